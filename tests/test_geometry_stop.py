"""The stop tooth (notches.stop_gap, notches.stop_width): the gap measured on the tube mesh and
in the DXF equals s, the bent mesh closes at the analysed angle s / r_t, the cut pattern
round-trips, and a tooth the laser cannot cut is a one-line error naming key, value and limit."""

from __future__ import annotations

import io
import json
import math

import ezdxf
import manifold3d as m3d
import numpy as np
import pytest
from notchtube.app.cli import main
from notchtube.geometry.bend import bend_tube, chain_for
from notchtube.geometry.cutpattern import cut_pattern, dxf_bytes, sidecar_bytes
from notchtube.geometry.tube import build_tube_mesh
from notchtube.solvers import Design, DesignError, solve
from notchtube.solvers.sections import contact_radius

D1 = Design.default()
STOP = 0.1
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
        "notches.stop_width": 0.8,
    },
}


def design(name: str, gap: float = STOP) -> Design:
    return D1.with_values({**CASES[name], "notches.stop_gap": gap})


def polar(points: np.ndarray) -> np.ndarray:
    return np.arctan2(points[:, 1], points[:, 0])


def window_half_angle(d: Design, depth: float, radius: float) -> float:
    """Half the polar angle of the +x window on a circle (closed forms, independent)."""
    r_o, n = d.tube.outer_radius, d.notches
    if n.walls == "parallel":
        return math.acos((r_o - depth) / radius)
    if n.pattern == "bilateral":
        return math.pi / 2 - math.asin(1 - depth / r_o)
    return math.pi - math.acos((depth - r_o) / r_o)


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_gap_on_the_mesh_is_the_stop_gap(name: str) -> None:
    d = design(name)
    mesh = build_tube_mesh(d)
    n = d.notches
    assert len(mesh.stop_vertices) > 0
    r_o, r_i = d.tube.outer_radius, d.tube.inner_radius
    beta = 0.5 * n.stop_width / r_o
    v = mesh.vertices
    for j, (start, h, depth) in enumerate(zip(n.notch_starts, n.widths, n.depths, strict=True)):
        in_notch = (v[:, 2] > start + 1e-9) & (v[:, 2] < start + h - 1e-9)
        tooth = np.intersect1d(np.flatnonzero(in_notch), mesh.stop_vertices)
        assert len(tooth) > 0
        # The tooth's top is the stop gap below the distal face ...
        assert start + h - v[tooth, 2].max() == pytest.approx(STOP, abs=1e-9)
        # ... and nothing stands in the +x window above it (the gap is open all across).
        gap = in_notch & (v[:, 2] > start + h - STOP + 1e-9) & (v[:, 0] > 0)
        for radius in (r_o, r_i):
            on = gap & (np.abs(np.hypot(v[:, 0], v[:, 1]) - radius) < 1e-6)
            half = window_half_angle(d, depth, radius)
            assert np.all(np.abs(polar(v[on])) >= half - 1e-6)
        # Across the tube the tooth spans its width on the outer (polygon) surface: polar
        # angles to +-beta (radial walls) or |y| to r_o sin(beta) (parallel walls).
        radius = np.hypot(v[tooth, 0], v[tooth, 1])
        outer = tooth[radius > r_o * math.cos(math.pi / mesh.segments) - 1e-9]
        if n.walls == "radial":
            assert np.abs(polar(v[outer])).max() == pytest.approx(beta, rel=1e-9)
        else:
            assert np.abs(v[outer, 1]).max() == pytest.approx(r_o * math.sin(beta), rel=1e-9)
        # Tooth vertices ride on the ring before the notch, past that ring's length.
        assert (mesh.piece_index[tooth] == 2 * j).all()
        assert (mesh.local_z[tooth] > mesh.piece_lengths[2 * j]).all()
    # manifold3d accepts the stitched mesh as one closed solid with the tube's genus.
    solid = m3d.Manifold(m3d.Mesh64(mesh.vertices, mesh.faces.astype(np.uint64)))
    assert solid.status() == m3d.Error.NoError and solid.genus() == mesh.genus


def test_the_teeth_add_their_closed_form_volume() -> None:
    plain, stop = build_tube_mesh(D1), build_tube_mesh(design("bilateral-radial"))
    r_o, r_i = D1.tube.outer_radius, D1.tube.inner_radius
    beta = 0.5 * D1.notches.stop_width / r_o
    tooth = beta * (r_o**2 - r_i**2) * (D1.notches.widths[0] - STOP)  # sector x length
    added = stop.volume_mm3 - plain.volume_mm3
    assert added == pytest.approx(D1.notches.count * tooth, rel=5e-3)  # 64-gon walls
    assert plain.genus == stop.genus  # a tooth hangs from one face: no new handle


def test_a_stop_gap_equal_to_the_width_leaves_no_tooth() -> None:
    d = D1.with_values({"notches.stop_gap": D1.notches.widths[0]})
    assert len(build_tube_mesh(d).stop_vertices) == 0
    assert all(w.tooth is None for w in cut_pattern(d).windows)


def bulge_points(poly) -> list[tuple[float, float, float]]:
    return [tuple(p) for p in poly.get_points("xyb")]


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
def test_the_gap_in_the_dxf_is_the_stop_gap(name: str) -> None:
    d = design(name)
    pattern = cut_pattern(d)
    doc = ezdxf.read(io.StringIO(dxf_bytes(pattern).decode("utf-8")))
    assert not doc.audit().has_errors
    cut = doc.modelspace().query('LWPOLYLINE[layer=="CUT"]')
    assert len(cut) == len(pattern.windows)
    r_o, n = d.tube.outer_radius, d.notches
    seam = math.pi / 2 if n.pattern == "bilateral" else math.pi
    centre = r_o * ((0.0 - seam) % (2 * math.pi))  # polar angle 0 on the unrolled OD
    teeth = 0
    for poly, window in zip(cut, pattern.windows, strict=True):
        points = bulge_points(poly)
        assert bulge_area(points) == pytest.approx(window.area, rel=1e-9)
        if window.tooth is None:
            assert len(points) == 8  # four filleted corners
            continue
        teeth += 1
        j = window.notch - 1
        h, r, w = n.widths[j], window.fillet_radius, n.stop_width
        xy = np.array([p[:2] for p in points])
        tips = xy[(xy[:, 1] > window.y_min + r + 1e-9) & (xy[:, 1] < window.y_max - 1e-9)]
        tips = tips[np.abs(tips[:, 0] - centre) < w]
        assert len(tips) == 2  # two sharp tooth tips
        assert window.y_max - tips[:, 1] == pytest.approx([STOP, STOP], abs=1e-12)
        assert sorted(tips[:, 0]) == pytest.approx([centre - w / 2, centre + w / 2])
        # Closed form: window minus its fillets, minus the tooth and its two root fillets.
        width = window.x_max - window.x_min
        expected = (
            width * h - (4 - math.pi) * r * r - w * (h - STOP) - 2 * (1 - math.pi / 4) * r * r
        )
        assert bulge_area(points) == pytest.approx(expected, rel=1e-9)
    assert teeth == n.count  # one tooth per notch, in the contact-side window


@pytest.mark.parametrize("name", ["bilateral-radial", "unilateral-parallel"])
def test_the_bent_tooth_meets_the_distal_face_at_the_analysed_closure(name: str) -> None:
    d = design(name)
    n, t = d.notches, d.tube
    mesh = build_tube_mesh(d)
    r_t = contact_radius(t.outer_radius, t.inner_radius, n.depths[0], n.pattern, n.walls)
    closure = STOP / r_t
    state = solve(d, 500.0)  # far beyond closure: every notch stops at its tooth
    assert state.converged and state.closed.all()
    np.testing.assert_allclose(state.angles, closure, rtol=1e-12)
    h, length = n.widths[0], n.widths[0] - STOP
    v = mesh.vertices
    for factor in (0.0, 0.5, 1.0):
        theta = factor * closure
        chain = chain_for(d, np.full(n.count, theta))
        bent = bend_tube(mesh, chain).vertices
        for start in n.notch_starts:
            # The tooth's outer top edge at x = r_o, polar angle 0 (a mesh vertex).
            tip = np.flatnonzero(
                (np.abs(v[:, 0] - t.outer_radius) < 1e-9)
                & (np.abs(v[:, 1]) < 1e-9)
                & (np.abs(v[:, 2] - (start + length)) < 1e-9)
            )
            assert len(tip) == 1
            frame = chain.frame_at(start + h)  # the distal face, bent
            gap = -float((bent[tip[0]] - frame[:3, 3]) @ frame[:3, 2])
            # Rigid tooth, constant-curvature notch about the neutral axis: the gap at the
            # contact radius is cos(theta) ((h / theta - r_t) tan(theta) - t), s when straight.
            expected = (
                STOP
                if theta == 0.0
                else math.cos(theta) * ((h / theta - r_t) * math.tan(theta) - length)
            )
            assert gap == pytest.approx(expected, abs=1e-9)
            if factor < 1.0:
                assert gap > 0.4 * STOP * (1.0 - factor)
            else:  # closes at s / r_t up to the small-angle term t theta^2 / 3 (0.2 um here)
                assert 0.0 <= gap <= 0.5 * length * closure**2 < 5e-3 * STOP
    # Tooth vertices move rigidly with their ring: pairwise distances are kept.
    bent = bend_tube(mesh, chain_for(d, np.full(n.count, closure))).vertices
    z = v[mesh.stop_vertices, 2]
    tooth = mesh.stop_vertices[(z > n.notch_starts[1]) & (z < n.notch_starts[1] + h)]
    before = np.linalg.norm(v[tooth, None] - v[None, tooth], axis=-1)
    after = np.linalg.norm(bent[tooth, None] - bent[None, tooth], axis=-1)
    np.testing.assert_allclose(after, before, atol=1e-9)


def test_the_sidecar_says_the_stop_is_drawn() -> None:
    d = design("per-notch")
    data = json.loads(sidecar_bytes(d, cut_pattern(d)))["cut_pattern"]
    assert data["stop_gap_drawn"] is True
    assert data["stop_gap_mm"] == STOP and data["stop_width_mm"] == 0.8
    assert data["stop_teeth"] == 3
    teeth = [w["tooth"] for w in data["windows"] if w["tooth"] is not None]
    assert [t["gap_mm"] for t in teeth] == pytest.approx([STOP] * 3, abs=1e-12)
    assert [t["length_mm"] for t in teeth] == pytest.approx([0.1, 0.2, 0.3])


@pytest.mark.parametrize(
    ("values", "key", "words"),
    [
        ({"notches.stop_gap": 0.02}, "notches.stop_gap", ["0.02 mm", "manufacturing.kerf 0.025"]),
        (
            {"notches.stop_gap": 0.248},
            "notches.stop_gap",
            ["0.248 mm", "0.002 mm stop tooth", "laser_resolution 0.005"],
        ),
        (
            {"notches.stop_gap": 0.1, "notches.stop_width": 0.05},
            "notches.stop_width",
            ["0.05 mm", "min_beam_width 0.1"],
        ),
        (
            {"notches.stop_gap": 0.1, "notches.stop_width": 4.45},
            "notches.stop_width",
            ["4.45 mm", "slot at the ID", "manufacturing.kerf 0.025"],
        ),
    ],
)
def test_a_tooth_the_laser_cannot_cut_is_an_error(values: dict, key: str, words: list) -> None:
    with pytest.raises(DesignError) as err:
        D1.with_values(values)
    assert err.value.key == key
    text = str(err.value)
    assert text.startswith(f"{key}: ") and "\n" not in text
    for word in words:
        assert word in text


def test_export_refuses_an_uncuttable_stop_in_one_line(tmp_path, capsys) -> None:
    code = main(["export", "--set", "notches.stop_gap=0.02", "--dxf", str(tmp_path / "p.dxf")])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.startswith("error: notches.stop_gap: 0.02 mm") and err.count("\n") == 1
    assert not list(tmp_path.iterdir())
    code = main(["export", "--set", "notches.stop_gap=0.1", "--dxf", str(tmp_path / "p.dxf")])
    assert code == 0
    side = json.loads((tmp_path / "p.json").read_text())
    assert side["cut_pattern"]["stop_gap_drawn"] is True
    assert side["cut_pattern"]["stop_teeth"] == D1.notches.count
