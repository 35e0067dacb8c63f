"""The laser cut pattern: every notch window (with its stop tooth) unrolled from the outer
surface, nominal or kerf-compensated, as DXF, SVG and JSON.

Plane geometry and file contents (bytes) only; must not build meshes or write files (export does).
"""

from __future__ import annotations

import importlib.metadata
import io
import json
import math
from dataclasses import dataclass
from xml.sax.saxutils import escape, quoteattr

from notchtube.geometry.errors import GeometryError
from notchtube.geometry.notchcut import notch_cuts
from notchtube.solvers.design import Design

QUARTER_BULGE = math.tan(math.pi / 8)
"""DXF bulge of a 90 deg counter-clockwise arc (tan of a quarter of the included angle)."""
KERF_MODES = ("nominal", "compensated")
"""How the cut paths relate to the kerf: "nominal" paths are the part's outline (the laser's
own CAM applies the kerf offset); "compensated" paths are the beam centre line, offset half
the kerf into every window so that the cut part has the nominal geometry."""
DEFAULT_KERF_MODE = "nominal"
"""The cut pattern's kerf mode unless asked otherwise (what notchtube always wrote)."""

Corner = tuple[float, float, float]
"""(x, y, radius) mm: a corner of a window's axis-aligned outline and its rounding radius."""


@dataclass(frozen=True)
class Tooth:
    """A stop tooth in the unrolled plane (`solvers.stop`), mm: it stands on the window's
    proximal edge y_min over x_min..x_max, up to y_min + length (the gap s below y_max)."""

    x_min: float
    x_max: float
    length: float
    """t = h - s, mm."""


@dataclass(frozen=True)
class Window:
    """One window outline in the unrolled plane, mm: a rectangle with filleted corners, less
    the stop tooth standing in it (if any), and the cut path offset from that outline.

    x = arc length on the outer diameter from the seam, y = axial position from the base.
    `x_min` ... `y_max` and `fillet_radius` are the nominal window; `outline` is the path.
    """

    notch: int
    """1-based notch number."""
    x_min: float
    x_max: float
    y_min: float
    y_max: float
    fillet_radius: float
    """mm, corner radius (the requested fillet, capped at half the width and height, and
    with a tooth at half each slot beside it and at the tooth's length)."""
    through: bool
    """The cut opens the wall (False: a blind flat of a shallow parallel-wall cut)."""
    tooth: Tooth | None = None
    """The stop tooth standing in this window (contact-side window of a stop notch)."""
    offset: float = 0.0
    """mm the path runs inside the nominal outline: kerf / 2 compensated, 0 nominal."""

    def corners(self) -> list[Corner]:
        """The nominal outline's corners, counter-clockwise from the lower left: fillets at
        the window's corners and the tooth's roots, sharp tooth tips."""
        x0, x1, y0, y1, r = self.x_min, self.x_max, self.y_min, self.y_max, self.fillet_radius
        out = [(x0, y0, r)]
        if self.tooth is not None:
            a, b, top = self.tooth.x_min, self.tooth.x_max, y0 + self.tooth.length
            out += [(a, y0, r), (a, top, 0.0), (b, top, 0.0), (b, y0, r)]
        return [*out, (x1, y0, r), (x1, y1, r), (x0, y1, r)]

    def path_corners(self) -> list[Corner]:
        """`corners` offset `offset` into the window: every edge moves by it along its
        inward normal, convex corners keep their centre (radius r - offset, at least 0) and
        sharp re-entrant ones (the tooth's tips) round to the offset (radius r + offset)."""
        d = self.offset
        corners = self.corners()
        if d == 0.0:
            return corners
        out = []
        for i, (x, y, r) in enumerate(corners):
            (xa, ya, _), (xb, yb, _) = corners[i - 1], corners[(i + 1) % len(corners)]
            ux, uy = _unit(x - xa, y - ya)  # incoming edge direction
            vx, vy = _unit(xb - x, yb - y)  # outgoing edge direction
            # Inward (left) normals (-uy, ux) and (-vy, vx) of a counter-clockwise outline.
            nx, ny = -uy - vy, ux + vx
            convex = ux * vy - uy * vx > 0.0
            out.append((x + d * nx, y + d * ny, max(r - d, 0.0) if convex else r + d))
        _check_edges(corners, out, self.notch)
        return out

    def outline(self) -> list[tuple[float, float, float]]:
        """Closed counter-clockwise cut path as DXF (x, y, bulge) vertices: the bulge of a
        vertex describes the segment to the next one (0 straight, +-tan(pi/8) a quarter
        arc, counter-clockwise at a convex corner and clockwise at a re-entrant one)."""
        corners = self.path_corners()
        n = len(corners)
        points = []
        for i in range(n):
            p, q = corners[i], corners[(i + 1) % n]
            ux, uy = _unit(q[0] - p[0], q[1] - p[1])
            points.append((p[0] + p[2] * ux, p[1] + p[2] * uy, 0.0))  # leaves corner i
            after = corners[(i + 2) % n]
            bulge = QUARTER_BULGE * _turn(p, q, after) if q[2] > 0.0 else 0.0
            points.append((q[0] - q[2] * ux, q[1] - q[2] * uy, bulge))  # reaches corner i+1
        out = []  # drop a vertex whose segment has zero length (no fillet, or a full round)
        for i, p in enumerate(points):
            q = points[(i + 1) % len(points)]
            if math.hypot(q[0] - p[0], q[1] - p[1]) > 1e-12:
                out.append(p)
        return out

    @property
    def area(self) -> float:
        """mm^2 the nominal window opens: the rectangle minus (4 - pi) r^2 for its fillets,
        minus the tooth (t x its width, plus (1 - pi/4) r^2 at each filleted root)."""
        return _outline_area(self.corners())

    @property
    def path_area(self) -> float:
        """mm^2 enclosed by the cut path (`outline`): `area` when nominal."""
        return _outline_area(self.path_corners())

    @property
    def path_length(self) -> float:
        """mm, length of the cut path: the sharp outline's perimeter minus (2 - pi/2) r for
        every rounded corner of radius r."""
        corners = self.path_corners()
        sharp = sum(
            math.hypot(q[0] - p[0], q[1] - p[1])
            for p, q in zip(corners, corners[1:] + corners[:1], strict=True)
        )
        return sharp - (2.0 - 0.5 * math.pi) * sum(r for _, _, r in corners)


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
    kerf: str = DEFAULT_KERF_MODE
    """"nominal" or "compensated" (`KERF_MODES`)."""
    kerf_mm: float = 0.0
    """mm, the design's `manufacturing.kerf`."""
    stop_gap: float = 0.0
    """mm, `notches.stop_gap` (0: plain notches, no teeth)."""

    @property
    def path_offset(self) -> float:
        """mm the paths run inside the nominal windows: kerf / 2 compensated, else 0."""
        return 0.5 * self.kerf_mm if self.kerf == "compensated" else 0.0

    def kerf_text(self) -> str:
        """One line for file headers: what the paths are with respect to the kerf."""
        if self.kerf == "compensated":
            return (
                f"kerf-compensated: paths offset {_num(self.path_offset)} mm (half the "
                f"{_num(self.kerf_mm)} mm kerf) into every window; the cut part has the "
                "nominal geometry"
            )
        return (
            f"nominal: paths are the part's outline, not kerf-compensated (kerf "
            f"{_num(self.kerf_mm)} mm: offset the beam by half of it into every window)"
        )


def cut_pattern(design: Design, kerf: str = DEFAULT_KERF_MODE) -> CutPattern:
    """Window outlines of `design` on the unrolled outer surface.

    The seam runs along the middle of the +y beam (bilateral) or of the spine (unilateral),
    where no window crosses it. A notch with a stop gap keeps its stop tooth (`solvers.stop`)
    in its +x window: w wide along the outer circumference, centred on polar angle 0, from
    the proximal edge up to h - s. `kerf` ("nominal" or "compensated", `KERF_MODES`) says
    whether the paths are the part's outline or offset half the kerf into every window.
    """
    if kerf not in KERF_MODES:
        raise GeometryError(f"cut pattern: kerf {kerf!r} is not one of {', '.join(KERF_MODES)}")
    r_o = design.tube.outer_radius
    n = design.notches
    seam = 0.5 * math.pi if n.pattern == "bilateral" else math.pi
    width = 2.0 * math.pi * r_o
    offset = 0.5 * design.manufacturing.kerf if kerf == "compensated" else 0.0
    windows = []
    for j, (cut, start, h) in enumerate(
        zip(notch_cuts(design), n.notch_starts, n.widths, strict=True)
    ):
        half = r_o * cut.window_half_angle
        for angle in sorted(cut.window_centres, key=lambda a: (a - seam) % (2.0 * math.pi)):
            centre = r_o * ((angle - seam) % (2.0 * math.pi))
            x0, x1 = centre - half, centre + half
            if not (x0 > 0.0 and x1 < width):
                raise GeometryError(f"cut pattern: window of notch {j + 1} crosses the seam")
            fillet = min(design.manufacturing.fillet_radius, 0.5 * (x1 - x0), 0.5 * h)
            tooth = None
            if cut.stop is not None and angle == 0.0:
                w = 0.5 * cut.stop.width
                tooth = Tooth(centre - w, centre + w, cut.stop.length)
                fillet = min(fillet, 0.5 * (tooth.x_min - x0), 0.5 * (x1 - tooth.x_max))
                fillet = min(fillet, tooth.length)
            windows.append(
                Window(j + 1, x0, x1, start, start + h, fillet, cut.through, tooth, offset)
            )
    return CutPattern(
        stock_width=width,
        stock_length=n.segment_length,
        seam_angle=seam,
        windows=tuple(windows),
        kerf=kerf,
        kerf_mm=design.manufacturing.kerf,
        stop_gap=n.stop_gap,
    )


def _unit(dx: float, dy: float) -> tuple[float, float]:
    length = math.hypot(dx, dy)
    return dx / length, dy / length


def _turn(p: Corner, q: Corner, r: Corner) -> float:
    """+1 when the outline turns left (counter-clockwise) at q, -1 when it turns right."""
    cross = (q[0] - p[0]) * (r[1] - q[1]) - (q[1] - p[1]) * (r[0] - q[0])
    return 1.0 if cross > 0.0 else -1.0


def _outline_area(corners: list[Corner]) -> float:
    """mm^2 of a counter-clockwise axis-aligned outline with rounded corners: the sharp
    polygon's area, less (1 - pi/4) r^2 at a convex corner, plus it at a re-entrant one."""
    n = len(corners)
    sharp = 0.0
    rounding = 0.0
    for i in range(n):
        p, q, r = corners[i - 1], corners[i], corners[(i + 1) % n]
        sharp += 0.5 * (q[0] * r[1] - r[0] * q[1])
        rounding -= _turn(p, q, r) * (1.0 - 0.25 * math.pi) * q[2] ** 2
    return sharp + rounding


def _check_edges(nominal: list[Corner], path: list[Corner], notch: int) -> None:
    """Raise `GeometryError` when an offset edge flips or cannot hold its corners' arcs."""
    n = len(path)
    for i in range(n):
        (ax, ay, _), (bx, by, _) = nominal[i], nominal[(i + 1) % n]
        (px, py, pr), (qx, qy, qr) = path[i], path[(i + 1) % n]
        along = (qx - px) * (bx - ax) + (qy - py) * (by - ay)
        length = math.hypot(qx - px, qy - py)
        if along < 0.0 or length < pr + qr - 1e-9:
            raise GeometryError(
                f"cut pattern: the kerf-compensated path of notch {notch} collapses (an edge "
                f"{math.hypot(bx - ax, by - ay):.4g} mm long cannot take the offset)"
            )


def program_version() -> str:
    """The installed notchtube version, or "0+unknown" when it is not installed."""
    try:
        return importlib.metadata.version("notchtube")
    except importlib.metadata.PackageNotFoundError:
        return "0+unknown"


def header_fields(pattern: CutPattern) -> dict[str, str]:
    """What the DXF header (custom properties) and the SVG metadata state about the paths."""
    return {
        "NOTCHTUBE_VERSION": program_version(),
        "NOTCHTUBE_UNITS": "mm",
        "NOTCHTUBE_KERF": pattern.kerf,
        "NOTCHTUBE_KERF_MM": _num(pattern.kerf_mm),
        "NOTCHTUBE_PATH_OFFSET_MM": _num(pattern.path_offset),
        "NOTCHTUBE_PATHS": pattern.kerf_text(),
        "NOTCHTUBE_STOP_GAP_MM": _num(pattern.stop_gap),
        "NOTCHTUBE_STOP_TEETH": str(sum(w.tooth is not None for w in pattern.windows)),
    }


def dxf_bytes(pattern: CutPattern) -> bytes:
    """DXF (R2010, mm): one closed LWPOLYLINE per window on layer CUT (fillets as bulges;
    a stop tooth is part of its window's outline), the stock rectangle on layer STOCK. The
    header's custom properties (`header_fields`) say whether the paths are kerf-compensated."""
    import ezdxf
    from ezdxf import units

    doc = ezdxf.new("R2010", setup=False)
    doc.units = units.MM
    doc.header["$MEASUREMENT"] = 1  # metric
    for tag, value in header_fields(pattern).items():
        doc.header.custom_vars.append(tag, value)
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


SVG_STROKE_PX = 1.0
"""Stroke width of the SVG paths in screen pixels (non-scaling): visible at true scale."""


def svg_bytes(pattern: CutPattern, title: str = "") -> bytes:
    """SVG in mm (width/height in mm, viewBox = stock): group STOCK holds the stock outline,
    group CUT one path per window. SVG's y points down, so the base (y = 0) is at the bottom
    edge. Strokes are `SVG_STROKE_PX` screen pixels wide whatever the zoom (vector-effect
    non-scaling-stroke), so the file is legible opened directly at true scale; `<desc>` and
    the CUT group's data-* attributes say whether the paths are kerf-compensated."""
    w, length = pattern.stock_width, pattern.stock_length

    def pt(x: float, y: float) -> str:
        return f"{_num(x)} {_num(length - y)}"

    paths: list[str] = []
    for window in pattern.windows:
        outline = window.outline()
        d = [f"M {pt(*outline[0][:2])}"]
        for i, (x0, y0, bulge) in enumerate(outline):
            x, y, _ = outline[(i + 1) % len(outline)]
            if bulge:
                r = _num(math.hypot(x - x0, y - y0) / math.sqrt(2.0))  # quarter arcs only
                # Counter-clockwise in the y-up plane is sweep-flag 0 once y is flipped.
                sweep = 0 if bulge > 0.0 else 1
                d.append(f"A {r} {r} 0 0 {sweep} {pt(x, y)}")
            else:
                d.append(f"L {pt(x, y)}")
        d.append("Z")
        paths.append(
            f'    <path id="notch{window.notch}-{len(paths) + 1}" {_STROKE} d="{" ".join(d)}"/>'
        )
    fields = header_fields(pattern)
    data = " ".join(
        f"data-{tag.removeprefix('NOTCHTUBE_').lower().replace('_', '-')}={quoteattr(value)}"
        for tag, value in fields.items()
        if tag not in ("NOTCHTUBE_PATHS", "NOTCHTUBE_VERSION")
    )
    stroke = f'fill="none" stroke-width="{_num(SVG_STROKE_PX)}"'
    text = "\n".join(
        [
            '<?xml version="1.0" encoding="UTF-8"?>',
            f"<!-- notchtube {escape(fields['NOTCHTUBE_VERSION'])} cut pattern, mm. Cut paths: "
            f"{escape(fields['NOTCHTUBE_PATHS'])}. -->",
            f'<svg xmlns="http://www.w3.org/2000/svg" width="{_num(w)}mm" '
            f'height="{_num(length)}mm" viewBox="0 0 {_num(w)} {_num(length)}">',
            f"  <title>{escape(title or 'notchtube cut pattern')}</title>",
            f"  <desc>Laser cut pattern in mm. Cut paths: {escape(fields['NOTCHTUBE_PATHS'])}. "
            f"Stop gap {fields['NOTCHTUBE_STOP_GAP_MM']} mm, "
            f"{fields['NOTCHTUBE_STOP_TEETH']} stop teeth drawn.</desc>",
            f'  <g id="STOCK" stroke="#0000ff" {stroke}>',
            f'    <path {_STROKE} d="M {pt(0, 0)} L {pt(w, 0)} L {pt(w, length)} '
            f'L {pt(0, length)} Z"/>',
            "  </g>",
            f'  <g id="CUT" stroke="#ff0000" {stroke} {data}>',
            *paths,
            "  </g>",
            "</svg>",
            "",
        ]
    )
    return text.encode("utf-8")


_STROKE = 'vector-effect="non-scaling-stroke"'
"""vector-effect is not inherited: every path carries it."""

GLB_UNITS = "m"
"""Unit of every GLB notchtube writes (glTF's unit is the metre; geometry.export)."""


def sidecar_bytes(design: Design, pattern: CutPattern) -> bytes:
    """JSON sidecar: the program version, the full design dict, the units of every file
    format, the kerf mode of the paths, the stop teeth and the window table.

    `stop_gap_drawn` is true only when at least one stop tooth is drawn (a stop gap > 0
    shorter than some notch's width); a plain-notch pattern says false."""
    teeth = sum(w.tooth is not None for w in pattern.windows)
    data = {
        "program": "notchtube",
        "version": program_version(),
        "units": "mm",
        "file_units": {
            "dxf": "mm",
            "svg": "mm",
            "stl": "mm",
            "3mf": "mm",
            "glb": GLB_UNITS,
        },
        "glb_units": GLB_UNITS,
        "glb_note": "glTF's unit is the metre: GLB vertices are the mm geometry scaled by 0.001",
        "design": design.to_dict(),
        "cut_pattern": {
            "x_axis": "arc length on the outer diameter from the seam, growing with the polar "
            "angle (from +x towards +y)",
            "y_axis": "axial position from the segment base",
            "stock_width_mm": pattern.stock_width,
            "stock_length_mm": pattern.stock_length,
            "seam_angle_deg": math.degrees(pattern.seam_angle),
            "kerf": pattern.kerf,
            "kerf_compensated": pattern.kerf == "compensated",
            "kerf_mm": pattern.kerf_mm,
            "path_offset_mm": pattern.path_offset,
            "paths": pattern.kerf_text(),
            "stop_gap_drawn": teeth > 0,
            "stop_gap_mm": pattern.stop_gap,
            "stop_width_mm": design.notches.stop_width if pattern.stop_gap > 0.0 else 0.0,
            "stop_teeth": teeth,
            "windows": [
                {
                    "notch": w.notch,
                    "x_min_mm": w.x_min,
                    "x_max_mm": w.x_max,
                    "y_min_mm": w.y_min,
                    "y_max_mm": w.y_max,
                    "fillet_radius_mm": w.fillet_radius,
                    "area_mm2": w.area,
                    "path_area_mm2": w.path_area,
                    "path_length_mm": w.path_length,
                    "through": w.through,
                    "tooth": None
                    if w.tooth is None
                    else {
                        "x_min_mm": w.tooth.x_min,
                        "x_max_mm": w.tooth.x_max,
                        "length_mm": w.tooth.length,
                        "gap_mm": w.y_max - w.y_min - w.tooth.length,
                    },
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
