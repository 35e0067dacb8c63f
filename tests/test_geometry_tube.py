"""Tests of the straight as-cut tube mesh: checks, genus formula, volume, sections, cache."""

from __future__ import annotations

import math
import threading

import manifold3d as m3d
import numpy as np
import pytest
from notchtube.geometry import tube as tube_module
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.notchcut import NotchCut, notch_cuts
from notchtube.geometry.tube import build_tube_mesh, expected_genus, tube_mesh
from notchtube.solvers.design import Design

D1 = Design.default()

CASES = {
    "bilateral-radial": {},
    "bilateral-parallel": {"notches.walls": "parallel"},
    "bilateral-parallel-blind": {"notches.walls": "parallel", "notches.depth": 0.2},
    "unilateral-radial": {"notches.pattern": "unilateral", "notches.depth": 2.4},
    "unilateral-radial-shallow": {"notches.pattern": "unilateral", "notches.depth": 1.0},
    "unilateral-parallel": {
        "notches.pattern": "unilateral",
        "notches.walls": "parallel",
        "notches.depth": 2.2,
    },
    "one-notch": {"notches.count": 1},
    "three-notches": {"notches.count": 3, "notches.spacing": 0.4},
    "twenty-notches": {"notches.count": 20},
    "per-notch-lists": {
        "notches.count": 4,
        "notches.depth": [1.2, 1.3, 1.4, 1.43],
        "notches.width": [0.2, 0.3, 0.25, 0.4],
        "notches.spacing": [0.5, 1.0, 0.3],
    },
    "mixed-blind-and-through": {
        "notches.count": 3,
        "notches.walls": "parallel",
        "notches.depth": [0.2, 0.6, 0.2],
    },
}


def design(name: str) -> Design:
    return D1.with_values(CASES[name])


def reference_volume_and_genus(d: Design, segments: int = 64) -> tuple[float, int]:
    """The obvious build: the polygon annulus extruded over L minus every cutter, in one
    manifold3d batch boolean (no slices, no stitching)."""
    r_o, r_i = d.tube.outer_radius, d.tube.inner_radius
    angle = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    annulus = m3d.CrossSection([r_o * ring, r_i * ring[::-1]])
    blank = m3d.Manifold.extrude(annulus, d.notches.segment_length)
    cutters = [
        m3d.Manifold.extrude(m3d.CrossSection(cut.cutter_polygons()), h).translate((0, 0, s))
        for cut, s, h in zip(notch_cuts(d), d.notches.notch_starts, d.notches.widths, strict=True)
    ]
    solid = m3d.Manifold.batch_boolean([blank, *cutters], m3d.OpType.Subtract)
    return solid.volume(), solid.genus()


@pytest.mark.parametrize("name", sorted(CASES))
def test_build_is_checked_and_matches_the_one_boolean_reference(name: str) -> None:
    d = design(name)
    mesh = build_tube_mesh(d)
    assert mesh.genus in expected_genus(d)
    # manifold3d accepts the stitched mesh as it is, with the same genus and volume.
    solid = m3d.Manifold(m3d.Mesh64(np.array(mesh.vertices), mesh.faces.astype(np.uint64)))
    assert solid.status() == m3d.Error.NoError
    assert solid.num_vert() == len(mesh.vertices)
    assert len(solid.decompose()) == 1
    assert solid.genus() == mesh.genus
    assert solid.volume() == pytest.approx(mesh.volume_mm3, rel=1e-12)
    volume, genus = reference_volume_and_genus(d)
    assert genus == mesh.genus
    # CrossSection (Clipper2) rounds coordinates near 1e-8 mm, hence not 1e-12.
    assert mesh.volume_mm3 == pytest.approx(volume, rel=1e-7)


@pytest.mark.parametrize("name", sorted(CASES))
def test_volume_is_within_the_polygon_error_of_the_analytic_volume(name: str) -> None:
    d = design(name)
    mesh = tube_mesh(d)
    r_o, r_i, n = d.tube.outer_radius, d.tube.inner_radius, mesh.segments
    # Coarse independent bound: the polygon differs from the circles only in the circular
    # segments between its edges and the circles, over the whole length.
    segments = sum(
        math.pi * r * r - 0.5 * n * r * r * math.sin(2 * math.pi / n) for r in (r_o, r_i)
    )
    assert abs(mesh.volume_mm3 - mesh.analytic_volume_mm3) <= segments * mesh.length_mm
    # Analytic volume by hand: annulus minus the removed area of every notch.
    removed = sum(c.removed_area * h for c, h in zip(notch_cuts(d), d.notches.widths, strict=True))
    annulus = math.pi * (r_o**2 - r_i**2) * d.notches.segment_length
    assert mesh.analytic_volume_mm3 == pytest.approx(annulus - removed, rel=1e-12)


def test_finer_polygons_converge_to_the_analytic_volume() -> None:
    d = design("twenty-notches")
    errors = [
        abs(build_tube_mesh(d, segments=n).volume_mm3 - build_tube_mesh(d).analytic_volume_mm3)
        for n in (32, 64, 128)
    ]
    # Polygon area error is O(1/n^2): each doubling cuts it by about 4.
    assert errors[1] < errors[0] / 3 and errors[2] < errors[1] / 3


def test_genus_formula() -> None:
    def genus(**values: object) -> tuple[int, ...]:
        return expected_genus(D1.with_values({f"notches.{k}": v for k, v in values.items()}))

    for count in (1, 5, 12, 20):
        assert genus(count=count) == (1 + 2 * count,)
        assert genus(count=count, walls="parallel") == (1 + 2 * count,)
        assert genus(count=count, pattern="unilateral", depth=2.4) == (1 + count,)
        assert genus(count=count, pattern="unilateral", walls="parallel", depth=2.0) == (1 + count,)
        assert genus(count=count, walls="parallel", depth=0.2) == (1,)  # blind flats
    assert genus(count=3, walls="parallel", depth=[0.2, 0.6, 0.2]) == (3,)
    # Tangent to the bore (d equals the wall): both counts are acceptable.
    assert genus(count=2, walls="parallel", depth=0.25) == (1, 5)


def test_a_tangent_cut_builds() -> None:
    d = D1.with_values({"notches.count": 2, "notches.walls": "parallel", "notches.depth": 0.25})
    assert build_tube_mesh(d).genus in (1, 5)


def test_analytic_areas_match_sampling() -> None:
    rng = np.random.default_rng(1)
    r_o, r_i = 1.5, 1.25
    r = np.sqrt(rng.uniform(r_i**2, r_o**2, 400_000))
    t = rng.uniform(0, 2 * np.pi, r.size)
    x, y = r * np.cos(t), r * np.sin(t)
    annulus = np.pi * (r_o**2 - r_i**2)
    for pattern, walls, depth in [
        ("bilateral", "radial", 1.3954),
        ("bilateral", "parallel", 1.3954),
        ("bilateral", "parallel", 0.2),
        ("unilateral", "radial", 2.4),
        ("unilateral", "radial", 1.0),
        ("unilateral", "parallel", 2.2),
        ("unilateral", "parallel", 2.9),
    ]:
        cut = NotchCut(pattern, walls, r_o, r_i, depth)
        inside = np.zeros(r.size, dtype=bool)
        for polygon in cut.cutter_polygons():
            inside |= _in_polygon(x, y, polygon)
        sampled = annulus * (1 - inside.mean())
        assert cut.material_area == pytest.approx(sampled, abs=4 * annulus / math.sqrt(r.size))


def _in_polygon(x: np.ndarray, y: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test, vectorised over points."""
    inside = np.zeros(x.shape, dtype=bool)
    for (x0, y0), (x1, y1) in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        crosses = (y0 > y) != (y1 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        inside ^= crosses & (x < xc)
    return inside


def test_sections_cover_every_notch_and_ring() -> None:
    d = design("per-notch-lists")
    mesh = tube_mesh(d)
    n = d.notches
    counts = np.bincount(mesh.piece_index, minlength=2 * n.count + 1)
    assert len(counts) == 2 * n.count + 1 and (counts > 0).all()
    z = mesh.vertices[:, 2]
    starts = mesh.piece_starts[mesh.piece_index]
    assert np.allclose(z, starts + mesh.local_z, atol=1e-12)
    assert (mesh.local_z >= 0).all()
    assert (mesh.local_z <= mesh.piece_lengths[mesh.piece_index] + 1e-12).all()
    for j, (s, h) in enumerate(zip(n.notch_starts, n.widths, strict=True)):
        notch = mesh.piece_index == 2 * j + 1
        # Inside the notch: the subdivision slices only, strictly between the ends.
        assert set(np.round(mesh.local_z[notch], 9)) == {
            round(h * i / mesh.subdivisions, 9) for i in range(1, mesh.subdivisions)
        }
        # Vertices on the notch ends belong to the rings on either side.
        on_start, on_end = np.abs(z - s) < 1e-12, np.abs(z - (s + h)) < 1e-12
        assert on_start.sum() >= 2 * mesh.segments and on_end.sum() >= 2 * mesh.segments
        assert (mesh.piece_index[on_start] == 2 * j).all()
        assert (mesh.piece_index[on_end] == 2 * j + 2).all()
        assert np.allclose(mesh.local_z[on_end], 0.0)
    assert (z[mesh.distal_vertices] == n.segment_length).all()
    assert len(mesh.distal_vertices) == 2 * mesh.segments


def test_mesh_arrays_are_read_only() -> None:
    mesh = tube_mesh(D1)
    with pytest.raises(ValueError):
        mesh.vertices[0, 0] = 1.0


def test_tension_only_change_hits_the_cache() -> None:
    mesh = tube_mesh(D1)
    assert tube_mesh(D1.with_values({"cables.bending_tension": 3})) is mesh
    assert tube_mesh(D1.with_values({"material.youngs_modulus": 60000})) is mesh
    assert tube_mesh(D1.with_values({"notches.depth": 1.3})) is not mesh
    assert tube_mesh(D1, segments=32) is not mesh


def test_concurrent_requests_build_once(monkeypatch: pytest.MonkeyPatch) -> None:
    calls = []
    real = tube_module.build_tube_mesh

    def counting(*args: object) -> object:
        calls.append(1)
        return real(*args)

    monkeypatch.setattr(tube_module, "build_tube_mesh", counting)
    d = D1.with_values({"notches.count": 7})
    tube_module.clear_cache()
    results = []
    threads = [threading.Thread(target=lambda: results.append(tube_mesh(d))) for _ in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(calls) == 1 and all(r is results[0] for r in results)


def test_wrong_volume_raises(monkeypatch: pytest.MonkeyPatch) -> None:
    real = tube_module._volume_budget

    def off_by_a_notch(cuts, widths, length, ring):  # type: ignore[no-untyped-def]
        analytic, expected, tolerance = real(cuts, widths, length, ring)
        return analytic, expected + cuts[0].removed_area * widths[0], tolerance

    monkeypatch.setattr(tube_module, "_volume_budget", off_by_a_notch)
    with pytest.raises(GeometryError, match="volume"):
        build_tube_mesh(D1)


def test_wrong_genus_raises(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(tube_module, "expected_genus", lambda d: (1 + d.notches.count,))
    with pytest.raises(GeometryError, match="genus 25"):
        build_tube_mesh(D1)


@pytest.mark.parametrize("damage", ["hole", "flip", "two-parts", "degenerate"])
def test_broken_meshes_are_rejected(damage: str) -> None:
    mesh = build_tube_mesh(D1.with_values({"notches.count": 2}))
    v, f = np.array(mesh.vertices), np.array(mesh.faces)
    if damage == "hole":
        f = f[1:]
    elif damage == "flip":
        f[0] = f[0, ::-1]
    elif damage == "two-parts":
        f = np.concatenate([f, f + len(v)])
        v = np.concatenate([v, v + np.array([10.0, 0.0, 0.0])])
    else:
        f = np.concatenate([f, [[0, 0, 1]]])
    with pytest.raises(GeometryError, match="tube mesh"):
        tube_module._verify_manifold(v, f)


def test_bad_resolution_is_an_error() -> None:
    with pytest.raises(GeometryError, match="segments"):
        build_tube_mesh(D1, segments=6)
