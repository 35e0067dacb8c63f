"""Units of the written files: every GLB is in metres (glTF's unit) and says so, the sidecar
states each format's unit, and the SVG keeps true scale (mm) with strokes in screen pixels."""

from __future__ import annotations

import io
import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh
from notchtube.geometry.bend import chain_for
from notchtube.geometry.cutpattern import cut_pattern, sidecar_bytes, svg_bytes
from notchtube.geometry.export import (
    deformed_assembly,
    export_files,
    glb_bytes,
    straight_assembly,
)
from notchtube.solvers import Design, solve

D1 = Design.default()
SVG = "{http://www.w3.org/2000/svg}"


def test_the_straight_glb_is_in_metres() -> None:
    scene = trimesh.load(io.BytesIO(glb_bytes(straight_assembly(D1))), file_type="glb")
    low, high = scene.bounds
    length_m = D1.notches.segment_length * 1e-3  # 14.25 mm
    od_m = D1.tube.outer_diameter * 1e-3
    assert high[2] - low[2] == pytest.approx(length_m, rel=1e-6)
    assert high[0] - low[0] == pytest.approx(od_m, rel=1e-6)  # a polygon vertex on +-x
    assert low[2] == pytest.approx(0.0, abs=1e-12)
    assert scene.metadata["units"] == "m" and scene.metadata["source_units"] == "mm"


def test_the_review_glb_is_in_metres_and_matches_the_mm_assembly(tmp_path) -> None:
    state = solve(D1, 2.0)
    meshes = deformed_assembly(D1, chain_for(D1, state.angles))
    path = tmp_path / "review.glb"
    export_files(D1, glb=path, deformed=True, angles_rad=state.angles)
    scene = trimesh.load(path, file_type="glb")
    mm = np.vstack([m.vertices for m in meshes])
    np.testing.assert_allclose(scene.bounds, 1e-3 * np.array([mm.min(0), mm.max(0)]), rtol=1e-6)
    tube = scene.geometry["tube"]
    np.testing.assert_allclose(tube.vertices, 1e-3 * meshes[0].vertices, rtol=1e-6, atol=1e-12)
    assert scene.bounds[1][0] > 2.0e-3  # bent towards +x by millimetres, not metres


def test_the_sidecar_states_the_unit_of_every_format() -> None:
    data = json.loads(sidecar_bytes(D1, cut_pattern(D1)))
    assert data["file_units"] == {"dxf": "mm", "svg": "mm", "stl": "mm", "3mf": "mm", "glb": "m"}
    assert data["glb_units"] == "m" and "0.001" in data["glb_note"]


def test_the_svg_keeps_true_scale_with_screen_pixel_strokes() -> None:
    pattern = cut_pattern(D1)
    root = ET.fromstring(svg_bytes(pattern, "D1"))
    assert root.get("width") == f"{pattern.stock_width:.5f}".rstrip("0") + "mm"
    assert root.get("height") == f"{pattern.stock_length:g}mm"
    view = [float(v) for v in root.get("viewBox", "").split()]
    assert view == pytest.approx([0, 0, pattern.stock_width, pattern.stock_length], abs=1e-5)
    for group in root.iter(f"{SVG}g"):
        assert group.get("fill") == "none" and float(group.get("stroke-width", "0")) >= 1.0
        paths = list(group.iter(f"{SVG}path"))
        assert paths and all(p.get("vector-effect") == "non-scaling-stroke" for p in paths)
