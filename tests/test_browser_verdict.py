"""The verdict at a glance in a real browser (Debian chromium via Playwright, software
WebGL): the default colour mode paints a closed pose in the failing colour, the legend
overlay stays over the 3D view when folders fold, the PASS/FAIL badge heads the panel,
and the tube fills the free view."""

from __future__ import annotations

import io
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from notchtube.app.dashboard import Session
from notchtube.app.dashboard._overlay import BADGE_LABEL, OVERLAY_ID, OVERLAY_LABEL
from notchtube.app.dashboard._scene import PANEL_FRACTION

from tests.support.browser import VIEWPORT, type_value, wait_for_text

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
GIZMO_PX = 80
"""px, the bottom-left corner where viser draws its coloured orientation gizmo."""


def _free_view(page: Any) -> np.ndarray:
    """RGB pixels of the 3D view left of the control panel, the legend overlay and the
    orientation gizmo painted white (their colours must not count as the tube)."""
    from PIL import Image

    overlay = page.locator(f"#{OVERLAY_ID}").bounding_box()
    pixels = np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"), dtype=np.int16)
    pixels = pixels.copy()
    if overlay is not None:
        x0, y0 = int(overlay["x"]) - 2, int(overlay["y"]) - 2
        x1, y1 = int(overlay["x"] + overlay["width"]) + 2, int(overlay["y"] + overlay["height"]) + 2
        pixels[max(y0, 0) : y1, max(x0, 0) : x1] = 255
    pixels[-GIZMO_PX:, :GIZMO_PX] = 255  # viser's orientation gizmo (red, green, blue)
    width = int(VIEWPORT["width"] * (1.0 - PANEL_FRACTION)) - 10
    return pixels[:, :width]


def _failing(pixels: np.ndarray) -> np.ndarray:
    """Mask of the failing colour (magenta, shaded): red and blue high, green near 0."""
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return (r > 110) & (b > 110) & (g < 0.45 * np.minimum(r, b))


def _passing(pixels: np.ndarray) -> np.ndarray:
    """Mask of viridis's teal-to-yellow half (the passing colours the D1 bands take)."""
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return (g > 90) & (g > r + 40) & (g > b - 30)


def _saturated(pixels: np.ndarray) -> np.ndarray:
    """Coloured pixels (bands, cables, gripper accents), not the greys of the grid,
    ghost, rigid ends or background."""
    return (pixels.max(axis=-1) - pixels.min(axis=-1)) > 60


def _until(page: Any, predicate: Callable[[np.ndarray], bool], timeout_s: float = 20.0) -> Any:
    """Screenshots until `predicate(free view pixels)` holds (software WebGL repaints
    within a few hundred ms); the last pixels either way."""
    deadline = time.monotonic() + timeout_s
    while True:
        pixels = _free_view(page)
        if predicate(pixels) or time.monotonic() > deadline:
            return pixels
        page.wait_for_timeout(400)


def _set_tension(page: Any, session: Session, tension: float) -> None:
    """Type a bending tension in the browser; until the session has pushed that pose."""
    type_value(page, "Bending tension (N)", f"{tension:g}")
    deadline = time.monotonic() + 30.0
    while session.state is None or session.state.bending_tension != tension:
        assert time.monotonic() < deadline, "the typed tension never reached the session"
        time.sleep(0.05)
    assert session.wait_idle(30)


def test_closed_pose_is_painted_in_the_failing_colour(page_session: tuple[Any, Session]) -> None:
    tab, session = page_session
    assert session.options_shown().colour_mode == "governing"
    _set_tension(tab, session, 0.2)  # D1 at 0.2 N: every notch below its limits (85 %)
    assert session.overlay.caption.startswith("all notches: stress governs")
    calm = _until(tab, lambda p: _passing(p).sum() > 1500 and _failing(p).sum() < 30)
    assert _passing(calm).sum() > 1500 and _failing(calm).sum() < 30, (
        _passing(calm).sum(),
        _failing(calm).sum(),
    )
    _set_tension(tab, session, 4.0)  # every notch closed at 6.97 % > 6 % recoverable
    wait_for_text(tab, "Notches closed: 12 of 12")
    closed = _until(tab, lambda p: _failing(p).sum() > 3000)
    failing, passing = _failing(closed).sum(), _passing(closed).sum()
    assert failing > 3000 and passing < 0.05 * failing, (failing, passing)
    # the coloured region fills a large part of the free view, well clear of the panel
    ys, xs = np.nonzero(_saturated(closed))
    height, width = closed.shape[:2]
    assert (xs.max() - xs.min()) > 0.4 * width and (ys.max() - ys.min()) > 0.25 * height


def test_straight_tube_spans_most_of_the_view_height(page_session: tuple[Any, Session]) -> None:
    tab, session = page_session
    _set_tension(tab, session, 0.0)
    pixels = _until(tab, lambda p: _saturated(p).sum() > 2000)
    ys, xs = np.nonzero(_saturated(pixels))
    assert (ys.max() - ys.min()) > 0.55 * pixels.shape[0]  # bands up to the gripper
    assert xs.min() > 0.05 * pixels.shape[1]  # not cut at the left edge


def test_legend_overlay_stays_over_the_view_when_folders_fold(
    page_session: tuple[Any, Session],
) -> None:
    tab, session = page_session
    overlay = tab.get_by_role("region", name=OVERLAY_LABEL)
    overlay.wait_for(timeout=15_000)
    wait_for_text(tab, "Governing criterion")
    for folder in ("Results", "Design"):  # fold them (Actuation stays open for the tension)
        tab.get_by_text(folder, exact=True).first.click()
    tab.get_by_text("Notches closed").first.wait_for(state="hidden", timeout=10_000)
    assert overlay.is_visible()
    text = overlay.inner_text()
    assert "Governing criterion" in text and session.overlay.caption in text
    assert "%" in text and "transverse tip load" in text
    box, canvas = overlay.bounding_box(), tab.locator("canvas").first.bounding_box()
    assert box is not None and canvas is not None
    assert canvas["x"] <= box["x"] and box["x"] + box["width"] <= canvas["x"] + canvas["width"]
    assert canvas["y"] <= box["y"] and box["y"] + box["height"] <= canvas["y"] + canvas["height"]
    # left of the control panel, not under it
    assert box["x"] + box["width"] <= VIEWPORT["width"] * (1.0 - PANEL_FRACTION) + 5
    loaded = tab.evaluate(
        "(id) => document.getElementById(id).querySelector('img').naturalWidth", OVERLAY_ID
    )
    assert loaded == 320  # the colour bar image decoded
    # the caption follows the pose without a reload
    _set_tension(tab, session, 4.0)
    tab.wait_for_function(
        "(args) => document.getElementById(args[0]).innerText.includes(args[1])",
        arg=[OVERLAY_ID, session.overlay.caption],
        timeout=15_000,
    )
    assert "strain" in session.overlay.caption


def test_badge_heads_the_panel_with_the_verdict(page_session: tuple[Any, Session]) -> None:
    tab, session = page_session
    badge = tab.get_by_role("status", name=BADGE_LABEL)
    tab.wait_for_function("() => document.body.innerText.includes('FAIL —')", timeout=30_000)
    text = badge.inner_text().strip()
    assert text == session.badge.text and text.startswith("FAIL — ")
    assert "\n" not in text and "%" in text
    colour = badge.evaluate("(e) => getComputedStyle(e).backgroundColor")
    assert colour == "rgb(198, 40, 40)"  # red: fails
    first = tab.get_by_text("Results", exact=True).first.bounding_box()
    assert badge.bounding_box()["y"] < first["y"]  # above every folder
