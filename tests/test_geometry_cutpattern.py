"""Tests of the laser cut pattern: window geometry, seam, DXF / SVG / JSON round trips."""

from __future__ import annotations

import io
import json
import math
import re
import xml.etree.ElementTree as ET

import ezdxf
import numpy as np
import pytest
from notchtube.geometry.cutpattern import (
    QUARTER_BULGE,
    cut_pattern,
    dxf_bytes,
    program_version,
    sidecar_bytes,
    svg_bytes,
)
from notchtube.solvers.design import Design

D1 = Design.default()
SVG = "{http://www.w3.org/2000/svg}"

CASES = {
    "bilateral-radial": {},
    "bilateral-parallel": {"notches.walls": "parallel"},
    "unilateral-radial": {"notches.pattern": "unilateral", "notches.depth": 2.4},
    "unilateral-parallel": {
        "notches.pattern": "unilateral",
        "notches.walls": "parallel",
        "notches.depth": 2.2,
    },
    "per-notch": {
        "notches.count": 3,
        "notches.depth": [1.2, 1.3, 1.4],
        "notches.width": [0.2, 0.3, 0.4],
        "notches.spacing": [0.5, 1.0],
    },
    "no-fillet": {"manufacturing.fillet_radius": 0.0},
    "full-round": {"manufacturing.fillet_radius": 0.5},
}


def design(name: str) -> Design:
    return D1.with_values(CASES[name])


def window_arc(d: Design, depth: float) -> float:
    """Arc length (mm on the OD) of one window, from the closed forms of the brief."""
    r_o = d.tube.outer_radius
    n = d.notches
    if n.pattern == "bilateral":
        if n.walls == "radial":
            return 2 * r_o * (math.pi / 2 - math.asin(1 - depth / r_o))
        return 2 * r_o * math.acos((r_o - depth) / r_o)
    if n.walls == "radial":
        half_spine = math.acos((depth - r_o) / r_o)
        return 2 * r_o * (math.pi - half_spine)
    return 2 * r_o * math.acos((r_o - depth) / r_o)


def expected_areas(d: Design) -> list[float]:
    """Window areas in pattern order: arc x width minus (4 - pi) r^2 for the four fillets."""
    per_notch = 2 if d.notches.pattern == "bilateral" else 1
    out = []
    for depth, h in zip(d.notches.depths, d.notches.widths, strict=True):
        w = window_arc(d, depth)
        r = min(d.manufacturing.fillet_radius, w / 2, h / 2)
        out += [w * h - (4 - math.pi) * r * r] * per_notch
    return out


def bulge_area(points: list[tuple[float, float, float]]) -> float:
    """Signed area of a closed polyline with DXF bulges (shoelace + circular segments)."""
    area = 0.0
    for (x0, y0, b), (x1, y1, _) in zip(points, points[1:] + points[:1], strict=True):
        area += 0.5 * (x0 * y1 - x1 * y0)
        if b:
            theta = 4 * math.atan(b)
            chord = math.hypot(x1 - x0, y1 - y0)
            radius = chord / (2 * math.sin(theta / 2))
            area += 0.5 * radius**2 * (theta - math.sin(theta)) * math.copysign(1, b)
    return area


@pytest.mark.parametrize("name", sorted(CASES))
def test_windows_follow_the_notches(name: str) -> None:
    d = design(name)
    pattern = cut_pattern(d)
    r_o = d.tube.outer_radius
    per_notch = 2 if d.notches.pattern == "bilateral" else 1
    assert len(pattern.windows) == per_notch * d.notches.count
    assert pattern.stock_width == pytest.approx(math.pi * d.tube.outer_diameter)
    assert pattern.stock_length == pytest.approx(d.notches.segment_length)
    for k, w in enumerate(pattern.windows):
        j = k // per_notch
        assert w.notch == j + 1
        assert w.y_min == d.notches.notch_starts[j]
        assert w.y_max - w.y_min == pytest.approx(d.notches.widths[j])
        assert w.x_max - w.x_min == pytest.approx(window_arc(d, d.notches.depths[j]))
        # No window touches the seam: it runs inside a beam (the spine).
        assert 0.0 < w.x_min < w.x_max < pattern.stock_width
    # The seam lies mid-beam: the material either side of it is equal.
    first, last = pattern.windows[0], pattern.windows[per_notch - 1]
    assert first.x_min == pytest.approx(pattern.stock_width - last.x_max)
    if d.notches.pattern == "bilateral" and d.notches.walls == "radial":
        alpha = math.asin(1 - d.notches.depths[0] / r_o)
        assert first.x_min == pytest.approx(r_o * alpha)  # half the +y beam's arc
    assert [w.area for w in pattern.windows] == pytest.approx(expected_areas(d), rel=1e-12)


@pytest.mark.parametrize("name", sorted(CASES))
def test_dxf_round_trip(name: str) -> None:
    d = design(name)
    pattern = cut_pattern(d)
    doc = ezdxf.read(io.StringIO(dxf_bytes(pattern).decode("utf-8")))
    auditor = doc.audit()
    assert len(auditor.errors) == 0 and len(auditor.fixes) == 0
    assert doc.header["$INSUNITS"] == 4  # millimetres
    assert {"CUT", "STOCK"} <= {layer.dxf.name for layer in doc.layers}
    msp = doc.modelspace()
    assert len(msp) == len(msp.query("LWPOLYLINE"))  # nothing else in the drawing
    stock = msp.query('LWPOLYLINE[layer=="STOCK"]')
    assert len(stock) == 1 and stock[0].closed
    assert bulge_area(list(stock[0].get_points("xyb"))) == pytest.approx(
        pattern.stock_width * pattern.stock_length
    )
    cut = msp.query('LWPOLYLINE[layer=="CUT"]')
    assert len(cut) == len(pattern.windows)  # exactly one closed outline per window
    areas = []
    for poly, window in zip(cut, pattern.windows, strict=True):
        assert poly.closed
        points = list(poly.get_points("xyb"))
        bulges = [p[2] for p in points]
        assert all(b == 0.0 or abs(b - QUARTER_BULGE) < 1e-12 for b in bulges)
        assert sum(1 for b in bulges if b) == (4 if window.fillet_radius > 0 else 0)
        xy = np.array([p[:2] for p in points])
        assert xy[:, 0].min() == pytest.approx(window.x_min)
        assert xy[:, 1].max() == pytest.approx(window.y_max)
        steps = np.linalg.norm(np.diff(np.vstack([xy, xy[:1]]), axis=0), axis=1)
        assert steps.min() > 1e-9  # no zero-length segments
        areas.append(bulge_area(points))
    assert areas == pytest.approx(expected_areas(d), rel=1e-9)


def test_full_round_fillet_is_capped_at_half_the_width() -> None:
    d = design("full-round")
    window = cut_pattern(d).windows[0]
    assert window.fillet_radius == pytest.approx(0.5 * d.notches.widths[0])
    assert len(window.outline()) == 6  # two straight sides, two half circles of two arcs


def svg_path_area(d: str, height: float) -> float:
    """Area (y up again) of an SVG path made of M, L, A (quarter circles) and Z."""
    tokens = re.findall(r"[MLAZ]|-?[\d.]+", d)
    points, bulges, i = [], [], 0
    while i < len(tokens):
        op = tokens[i]
        if op in "ML":
            points.append((float(tokens[i + 1]), height - float(tokens[i + 2])))
            bulges.append(0.0)
            i += 3
        elif op == "A":
            sweep = int(tokens[i + 5])
            bulges[-1] = QUARTER_BULGE * (1 if sweep == 0 else -1)
            points.append((float(tokens[i + 6]), height - float(tokens[i + 7])))
            bulges.append(0.0)
            i += 8
        else:
            i += 1
    if points[-1] == points[0]:  # the last arc returns to the start
        points.pop()
        bulges.pop()
    return bulge_area([(x, y, b) for (x, y), b in zip(points, bulges, strict=True)])


@pytest.mark.parametrize("name", ["bilateral-radial", "unilateral-parallel", "full-round"])
def test_svg_parses_with_one_path_per_window(name: str) -> None:
    d = design(name)
    pattern = cut_pattern(d)
    root = ET.fromstring(svg_bytes(pattern, "a <title> & more"))
    assert root.tag == f"{SVG}svg"
    assert root.get("width", "").endswith("mm") and root.get("height", "").endswith("mm")
    view = [float(v) for v in root.get("viewBox", "").split()]
    assert view == pytest.approx([0, 0, pattern.stock_width, pattern.stock_length], abs=1e-5)
    groups = {g.get("id"): g for g in root.iter(f"{SVG}g")}
    assert len(list(groups["STOCK"].iter(f"{SVG}path"))) == 1
    cut = list(groups["CUT"].iter(f"{SVG}path"))
    assert len(cut) == len(pattern.windows)
    assert len(list(root.iter(f"{SVG}path"))) == len(pattern.windows) + 1
    areas = [svg_path_area(p.get("d", ""), pattern.stock_length) for p in cut]
    assert areas == pytest.approx(expected_areas(d), rel=1e-4)  # 0.1 um coordinates


def test_sidecar_holds_the_design_and_version() -> None:
    d = design("per-notch")
    data = json.loads(sidecar_bytes(d, cut_pattern(d)))
    assert data["version"] == program_version() and data["version"]
    assert data["design"] == json.loads(json.dumps(d.to_dict()))
    assert Design.from_dict(data["design"]) == d
    assert data["units"] == "mm" and len(data["cut_pattern"]["windows"]) == 6
    assert data["cut_pattern"]["seam_angle_deg"] == pytest.approx(90.0)
