"""Undo/redo, reload, share links and the baseline in a real browser (Debian chromium via
Playwright, tests/support/browser.py)."""

from __future__ import annotations

import io
import re
from typing import Any

import numpy as np
import pytest
from notchtube.app.dashboard import Dashboard

from tests.support.browser import READOUT_JS, number_box, open_tab

pytestmark = [pytest.mark.filterwarnings("ignore::DeprecationWarning")]


def tension(page: Any) -> str:
    """The bending tension the readout shows, e.g. "2.00"."""
    match = re.search(r"F_b (\d+\.\d\d) N", page.evaluate(READOUT_JS))
    assert match, page.evaluate(READOUT_JS)
    return match.group(1)


def wait_text(page: Any, text: str, timeout: int = 15_000) -> None:
    page.wait_for_function("(t) => document.body.innerText.includes(t)", arg=text, timeout=timeout)


def wait_tension(page: Any, value: str) -> None:
    wait_text(page, f"F_b {value} N")
    assert tension(page) == value


def type_value(page: Any, label: str, value: str) -> None:
    box = number_box(page, label)
    box.fill(value)
    box.press("Enter")


def button(page: Any, name: str) -> Any:
    return page.get_by_role("button", name=name, exact=True)


def test_undo_and_redo_with_buttons_and_keys(page: Any) -> None:
    before = tension(page)
    type_value(page, "Bending tension (N)", "3.3")
    wait_tension(page, "3.30")
    button(page, "Undo").click()
    wait_tension(page, before)
    assert float(number_box(page, "Bending tension (N)").input_value()) == float(before)
    button(page, "Redo").click()
    wait_tension(page, "3.30")

    page.evaluate("document.activeElement.blur()")  # focus off the inputs
    page.keyboard.press("Control+z")
    wait_tension(page, before)
    page.keyboard.press("Control+Shift+z")
    wait_tension(page, "3.30")
    page.keyboard.press("Control+z")
    wait_tension(page, before)
    page.keyboard.press("Control+y")
    wait_tension(page, "3.30")

    number_box(page, "Notch count").focus()  # typing: Ctrl+Z belongs to the input
    page.keyboard.press("Control+z")
    page.wait_for_timeout(1500)
    assert tension(page) == "3.30"


def test_reload_opens_the_newest_design(page: Any) -> None:
    type_value(page, "Notch count", "9")
    wait_text(page, "of 9")
    page.wait_for_function("() => location.pathname.startsWith('/d/1.')", timeout=15_000)
    first = page.evaluate("location.pathname")
    page.reload()
    page.get_by_text("Bending angle Θ").first.wait_for(timeout=30_000)
    wait_text(page, "of 9")
    assert number_box(page, "Notch count").input_value() == "9"
    type_value(page, "Notch count", "8")  # after a reload, viser rewrites the URL too
    wait_text(page, "of 8")
    page.wait_for_function("(p) => location.pathname !== p", arg=first, timeout=15_000)
    page.wait_for_timeout(500)
    assert "websocket=" not in page.url
    page.reload()
    page.get_by_text("Bending angle Θ").first.wait_for(timeout=30_000)
    wait_text(page, "of 8")
    assert number_box(page, "Notch count").input_value() == "8"


def test_share_link_round_trip_in_a_fresh_context(
    browser: Any, dashboard: Dashboard, page: Any
) -> None:
    type_value(page, "Notch count", "10")
    wait_text(page, "of 10")
    type_value(page, "Bending tension (N)", "2.7")
    wait_tension(page, "2.70")
    field = number_box(page, "Share link")
    page.wait_for_function(
        "() => [...document.querySelectorAll('input')].some((i) => i.value.includes('/d/1.'))"
        " && location.pathname.startsWith('/d/1.')",
        timeout=15_000,
    )
    page.wait_for_timeout(300)
    link = field.input_value()
    assert link.startswith(dashboard.url + "/d/1.")
    assert link.endswith(page.evaluate("location.pathname"))
    other = open_tab(browser, link)  # a new context: no shared state but the link
    try:
        wait_text(other, "of 10")
        wait_tension(other, "2.70")
        assert number_box(other, "Notch count").input_value() == "10"
        wait_text(other, "Opened the shared design")
    finally:
        other.context.close()


def test_a_tampered_link_shows_one_line_and_opens_the_default(
    browser: Any, dashboard: Dashboard
) -> None:
    tab = open_tab(browser, f"{dashboard.url}/d/1.eJyrVkrOzy0oSi0uTk1RslIqS8wpTVWqBQBpGgn%3C")
    try:
        wait_text(tab, "share link: the data is not base64url")
        wait_text(tab, "Opened the default design instead.")
        assert f"of {dashboard.design.notches.count}" in tab.evaluate(READOUT_JS)
        assert tab.evaluate("document.querySelectorAll('script[src]').length") == 0
    finally:
        tab.context.close()


def test_baseline_pin_swap_and_clear_show_both_designs(page: Any) -> None:
    pinned = tension(page)
    button(page, "Pin as baseline").click()
    wait_text(page, "Compared with the baseline")
    moved = "1.10" if pinned != "1.10" else "2.20"
    type_value(page, "Bending tension (N)", moved)
    wait_tension(page, moved)
    wait_text(page, "Θ (°)")

    def theta_row() -> list[str]:
        text = page.evaluate(
            "() => [...document.querySelectorAll('tr')].map((r) => r.innerText)"
            ".find((t) => t.startsWith('Θ')) || ''"
        )
        return [cell.strip() for cell in text.split("\t")]

    page.wait_for_function(
        "() => [...document.querySelectorAll('tr')].some((r) => r.innerText.startsWith('Check')"
        " && /(PASS|FAIL)\\s+(PASS|FAIL)/.test(r.innerText))",
        timeout=60_000,
    )
    row = theta_row()
    base, current, delta = (float(v) for v in row[1:4])
    assert base != current and delta == pytest.approx(current - base, abs=0.011)
    shown = re.search(r"Bending angle Θ: (\d+\.\d\d)°", page.evaluate(READOUT_JS))
    assert shown and float(shown.group(1)) == pytest.approx(current, abs=0.006)

    button(page, "Swap").click()
    wait_tension(page, pinned)
    page.wait_for_function(
        "(c) => [...document.querySelectorAll('tr')].some((r) => r.innerText.startsWith('Θ')"
        " && r.innerText.split('\\t')[1].trim() === c)",
        arg=f"{current:.2f}",
        timeout=15_000,
    )  # the old current design is now the baseline
    button(page, "Clear baseline").click()
    page.wait_for_function(
        "() => !document.body.innerText.includes('Compared with the baseline')",
        timeout=15_000,
    )
    wait_text(page, "Cleared the baseline.")


def canvas_pixels(page: Any) -> np.ndarray:
    """RGB pixels of the 3D canvas region as the browser shows it (labels included)."""
    from PIL import Image

    png = page.locator("canvas").first.screenshot()
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def stable_pixels(page: Any) -> np.ndarray:
    """The canvas once two screenshots 0.5 s apart agree (software WebGL has drawn)."""
    last = canvas_pixels(page)
    for _ in range(20):
        page.wait_for_timeout(500)
        now = canvas_pixels(page)
        if np.array_equal(now, last):
            return now
        last = now
    raise AssertionError("the 3D view did not settle")


def view_without(page: Any, nodes: list[Any]) -> tuple[np.ndarray, np.ndarray]:
    """(shown, hidden): the free 3D view's pixels with the scene `nodes` shown and hidden
    (the same camera), under the legend overlay's strip, left of the control panel and right
    of the orientation gizmo. A late push (the analysis) between the shots changes the view
    back: then they are taken again (three tries)."""
    for _ in range(3):
        shown = stable_pixels(page)
        for node in nodes:
            node.visible = False
        hidden = stable_pixels(page)
        for node in nodes:
            node.visible = True
        if np.array_equal(shown, stable_pixels(page)):
            break
    else:
        raise AssertionError("the view kept changing")
    height, width = shown.shape[:2]
    view = (slice(int(0.15 * height), height), slice(80, int(0.68 * width)))
    return shown[view], hidden[view]


def test_the_baseline_ghost_leaves_the_current_tube_colours_unchanged(
    page_session: tuple[Any, Any],
) -> None:
    """Pinned at 2 N and moved to 1 N: the ghost is drawn (pixels change where it is), but
    every pixel of the current tube's stress colours is the same with the ghost shown as
    with it hidden (the old ghost lay over the tube and tinted it blue)."""
    page, session = page_session
    type_value(page, "Bending tension (N)", "2")
    wait_tension(page, "2.00")
    button(page, "Pin as baseline").click()
    wait_text(page, "Compared with the baseline")
    type_value(page, "Bending tension (N)", "1")
    wait_tension(page, "1.00")
    page.wait_for_function(
        "() => [...document.querySelectorAll('tr')].some((r) => r.innerText.startsWith('Check')"
        " && /(PASS|FAIL)\\s+(PASS|FAIL)/.test(r.innerText))",
        timeout=60_000,
    )
    scene = session.scene
    for _ in range(100):
        if scene.baseline_shown:
            break
        page.wait_for_timeout(100)
    assert scene.baseline_shown and session.wait_idle(30)

    shown, hidden = view_without(page, [scene._baseline_node, scene._baseline_label])
    changed = np.any(np.abs(shown - hidden) > 4, axis=2)
    assert changed.mean() > 0.002, "the ghost is not drawn"
    # the tube's stress colours (viridis / magenta: saturated; the grid, the straight
    # ghost, the gripper and the page are grey or white; the cables are thin lines)
    tube = (hidden.max(axis=2) - hidden.min(axis=2)) > 60
    assert tube.mean() > 0.002, "no coloured tube pixels found"
    assert not np.any(changed & tube), f"{np.sum(changed & tube)} tube pixels tinted"
    # and the ghost stands apart: every changed pixel is left of the tube's pixels
    tube_left = np.nonzero(tube.any(axis=0))[0].min()
    assert np.nonzero(changed.any(axis=0))[0].max() < tube_left


def test_the_straight_outline_does_not_tint_the_tube(page_session: tuple[Any, Any]) -> None:
    """The straight tube is a phantom outline (lines), not a translucent solid: shown or
    hidden, the tube's stress colours are the same except where a one-pixel line crosses
    them (the old solid tinted the whole overlap with the bent tube near the base)."""
    page, session = page_session
    type_value(page, "Bending tension (N)", "0.5")
    wait_tension(page, "0.50")
    assert session.wait_idle(30)
    scene = session.scene
    assert scene._ghost is not None and scene._ghost.visible
    shown, hidden = view_without(page, [scene._ghost])
    changed = np.any(np.abs(shown - hidden) > 4, axis=2)
    assert changed.mean() > 0.0005, "the outline is not drawn"
    tube = (hidden.max(axis=2) - hidden.min(axis=2)) > 60
    assert tube.mean() > 0.002, "no coloured tube pixels found"
    # lines only: a small share of the tube's pixels, not a tinted area
    assert np.sum(changed & tube) < 0.05 * np.sum(tube), np.sum(changed & tube)
