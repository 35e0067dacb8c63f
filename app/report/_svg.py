"""Static x-y charts as inline SVG text: the dashboard's plot series (`Curve`s of
`app/dashboard/_plots.py`) drawn with axes, ticks, a title and a legend.

No scripts, no external references; every text is escaped. Lengths in SVG user units
(1 unit = 1 CSS px at 100 %).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from html import escape

import numpy as np
from notchtube.app.dashboard._plots import Curve, assemble, xy_scales

WIDTH = 520
"""Chart width, SVG units."""
PLOT_HEIGHT = 250
"""Height of the plotting area, SVG units."""
LEFT, RIGHT, TOP, BOTTOM = 62, 16, 30, 42
"""Margins around the plotting area (axis labels and ticks), SVG units."""
LEGEND_ROW = 17
"""Height of one legend row, SVG units."""
LEGEND_CHARS = 32
"""Longest legend label that still fits two entries per row, characters."""
FONT = 'font-family="DejaVu Sans, Arial, sans-serif"'


@dataclass(frozen=True)
class Chart:
    """One x-y chart: what the dashboard's Plots folder draws for one plot."""

    title: str
    x_label: str
    y_label: str
    curves: tuple[Curve, ...]
    integer_x: bool = False
    """Whole-number ticks on x (notch numbers)."""


def nice_ticks(lo: float, hi: float, count: int = 6, integer: bool = False) -> list[float]:
    """About `count` round tick values (1, 2, 2.5 or 5 x 10^k apart) inside [lo, hi];
    whole numbers only when `integer`."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [lo] if math.isfinite(lo) else []
    raw = (hi - lo) / max(count - 1, 1)
    power = 10.0 ** math.floor(math.log10(raw))
    step = next(m * power for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * power >= raw)
    if integer:
        step = max(1.0, round(step))
    first = math.ceil(lo / step - 1e-9) * step
    ticks = []
    value = first
    while value <= hi + 1e-9 * step:
        ticks.append(0.0 if abs(value) < 1e-12 * step else value)
        value += step
    return ticks


def _label(value: float) -> str:
    return f"{value:.6g}"


def _dash(style: dict[str, object]) -> str:
    dash = style.get("dash")
    if isinstance(dash, (list, tuple)) and dash:
        return f' stroke-dasharray="{" ".join(f"{float(d):g}" for d in dash)}"'
    return ""


def chart_svg(chart: Chart) -> str:
    """The chart as one `<svg>` element (inline SVG for HTML and WeasyPrint)."""
    data, _ = assemble(chart.x_label, chart.curves)
    y_lo, y_hi = xy_scales(data)["y"]["range"]
    x_axis = data[0]
    x_lo, x_hi = (float(x_axis.min()), float(x_axis.max())) if len(x_axis) else (0.0, 1.0)
    if x_hi <= x_lo:
        x_lo, x_hi = x_lo - 0.5, x_hi + 0.5
    if y_hi <= y_lo:
        y_lo, y_hi = y_lo - 0.5, y_hi + 0.5
    plot_w = WIDTH - LEFT - RIGHT
    longest = max((len(str(c.style.get("label", ""))) for c in chart.curves), default=0)
    per_row = 2 if longest <= LEGEND_CHARS else 1
    rows = math.ceil(len(chart.curves) / per_row)
    height = TOP + PLOT_HEIGHT + BOTTOM + rows * LEGEND_ROW + 6

    def sx(x: float) -> float:
        return LEFT + (x - x_lo) / (x_hi - x_lo) * plot_w

    def sy(y: float) -> float:
        return TOP + PLOT_HEIGHT - (y - y_lo) / (y_hi - y_lo) * PLOT_HEIGHT

    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class="chart" width="{WIDTH}" '
        f'height="{height}" viewBox="0 0 {WIDTH} {height}" role="img" '
        f'aria-label="{escape(chart.title)}">',
        f'<text x="{WIDTH / 2:.1f}" y="18" text-anchor="middle" font-size="14" '
        f'font-weight="bold" {FONT}>{escape(chart.title)}</text>',
        f'<rect x="{LEFT}" y="{TOP}" width="{plot_w}" height="{PLOT_HEIGHT}" fill="#fafafa" '
        'stroke="#999" stroke-width="1"/>',
    ]
    for x in nice_ticks(x_lo, x_hi, 7, chart.integer_x):
        px = sx(x)
        out.append(
            f'<line x1="{px:.1f}" y1="{TOP}" x2="{px:.1f}" y2="{TOP + PLOT_HEIGHT}" '
            'stroke="#e2e2e2" stroke-width="1"/>'
            f'<text x="{px:.1f}" y="{TOP + PLOT_HEIGHT + 15}" text-anchor="middle" '
            f'font-size="11" {FONT}>{escape(_label(x))}</text>'
        )
    for y in nice_ticks(y_lo, y_hi, 6):
        py = sy(y)
        out.append(
            f'<line x1="{LEFT}" y1="{py:.1f}" x2="{LEFT + plot_w}" y2="{py:.1f}" '
            'stroke="#e2e2e2" stroke-width="1"/>'
            f'<text x="{LEFT - 5}" y="{py + 4:.1f}" text-anchor="end" font-size="11" '
            f"{FONT}>{escape(_label(y))}</text>"
        )
    out.append(
        f'<text x="{LEFT + plot_w / 2:.1f}" y="{TOP + PLOT_HEIGHT + 33}" text-anchor="middle" '
        f'font-size="12" {FONT}>{escape(chart.x_label)}</text>'
        f'<text x="14" y="{TOP + PLOT_HEIGHT / 2:.1f}" text-anchor="middle" font-size="12" '
        f'transform="rotate(-90 14 {TOP + PLOT_HEIGHT / 2:.1f})" {FONT}>'
        f"{escape(chart.y_label)}</text>"
    )
    for curve in chart.curves:
        out.extend(_curve(curve, sx, sy))
    legend_top = TOP + PLOT_HEIGHT + BOTTOM
    column = (WIDTH - LEFT) / per_row
    for i, curve in enumerate(chart.curves):
        x0 = LEFT + (i % per_row) * column
        y0 = legend_top + (i // per_row) * LEGEND_ROW
        out.append(_legend_entry(curve, x0, y0))
    out.append("</svg>")
    return "".join(out)


def _style(curve: Curve) -> tuple[str, float, dict[str, object] | None]:
    style = curve.style
    stroke = str(style.get("stroke", "#333333"))
    width = float(style.get("width", 2) or 0)
    points = style.get("points")
    return stroke, width, points if isinstance(points, dict) and points.get("show") else None


def _curve(curve: Curve, sx: Callable[[float], float], sy: Callable[[float], float]) -> list[str]:
    """SVG of one series: its polyline pieces between NaNs, and its point markers."""
    stroke, width, points = _style(curve)
    x, y = np.asarray(curve.x, float), np.asarray(curve.y, float)
    keep = np.isfinite(x) & np.isfinite(y)
    out: list[str] = []
    if curve.line and width > 0:
        order = np.argsort(x, kind="stable") if len(x) else np.zeros(0, int)
        for piece in _runs(keep[order]):
            idx = order[piece]
            if len(idx) < 2:
                continue
            coords = " ".join(
                f"{sx(a):.1f},{sy(b):.1f}" for a, b in zip(x[idx], y[idx], strict=True)
            )
            out.append(
                f'<polyline points="{coords}" fill="none" stroke="{escape(stroke)}" '
                f'stroke-width="{width:g}"{_dash(curve.style)}/>'
            )
    if points is not None or not curve.line:
        size = float(points.get("size", 8)) if points else 8.0
        fill = str(points.get("fill", stroke)) if points else stroke
        for a, b in zip(x[keep], y[keep], strict=True):
            out.append(
                f'<circle cx="{sx(a):.1f}" cy="{sy(b):.1f}" r="{size / 2:.1f}" '
                f'fill="{escape(fill)}" stroke="{escape(stroke)}"/>'
            )
    return out


def _runs(mask: np.ndarray) -> list[np.ndarray]:
    """Index arrays of the runs of True in `mask`."""
    idx = np.flatnonzero(mask)
    if not len(idx):
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1) + 1
    return list(np.split(idx, breaks))


def _legend_entry(curve: Curve, x0: float, y0: float) -> str:
    stroke, width, points = _style(curve)
    label = escape(str(curve.style.get("label", "")))
    mid = y0 + 6
    if curve.line and width > 0:
        swatch = (
            f'<line x1="{x0:.1f}" y1="{mid:.1f}" x2="{x0 + 22:.1f}" y2="{mid:.1f}" '
            f'stroke="{escape(stroke)}" stroke-width="{width:g}"{_dash(curve.style)}/>'
        )
    else:
        fill = str(points.get("fill", stroke)) if points else stroke
        swatch = f'<circle cx="{x0 + 11:.1f}" cy="{mid:.1f}" r="4" fill="{escape(fill)}"/>'
    return f'{swatch}<text x="{x0 + 28:.1f}" y="{mid + 4:.1f}" font-size="11" {FONT}>{label}</text>'


def charts_svg(charts: Sequence[Chart]) -> list[str]:
    """`chart_svg` of each chart."""
    return [chart_svg(c) for c in charts]
