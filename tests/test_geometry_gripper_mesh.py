"""Tests of the gripper mesh: valid parts, loop closure, jaw pose, groove, mounting."""

from __future__ import annotations

import manifold3d as m3d
import numpy as np
import pytest
import trimesh
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.gripper_mesh import gripper_mesh
from notchtube.solvers.design import Design, DesignError

D1 = Design.default()


def solid(part) -> m3d.Manifold:  # type: ignore[no-untyped-def]
    return m3d.Manifold(m3d.Mesh64(np.array(part.vertices), part.faces.astype(np.uint64)))


def probe(part, point) -> float:  # type: ignore[no-untyped-def]
    """Volume of the part inside a 0.02 mm cube centred on `point` (mm^3)."""
    cube = m3d.Manifold.cube((0.02, 0.02, 0.02), center=True).translate(tuple(point))
    return (solid(part) ^ cube).volume()


@pytest.mark.parametrize("psi", [0.0, 25.0, 60.0])
@pytest.mark.parametrize("od", [3.0, 5.0])
def test_parts_are_single_closed_solids(psi: float, od: float) -> None:
    d = D1.with_values({"tube.outer_diameter": od, "tube.inner_diameter": od - 0.5})
    g = gripper_mesh(d, psi)
    assert [p.name for p in g.parts] == ["body", "moving_jaw", "coupler", "pull_rod"]
    for part in g.parts:
        m = solid(part)
        assert m.status() == m3d.Error.NoError and len(m.decompose()) == 1
        assert m.volume() == pytest.approx(part.volume_mm3, rel=1e-9)
        tm = trimesh.Trimesh(part.vertices, part.faces, process=False)
        assert tm.is_watertight and tm.is_winding_consistent and tm.volume > 0
    radius = 0.5 * od
    body = g.part("body").vertices
    assert np.hypot(body[:, 0], body[:, 1]).max() <= radius + 1e-9
    assert body[:, 2].min() == pytest.approx(0.0, abs=1e-9)


ODD_GRIPPERS = {
    "linkage-reaching-into-the-tube": {
        "tube.outer_diameter": 6.5,
        "tube.inner_diameter": 5.2,
        "cables.bending_cable_offset": 0.0,
        "gripper.length": 3.0,
        "gripper.jaw_length": 0.9,
        "gripper.lever_arm": 2.5,
        "gripper.coupler_length": 2.55,
        "gripper.lever_angle": 63.9,
        "gripper.max_jaw_angle": 23.0,
        "gripper.groove_position": 0.5,  # the 0.2 mm needle's groove fits the short jaw
        "gripper.needle_diameters": [0.2],
        "gripper.jaw_angle": 10.0,
    },
    "pivot-next-to-the-base": {
        "tube.outer_diameter": 6.8,
        "tube.inner_diameter": 5.4,
        "cables.bending_cable_offset": 0.0,
        "gripper.length": 18.8,
        "gripper.jaw_length": 18.1,
        "gripper.lever_arm": 1.3,
        "gripper.coupler_length": 3.07,
        "gripper.lever_angle": 78.8,
        "gripper.max_jaw_angle": 33.0,
        "gripper.groove_position": 12.6,
        "gripper.jaw_angle": 10.5,
    },
}


@pytest.mark.parametrize("name", sorted(ODD_GRIPPERS))
def test_unusual_proportions_still_build(name: str) -> None:
    g = gripper_mesh(D1.with_values(ODD_GRIPPERS[name]))
    for part in g.parts:
        m = solid(part)
        assert m.status() == m3d.Error.NoError and len(m.decompose()) == 1
    assert np.linalg.norm(g.tail_pin - g.rod_pin) == pytest.approx(
        ODD_GRIPPERS[name]["gripper.coupler_length"]
    )


@pytest.mark.parametrize("psi", [0.0, 17.0, 60.0])
def test_loop_closure_and_pins(psi: float) -> None:
    gr = D1.gripper
    g = gripper_mesh(D1, psi)
    o, c, b = g.pivot, g.tail_pin, g.rod_pin
    assert o == pytest.approx([0.0, 0.0, gr.length - gr.jaw_length])
    assert np.linalg.norm(c - o) == pytest.approx(gr.lever_arm)
    assert np.linalg.norm(c - b) == pytest.approx(gr.coupler_length)
    assert b[:2] == pytest.approx([0.0, 0.0])  # the pull-rod pin stays on the axis
    gamma = np.arccos(np.dot(c - o, b - o) / np.linalg.norm(c - o) / np.linalg.norm(b - o))
    assert np.degrees(gamma) == pytest.approx(gr.lever_angle + psi)
    # a sin(gamma) = b sin(beta)
    assert gr.lever_arm * np.sin(gamma) == pytest.approx(
        gr.coupler_length * np.sin(np.radians(g.beta_deg))
    )
    # The coupler's pin bosses (radius 0.1 r_o) are centred on B and C, the rod's on B.
    boss = 0.1 * D1.tube.outer_radius
    for name, pins in (("coupler", (b, c)), ("pull_rod", (b,))):
        xz = g.part(name).vertices[:, [0, 2]]
        for pin in pins:
            ring = np.abs(np.linalg.norm(xz - pin[[0, 2]], axis=1) - boss) < 1e-9
            assert ring.sum() >= 16


def test_moving_jaw_turns_rigidly_about_the_pivot() -> None:
    closed, opened = gripper_mesh(D1, 0.0), gripper_mesh(D1, 35.0)
    a, b = closed.part("moving_jaw").vertices, opened.part("moving_jaw").vertices
    c, s = np.cos(np.radians(35.0)), np.sin(np.radians(35.0))
    rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    assert np.allclose((a - closed.pivot) @ rot.T + closed.pivot, b, atol=1e-12)
    # Opening moves the jaw tip towards +x and pushes the rod pin distally.
    assert b[:, 0].max() > a[:, 0].max() + 1.0
    assert opened.rod_pin[2] > closed.rod_pin[2]
    assert np.array_equal(closed.part("body").vertices, opened.part("body").vertices)


def test_closed_jaws_meet_on_the_contact_point_without_overlap() -> None:
    g = gripper_mesh(D1, 0.0)
    body, jaw = g.part("body"), g.part("moving_jaw")
    assert g.contact_point == pytest.approx([0.0, 0.0, D1.gripper.length])
    step = np.array([0.011, 0.0, 0.0])
    below, above = g.contact_point - step, g.contact_point + step
    assert probe(body, below) > 0.9 * 0.02**3 and probe(body, above) == 0.0
    assert probe(jaw, above) > 0.9 * 0.02**3 and probe(jaw, below) == 0.0
    for psi in (0.0, D1.gripper.max_jaw_angle):
        pose = gripper_mesh(D1, psi)
        assert (solid(pose.part("body")) ^ solid(pose.part("moving_jaw"))).volume() < 1e-9


def test_needle_groove_in_the_fixed_jaw() -> None:
    gr = D1.gripper
    g = gripper_mesh(D1, 0.0)
    depth = g.groove_depth_mm
    # The solvers' groove: just deep enough for the largest needle, r cos^2(phi) / sin(phi).
    phi = np.radians(gr.groove_half_angle)
    assert depth == pytest.approx(0.4 * np.cos(phi) ** 2 / np.sin(phi))
    apex_z = g.pivot[2] + gr.groove_position
    body = g.part("body")
    assert probe(body, [-0.5 * depth, 0.0, apex_z]) == 0.0  # inside the V: cut away
    assert probe(body, [-depth - 0.02, 0.0, apex_z]) > 0.0  # below the apex: material
    flank = (depth + 0.05) * np.tan(phi)
    assert probe(body, [-0.5 * depth, 0.0, apex_z + flank]) > 0.0  # beside the V


def test_mounting_on_a_frame() -> None:
    frame = np.eye(4)
    c, s = np.cos(0.7), np.sin(0.7)
    frame[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    frame[:3, 3] = [3.0, 0.0, 12.0]
    g = gripper_mesh(D1)
    mounted = g.mounted(frame)
    assert mounted.contact_point == pytest.approx(frame[:3, :3] @ g.contact_point + frame[:3, 3])
    for a, b in zip(g.parts, mounted.parts, strict=True):
        assert np.allclose(b.vertices, a.vertices @ frame[:3, :3].T + frame[:3, 3])


def test_jaw_angle_out_of_range_is_an_error() -> None:
    with pytest.raises(GeometryError, match="jaw_angle"):
        gripper_mesh(D1, 75.0)


def test_smallest_stock_tube_meshes_with_the_default_gripper() -> None:
    """OD 1.0 / ID 0.8 from static/stock_tubes.toml with the default gripper: the 0.8 mm
    needle's groove (0.283 mm deep) is deeper than a half-radius jaw, so the fixed jaw
    thickens to keep a floor under the apex instead of being cut in two."""
    d = D1.with_values(
        {
            "tube.outer_diameter": 1.0,
            "tube.inner_diameter": 0.8,
            "notches.depth": 0.43,
            "cables.bending_cable_offset": 0.25,
        }
    )
    g = gripper_mesh(d)
    assert g.groove_depth_mm == pytest.approx(0.4 * 0.5 / np.sin(np.radians(45.0)))
    for part in g.parts:
        assert len(solid(part).decompose()) == 1
    body = g.part("body").vertices
    assert body[:, 0].min() < -g.groove_depth_mm  # material under the groove's apex


@pytest.mark.parametrize("half_angle", [31.0, 35.0, 60.0, 85.0])
def test_groove_angles_that_validate_mesh(half_angle: float) -> None:
    g = gripper_mesh(D1.with_values({"gripper.groove_half_angle": half_angle}))
    assert all(len(solid(p).decompose()) == 1 for p in g.parts)


def test_groove_too_deep_for_the_jaw_or_needle_sunk_is_rejected_at_construction() -> None:
    # Below 30 deg the 0.4 mm needle sinks under the jaw face of the 0.8 mm needle's groove:
    # the gripper report's own check, now run by validation.
    with pytest.raises(DesignError, match=r"0\.4 mm needle sinks") as err:
        D1.with_values({"gripper.groove_half_angle": 20.0})
    assert err.value.key == "gripper.needle_diameters"
    # A groove deeper than the jaw within the tube's envelope can hold (0.85 r_o).
    with pytest.raises(DesignError, match=r"holds at most 0\.255 mm") as err:
        D1.with_values(
            {
                "tube.outer_diameter": 0.6,
                "tube.inner_diameter": 0.5,
                "notches.depth": 0.2,
                "notches.count": 4,
                "cables.cable_diameter": 0.1,
                "cables.bending_cable_offset": 0.15,
            }
        )
    assert err.value.key == "gripper.groove_half_angle"
