"""The laser cut pattern: every notch window unrolled from the outer surface, as DXF, SVG and JSON.

Plane geometry and file contents (bytes) only; must not build meshes or write files (export does).
"""

from __future__ import annotations

import importlib.metadata
import io
import json
import math
from dataclasses import dataclass
from xml.sax.saxutils import escape

from notchtube.geometry.errors import GeometryError
from notchtube.geometry.notchcut import notch_cuts
from notchtube.solvers.design import Design

QUARTER_BULGE = math.tan(math.pi / 8)
"""DXF bulge of a 90 deg counter-clockwise arc (tan of a quarter of the included angle)."""


@dataclass(frozen=True)
class Window:
    """One window outline in the unrolled plane, mm: a rectangle with filleted corners.

    x = arc length on the outer diameter from the seam, y = axial position from the base.
    """

    notch: int
    """1-based notch number."""
    x_min: float
    x_max: float
    y_min: float
    y_max: float
    fillet_radius: float
    """mm, corner radius (the requested fillet, capped at half the width and height)."""
    through: bool
    """The cut opens the wall (False: a blind flat of a shallow parallel-wall cut)."""

    @property
    def area(self) -> float:
        """Enclosed area, mm^2: the rectangle minus (4 - pi) r^2 for its four fillets."""
        r = self.fillet_radius
        return (self.x_max - self.x_min) * (self.y_max - self.y_min) - (4.0 - math.pi) * r * r

    def outline(self) -> list[tuple[float, float, float]]:
        """Closed counter-clockwise outline as DXF (x, y, bulge) vertices: the bulge of a
        vertex describes the segment to the next one (0 straight, tan(pi/8) a fillet)."""
        x0, x1, y0, y1, r = self.x_min, self.x_max, self.y_min, self.y_max, self.fillet_radius
        b = QUARTER_BULGE if r > 0.0 else 0.0
        points = [
            (x0 + r, y0, 0.0),
            (x1 - r, y0, b),
            (x1, y0 + r, 0.0),
            (x1, y1 - r, b),
            (x1 - r, y1, 0.0),
            (x0 + r, y1, b),
            (x0, y1 - r, 0.0),
            (x0, y0 + r, b),
        ]
        out = []  # drop a vertex whose segment has zero length (no fillet, or a full round)
        for i, p in enumerate(points):
            q = points[(i + 1) % len(points)]
            if math.hypot(q[0] - p[0], q[1] - p[1]) > 1e-12:
                out.append(p)
        return out


@dataclass(frozen=True)
class CutPattern:
    """The unrolled tube: stock rectangle [0, stock_width] x [0, stock_length], mm."""

    stock_width: float
    """pi * OD, mm."""
    stock_length: float
    """Segment length L, mm."""
    seam_angle: float
    """rad, polar angle (from +x towards +y) of the seam x = 0; x grows with the angle."""
    windows: tuple[Window, ...]
    """Every window, base first; bilateral notches give two each (the -x one first)."""


def cut_pattern(design: Design) -> CutPattern:
    """Window outlines of `design` on the unrolled outer surface.

    The seam runs along the middle of the +y beam (bilateral) or of the spine (unilateral),
    where no window crosses it. `notches.stop_gap` is not drawn (plain windows).
    """
    r_o = design.tube.outer_radius
    n = design.notches
    seam = 0.5 * math.pi if n.pattern == "bilateral" else math.pi
    width = 2.0 * math.pi * r_o
    windows = []
    for j, (cut, start, h) in enumerate(
        zip(notch_cuts(design), n.notch_starts, n.widths, strict=True)
    ):
        half = r_o * cut.window_half_angle
        centres = sorted(r_o * ((c - seam) % (2.0 * math.pi)) for c in cut.window_centres)
        for centre in centres:
            x0, x1 = centre - half, centre + half
            if not (x0 > 0.0 and x1 < width):
                raise GeometryError(f"cut pattern: window of notch {j + 1} crosses the seam")
            fillet = min(design.manufacturing.fillet_radius, 0.5 * (x1 - x0), 0.5 * h)
            windows.append(Window(j + 1, x0, x1, start, start + h, fillet, cut.through))
    return CutPattern(
        stock_width=width, stock_length=n.segment_length, seam_angle=seam, windows=tuple(windows)
    )


def program_version() -> str:
    """The installed notchtube version, or "0+unknown" when it is not installed."""
    try:
        return importlib.metadata.version("notchtube")
    except importlib.metadata.PackageNotFoundError:
        return "0+unknown"


def dxf_bytes(pattern: CutPattern) -> bytes:
    """DXF (R2010, mm): one closed LWPOLYLINE per window on layer CUT (fillets as bulges),
    the stock rectangle on layer STOCK."""
    import ezdxf
    from ezdxf import units

    doc = ezdxf.new("R2010", setup=False)
    doc.units = units.MM
    doc.header["$MEASUREMENT"] = 1  # metric
    doc.layers.add("CUT", color=1)
    doc.layers.add("STOCK", color=5)
    msp = doc.modelspace()
    w, length = pattern.stock_width, pattern.stock_length
    msp.add_lwpolyline(
        [(0.0, 0.0), (w, 0.0), (w, length), (0.0, length)],
        close=True,
        dxfattribs={"layer": "STOCK"},
    )
    for window in pattern.windows:
        msp.add_lwpolyline(window.outline(), format="xyb", close=True, dxfattribs={"layer": "CUT"})
    stream = io.StringIO()
    doc.write(stream)
    return stream.getvalue().encode(doc.output_encoding)


def svg_bytes(pattern: CutPattern, title: str = "") -> bytes:
    """SVG in mm (viewBox = stock): group STOCK holds the stock outline, group CUT one path
    per window. SVG's y points down, so the base (y = 0) is at the bottom edge."""
    w, length = pattern.stock_width, pattern.stock_length

    def pt(x: float, y: float) -> str:
        return f"{_num(x)} {_num(length - y)}"

    paths: list[str] = []
    for window in pattern.windows:
        outline = window.outline()
        d = [f"M {pt(*outline[0][:2])}"]
        for i, (_, _, bulge) in enumerate(outline):
            x, y, _ = outline[(i + 1) % len(outline)]
            if bulge:
                r = _num(window.fillet_radius)
                # Counter-clockwise in the y-up plane is sweep-flag 0 once y is flipped.
                d.append(f"A {r} {r} 0 0 0 {pt(x, y)}")
            else:
                d.append(f"L {pt(x, y)}")
        d.append("Z")
        paths.append(f'    <path id="notch{window.notch}-{len(paths) + 1}" d="{" ".join(d)}"/>')
    stroke = 'fill="none" stroke-width="0.01"'
    text = "\n".join(
        [
            '<?xml version="1.0" encoding="UTF-8"?>',
            f'<svg xmlns="http://www.w3.org/2000/svg" width="{_num(w)}mm" '
            f'height="{_num(length)}mm" viewBox="0 0 {_num(w)} {_num(length)}">',
            f"  <title>{escape(title or 'notchtube cut pattern')}</title>",
            f'  <g id="STOCK" stroke="#0000ff" {stroke}>',
            f'    <path d="M {pt(0, 0)} L {pt(w, 0)} L {pt(w, length)} L {pt(0, length)} Z"/>',
            "  </g>",
            f'  <g id="CUT" stroke="#ff0000" {stroke}>',
            *paths,
            "  </g>",
            "</svg>",
            "",
        ]
    )
    return text.encode("utf-8")


def sidecar_bytes(design: Design, pattern: CutPattern) -> bytes:
    """JSON sidecar: the program version, the full design dict and the window table."""
    data = {
        "program": "notchtube",
        "version": program_version(),
        "units": "mm",
        "design": design.to_dict(),
        "cut_pattern": {
            "x_axis": "arc length on the outer diameter from the seam, growing with the polar "
            "angle (from +x towards +y)",
            "y_axis": "axial position from the segment base",
            "stock_width_mm": pattern.stock_width,
            "stock_length_mm": pattern.stock_length,
            "seam_angle_deg": math.degrees(pattern.seam_angle),
            "stop_gap_drawn": False,
            "windows": [
                {
                    "notch": w.notch,
                    "x_min_mm": w.x_min,
                    "x_max_mm": w.x_max,
                    "y_min_mm": w.y_min,
                    "y_max_mm": w.y_max,
                    "fillet_radius_mm": w.fillet_radius,
                    "area_mm2": w.area,
                    "through": w.through,
                }
                for w in pattern.windows
            ],
        },
    }
    return (json.dumps(data, indent=2) + "\n").encode("utf-8")


def _num(value: float) -> str:
    """A coordinate for SVG: 0.1 um resolution, no trailing zeros."""
    text = f"{value:.5f}".rstrip("0").rstrip(".")
    return "0" if text in ("", "-0") else text
