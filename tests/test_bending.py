"""Quasi-static bending model: closed forms, golden numbers, invariants (docs/model.md §5)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from notchtube.solvers import Design, DesignError
from notchtube.solvers.bending import backbone_moments, capstan, segment_model, solve, tension_sweep
from notchtube.solvers.sections import section_for

from tests.support.interface_keys import SOLVE_KEYS

LINEAR_60 = {"material.youngs_modulus": 60000.0, "material.plateau_modulus": 60000.0}


def d1(**values) -> Design:
    """The paper's reference D1 (linear 60 GPa, paper model: its golden numbers)."""
    base = {"cables.bending_cable_offset": 1.15, "model.correction": "none", **LINEAR_60}
    base.update(values)
    return Design.default().with_values(base)


def test_frictionless_linear_closed_form_exact() -> None:
    design = d1(**{"cables.friction": 0.0})
    sec = section_for(design, design.notches.depth)
    for f_b in (0.5, 2.0, 4.0):
        state = solve(design, f_b)
        expected = f_b * 1.15 * 0.25 / (60000.0 * sec.i_bend)
        np.testing.assert_allclose(state.angles, expected, rtol=1e-12)
        assert state.converged


def test_reference_d1_frictionless_and_friction() -> None:
    assert math.degrees(solve(d1(**{"cables.friction": 0.0}), 4.0).bending_angle) == pytest.approx(
        44.4, rel=0.02
    )
    assert math.degrees(solve(d1(), 4.0).bending_angle) == pytest.approx(42.0, rel=0.02)


def test_zero_friction_matches_moment_curvature_law_exactly() -> None:
    """Superelastic material, mu = 0: every notch carries F_b d_c and bends h kappa(M)."""
    design = Design.default().with_values({"cables.friction": 0.0})
    model = segment_model(design)
    state = solve(design, 3.0)
    kappa = model.groups[0][1].curvature_at(np.full(12, 3.0 * 1.15))
    expected = np.minimum(kappa * 0.25, model.closure)
    np.testing.assert_allclose(state.angles, expected, rtol=1e-12)
    assert np.ptp(state.angles) == 0.0


def test_capstan_closed_form() -> None:
    angles = np.array([0.1, 0.2, 0.05])
    forces = capstan(5.0, angles, 0.2, unloading=False)
    np.testing.assert_allclose(forces.tension_out, 5.0 * np.exp(-0.2 * np.cumsum(angles)))
    assert forces.tension_out[-1] == pytest.approx(5.0 * math.exp(-0.2 * 0.35))
    up = capstan(5.0, angles, 0.2, unloading=True)
    np.testing.assert_allclose(up.tension_out, 5.0 * np.exp(0.2 * np.cumsum(angles)))
    np.testing.assert_allclose(
        forces.normal, (forces.tension_in + forces.tension_out) * np.sin(angles / 2)
    )


def test_tip_tension_after_friction() -> None:
    state = solve(d1(), 4.0)
    assert state.cable.tension_out[-1] == pytest.approx(4.0 * math.exp(-0.15 * state.bending_angle))


@pytest.mark.parametrize("tip_load", [None, np.array([0.3, 0.0, -0.2])])
@pytest.mark.parametrize("friction", [0.0, 0.15, 0.4])
def test_moment_routes_agree(friction: float, tip_load) -> None:
    design = d1(**{"cables.friction": friction})
    state = solve(design, 4.0, tip_load=tip_load)
    route_b = backbone_moments(state)
    np.testing.assert_allclose(route_b, state.moments, rtol=0.01)


def test_moment_routes_agree_superelastic_with_gripper() -> None:
    design = Design.default()
    state = solve(design, 0.8, 0.3)
    assert not np.all(state.closed)
    np.testing.assert_allclose(backbone_moments(state), state.moments, rtol=0.01)


@pytest.mark.parametrize("correction", ["none", "fea"])
def test_angle_non_decreasing_in_tension_and_proximal_bends_more(correction: str) -> None:
    """Loading: the moment falls distally, so the proximal notch bends more; with the FEA
    correction the first and the last notch are measured by their own cells (D1 at
    refinement 2: k_base 0.669 and k_tip above k_interior 0.653, their roots sit next to
    the long base and tip pieces rather than a shared ring), so the rule holds between the
    interior notches."""
    design = Design.default().with_values({"model.correction": correction})
    first, last = (0, None) if correction == "none" else (1, -1)
    previous = -1.0
    for f_b in np.linspace(0.0, 12.0, 49):
        state = solve(design, f_b)
        assert state.converged
        assert state.bending_angle >= previous - 1e-12
        previous = state.bending_angle
        diff = np.diff(state.angles[first:last])
        assert np.all(diff <= 1e-12), "distal notch bent more than proximal"


def test_unloading_lies_above_loading() -> None:
    design = d1()
    for f_b in (1.0, 2.0, 3.0):
        load = solve(design, f_b).bending_angle
        unload = solve(design, f_b, unloading=True).bending_angle
        assert unload > load
    # and distal notches bend more than proximal ones when the friction reverses
    state = solve(design, 2.0, unloading=True)
    assert np.all(np.diff(state.angles) >= -1e-12)


def test_closure_saturates() -> None:
    design = Design.default()
    model = segment_model(design)
    state = solve(design, 200.0)
    assert state.converged and np.all(state.closed)
    np.testing.assert_allclose(state.angles, model.closure, rtol=1e-12)
    assert model.closure[0] == pytest.approx(0.25 / 1.5)
    stop = Design.default().with_values({"notches.stop_gap": 0.1})
    assert segment_model(stop).closure[0] == pytest.approx(0.1 / 1.5)


def test_superelastic_plateau_bends_more_than_linear() -> None:
    nonlinear = solve(Design.default(), 6.0).bending_angle
    linear = solve(
        Design.default().with_values({"material.plateau_modulus": 50000.0}), 6.0
    ).bending_angle
    assert nonlinear > linear


def test_gripper_cable_straight_segment_has_no_influence() -> None:
    state = solve(Design.default(), 0.0, 5.0)
    assert state.bending_angle == 0.0
    assert state.gripper_influence == 0.0


def test_gripper_cable_increases_angle_and_wraps() -> None:
    design = d1()
    state = solve(design, 3.0, 3.0)
    assert state.converged
    assert state.gripper_influence > 0.0
    path = state.gripper_path
    assert path is not None and path.wrapped
    assert 0.0 < path.wrap_angle <= state.bending_angle + 1e-12
    assert path.tip_tension == pytest.approx(
        3.0 * math.exp(-design.cables.friction * path.wrap_angle)
    )


def test_gripper_cable_tangent_points_are_tangent() -> None:
    state = solve(d1(), 3.0, 3.0)
    path = state.gripper_path
    assert path is not None and path.proximal is not None and path.distal is not None
    for point, external in ((path.distal, path.anchor), (path.proximal, path.actuator)):
        t = np.array([math.sin(point.heading), math.cos(point.heading)])
        d = external - point.point
        d /= np.linalg.norm(d)
        assert abs(t[0] * d[1] - t[1] * d[0]) < 1e-9
    # The taut path never leaves the lumen: every wall point lies outside the chords.
    chain = state.chain
    s = np.linspace(0, len(chain.lengths) - 1e-9, 2000)
    pieces = np.floor(s).astype(int)
    wall = chain.map_local(
        pieces, np.full(len(s), path.wall_offset), (s - pieces) * chain.lengths[pieces]
    )
    for a, b in ((path.actuator, path.proximal.point), (path.distal.point, path.anchor)):
        e = (b - a) / np.linalg.norm(b - a)
        side = e[0] * (wall[:, 1] - a[1]) - e[1] * (wall[:, 0] - a[0])
        assert np.all(side <= 1e-9)


def test_tip_load_towards_plus_x_bends_more() -> None:
    design = Design.default()
    base = solve(design, 2.0).bending_angle
    pushed = solve(design, 2.0, tip_load=np.array([0.2, 0.0, 0.0])).bending_angle
    assert pushed > base


def test_rest_angle_is_the_unloaded_shape() -> None:
    design = Design.default().with_values({"notches.rest_angle": 2.0})
    state = solve(design, 0.0)
    np.testing.assert_allclose(np.degrees(state.angles), 2.0)
    assert state.max_strain == 0.0


def test_to_dict_has_interface_keys() -> None:
    data = solve(Design.default(), 2.0, 1.0).to_dict()
    assert set(SOLVE_KEYS) <= set(data)
    assert len(data["notch_angles_deg"]) == 12 and len(data["tip_position_mm"]) == 3
    assert data["bending_angle_deg"] == pytest.approx(sum(data["notch_angles_deg"]))


def test_tip_position_frictionless_arc() -> None:
    """Uniform notch angles with rigid rings: tip position from the chain closed form."""
    design = d1(**{"cables.friction": 0.0})
    state = solve(design, 2.0)
    theta = state.angles[0]
    x = z = heading = 0.0
    pieces = [(2.0, 0.0)] + [(0.25, theta), (0.75, 0.0)] * 11 + [(0.25, theta), (1.0, 0.0)]
    for length, angle in pieces:
        if angle == 0.0:
            dx, dz = 0.0, length
        else:
            dx, dz = length * (1 - math.cos(angle)) / angle, length * math.sin(angle) / angle
        x += math.cos(heading) * dx + math.sin(heading) * dz
        z += -math.sin(heading) * dx + math.cos(heading) * dz
        heading += angle
    np.testing.assert_allclose(state.tip_position, [x, 0.0, z], atol=1e-12)


def test_invalid_tension_is_a_design_error() -> None:
    with pytest.raises(DesignError, match=r"cables\.bending_tension"):
        solve(Design.default(), -1.0)
    with pytest.raises(DesignError, match=r"cables\.gripper_tension"):
        solve(Design.default(), 1.0, math.nan)


designs = st.fixed_dictionaries(
    {
        "pattern": st.sampled_from(["bilateral", "unilateral"]),
        "walls": st.sampled_from(["radial", "parallel"]),
        "od": st.floats(1.0, 4.0),
        "wall": st.floats(0.08, 0.4),
        "depth_frac": st.floats(0.05, 0.95),
        "count": st.integers(1, 40),
        "width": st.floats(0.05, 1.0),
        "spacing": st.floats(0.1, 1.5),
        "friction": st.floats(0.0, 0.6),
        "plateau": st.floats(0.02, 1.0),
        "yield": st.floats(150.0, 900.0),
        "offset_frac": st.floats(0.0, 1.0),
        "f_b": st.floats(0.0, 20.0),
        "f_g": st.floats(0.0, 20.0),
        "unloading": st.booleans(),
    }
)


def _design_from(p: dict) -> Design:
    od = p["od"]
    idia = max(od - 2 * p["wall"], 0.4)
    r_o, r_i = od / 2, idia / 2
    if p["pattern"] == "bilateral":
        depth = p["depth_frac"] * r_o
    else:
        depth = (r_o - r_i) + p["depth_frac"] * (r_o + r_i)
    cable = min(0.2, 0.5 * r_i)
    return Design.default().with_values(
        {
            "tube.outer_diameter": od,
            "tube.inner_diameter": idia,
            "notches.pattern": p["pattern"],
            "notches.walls": p["walls"],
            "notches.count": p["count"],
            "notches.depth": depth,
            "notches.width": p["width"],
            "notches.spacing": p["spacing"],
            "cables.friction": p["friction"],
            "cables.cable_diameter": cable,
            "cables.bending_cable_offset": p["offset_frac"] * (r_i - cable / 2),
            "material.plateau_modulus": p["plateau"] * 50000.0,
            "material.first_yield_stress": p["yield"],
        }
    )


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(designs)
def test_no_nan_no_unconverged_no_crash(p: dict) -> None:
    try:
        design = _design_from(p)
    except DesignError:
        return  # outside the validated ranges: rejected with a message, which is fine
    state = solve(design, p["f_b"], p["f_g"], unloading=p["unloading"])
    assert state.converged, (state.residual, state.iterations)
    data = state.to_dict()
    values = [
        data["bending_angle_deg"],
        data["max_strain"],
        data["gripper_influence_deg"],
        *data["notch_angles_deg"],
        *data["tip_position_mm"],
        *data["notch_moments_nmm"],
    ]
    assert np.all(np.isfinite(values))
    model = segment_model(design)
    assert np.all(state.angles <= model.closure + 1e-12)
    assert np.all(state.angles >= -1e-12)


def test_tension_sweep_is_a_hysteresis_loop() -> None:
    sweep = tension_sweep(d1(), 4.0, samples=9)
    assert sweep.loading[0] == 0.0 and sweep.unloading[0] == 0.0
    assert np.all(np.diff(sweep.loading) > 0) and np.all(np.diff(sweep.unloading) > 0)
    assert np.all(sweep.unloading[1:] > sweep.loading[1:])
    assert sweep.loading[-1] == pytest.approx(solve(d1(), 4.0).bending_angle, rel=1e-9)


def test_solve_path_follows_each_branch_like_seeded_solves() -> None:
    """solve_path is the seeded loop: per-point branches and gripper tensions, each
    point equal to a solve seeded with the previous point's shape."""
    from notchtube.solvers.bending import solve_path

    design = d1()
    tensions = [0.5, 2.0, 4.0, 2.0]
    branches = [False, False, False, True]
    states = solve_path(design, tensions, [0.0, 0.0, 0.3, 0.3], branches)
    seed = None
    for state, f_b, f_g, unload in zip(states, tensions, [0, 0, 0.3, 0.3], branches, strict=True):
        ref = solve(design, f_b, f_g, unloading=unload, initial=seed, with_influence=False)
        seed = ref.angles
        assert np.allclose(state.angles, ref.angles, atol=1e-9) and state.unloading == unload
    # friction: at 2 N the unloading branch sits above the loading branch (hysteresis)
    assert states[3].bending_angle > states[1].bending_angle


def test_closing_tension_brackets_full_closure() -> None:
    from notchtube.solvers.bending import closing_tension

    design = d1()
    f_close = closing_tension(design, rtol=0.01)
    assert np.all(solve(design, f_close).closed)
    assert not np.all(solve(design, 0.98 * f_close).closed)
