"""Physics tests of the hybrid gripper: lever law vs virtual work, closed forms, needle seats.

Every expected value comes from an independent construction, never from solvers.gripper.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from notchtube.solvers.design import Design, DesignError, Gripper
from notchtube.solvers.gripper import (
    gripper_report,
    groove_geometry,
    jaw_force_curve,
    lever_force,
    linkage_pose,
    needle_seating,
    stroke_mm,
)
from scipy.optimize import brentq


def gripper_with(**values: object) -> Gripper:
    """The default gripper with validated overrides (keys of the [gripper] section)."""
    return Design.default().with_values({f"gripper.{k}": v for k, v in values.items()}).gripper


# Link ratios b/a from near-locking to long couplers, at several starting lever angles.
LINKAGES = [
    {},
    {"coupler_length": 1.02, "lever_angle": 20.0, "max_jaw_angle": 55.0},
    {"coupler_length": 2.0, "lever_arm": 0.8},
    {"coupler_length": 4.0, "lever_angle": 70.0, "max_jaw_angle": 90.0},
    {"lever_arm": 1.6, "coupler_length": 1.7, "lever_angle": 15.0, "max_jaw_angle": 45.0},
]


def pin_b_by_intersection(g: Gripper, psi_rad: float) -> float:
    """x_B from |B - C| = b with B on the axis, solved numerically (not the closed form)."""
    gamma = math.radians(g.lever_angle) + psi_rad
    cx, cy = g.lever_arm * math.cos(gamma), g.lever_arm * math.sin(gamma)
    return brentq(
        lambda x: math.hypot(x - cx, cy) - g.coupler_length, cx, cx + 2 * g.coupler_length
    )


# ---------------------------------------------------------------------------------------
# Lever
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("values", LINKAGES)
def test_force_law_matches_virtual_work(values: dict) -> None:
    """F_j L_j dψ = F_in dx_B (pulling closes): central differences of x_B over the range."""
    g = gripper_with(**values)
    h = 1e-5
    psi = np.radians(np.linspace(0.0, g.max_jaw_angle, 25))
    psi = np.clip(psi, h, math.radians(g.max_jaw_angle) - h)
    dx_dpsi = np.array(
        [(pin_b_by_intersection(g, p + h) - pin_b_by_intersection(g, p - h)) / (2 * h) for p in psi]
    )
    assert np.all(dx_dpsi < 0.0), "opening must move B towards the pivot (a pull closes)"
    f_in = 3.7
    expected = f_in * (-dx_dpsi) / g.jaw_length
    got = [lever_force(g, f_in, math.degrees(p)).jaw_force_n for p in psi]
    np.testing.assert_allclose(got, expected, rtol=1e-7)


def test_equal_links_closed_form() -> None:
    """a = b: β = γ and F_j / F_in = 2 (a/L_j) sin γ."""
    g = gripper_with(lever_arm=1.3, coupler_length=1.3, lever_angle=20.0, max_jaw_angle=60.0)
    psi = np.linspace(0.0, 60.0, 13)
    pose = linkage_pose(g, psi)
    gamma = np.radians(20.0 + psi)
    np.testing.assert_allclose(pose.beta_deg, np.degrees(gamma), rtol=1e-12)
    np.testing.assert_allclose(
        pose.force_ratio, 2 * (1.3 / g.jaw_length) * np.sin(gamma), rtol=1e-12
    )
    np.testing.assert_allclose(pose.slider_position_mm, 2 * 1.3 * np.cos(gamma), rtol=1e-12)


@pytest.mark.parametrize("values", LINKAGES)
def test_loop_closure_and_pin_positions(values: dict) -> None:
    """a sin γ = b sin β, γ = γ₀ + ψ, and x_B agrees with the circle-line intersection."""
    g = gripper_with(**values)
    psi = np.linspace(0.0, g.max_jaw_angle, 17)
    pose = linkage_pose(g, psi)
    gamma, beta = np.radians(pose.gamma_deg), np.radians(pose.beta_deg)
    np.testing.assert_allclose(pose.gamma_deg, g.lever_angle + psi, rtol=1e-12)
    np.testing.assert_allclose(
        g.lever_arm * np.sin(gamma), g.coupler_length * np.sin(beta), rtol=1e-12, atol=1e-15
    )
    expected = [pin_b_by_intersection(g, math.radians(p)) for p in psi]
    np.testing.assert_allclose(pose.slider_position_mm, expected, rtol=1e-10)


@pytest.mark.parametrize("values", LINKAGES)
def test_stroke_is_the_pull_from_open_to_closed(values: dict) -> None:
    g = gripper_with(**values)
    closed = pin_b_by_intersection(g, 0.0)
    opened = pin_b_by_intersection(g, math.radians(g.max_jaw_angle))
    assert stroke_mm(g) == pytest.approx(closed - opened, rel=1e-10)
    assert stroke_mm(g) > 0.0


def test_default_lever_numbers() -> None:
    """Default design (a 1, b 1.2, γ₀ 50°, L_j 2.5 mm) worked by hand."""
    g = Design.default().gripper
    beta0 = math.asin(math.sin(math.radians(50.0)) / 1.2)
    ratio0 = 0.4 * math.sin(math.radians(50.0) + beta0) / math.cos(beta0)
    res = lever_force(g, 5.0, 0.0)
    assert res.force_ratio == pytest.approx(ratio0, rel=1e-12)
    assert res.force_ratio == pytest.approx(0.51965, abs=1e-5)
    assert res.jaw_force_n == pytest.approx(5.0 * ratio0, rel=1e-12)
    assert res.beta_deg == pytest.approx(math.degrees(beta0), rel=1e-12)
    assert stroke_mm(g) == pytest.approx(1.16217, abs=1e-5)


def test_jaw_force_curve_is_linear_in_input_force() -> None:
    g = Design.default().gripper
    forces = [1.0, 2.5, 5.0, 10.0]
    curve = jaw_force_curve(g, forces)
    assert curve.jaw_force_n.shape == (4, curve.jaw_angles_deg.size)
    assert curve.jaw_angles_deg[0] == 0.0
    assert curve.jaw_angles_deg[-1] == g.max_jaw_angle
    for i, f in enumerate(forces):
        row = [lever_force(g, f, p).jaw_force_n for p in curve.jaw_angles_deg]
        np.testing.assert_allclose(curve.jaw_force_n[i], row, rtol=1e-12)
    assert set(curve.to_dict()) == {
        "input_forces_n",
        "jaw_angles_deg",
        "force_ratio",
        "jaw_force_n",
    }


def test_out_of_range_inputs_name_the_key() -> None:
    g = Design.default().gripper
    with pytest.raises(DesignError) as err:
        lever_force(g, 1.0, g.max_jaw_angle + 1.0)
    assert err.value.key == "gripper.jaw_angle"
    with pytest.raises(DesignError) as err:
        jaw_force_curve(g, [1.0, -2.0])
    assert err.value.key == "gripper.input_force"


# ---------------------------------------------------------------------------------------
# Needle groove
# ---------------------------------------------------------------------------------------


def seat_by_construction(g: Gripper, depth: float, d_needle: float) -> dict[str, float]:
    """Independent seat: slide the needle down the bisector until it touches a flank or an
    edge of the mouth, then close a line through the pivot until it touches the circle."""
    r, phi = 0.5 * d_needle, math.radians(g.groove_half_angle)
    apex = np.array([g.groove_position, -depth])
    half_width = depth * math.tan(phi)
    flank_dir = np.array([math.sin(phi), math.cos(phi)])  # right flank, from the apex up

    def clearance(h: float) -> float:
        """Distance from the centre at height h above the apex to the right flank segment."""
        rel = np.array([0.0, h])
        t = np.clip(rel @ flank_dir, 0.0, depth / math.cos(phi))
        return float(np.linalg.norm(rel - t * flank_dir)) - r

    h = brentq(clearance, 1e-12, depth + 2 * r + 1.0)
    centre = apex + np.array([0.0, h])
    t_contact = float(np.array([0.0, h]) @ flank_dir)

    def gap(psi: float) -> float:
        """Signed distance from the centre to the jaw line through O at ψ, minus r."""
        normal = np.array([-math.sin(psi), math.cos(psi)])
        return float(-(centre @ normal)) - r

    alpha = math.atan2(centre[1], centre[0])  # the line through the centre: gap = -r
    psi = brentq(gap, alpha, alpha + math.pi / 2)
    return {
        "centre_height": h,
        "flank_contact": min(t_contact, depth / math.cos(phi)),
        "seated": t_contact <= depth / math.cos(phi) + 1e-9,
        "psi_deg": math.degrees(psi),
        "half_width": half_width,
    }


def test_default_design_seats_both_needles() -> None:
    g = Design.default().gripper
    seats = needle_seating(g)
    assert [s.diameter_mm for s in seats] == [0.4, 0.8]
    assert all(s.seated for s in seats)
    phi = math.radians(g.groove_half_angle)
    depth = groove_geometry(g).depth_mm
    assert depth == pytest.approx(0.4 * math.cos(phi) ** 2 / math.sin(phi), rel=1e-12)
    for s in seats:
        r = 0.5 * s.diameter_mm
        assert s.centre_height_mm == pytest.approx(r / math.sin(phi), rel=1e-12)
        assert s.flank_contact_mm == pytest.approx(r / math.tan(phi), rel=1e-12)
        ref = seat_by_construction(g, depth, s.diameter_mm)
        assert s.centre_height_mm == pytest.approx(ref["centre_height"], rel=1e-9)
        assert s.contact_jaw_angle_deg == pytest.approx(ref["psi_deg"], abs=1e-9)
        assert 0.0 < s.contact_jaw_angle_deg < g.max_jaw_angle
    # Worked by hand: the 0.4 mm centre lies on the jaw face (ψ = asin(0.2/1.5)); the larger
    # needle opens the jaw further.
    assert seats[0].contact_jaw_angle_deg == pytest.approx(math.degrees(math.asin(0.2 / 1.5)))
    assert seats[1].contact_jaw_angle_deg == pytest.approx(25.8701, abs=1e-4)


@pytest.mark.parametrize(
    ("half_angle", "depth", "diameters"),
    [(30.0, 0.35, (0.3, 0.55)), (60.0, 0.15, (0.25, 0.5)), (45.0, 0.2, (0.3, 0.8))],
)
def test_seat_geometry_against_construction(half_angle: float, depth: float, diameters) -> None:
    """Flank seats (r / sin φ, r cot φ) and mouth-edge rests alike, against brentq."""
    g = gripper_with(groove_half_angle=half_angle, needle_diameters=list(diameters))
    for s in needle_seating(g, groove_depth_mm=depth):
        ref = seat_by_construction(g, depth, s.diameter_mm)
        assert s.seated == ref["seated"]
        assert s.centre_height_mm == pytest.approx(ref["centre_height"], rel=1e-9)
        assert s.flank_contact_mm == pytest.approx(ref["flank_contact"], rel=1e-9)
        assert s.contact_jaw_angle_deg == pytest.approx(ref["psi_deg"], abs=1e-8)
        assert s.protrusion_mm == pytest.approx(ref["centre_height"] - depth + 0.5 * s.diameter_mm)


def test_shallow_groove_leaves_big_needle_on_the_edges() -> None:
    g = Design.default().gripper
    seats = needle_seating(g, groove_depth_mm=0.2)  # seats r <= 0.2 / (cos²φ / sin φ) = 0.283
    assert [s.seated for s in seats] == [True, False]
    big = seats[1]
    half_width = 0.2 * math.tan(math.radians(45.0))
    # Resting on both edges: the centre is r from each edge of the mouth.
    assert math.hypot(half_width, big.centre_height_mm - 0.2) == pytest.approx(0.4, rel=1e-12)


def test_needle_force_is_lever_law_at_the_groove() -> None:
    g = Design.default().gripper
    for s in needle_seating(g, input_force_n=4.0):
        at_jaw = lever_force(g, 4.0, s.contact_jaw_angle_deg).jaw_force_n
        assert s.jaw_force_n == pytest.approx(at_jaw * g.jaw_length / g.groove_position, rel=1e-12)


def test_too_big_needle_raises_naming_it() -> None:
    g = dataclasses.replace(Design.default().gripper, needle_diameters=(2.0,))
    with pytest.raises(DesignError) as err:
        needle_seating(g)
    assert err.value.key == "gripper.needle_diameters"
    assert "2 mm needle" in str(err.value)
    assert "max_jaw_angle 60" in str(err.value)
    # Validation runs the same check: such a design is rejected at construction, same words.
    with pytest.raises(DesignError) as at_build:
        gripper_with(needle_diameters=[2.0])
    assert str(at_build.value) == str(err.value)
    # The same needle in a shallow groove rests on the edges and still needs too much opening.
    with pytest.raises(DesignError, match="2 mm needle"):
        needle_seating(g, groove_depth_mm=0.2)


def test_needle_sunk_below_the_jaw_face_raises() -> None:
    g = Design.default().gripper
    with pytest.raises(DesignError) as err:
        needle_seating(g, groove_depth_mm=0.55)  # 0.4 mm needle top at 0.483 mm above apex
    assert err.value.key == "gripper.needle_diameters"
    assert "0.4 mm needle" in str(err.value)


def test_report_contract_and_defaults() -> None:
    g = Design.default().gripper
    report = gripper_report(g).to_dict()
    assert {"jaw_force_n", "force_ratio", "needles", "stroke_mm", "gamma_deg", "beta_deg"} <= set(
        report
    )
    assert report["force_ratio"] == pytest.approx(lever_force(g, g.input_force, 0.0).force_ratio)
    assert report["jaw_force_n"] == pytest.approx(g.input_force * report["force_ratio"])
    for needle in report["needles"]:
        assert {"diameter_mm", "seated", "contact_jaw_angle_deg"} <= set(needle)
        assert isinstance(needle["seated"], bool)
    other = gripper_report(g, input_force_n=2.0, jaw_angle_deg=30.0).to_dict()
    assert other["jaw_force_n"] == pytest.approx(lever_force(g, 2.0, 30.0).jaw_force_n)
    assert other["gamma_deg"] == pytest.approx(g.lever_angle + 30.0)


def test_capstan_never_amplifies_tension_when_the_segment_bends_backwards() -> None:
    """Negative notch angles (rest angles towards -x) turn the headings the other way; the
    wrap angle is a magnitude, so the tension at the anchor never exceeds the actuator's."""
    from notchtube.solvers.chain import Chain
    from notchtube.solvers.gripper_cable import gripper_cable_path

    d = Design.default().with_values({"cables.friction": 0.5})
    for sign in (1.0, -1.0):
        chain = Chain.from_design(d, np.full(12, sign * 0.16))
        path = gripper_cable_path(chain, d, 10.0)
        assert path.wrap_angle >= 0.0
        assert path.tip_tension <= path.tension
        assert np.all(np.isfinite(path.moments(chain.points[1::2, None].real * [1, 0])))
