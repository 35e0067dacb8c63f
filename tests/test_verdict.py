"""The verdict at a glance, without a browser: the governing colour mode against the check's
own criteria, notch bands that cover the tube exactly, the one-line badge, and a camera
framing that keeps the whole sweep in the free view with a visible load arrow."""

from __future__ import annotations

import math

import numpy as np
import pytest
from notchtube.app.dashboard._scene import (
    CAMERA_FOV_DEG,
    LEGEND_FEA_FRACTION,
    LEGEND_FRACTION,
    PANEL_FRACTION,
    VIEW_ASPECT,
    colouring,
    fea_skin,
    frame_points,
    framing_for,
    phantom_outline,
    sweep_points,
)
from notchtube.app.dashboard._sections import bend_sections, slice_faces, split_bands
from notchtube.app.present import check_markdown, verdict
from notchtube.geometry.colours import (
    NEUTRAL,
    OVERSTRAIN,
    VIRIDIS,
    governing_field,
    governing_scale,
    mesh_band_edges,
    scalar_colours,
)
from notchtube.geometry.review import COLOUR_MODES, DEFAULT_COLOUR_MODE, vertex_colours
from notchtube.geometry.tube import tube_mesh
from notchtube.solvers import Design
from notchtube.solvers.bending import solve
from notchtube.solvers.stress import check, load_response


def _signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Enclosed volume by the divergence theorem (orientation-sensitive)."""
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def test_governing_is_the_default_mode() -> None:
    assert DEFAULT_COLOUR_MODE == "governing" == COLOUR_MODES[0]
    assert {"utilisation", "strain", "sections"} <= set(COLOUR_MODES)


def test_at_4_n_every_notch_of_d1_is_closed_and_coloured_failing(d1: Design) -> None:
    """Issue 14: at 4 N every notch closes at 6.97 % > 6 % recoverable, so the governing
    mode colours every notch band as failing, though the stress alone passes distal ones."""
    state = solve(d1, 4.0)
    assert all(state.to_dict()["notch_closed"])
    assert np.allclose(state.strains, 0.0697, atol=5e-5)
    pose = load_response(d1, state.angles)
    assert pose.utilisation.min() < 1.0  # the utilisation mode shows distal notches passing
    colour = colouring(state, "governing", pose.utilisation)
    count = d1.notches.count
    assert colour.layout == "bands" and colour.rgb.shape == (count + 1, 3)
    assert np.all(colour.rgb[:count] == OVERSTRAIN)  # every band magenta
    assert np.all(colour.rgb[count] == NEUTRAL)  # base and tip rigid, neutral
    stress_only = colouring(state, "utilisation", pose.utilisation)
    assert not np.all(stress_only.rgb[:count] == OVERSTRAIN)
    # the review GLB colours the same bands: every vertex between notch 1's proximal face
    # and notch N's distal face magenta, the rest neutral
    mesh = tube_mesh(d1)
    rgba = vertex_colours(mesh, state, "governing")
    edges = mesh_band_edges(mesh)
    z = mesh.vertices[:, 2]
    inside = (z >= edges[0]) & (z < edges[-1])
    assert np.all(rgba[inside, :3] == OVERSTRAIN) and np.all(rgba[~inside, :3] == NEUTRAL)


def test_governing_uses_the_checks_knock_down_and_recoverable_strain(d1: Design) -> None:
    design = d1.with_values({"cables.bending_tension": 2.0})
    state = solve(design)
    result = check(design)
    # the check's own knock-down: its judged stress criterion over the model's utilisation
    judged = next(c.value for c in result.criteria if c.name == "stress utilisation")
    knock = judged / result.utilisation
    assert knock > 1.0  # the FEA-corrected model knocks the stress down
    field = governing_field(design, result.current_utilisation, state.strains)
    assert field.knock_down == pytest.approx(knock, rel=1e-12)
    expected = np.maximum(
        knock * result.current_utilisation, state.strains / design.material.recoverable_strain
    )
    assert np.allclose(field.value, expected, rtol=1e-9)
    governs = np.where(field.strain_governs, "strain", "stress")
    assert governs[0] == "stress" and governs[-1] == "strain"  # D1 at 2 N: both govern
    first_strain = int(np.argmax(field.strain_governs))
    assert field.caption().startswith(f"notches 1–{first_strain}: stress; ")
    # colours: below 100 % on viridis (pass), above flat magenta (fail)
    rgb = scalar_colours(field.value, governing_scale(design))[:, :3]
    for value, colour in zip(field.value, rgb, strict=True):
        if value > 1.0:
            assert np.all(colour == OVERSTRAIN)
        else:
            assert np.min(np.abs(VIRIDIS - colour).sum(axis=1)) <= 3


def test_bands_cover_the_tube_exactly_and_keep_its_orientation(d1: Design) -> None:
    for design in (d1, d1.with_values({"notches.spacing": 0.3, "notches.count": 15})):
        mesh = tube_mesh(design)
        split = split_bands(mesh)
        count = design.notches.count
        assert split.names[-1] == "rigid" and len(split.parts) == count + 1
        edges = mesh_band_edges(mesh)
        volume = sum(_signed_volume(p.straight, p.faces.astype(np.int64)) for p in split.parts)
        assert volume == pytest.approx(_signed_volume(mesh.vertices, mesh.faces), rel=1e-9)
        assert volume == pytest.approx(mesh.volume_mm3, rel=1e-9)
        for j, part in enumerate(split.parts[:-1]):
            z = part.straight[:, 2]
            assert z.min() >= edges[j] - 1e-9 and z.max() <= edges[j + 1] + 1e-9
        rigid = split.parts[-1].straight[:, 2]
        assert np.all((rigid <= edges[0] + 1e-9) | (rigid >= edges[-1] - 1e-9))
        # each ring boundary lies within 20 % of its ring's length from the ring's middle
        starts, lengths = mesh.piece_starts, mesh.piece_lengths
        middles = starts[2:-1:2] + 0.5 * lengths[2:-1:2]
        assert np.all(np.abs(edges[1:-1] - middles) <= 0.2 * lengths[2:-1:2] + 1e-12)
        # bent, every band vertex is where the chain maps it
        chain = solve(design, 1.5).chain
        bent = bend_sections(split, chain)
        for part, vertices in zip(split.parts, bent.parts, strict=True):
            assert np.allclose(vertices, chain.map_points(part.straight), atol=1e-5)


def test_straight_outline_traces_the_tube_end_circles_and_four_generators(d1: Design) -> None:
    """The straight tube is drawn as lines (no surface to tint the bent tube): both end
    circles at the outer radius and four generators over the whole length."""
    mesh = tube_mesh(d1)
    lines = phantom_outline(mesh.vertices)
    assert lines.shape[1:] == (2, 3)
    points = lines.reshape(-1, 3).astype(float)
    radius = np.hypot(points[:, 0], points[:, 1])
    r_o, length = d1.tube.outer_radius, d1.notches.segment_length
    assert np.allclose(radius, r_o, rtol=1e-5)
    assert set(np.round(points[:, 2], 4)) == {0.0, round(length, 4)}
    axial = lines[np.abs(lines[:, 1, 2] - lines[:, 0, 2]) > 0.5 * length]
    assert len(axial) == 4  # generators at 0, 90, 180 and 270 degrees
    angles = np.sort(np.degrees(np.arctan2(axial[:, 0, 1], axial[:, 0, 0])) % 360.0)
    assert angles == pytest.approx([0.0, 90.0, 180.0, 270.0], abs=1e-3)


def test_slice_faces_cuts_across_a_plane_without_changing_area_or_volume() -> None:
    import trimesh

    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    vertices, faces = np.asarray(box.vertices), np.asarray(box.faces, dtype=np.int64)
    out_v, out_f = slice_faces(vertices, faces, np.array([-0.2, 0.1, 0.35]))
    assert _signed_volume(out_v, out_f) == pytest.approx(1.0, rel=1e-12)
    cut = trimesh.Trimesh(out_v, out_f, process=False)
    assert cut.area == pytest.approx(6.0, rel=1e-12)
    fz = out_v[out_f, 2]
    for level in (-0.2, 0.1, 0.35):  # no face crosses a cutting plane any more
        assert not np.any((fz.min(axis=1) < level - 1e-9) & (fz.max(axis=1) > level + 1e-9))
    assert np.unique(np.round(out_v, 12), axis=0).shape[0] == len(out_v)  # shared edge points


def test_badge_names_the_governing_criterion_with_units(d1: Design) -> None:
    data = check(d1.with_values({"cables.bending_tension": 4.0})).to_dict()
    shown = verdict(data)
    ratios = {c["name"]: c["value"] / c["limit"] for c in data["criteria"] if not c["ok"]}
    top = max(ratios, key=ratios.__getitem__)
    assert not shown.passes and shown.criterion == top
    assert shown.ratio == pytest.approx(ratios[top])
    assert shown.text.startswith("FAIL — ") and f"{100 * ratios[top]:.0f} %" in shown.text
    assert "\n" not in shown.text and f"{len(ratios)} of 4 criteria fail" in shown.text
    strain = next(c for c in data["criteria"] if c["name"] == "closure strain")
    text = check_markdown(check(d1.with_values({"cables.bending_tension": 4.0})))
    assert f"closure strain: {100 * strain['value']:.3g} % (limit 6 %)" in text
    assert "tip deflection: " in text and " mm (limit 0.5 mm)" in text
    assert "stress utilisation: " in text and "% (limit 100 %)" in text


def test_badge_of_a_passing_design_names_its_closest_criterion(d1: Design) -> None:
    design = d1.with_values(
        {
            "model.correction": "none",
            "optimisation.max_tip_deflection": 50.0,
            "load.transverse_tip_force": 0.1,
            "notches.stop_gap": 0.2,
        }
    )
    result = check(design)
    assert result.passes
    strains = [0.05 + 0.001 * j for j in range(design.notches.count)]
    shown = verdict(result.to_dict(), strains)
    worst = max(result.criteria, key=lambda c: c.value / c.limit)
    assert shown.passes and shown.criterion == worst.name == "closure strain"
    assert shown.text == (
        f"PASS — worst: closure strain {100 * worst.value / worst.limit:.0f} % of recoverable "
        f"at notch {design.notches.count} ({100 * worst.value:.3g} % vs 6 %)"
    )


def _project(framing, points: np.ndarray) -> np.ndarray:
    """(P, 2) normalised device coordinates of `points` for a pinhole camera at the
    framing's position looking at its aim point, up +z."""
    position, aim = np.asarray(framing.position), np.asarray(framing.look_at)
    forward = (aim - position) / np.linalg.norm(aim - position)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    rel = points - position
    depth = rel @ forward
    t = math.tan(math.radians(CAMERA_FOV_DEG) / 2)
    return np.column_stack([(rel @ right) / (depth * t * VIEW_ASPECT), (rel @ up) / (depth * t)])


@pytest.mark.parametrize(
    "values", [{}, {"notches.count": 20}, {"gripper.length": 20.0}, {"tube.outer_diameter": 4.0}]
)
def test_framing_fills_the_free_view_with_the_whole_sweep(d1: Design, values: dict) -> None:
    design = d1.with_values(values)
    framing = framing_for(design)
    ndc = _project(framing, sweep_points(design))
    free_right = 1.0 - 2.0 * PANEL_FRACTION  # the control panel covers the rest
    assert ndc[:, 0].min() >= -1.0 and ndc[:, 0].max() <= free_right
    free_top = 1.0 - 2.0 * LEGEND_FRACTION  # the legend overlay's strip covers the rest
    assert ndc[:, 1].min() >= -1.0 and ndc[:, 1].max() <= free_top
    width = (ndc[:, 0].max() - ndc[:, 0].min()) / (free_right + 1.0)
    height = (ndc[:, 1].max() - ndc[:, 1].min()) / (free_top + 1.0)
    assert max(width, height) >= 0.75  # fills the free view in one direction at least
    # the transverse load (+y) is seen at an angle, not end-on
    view = np.asarray(framing.look_at) - np.asarray(framing.position)
    cosine = abs(view[1]) / np.linalg.norm(view)
    assert math.degrees(math.acos(cosine)) >= 30.0


def test_fe_skin_stands_beside_the_sweep_and_the_framing_takes_it_in(d1: Design) -> None:
    framing = framing_for(d1)
    z = np.linspace(0.0, 5.0, 6)
    phi = np.linspace(0.0, 2 * np.pi, 16)
    ring = np.column_stack([1.5 * np.cos(phi), 1.5 * np.sin(phi)])
    vertices = np.array([[x, y, h] for h in z for x, y in ring])
    skin = fea_skin(d1, vertices, np.array([[0, 1, 2]]), np.full(len(vertices), 300.0))
    assert skin.peak_utilisation == pytest.approx(300.0 / d1.allowable_stress)
    placed = vertices + np.asarray(skin.position)
    assert placed[:, 0].max() < framing.low[0] - d1.tube.outer_diameter  # clear of the sweep
    corners = np.array([framing.low, framing.high, placed.min(axis=0), placed.max(axis=0)])
    wider = frame_points(corners, framing.reach_mm, LEGEND_FEA_FRACTION)
    ndc = _project(wider, np.vstack([placed, sweep_points(d1)]))
    assert ndc[:, 0].min() >= -1.0 and ndc[:, 0].max() <= 1.0 - 2.0 * PANEL_FRACTION
    assert ndc[:, 1].min() >= -1.0 and ndc[:, 1].max() <= 1.0 - 2.0 * LEGEND_FEA_FRACTION
