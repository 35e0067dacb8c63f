"""Kerf compensation of the cut pattern: compensated paths run half the kerf inside every window
(closed-form area and length of a filleted rectangle, and of a window with a stop tooth), and
the DXF header, the SVG and the sidecar say which kind of paths they hold."""

from __future__ import annotations

import io
import json
import math
import xml.etree.ElementTree as ET

import ezdxf
import pytest
from notchtube.app.cli import main
from notchtube.geometry.cutpattern import (
    KERF_MODES,
    cut_pattern,
    dxf_bytes,
    sidecar_bytes,
    svg_bytes,
)
from notchtube.geometry.errors import GeometryError
from notchtube.solvers import Design

D1 = Design.default()
KERF = D1.manufacturing.kerf
SVG = "{http://www.w3.org/2000/svg}"


def dxf_paths(data: bytes) -> tuple[ezdxf.document.Drawing, list[list[tuple[float, ...]]]]:
    doc = ezdxf.read(io.StringIO(data.decode("utf-8")))
    cut = doc.modelspace().query('LWPOLYLINE[layer=="CUT"]')
    return doc, [[tuple(p) for p in poly.get_points("xyb")] for poly in cut]


def area_and_length(points: list[tuple[float, ...]]) -> tuple[float, float]:
    """Area and length of a closed DXF polyline with bulges (arcs of any angle)."""
    area = length = 0.0
    for (x0, y0, b), (x1, y1, _) in zip(points, points[1:] + points[:1], strict=True):
        area += 0.5 * (x0 * y1 - x1 * y0)
        chord = math.hypot(x1 - x0, y1 - y0)
        if b:
            theta = 4 * math.atan(b)
            radius = chord / (2 * math.sin(abs(theta) / 2))
            area += 0.5 * radius**2 * (theta - math.sin(theta))
            length += radius * abs(theta)
        else:
            length += chord
    return area, length


@pytest.mark.parametrize("fillet", [0.02, 0.0125, 0.01, 0.0])
def test_compensated_paths_are_the_windows_offset_by_half_the_kerf(fillet: float) -> None:
    d = D1.with_values({"manufacturing.fillet_radius": fillet})
    nominal, compensated = cut_pattern(d), cut_pattern(d, kerf="compensated")
    assert compensated.path_offset == 0.5 * KERF and nominal.path_offset == 0.0
    _, paths_n = dxf_paths(dxf_bytes(nominal))
    _, paths_c = dxf_paths(dxf_bytes(compensated))
    for window, pn, pc in zip(compensated.windows, paths_n, paths_c, strict=True):
        w, h, r, k = window.x_max - window.x_min, window.y_max - window.y_min, fillet, KERF
        # Nominal: the filleted rectangle itself.
        assert area_and_length(pn) == pytest.approx(
            (w * h - (4 - math.pi) * r * r, 2 * (w + h) - (8 - 2 * math.pi) * r), rel=1e-9
        )
        # Compensated: every side k / 2 inwards, the fillets concentric (r - k / 2, or sharp).
        rc = max(r - k / 2, 0.0)
        expected = (
            (w - k) * (h - k) - (4 - math.pi) * rc * rc,
            2 * (w - k) + 2 * (h - k) - (8 - 2 * math.pi) * rc,
        )
        assert area_and_length(pc) == pytest.approx(expected, rel=1e-9)
        assert (window.path_area, window.path_length) == pytest.approx(expected, rel=1e-12)
        xs, ys = [p[0] for p in pc], [p[1] for p in pc]
        assert min(xs) == pytest.approx(window.x_min + k / 2)
        assert max(ys) == pytest.approx(window.y_max - k / 2)
        assert sum(1 for p in pc if p[2]) == (4 if rc > 0 else 0)


def test_a_compensated_stop_window_grows_the_tooth_by_half_the_kerf() -> None:
    s, tooth_w = 0.1, 0.5
    d = D1.with_values({"notches.stop_gap": s, "notches.stop_width": tooth_w})
    pattern = cut_pattern(d, kerf="compensated")
    _, paths = dxf_paths(dxf_bytes(pattern))
    window, points = next(
        (w, p) for w, p in zip(pattern.windows, paths, strict=True) if w.tooth is not None
    )
    w, h, r, δ = window.x_max - window.x_min, window.y_max - window.y_min, 0.02, KERF / 2
    t = h - s
    quarter = 1 - math.pi / 4
    # The rectangle shrinks by d each side; the tooth (w x t above the offset floor) widens
    # by d each side; convex corners (window, tooth roots) r - d, the tooth tips round to d.
    area = (
        (w - 2 * δ) * (h - 2 * δ)
        - 4 * quarter * (r - δ) ** 2
        - (tooth_w + 2 * δ) * t
        - 2 * quarter * (r - δ) ** 2
        + 2 * quarter * δ**2
    )
    length = (
        2 * (w - 2 * δ)
        + 2 * (h - 2 * δ)
        + 2 * t
        - 6 * (2 - math.pi / 2) * (r - δ)
        - 2 * (2 - math.pi / 2) * δ
    )
    assert area_and_length(points) == pytest.approx((area, length), rel=1e-9)
    assert (window.path_area, window.path_length) == pytest.approx((area, length), rel=1e-12)
    # The gap above the tooth narrows to s - kerf: the beam's centre line runs in it.
    tips = [p for p in points if p[2] < 0]  # clockwise arcs: the rounded tooth tips
    assert len(tips) == 2
    top = max(p[1] for p in points)
    assert top - max(p[1] for p in tips) == pytest.approx(s - KERF, abs=1e-12)


def test_the_files_say_whether_the_paths_are_compensated() -> None:
    for mode in KERF_MODES:
        pattern = cut_pattern(D1, kerf=mode)
        doc, _ = dxf_paths(dxf_bytes(pattern))
        header = dict(doc.header.custom_vars)
        assert header["NOTCHTUBE_KERF"] == mode
        assert float(header["NOTCHTUBE_KERF_MM"]) == KERF
        offset = KERF / 2 if mode == "compensated" else 0.0
        assert float(header["NOTCHTUBE_PATH_OFFSET_MM"]) == offset
        assert ("not kerf-compensated" in header["NOTCHTUBE_PATHS"]) is (mode == "nominal")
        root = ET.fromstring(svg_bytes(pattern))
        cut = next(g for g in root.iter(f"{SVG}g") if g.get("id") == "CUT")
        assert cut.get("data-kerf") == mode and float(cut.get("data-path-offset-mm")) == offset
        desc = root.find(f"{SVG}desc")
        assert desc is not None and header["NOTCHTUBE_PATHS"] in (desc.text or "")
        side = json.loads(sidecar_bytes(D1, pattern))["cut_pattern"]
        assert side["kerf"] == mode and side["kerf_compensated"] is (mode == "compensated")
        assert side["kerf_mm"] == KERF and side["path_offset_mm"] == offset


def test_an_unknown_kerf_mode_is_an_error() -> None:
    with pytest.raises(GeometryError, match="kerf 'half' is not one of nominal, compensated"):
        cut_pattern(D1, kerf="half")


def test_cli_kerf_flag_default_nominal_and_compensated(tmp_path, capsys) -> None:
    assert main(["export", "--dxf", str(tmp_path / "n.dxf"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["kerf"] == "nominal"
    code = main(["export", "--kerf", "compensated", "--svg", str(tmp_path / "c.svg"), "--json"])
    assert code == 0 and json.loads(capsys.readouterr().out)["kerf"] == "compensated"
    assert json.loads((tmp_path / "n.json").read_text())["cut_pattern"]["kerf"] == "nominal"
    side = json.loads((tmp_path / "c.json").read_text())["cut_pattern"]
    assert side["kerf"] == "compensated" and side["path_offset_mm"] == KERF / 2
    doc, _ = dxf_paths((tmp_path / "n.dxf").read_bytes())
    assert dict(doc.header.custom_vars)["NOTCHTUBE_KERF"] == "nominal"
    assert main(["export", "--kerf", "half", "--dxf", str(tmp_path / "x.dxf")]) == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'half'" in err and err.count("\n") == 1
    assert not (tmp_path / "x.dxf").exists()
    with pytest.raises(SystemExit):
        main(["export", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--kerf {nominal,compensated}" in text and "(default)" in text
