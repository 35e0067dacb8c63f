"""Real-browser tests of the dashboard: Debian chromium driven by Playwright (software WebGL).

Set NOTCHTUBE_SCREENSHOTS=1 to also save README screenshots into docs/screenshots/.
"""

from __future__ import annotations

import io
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from notchtube.app.dashboard import Dashboard

from tests.support.browser import number_box, open_tab, readout

SCREENSHOTS = Path(__file__).resolve().parent.parent / "docs" / "screenshots"

pytestmark = [
    pytest.mark.filterwarnings("ignore::DeprecationWarning"),
]


def canvas_pixels(page: Any) -> np.ndarray:
    """RGB pixels of the 3D canvas as rendered."""
    from PIL import Image as image

    png = page.locator("canvas").first.screenshot()
    return np.asarray(image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def settle(page: Any, seconds: float = 0.6) -> None:
    """Give software WebGL a few frames to draw the latest scene."""
    page.wait_for_timeout(int(seconds * 1000))


def save_screenshot(page: Any, name: str) -> None:
    if os.environ.get("NOTCHTUBE_SCREENSHOTS") == "1":
        SCREENSHOTS.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(SCREENSHOTS / name))


def test_page_loads_with_canvas_and_panels(page: Any) -> None:
    assert page.locator("canvas").first.is_visible()
    for label in ("Bending tension (N)", "Gripper tension (N)", "Notch count", "Branch"):
        assert page.get_by_text(label, exact=True).first.is_visible()
    text = readout(page)
    assert "°" in text and "Solver: converged" in text
    page.get_by_text("Stress check:").first.wait_for(timeout=30_000)
    if os.environ.get("NOTCHTUBE_SCREENSHOTS") == "1":
        box = number_box(page, "Bending tension (N)")  # the README shows D1 bent by 2 N
        box.fill("2")
        box.press("Enter")
        page.wait_for_function(
            "() => document.body.innerText.includes('F_b 2.00 N')", timeout=10_000
        )
        page.wait_for_timeout(1500)  # the check and the badge follow the live view
        page.evaluate(  # typing scrolled the panel: show its top (badge, history, results)
            "() => { document.activeElement?.blur(); for (const e of"
            " document.querySelectorAll('*')) if (e.scrollTop) e.scrollTop = 0; }"
        )
        settle(page, 1.5)
        save_screenshot(page, "dashboard.png")
        box = number_box(page, "Gripper tension (N)")
        box.fill("1.5")
        box.press("Enter")
        page.wait_for_function(
            "() => document.body.innerText.includes('F_g 1.50 N')", timeout=10_000
        )
        for folder in ("Results", "Actuation", "Design", "Plots"):  # fold to reach the plots
            page.get_by_text(folder, exact=True).first.click()
        page.get_by_text("Θ vs bending tension").first.wait_for(timeout=30_000)
        page.get_by_text("Θ vs bending tension").first.scroll_into_view_if_needed()
        settle(page, 1.5)
        save_screenshot(page, "dashboard-plots.png")


def test_tension_slider_changes_readout_and_rendered_image(page: Any) -> None:
    settle(page)
    before_text, before_pixels = readout(page), canvas_pixels(page)
    box = number_box(page, "Bending tension (N)")
    box.focus()
    started = time.perf_counter()
    for _ in range(10):  # 10 steps of 0.05 N from D1's 0 N, as fast as the keyboard repeats
        page.keyboard.press("ArrowUp")
    page.wait_for_function("() => document.body.innerText.includes('F_b 0.50 N')", timeout=10_000)
    elapsed = time.perf_counter() - started
    after_text = readout(page)
    assert after_text != before_text
    settle(page)
    after_pixels = canvas_pixels(page)
    changed = np.mean(np.any(np.abs(after_pixels - before_pixels) > 30, axis=2))
    assert changed > 0.001, f"only {100 * changed:.3f} % of the canvas pixels changed"
    assert elapsed < 10.0


def test_two_tabs_hold_different_designs(browser: Any, dashboard: Dashboard) -> None:
    first, second = open_tab(browser, dashboard.url), open_tab(browser, dashboard.url)
    try:
        count = number_box(first, "Notch count")
        count.fill("8")
        count.press("Enter")
        first.wait_for_function("() => document.body.innerText.includes('of 8')", timeout=10_000)
        second.wait_for_timeout(500)
        assert "of 12" in readout(second)
        assert number_box(second, "Notch count").input_value() == "12"
    finally:
        first.context.close()
        second.context.close()


def test_stl_download_arrives_and_is_watertight(page: Any, tmp_path: Path) -> None:
    import trimesh

    page.get_by_text("Files", exact=True).first.click()
    button = page.get_by_role("button", name="Download STL")
    button.wait_for(timeout=10_000)
    with page.expect_download(timeout=60_000) as info:
        button.click()
    download = info.value
    assert download.suggested_filename.endswith(".stl")
    target = tmp_path / download.suggested_filename
    download.save_as(str(target))
    mesh = trimesh.load(str(target), file_type="stl")
    assert mesh.is_watertight and mesh.volume > 0.0
