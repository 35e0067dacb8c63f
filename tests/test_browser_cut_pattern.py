"""The SVG cut pattern opened directly in a real browser (Debian chromium) at true scale:
its strokes are visible (screen-pixel wide), where 0.01 mm strokes rendered next to blank."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
from notchtube.geometry.cutpattern import cut_pattern, svg_bytes
from notchtube.solvers import Design
from PIL import Image


def red_pixels(browser: Any, path: Path) -> tuple[int, tuple[int, int]]:
    """Clearly red pixels of the file opened at 100 % (true scale: 96 px per inch)."""
    page = browser.new_page(viewport={"width": 300, "height": 300})
    try:
        page.goto(path.as_uri())
        box = page.evaluate(
            "(() => { const r = document.documentElement.getBoundingClientRect();"
            " return [r.width, r.height]; })()"
        )
        image = np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB")).astype(int)
    finally:
        page.close()
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return int(((r > 150) & (g < 130) & (b < 130)).sum()), (round(box[0]), round(box[1]))


def test_the_svg_is_legible_at_true_scale(browser: Any, tmp_path: Path) -> None:
    design = Design.default()
    pattern = cut_pattern(design)
    ours = tmp_path / "pattern.svg"
    ours.write_bytes(svg_bytes(pattern, design.name))
    count, size = red_pixels(browser, ours)
    # True scale: 9.42 x 14.25 mm is 35.6 x 53.9 CSS px.
    assert size == (round(pattern.stock_width / 25.4 * 96), round(pattern.stock_length / 25.4 * 96))
    # 24 window outlines of about 9 mm (34 px) each, drawn one pixel wide.
    assert count > 300
    # The same drawing with 0.01 mm strokes (what the file used to have) is nearly blank.
    old = ours.read_text().replace('vector-effect="non-scaling-stroke"', "")
    old = old.replace('stroke-width="1"', 'stroke-width="0.01"')
    thin = tmp_path / "thin.svg"
    thin.write_text(old)
    assert red_pixels(browser, thin)[0] < count / 10
