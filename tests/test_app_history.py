"""Undo/redo, share links and the baseline on a real dashboard server, driven at the
protocol level (tests.support.probe); the browser side is tests/test_browser_history.py."""

from __future__ import annotations

import base64
import html
import math
import time
import urllib.error
import urllib.request
import zlib
from typing import Any

import numpy as np
import pytest
from notchtube.app.dashboard import Dashboard
from notchtube.app.dashboard._page import js_string
from notchtube.app.dashboard._share import decode, encode
from notchtube.solvers.design import Design

from tests.support.probe import ProbeClient
from tests.support.tabs import Tab


def open_at(board: Dashboard, url: str) -> tuple[ProbeClient, Any]:
    """A probe tab whose page is `url` (its websocket connects to the same path)."""
    before = set(board.sessions)
    probe = ProbeClient(url)
    session = board.wait_for_session(before)
    assert session.wait_idle(30)
    return probe, session


def settle(tab: Tab) -> None:
    assert tab.session.wait_idle(30)


def eventually(condition: Any, timeout: float = 30.0) -> bool:
    """Poll `condition()` until it holds (background work such as the check)."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


def test_undo_redo_and_reset_walk_edits_and_a_preset(tab: Tab) -> None:
    s = tab.session
    opened = s.design
    tab.set("cables.bending_tension", 3.0)
    time.sleep(0.6)  # a separate step, not part of a drag
    tab.set("notches.count", 10)
    after_edits = s.design
    s.load_preset("unilateral-wrist")
    settle(tab)
    preset = s.design
    assert preset.notches.pattern == "unilateral" and s.keep.position == (3, 4)

    s.undo()
    settle(tab)
    assert s.design == after_edits and "of 10" in tab.results
    assert tab.session.panels.controls["notches.count"].handle.value == 10
    s.undo()
    settle(tab)
    assert s.design.notches.count == 12 and s.design.cables.bending_tension == 3.0
    assert "F_b 3.00 N" in tab.results
    s.undo()
    settle(tab)
    assert s.design == opened and s.keep.position == (0, 4)
    s.undo()
    settle(tab)
    assert s.design == opened and "Nothing to undo" in tab.status
    for _ in range(3):
        s.redo()
        settle(tab)
    assert s.design == preset and s.keep.position == (3, 4)
    s.reset()
    settle(tab)
    assert s.design == opened and s.keep.position == (4, 5)  # reset is a step too
    s.undo()
    settle(tab)
    assert s.design == preset


def test_a_slider_drag_is_one_undo_step(tab: Tab) -> None:
    s = tab.session
    before = s.design
    start = s.keep.position[0]
    for i in range(12):  # a drag: 12 values 30 ms apart
        tab.probe.set_value("Bending tension (N)", round(1.0 + 0.1 * i, 2))
        time.sleep(0.03)
    settle(tab)
    assert s.design.cables.bending_tension == pytest.approx(2.1)
    assert s.keep.position[0] == start + 1
    s.undo()
    settle(tab)
    assert s.design == before


def test_undo_applies_within_one_live_update(tab: Tab) -> None:
    s = tab.session
    tab.set("cables.friction", 0.3)
    target = s.keep._history._entries[s.keep.position[0] - 1].value
    pushes = len(s.timings)
    started = time.perf_counter()
    s.undo()
    settle(tab)
    assert len(s.timings) == pushes + 1  # one live update pushed the undone design
    assert s.design == target and s.state is not None and s.state.design == target
    assert time.perf_counter() - started < 5.0


def test_history_buttons_over_the_protocol_and_a_forged_label(tab: Tab) -> None:
    s = tab.session
    before = s.design
    tab.set("cables.friction", 0.25)
    tab.probe.set_value("History", "Undo")
    tab.probe.wait_for(lambda _p: s.keep.position[0] == 0 or s.design == before, 10)
    settle(tab)
    assert s.design == before
    tab.probe.set_value("History", "Redo")
    time.sleep(0.3)
    settle(tab)
    assert s.design.cables.friction == 0.25
    tab.probe.set_value("History", "<img src=x onerror=alert(1)>")  # not offered: ignored
    time.sleep(0.3)
    settle(tab)
    assert s.design.cables.friction == 0.25 and s.errors == 0


def test_share_link_opens_the_same_design_and_view(dashboard: Dashboard, tab: Tab) -> None:
    s = tab.session
    s.panels.colour_mode.value = "strain"
    s.panels.branch.value = "unloading"
    tab.set("notches.count", 9)
    tab.set("cables.bending_tension", 2.5)
    link = s.keep.link
    token = link.rsplit("/d/", 1)[1]
    assert link.startswith(dashboard.url + "/d/1.")
    assert decode(token).design == s.design
    assert js_string(token) in s.keep._url.script  # the page URL becomes the link
    assert tab.probe.wait_for(lambda p: p.values.get(p.labels.get("Share link")) == link)

    with urllib.request.urlopen(link, timeout=10) as page:  # a reload / a fresh browser
        assert page.status == 200 and page.headers["Content-Type"].startswith("text/html")
        assert b'<div id="root">' in page.read()
    probe, other = open_at(dashboard, link)
    try:
        assert other.design == s.design
        assert other.options_shown() == s.options_shown()
        assert other.options_shown().colour_mode == "strain"
        assert "Opened the shared design" in html.unescape(other.panels.status.content)
        assert other.keep.link.endswith(token)
    finally:
        probe.close()


@pytest.mark.parametrize(
    ("token", "expected"),
    [
        ("1.!!!!", "not base64url"),
        ("1.aGVsbG8h", "not zlib-compressed"),
        ("9.eJyrVgpIzCtRslIqSS0uUaoFAC5HBZI", "version '9' is not supported"),
        ("1." + "A" * 7000, "the limit is 6000"),
        ("hello", "is not a share link token"),
    ],
)
def test_a_tampered_link_opens_the_default_design_with_one_line(
    dashboard: Dashboard, token: str, expected: str
) -> None:
    probe, session = open_at(dashboard, f"{dashboard.url}/d/{token}")
    try:
        status = html.unescape(session.panels.status.content)
        assert session.design == dashboard.design and session.errors == 0
        assert status.startswith("**Error:** share link: ") and expected in status
        assert "\n" not in status and "Opened the default design instead." in status
    finally:
        probe.close()


def test_a_link_with_an_invalid_design_value_names_the_key(dashboard: Dashboard) -> None:
    version = encode(Design.default(), {}).split(".", 1)[0]

    payload = b'{"p": "default", "d": {"notches.count": 100000}}'
    token = f"{version}." + base64.urlsafe_b64encode(zlib.compress(payload)).rstrip(b"=").decode()
    probe, session = open_at(dashboard, f"{dashboard.url}/d/{token}")
    try:
        status = html.unescape(session.panels.status.content)
        assert "share link: notches.count: " in status and "100000" in status
        assert session.design == dashboard.design
    finally:
        probe.close()


def test_only_share_paths_serve_the_page(dashboard: Dashboard) -> None:
    for path in ("/d/a/b", "/d/", "/d/../index.html"):
        with pytest.raises(urllib.error.HTTPError) as info:
            urllib.request.urlopen(dashboard.url + path, timeout=10)
        assert info.value.code == 404, path


def test_baseline_pin_compare_swap_and_clear(tab: Tab) -> None:
    s = tab.session
    tab.set("cables.bending_tension", 2.0)
    pinned = s.design
    s.pin_baseline()
    tab.set("cables.bending_tension", 1.0)
    assert eventually(
        lambda: s.plots.baseline is not None and "| Check | …" not in s.baseline.readout.content
    )
    settle(tab)
    text = html.unescape(s.baseline.readout.content)
    assert s.baseline.ghost_shown and s.plots.baseline is not None
    base_theta = s.baseline.pinned.state.bending_angle
    assert base_theta > s.state.bending_angle > 0.0
    row = next(line for line in text.splitlines() if line.startswith("| Θ"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert float(cells[1]) == pytest.approx(math.degrees(base_theta), abs=0.006)
    assert float(cells[2]) == pytest.approx(math.degrees(s.state.bending_angle), abs=0.006)
    assert float(cells[3]) == pytest.approx(float(cells[2]) - float(cells[1]), abs=0.011)
    assert "| Check |" in text and "Tip deflection" in text

    current = s.design
    s.swap_baseline()
    settle(tab)
    assert s.design == pinned and s.baseline.pinned.design == current
    s.clear_baseline()
    settle(tab)
    assert s.baseline.pinned is None and not s.baseline.ghost_shown
    assert s.baseline.readout.content == ""
    assert eventually(lambda: s.plots.baseline is None, 10)


def _inside(box: np.ndarray, low: Any, high: Any) -> bool:
    return bool(
        np.all(box[0] >= np.asarray(low) - 1e-6) and np.all(box[1] <= np.asarray(high) + 1e-6)
    )


def test_baseline_ghost_stands_beside_the_tube_and_the_fe_skin(tab: Tab) -> None:
    """The ghost is the baseline bent to its pinned pose, standing left (-x) of everything
    the current design can sweep (straight to fully closed) and of the FE skin, never over
    the tube; the camera frames it, and clearing it frames the segment alone again."""
    from notchtube.app.dashboard._baseline import BASELINE_GAP_OD
    from notchtube.app.dashboard._scene import fea_skin
    from notchtube.geometry import bend_tube, tube_mesh

    s = tab.session
    tab.set("cables.bending_tension", 2.0)
    s.pin_baseline()
    tab.set("cables.bending_tension", 1.0)
    assert eventually(lambda: s.scene.baseline_shown)
    settle(tab)
    scene, pinned = s.scene, s.baseline.pinned
    sweep = scene._framing  # the current design's sweep box, every pose, gripper included
    box = scene.baseline_box
    od = pinned.design.tube.outer_diameter
    gap = sweep.low[0] - box[1, 0]
    assert gap == pytest.approx(BASELINE_GAP_OD * od, rel=1e-4)  # left of the whole sweep
    assert _inside(box, scene.camera_framing.low, scene.camera_framing.high)
    bent = bend_tube(tube_mesh(pinned.design), pinned.state.chain).vertices
    extent = bent.max(axis=0) - bent.min(axis=0)  # the pinned pose: bent at 2 N
    np.testing.assert_allclose(box[1] - box[0], extent, atol=1e-4)
    now = bend_tube(tube_mesh(s.design), s.state.chain).vertices  # the 1 N pose on screen
    assert extent[0] > np.ptp(now[:, 0]) > od  # the ghost is bent further than the tube

    # an FE skin beside the tube pushes the ghost further left, clear of it
    mesh = tube_mesh(s.design)
    skin = fea_skin(s.design, mesh.vertices, mesh.faces, np.zeros(len(mesh.vertices)))
    scene.show_fea_skin(skin, True)
    skin_left = skin.position[0] + float(np.min(skin.vertices[:, 0]))
    assert scene.baseline_box[1, 0] == pytest.approx(skin_left - BASELINE_GAP_OD * od, rel=1e-4)
    assert _inside(scene.baseline_box, scene.camera_framing.low, scene.camera_framing.high)
    scene.remove_fea_skin()
    np.testing.assert_allclose(scene.baseline_box, box, atol=1e-9)  # back beside the sweep

    s.clear_baseline()
    settle(tab)
    assert not scene.baseline_shown and scene.baseline_box is None
    assert scene.camera_framing == scene._framing  # the segment alone again
