"""Stress check under the transverse tip load and tip deflection (docs/model.md §7): golden
numbers, closed forms from the independent chain, invariants, the sweep, the report."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from notchtube.solvers import Design
from notchtube.solvers.bending import jaw_point, segment_model, solve
from notchtube.solvers.chain import Chain
from notchtube.solvers.sections import notch_section, section_for
from notchtube.solvers.stress import (
    CORNERS,
    branch_angles,
    check,
    evaluate,
    load_response,
    section_stress,
    torsion_model,
)

from tests.support.interface_keys import CHECK_KEYS

PAPER = {"model.correction": "none"}
"""The paper's model (docs/model.md §7): the golden numbers and closed forms of this module
are its own; the FEA-corrected model is tested against FE in tests/test_corrections.py."""
D1 = Design.default().with_values(PAPER)
UNIFORM_90 = np.full(12, math.radians(90.0) / 12)


def chain_levers(design: Design, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 2) r_x and r_z of the jaw point at the proximal and distal face of every notch,
    in the face frames, from solvers/chain.py (independent of the stress module's maths)."""
    chain = Chain.from_design(design, angles)
    jaw = jaw_point(chain, design.gripper.length)
    lateral, axial = np.empty((len(angles), 2)), np.empty((len(angles), 2))
    for j in range(len(angles)):
        for f, piece in enumerate((2 * j + 1, 2 * j + 2)):  # notch start, ring after it
            r = jaw - chain.origins[piece]
            c, s = math.cos(chain.headings[piece]), math.sin(chain.headings[piece])
            lateral[j, f] = c * r[0] - s * r[1]
            axial[j, f] = s * r[0] + c * r[1]
    return lateral, axial


def test_golden_d1_at_90_degrees_proximal_notch() -> None:
    """docs/model.md §7: torsion ≈ 16.3 N·mm, M_x ≈ 7.3 N·mm, corner σ_z ≈ 579 MPa (±3 %) at
    the proximal notch; fails 450 MPa, driven by torsion (transverse bending adds ~10 %)."""
    r = load_response(D1, UNIFORM_90)
    torsion, moment = r.torsion[0, 0], r.transverse_moment[0, 0]  # notch 1, proximal face
    assert torsion == pytest.approx(16.3, rel=0.03)
    assert moment == pytest.approx(7.3, rel=0.03)
    sigma = np.abs(r.normal_stress[0, 0, :4])
    assert sigma.max() == pytest.approx(579.0, rel=0.03)
    sec = section_for(D1, D1.notches.depth)
    torsion_part = torsion * 0.25 * sec.corners[0, 0] / (4 * sec.beam_i_soft * sec.beam_centroid)
    bending_part = moment * sec.corners[0, 1] / sec.i_transverse
    assert sigma.max() == pytest.approx(torsion_part + bending_part, rel=1e-12)
    assert 0.08 < bending_part / torsion_part < 0.14  # "transverse bending adds ~10 %"
    # The example message: 617 MPa, 137 % of first yield.
    assert r.von_mises[0].max() == pytest.approx(617.0, rel=0.01)
    assert r.utilisation[0] == pytest.approx(1.37, abs=0.01)


def test_levers_match_the_kinematic_chain_at_every_face() -> None:
    rng = np.random.default_rng(3)
    design = D1.with_values(
        {
            "notches.count": 7,
            "notches.pattern": "unilateral",
            "notches.depth": 2.2,
            "gripper.length": 5.0,
        }
    )
    for d, angles in (
        (D1, UNIFORM_90),
        (D1, rng.uniform(0, 0.16, 12)),
        (design, rng.uniform(0, 0.2, 7)),
    ):
        lateral, axial = chain_levers(d, angles)
        r = load_response(d, angles)
        force = d.load.transverse_tip_force
        shear_centre = np.array(
            [
                torsion_model(section_for(d, x), h, 5e4, 1.9e4).shear_centre_x
                for x, h in zip(d.notches.depths, d.notches.widths, strict=True)
            ]
        )
        np.testing.assert_allclose(r.torsion, force * (lateral - shear_centre[:, None]), atol=1e-10)
        np.testing.assert_allclose(r.transverse_moment, force * axial, atol=1e-10)


def test_tip_deflection_castigliano_closed_form_and_golden() -> None:
    """Σ (r_z² h / (E I_x) + r_x² / k_t) F at mid-notch, k_t = 24 E I_y,b ȳ_b² / h³."""
    sec = section_for(D1, D1.notches.depth)
    e, h, force = D1.material.youngs_modulus, 0.25, 1.0
    k_t = 24 * e * sec.beam_i_soft * sec.beam_centroid**2 / h**3
    chain = Chain.from_design(D1, UNIFORM_90)
    jaw = jaw_point(chain, D1.gripper.length)
    mid, heading = chain.notch_midpoints()
    r = jaw - mid
    r_x = np.cos(heading) * r[:, 0] - np.sin(heading) * r[:, 1]
    r_z = np.sin(heading) * r[:, 0] + np.cos(heading) * r[:, 1]
    expected = force * np.sum(r_z**2 * h / (e * sec.i_transverse) + r_x**2 / k_t)
    got = load_response(D1, UNIFORM_90).tip_deflection
    assert got == pytest.approx(expected, rel=1e-10)
    assert got == pytest.approx(0.09, rel=0.05)  # docs/model.md "≈ 0.09 mm" (we get 0.087)
    # Linear elastic: halving E doubles the deflection.
    soft = D1.with_values({"material.youngs_modulus": 25000.0, "material.plateau_modulus": 2500.0})
    assert load_response(soft, UNIFORM_90).tip_deflection == pytest.approx(2 * got, rel=1e-10)


def test_straight_segment_has_no_torsion_and_the_cantilever_moment() -> None:
    r = load_response(D1, np.zeros(12))
    np.testing.assert_allclose(r.torsion, 0.0, atol=1e-12)
    starts = np.array(D1.notches.notch_starts)
    jaw_z = D1.notches.segment_length + D1.gripper.length
    np.testing.assert_allclose(r.transverse_moment[:, 0], jaw_z - starts, rtol=1e-12)
    np.testing.assert_allclose(r.transverse_moment[:, 1], jaw_z - starts - 0.25, rtol=1e-12)
    # Straight: only bending and shear; the tube-piece share is a straight cantilever.
    sec = section_for(D1, D1.notches.depth)
    sigma_a = (jaw_z - starts[0]) * sec.corners[0, 1] / sec.i_transverse
    assert abs(r.normal_stress[0, 0, 0]) == pytest.approx(sigma_a, rel=1e-12)


def test_stress_is_linear_in_the_load_and_mirrors_between_beams() -> None:
    base = load_response(D1, UNIFORM_90)
    double = load_response(D1.with_values({"load.transverse_tip_force": 2.0}), UNIFORM_90)
    np.testing.assert_allclose(double.von_mises, 2 * base.von_mises, rtol=1e-12)
    assert double.tip_deflection == pytest.approx(2 * base.tip_deflection, rel=1e-12)
    # -y beam corners A'-D' carry exactly minus the +y beam's normal stress at each face.
    np.testing.assert_allclose(base.normal_stress[..., 4:8], -base.normal_stress[..., :4])
    # Guided beams: the warping moment flips between the faces, so corner B at one face
    # carries what corner A carries at the other (up to the change of lever across h).
    assert abs(base.normal_stress[0, 0, 1]) > abs(base.normal_stress[0, 0, 0])
    safety = load_response(D1.with_values({"load.safety_factor": 2.0}), UNIFORM_90)
    np.testing.assert_allclose(safety.utilisation, 2 * base.utilisation, rtol=1e-12)
    zero = load_response(D1.with_values({"load.transverse_tip_force": 0.0}), UNIFORM_90)
    assert np.all(zero.von_mises == 0.0)


def test_bilateral_torsion_model_is_the_guided_beam_model() -> None:
    sec = section_for(D1, D1.notches.depth)
    model = torsion_model(sec, 0.25, 5e4, 1.88e4)
    assert model.warping_constant == pytest.approx(2 * sec.beam_i_soft * sec.beam_centroid**2)
    k_t = 24 * 5e4 * sec.beam_i_soft * sec.beam_centroid**2 / 0.25**3
    assert model.stiffness == pytest.approx(k_t, rel=1e-12)
    assert model.shear_centre_x == 0.0 and model.warping_share == 1.0


def test_unilateral_arc_shear_centre_and_warping_constant_by_quadrature() -> None:
    """Thin open arc: semicircle shear centre 4 r / pi beyond the centre (Timoshenko); the
    closed-form Γ and the shear-centre condition ∫ω y dA = 0 against quadrature."""
    r_o, r_i = 1.0, 0.9
    semi = notch_section(r_o, r_i, r_o, "unilateral", "radial")  # cut to the axis
    model = torsion_model(semi, 0.5, 5e4, 1.88e4)
    r_m, t = 0.95, 0.1
    assert -model.shear_centre_x == pytest.approx(4 * r_m / math.pi, rel=1e-12)
    for depth in (1.2, 1.6, 1.9):
        sec = notch_section(r_o, r_i, depth, "unilateral", "radial")
        m = torsion_model(sec, 0.5, 5e4, 1.88e4)
        beta, e = m.arc_half_angle, -m.shear_centre_x
        psi, w = np.polynomial.legendre.leggauss(64)
        psi, w = beta * psi, beta * w
        omega = r_m * (r_m * psi - e * np.sin(psi))
        d_area = t * r_m * w
        assert np.sum(omega * r_m * np.sin(psi) * d_area) == pytest.approx(0.0, abs=1e-12)
        assert m.warping_constant == pytest.approx(np.sum(omega**2 * d_area), rel=1e-9)
        assert m.torsion_constant == pytest.approx(2 * beta * r_m * t**3 / 3, rel=1e-12)
        assert 0.0 < m.warping_share < 1.0


@pytest.mark.parametrize("branch", ["loading", "unloading"])
def test_branch_poses_equal_the_bending_solver(branch: str) -> None:
    designs = (
        D1,
        D1.with_values(
            {
                "cables.friction": 0.4,
                "notches.count": 5,
                "notches.depth": [1.30, 1.35, 1.40, 1.42, 1.44],
            }
        ),
        Design.preset("unilateral-wrist"),
        D1.with_values({"notches.rest_angle": 2.0, "material.plateau_modulus": 50000.0}),
    )
    for design in designs:
        tensions = np.linspace(0.0, 6.0, 13)
        poses = branch_angles(design, tensions, branch)
        for f_b, pose in zip(tensions, poses, strict=True):
            state = solve(design, f_b, unloading=branch == "unloading")
            # 2e-6 rad: the tension -> angle nodes' interpolation; the FEA-corrected
            # unilateral wrist is the largest, 1.8e-6 at 1.4° (docs/model.md §13.7)
            np.testing.assert_allclose(pose, state.angles, atol=2e-6)


def test_sweep_covers_the_whole_range_on_both_branches() -> None:
    result = check(D1)
    closure = float(np.sum(segment_model(D1).closure))
    assert result.bending_angle_max == pytest.approx(closure)
    assert {c.branch for c in result.curves} == {"loading", "unloading"}
    for curve in result.curves:
        assert curve.bending_angle[0] == pytest.approx(0.0, abs=1e-12)
        assert curve.bending_angle[-1] == pytest.approx(closure, rel=1e-9)
        assert np.all(np.diff(curve.bending_angle) >= -1e-12)
        assert np.all(np.diff(curve.bending_tension) >= 0.0)
    assert math.degrees(result.sweep_resolution) < 4.0
    # The closing tension closes every notch; 1 % less does not.
    f_close = result.closing_tension
    assert solve(D1, f_close * 1.001).closed.all()
    assert not solve(D1, f_close * 0.99).closed.all()
    # Frictionless: one branch, and it contains the uniform 90 deg pose's utilisation.
    smooth = check(D1.with_values({"cables.friction": 0.0}))
    assert [c.branch for c in smooth.curves] == ["loading"]
    assert smooth.utilisation >= 0.999 * load_response(D1, UNIFORM_90).utilisation.max()


def test_friction_poses_govern_more_than_the_frictionless_family() -> None:
    """With friction the proximal notches close first on loading: the jaw swings further
    out in the base frame, so the proximal notch sees more torsion than frictionless."""
    assert check(D1).utilisation > check(D1.with_values({"cables.friction": 0.0})).utilisation


def test_d1_fails_and_the_report_says_what_to_do() -> None:
    result = check(D1)
    data = result.to_dict()
    json.dumps(data, allow_nan=False)
    assert set(CHECK_KEYS) <= set(data)
    assert not data["passes"]
    governing = data["governing"]
    assert governing["notch"] == 1 and governing["corner"] in CORNERS
    assert governing["face"] == "proximal"
    assert governing["utilisation"] == pytest.approx(data["utilisation"])
    assert data["max_von_mises_mpa"] == pytest.approx(data["utilisation"] * 450.0)
    assert abs(governing["torsion_normal_stress_mpa"]) > 5 * abs(
        governing["bending_normal_stress_mpa"]
    )
    stress_message = data["messages"][0]
    assert stress_message.startswith("notch 1, corner ")
    assert "MPa at Θ =" in stress_message and "% of first yield" in stress_message
    assert "reduce the notch width or the gripper length" in stress_message
    # D1's beams close at sin(4 deg) = 6.98 % > 6 %: beyond recoverable strain.
    assert data["closure_strain"] == pytest.approx(math.sin(math.radians(4.0)), rel=1e-3)
    assert any("exceeds the recoverable strain" in m for m in data["messages"])
    failed = {c["name"] for c in data["criteria"] if not c["ok"]}
    assert failed == {"stress utilisation", "closure strain"}
    assert data["tip_deflection_mm"] == pytest.approx(
        max(
            data["curves"]["loading"]["tip_deflection_mm"]
            + data["curves"]["unloading"]["tip_deflection_mm"]
        )
    )
    assert len(data["notch_utilisation"]) == 12


def test_plateau_and_elastic_messages() -> None:
    plateau = check(D1.with_values({"notches.depth": 1.42}))  # sin(alpha) = 5.3 %
    text = " ".join(plateau.messages)
    assert "superelastic plateau" in text and "within the recoverable strain" in text
    elastic = check(D1.with_values({"notches.stop_gap": 0.03}))  # 0.84 % < 0.9 %
    assert any("close elastically" in m for m in elastic.messages)
    bent = check(D1, bending_tension=2.0)
    assert any(m.startswith("actuation: at the current pose") for m in bent.messages)
    assert bent.current_bending_angle == pytest.approx(solve(D1, 2.0).bending_angle)


def test_current_pose_with_gripper_is_part_of_the_check() -> None:
    result = check(D1, bending_tension=2.5, gripper_tension=1.5)
    state = solve(D1, 2.5, 1.5)
    expected = load_response(D1, state.angles).utilisation
    np.testing.assert_allclose(result.current_utilisation, expected, rtol=1e-12)
    assert result.utilisation >= expected.max()


def test_section_stress_field_reproduces_the_check_points() -> None:
    state = solve(D1, 2.0)
    r = load_response(D1, state.angles)
    sec = section_for(D1, D1.notches.depth)
    mids = np.array([(0.0, 1.5), (0.0, 1.25), (0.0, -1.5), (0.0, -1.25)])
    points = np.vstack([sec.corners, mids])
    for j in (0, 5, 11):
        for f, along in ((0, -1.0), (1, 1.0)):
            vm, util = section_stress(D1, state, j, points, along)
            np.testing.assert_allclose(vm, r.von_mises[j, f], rtol=1e-10)
            np.testing.assert_allclose(util, vm / 450.0, rtol=1e-12)
    # Vectorised over many points and smooth in between: mid-length sits between the faces.
    grid = np.column_stack([np.linspace(-0.1, 0.1, 1000), np.full(1000, 1.4)])
    vm_mid = section_stress(D1, state, 0, grid, 0.0).von_mises
    assert vm_mid.shape == (1000,) and np.all(np.isfinite(vm_mid))
    with pytest.raises(IndexError):
        section_stress(D1, state, 12, grid)


def test_evaluate_matches_check_and_unilateral_runs() -> None:
    ev, result = evaluate(D1), check(D1)
    assert ev.utilisation == pytest.approx(result.utilisation, rel=1e-12)
    assert ev.tip_deflection == pytest.approx(result.tip_deflection, rel=1e-12)
    wrist = check(Design.preset("unilateral-wrist"))
    assert wrist.governing.beam == "spine" and math.isfinite(wrist.utilisation)
    json.dumps(wrist.to_dict(), allow_nan=False)


def test_benchmark_hook_reports_the_target() -> None:
    from benchmarks.stress import benchmarks

    row = benchmarks(quick=True)["check_20_notches"]
    # The figure is a real timing of check() on 20 notches: positive, ordered, and within a
    # factor of the target (a hook that timed nothing, or the wrong call, fails).
    assert 0.05 < row["median_ms"] <= row["p95_ms"] < 50 * row["target_ms"]


def test_deepest_valid_unilateral_parallel_notch_checks_finite() -> None:
    """The open-arc torsion model needs the chord cut to cross the mid-wall radius; the
    validated depth limit (sections.depth_range) keeps it there, so check() never divides
    by a zero arc (it did for 2.875 <= g < 2.9 on the default tube)."""
    from notchtube.solvers import DesignError
    from notchtube.solvers.sections import depth_range

    base = Design.default().with_values(
        {"notches.pattern": "unilateral", "notches.walls": "parallel"}
    )
    _, deepest = depth_range(1.5, 1.25, "unilateral", "parallel", 0.1)
    result = check(base.with_values({"notches.depth": deepest}))
    assert json.dumps(result.to_dict(), allow_nan=False)
    assert math.isfinite(result.utilisation) and result.utilisation > 0.0
    for depth in (deepest + 1e-3, 2.875, 2.89):
        with pytest.raises(DesignError, match=r"min_beam_width 0\.1 mm") as err:
            base.with_values({"notches.depth": depth})
        assert err.value.key == "notches.depth" and f"{deepest:.4g}" in str(err.value)


@pytest.mark.parametrize(
    ("pattern", "walls", "depth"),
    [("bilateral", "radial", 1.3954), ("bilateral", "parallel", 1.2),
     ("unilateral", "radial", 2.4), ("unilateral", "parallel", 2.4)],
)  # fmt: skip
def test_stress_coefficients_scale_as_a_stress(pattern: str, walls: str, depth: float) -> None:
    """Dimensional check: scaling every length by s scales the stress per unit torque or
    moment by s^-3 and per unit force by s^-2 (the unilateral warping shear once lacked
    a factor r_m and scaled as s^-4)."""
    from notchtube.solvers.stress import check_points, stress_coefficients, torsion_model

    out = []
    for s in (1.0, 2.0):
        section = notch_section(1.5 * s, 1.25 * s, depth * s, pattern, walls)
        torsion = torsion_model(section, 0.25 * s, 50e3, 18.8e3)
        points = check_points(section)[0]
        out.append(stress_coefficients(section, 0.25 * s, torsion, points, np.ones(len(points))))
    for name, power in (("warp", 3), ("bend", 3), ("shear_t", 3), ("shear_v", 2)):
        a, b = np.asarray(getattr(out[0], name)), np.asarray(getattr(out[1], name))
        assert np.allclose(a, b * 2.0**power, rtol=1e-9, atol=0.0), name
