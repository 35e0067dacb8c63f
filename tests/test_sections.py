"""Notch sections: golden numbers, closed forms against independent integration, limits,
quadrature exactness, corners, extreme fibre and closure (docs/model.md §2, §4)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from notchtube.solvers.design import Design
from notchtube.solvers.sections import NotchSection, notch_section, section_for, tube_section
from scipy.integrate import quad

R_O, R_I = 1.5, 1.25  # D1 tube, mm
D1_EXACT = R_O * (1.0 - math.sin(math.radians(4.0)))  # depth for alpha = 4 deg exactly
D1_PRESET = 1.3954  # the preset's rounded depth (alpha = 3.9987 deg)

TUBES = [(1.5, 1.25), (0.9, 0.6)]
CASES = [  # (pattern, walls, depth as a fraction of r_o)
    *[("bilateral", "radial", f) for f in (0.0, 0.2, 0.6, D1_PRESET / R_O, 0.98)],
    *[("bilateral", "parallel", f) for f in (0.05, 1.0 - R_I / R_O, 0.5, D1_PRESET / R_O, 0.97)],
    *[("unilateral", "radial", f) for f in (0.15, 0.7, 1.0, 2.2 / R_O, 1.9)],
    *[("unilateral", "parallel", f) for f in (0.15, 0.7, 1.0, 2.2 / R_O, 1.9)],
]


def _case_id(case: tuple[str, str, float]) -> str:
    return f"{case[0]}-{case[1]}-{case[2]:.3f}"


# ----------------------------------------------------------------------------------------
# An independent description of every region: for each x, the y >= 0 part of the section is
# one interval [lo(x), hi(x)] (empty when hi <= lo); the section is symmetric in y.
# ----------------------------------------------------------------------------------------

Limits = tuple[Callable[[float], float], Callable[[float], float], list[float]]


def _limits(pattern: str, walls: str, r_o: float, r_i: float, depth: float) -> Limits:
    """(lo, hi, kinks) of the y >= 0 half, straight from the geometric description."""

    def outer(x: float) -> float:
        return math.sqrt(max(r_o * r_o - x * x, 0.0))

    def inner(x: float) -> float:
        return math.sqrt(max(r_i * r_i - x * x, 0.0))

    kinks = [-r_i, 0.0, r_i]
    if pattern == "tube":
        return inner, outer, kinks
    if pattern == "bilateral" and walls == "parallel":
        c = r_o - depth  # annulus with |x| <= c

        def hi(x: float) -> float:
            return outer(x) if abs(x) <= c else 0.0

        return inner, hi, [*kinks, -c, c]
    if pattern == "unilateral" and walls == "parallel":
        k = r_o - depth  # annulus with x <= k

        def hi(x: float) -> float:
            return outer(x) if x <= k else 0.0

        return inner, hi, [*kinks, k]
    if pattern == "bilateral":  # radial walls: the beam is the wedge |x| <= y tan(alpha)
        alpha = math.asin(1.0 - depth / r_o)

        def lo(x: float) -> float:
            return max(inner(x), abs(x) / math.tan(alpha)) if alpha < math.pi / 2 else inner(x)

        s = math.sin(alpha)
        return lo, outer, [*kinks, -r_o * s, -r_i * s, r_i * s, r_o * s]
    # unilateral radial: points within beta of the -x direction
    beta = math.acos((depth - r_o) / r_o)
    c = math.cos(beta)
    if beta <= math.pi / 2:

        def hi(x: float) -> float:
            return min(outer(x), -x * math.tan(beta)) if x < 0.0 else 0.0

        return inner, hi, [*kinks, -r_o * c, -r_i * c]

    def lo(x: float) -> float:
        return max(inner(x), x * math.tan(math.pi - beta)) if x > 0.0 else inner(x)

    return lo, outer, [*kinks, -r_o * c, -r_i * c]


def _strip_integrals(limits: Limits, r_o: float) -> dict[str, float]:
    """Area, first and second moments by adaptive quadrature over x of exact y-strips."""
    lo, hi, kinks = limits
    points = sorted({k for k in kinks if -r_o < k < r_o})

    def integral(f: Callable[[float, float, float], float], epsabs: float = 1e-16) -> float:
        def strip(x: float) -> float:
            a, b = lo(x), hi(x)
            return f(x, a, b) if b > a else 0.0

        value, _ = quad(strip, -r_o, r_o, points=points, limit=400, epsabs=epsabs, epsrel=1e-12)
        return value

    half_area = integral(lambda x, a, b: b - a)
    return {
        "area": 2.0 * half_area,
        "x1": 2.0 * integral(lambda x, a, b: x * (b - a), epsabs=1e-14 * r_o**3),  # may be 0
        "x2": 2.0 * integral(lambda x, a, b: x * x * (b - a)),
        "y2": 2.0 * integral(lambda x, a, b: (b**3 - a**3) / 3.0),
        "half_area": half_area,
        "half_y1": integral(lambda x, a, b: (b * b - a * a) / 2.0),
    }


def _inside(limits: Limits, x: np.ndarray, y: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    lo, hi, _ = limits
    return np.array(
        [lo(a) - tol <= abs(b) <= hi(a) + tol for a, b in zip(x, y, strict=True)], dtype=bool
    )


def _make(case: tuple[str, str, float], tube: tuple[float, float]) -> NotchSection:
    pattern, walls, fraction = case
    return notch_section(tube[0], tube[1], fraction * tube[0], pattern, walls)


# ----------------------------------------------------------------------------------------
# Golden numbers (docs/model.md §2.1)
# ----------------------------------------------------------------------------------------


def test_d1_golden_numbers_to_the_printed_digits() -> None:
    s = notch_section(R_O, R_I, D1_EXACT, "bilateral")
    assert math.degrees(s.half_angle) == pytest.approx(4.0, abs=1e-12)
    assert f"{s.beam_area:.4f}" == "0.0480"
    assert f"{s.beam_centroid:.4f}" == "1.3777"
    assert f"{s.beam_i_soft:.3e}" == "1.485e-04"
    assert f"{s.i_bend:.3e}" == "2.970e-04"
    assert f"{s.i_transverse:.4f}" == "0.1827"
    assert f"{tube_section(R_O, R_I).i_bend:.4f}" == "2.0586"
    assert s.i_bend == pytest.approx(2.0 * s.beam_i_soft, rel=1e-15)
    assert s.neutral_x == 0.0
    assert s.contact_radius == R_O


def test_d1_preset_depth_is_rounded_alpha() -> None:
    """d = 1.3954 is alpha = 4 deg rounded to 0.1 um; I_y (~alpha^3) moves by 0.1 %."""
    preset = section_for(Design.default(), Design.default().notches.depths[0])
    exact = notch_section(R_O, R_I, D1_EXACT, "bilateral")
    assert preset.depth == D1_PRESET
    assert math.degrees(preset.half_angle) == pytest.approx(3.99867, abs=1e-5)
    assert preset.i_bend == pytest.approx(exact.i_bend, rel=2e-3)
    assert preset.i_bend < exact.i_bend
    assert f"{preset.i_bend:.3e}" == "2.967e-04"


# ----------------------------------------------------------------------------------------
# Closed forms against an independent integration of the region
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("tube", TUBES)
@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_closed_forms_match_strip_integration(case: tuple[str, str, float], tube) -> None:
    s = _make(case, tube)
    ref = _strip_integrals(_limits(s.pattern, s.walls, *tube, s.depth), tube[0])
    x_c = ref["x1"] / ref["area"]
    assert s.area == pytest.approx(ref["area"], rel=1e-10)
    assert s.neutral_x == pytest.approx(x_c, rel=1e-10, abs=1e-10 * tube[0])
    assert s.i_bend == pytest.approx(ref["x2"] - ref["area"] * x_c**2, rel=1e-9)
    assert s.i_transverse == pytest.approx(ref["y2"], rel=1e-10)
    if s.pattern == "bilateral":  # one beam = the y > 0 half
        assert s.beam_area == pytest.approx(ref["half_area"], rel=1e-10)
        assert s.beam_centroid == pytest.approx(ref["half_y1"] / ref["half_area"], rel=1e-10)
        assert s.beam_i_soft == pytest.approx(0.5 * ref["x2"], rel=1e-10)
    else:
        assert s.beam_area == s.area
        assert s.beam_centroid == 0.0
        assert s.beam_i_soft == s.i_bend


def test_tube_matches_strip_integration() -> None:
    s = tube_section(R_O, R_I)
    ref = _strip_integrals(_limits("tube", "radial", R_O, R_I, 0.0), R_O)
    assert s.area == pytest.approx(ref["area"], rel=1e-12)
    assert s.i_bend == pytest.approx(ref["x2"], rel=1e-12)
    assert s.i_transverse == pytest.approx(ref["y2"], rel=1e-12)
    assert (s.pattern, s.depth, s.neutral_x, s.half_angle) == ("tube", 0.0, 0.0, math.pi / 2)
    assert s.beam_area == s.area and s.beam_i_soft == s.i_bend


# ----------------------------------------------------------------------------------------
# Limits
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("walls", ["radial", "parallel"])
def test_uncut_limit_is_the_tube(walls: str) -> None:
    """alpha = pi/2 (d = 0): both inertias are the full tube's."""
    s = notch_section(R_O, R_I, 0.0, "bilateral", walls)
    tube = tube_section(R_O, R_I)
    assert s.half_angle == pytest.approx(math.pi / 2, rel=1e-15)
    assert s.area == pytest.approx(tube.area, rel=1e-14)
    assert s.i_transverse == pytest.approx(tube.i_transverse, rel=1e-14)
    assert s.i_bend == pytest.approx(tube.i_bend, rel=1e-14)


def test_small_alpha_limit_and_its_rate() -> None:
    """I_y,tot -> (r_o^4 - r_i^4) alpha^3 / 3, relative error -alpha^2 / 5 (next term)."""
    for alpha in (0.02, 0.01, 0.005):
        s = notch_section(R_O, R_I, R_O * (1.0 - math.sin(alpha)), "bilateral")
        assert s.half_angle == pytest.approx(alpha, rel=1e-12)
        approx = (R_O**4 - R_I**4) * alpha**3 / 3.0
        error = s.i_bend / approx - 1.0
        assert error == pytest.approx(-(alpha**2) / 5.0, rel=1e-3)


def test_unilateral_walls_coincide_for_a_cut_through_the_axis() -> None:
    """g = r_o: radial and parallel walls are the same plane; the spine is a half annulus."""
    radial = notch_section(R_O, R_I, R_O, "unilateral", "radial")
    parallel = notch_section(R_O, R_I, R_O, "unilateral", "parallel")
    for name in ("area", "neutral_x", "i_bend", "i_transverse", "half_angle", "extreme_fibre"):
        assert getattr(radial, name) == pytest.approx(getattr(parallel, name), rel=1e-12)
    y_bar = 4.0 * (R_O**3 - R_I**3) / (3.0 * math.pi * (R_O**2 - R_I**2))
    assert radial.neutral_x == pytest.approx(-y_bar, rel=1e-13)
    assert radial.area == pytest.approx(0.5 * math.pi * (R_O**2 - R_I**2), rel=1e-14)


def test_thin_parallel_and_radial_beams_limit_ratios() -> None:
    """As d -> r_o the beams do not converge: a strip of half-width c = r_o - d keeps its
    width down to the ID, a sector narrows to r_i c / r_o. Thin limits (c -> 0):
    A_par / A_rad = 2 r_o / (r_o + r_i), I_x,par / I_x,rad = 4 r_o (r_o^3 - r_i^3) /
    (3 (r_o^4 - r_i^4))."""
    area_ratio = 2 * R_O / (R_O + R_I)
    inertia_ratio = 4 * R_O * (R_O**3 - R_I**3) / (3 * (R_O**4 - R_I**4))
    for fraction, rel in ((0.995, 2e-5), (0.9999, 1e-8)):
        radial = notch_section(R_O, R_I, R_O * fraction, "bilateral", "radial")
        parallel = notch_section(R_O, R_I, R_O * fraction, "bilateral", "parallel")
        assert parallel.area / radial.area == pytest.approx(area_ratio, rel=rel)
        assert parallel.i_transverse / radial.i_transverse == pytest.approx(inertia_ratio, rel=rel)


def test_deeper_notches_are_softer() -> None:
    for pattern, walls, depths in [
        ("bilateral", "radial", (0.3, 0.8, 1.3954)),
        ("bilateral", "parallel", (0.3, 0.8, 1.3954)),
        ("unilateral", "radial", (1.0, 1.8, 2.6)),
        ("unilateral", "parallel", (1.0, 1.8, 2.6)),
    ]:
        inertia = [notch_section(R_O, R_I, d, pattern, walls).i_bend for d in depths]
        assert inertia[0] > inertia[1] > inertia[2]


# ----------------------------------------------------------------------------------------
# Quadrature
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("tube", TUBES)
@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_quadrature_reproduces_the_closed_forms(case: tuple[str, str, float], tube) -> None:
    s = _make(case, tube)
    x, y, w = s.points[:, 0], s.points[:, 1], s.weights
    assert s.points.shape == (w.size, 2)
    assert np.all(w > 0.0)
    assert w.sum() == pytest.approx(s.area, rel=1e-12)
    assert (x * w).sum() == pytest.approx(s.neutral_x * s.area, abs=1e-12 * s.area * tube[0])
    assert abs((y * w).sum()) <= 1e-13 * s.area * tube[0]
    assert ((x - s.neutral_x) ** 2 * w).sum() == pytest.approx(s.i_bend, rel=1e-10)
    assert (y * y * w).sum() == pytest.approx(s.i_transverse, rel=1e-10)
    if s.pattern == "bilateral":
        beam = y > 0.0
        assert w[beam].sum() == pytest.approx(s.beam_area, rel=1e-12)
        assert (y * w)[beam].sum() == pytest.approx(s.beam_centroid * s.beam_area, rel=1e-12)
        assert (x * x * w)[beam].sum() == pytest.approx(s.beam_i_soft, rel=1e-10)


@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_quadrature_points_lie_in_the_region(case: tuple[str, str, float]) -> None:
    s = _make(case, TUBES[0])
    limits = _limits(s.pattern, s.walls, R_O, R_I, s.depth)
    assert _inside(limits, s.points[:, 0], s.points[:, 1]).all()


def test_tube_quadrature_is_exact() -> None:
    s = tube_section(R_O, R_I, quadrature=8)
    x, y, w = s.points[:, 0], s.points[:, 1], s.weights
    assert w.sum() == pytest.approx(s.area, rel=1e-13)
    assert (x * x * w).sum() == pytest.approx(s.i_bend, rel=1e-12)
    assert (y * y * w).sum() == pytest.approx(s.i_transverse, rel=1e-12)
    assert np.all(np.hypot(x, y) > R_I) and np.all(np.hypot(x, y) < R_O)


# ----------------------------------------------------------------------------------------
# Corners, extreme fibre, closure
# ----------------------------------------------------------------------------------------


def test_bilateral_radial_corners() -> None:
    s = notch_section(R_O, R_I, D1_EXACT, "bilateral")
    sa, ca = math.sin(s.half_angle), math.cos(s.half_angle)
    upper = [
        (R_O * sa, R_O * ca),
        (-R_O * sa, R_O * ca),
        (R_I * sa, R_I * ca),
        (-R_I * sa, R_I * ca),
    ]
    expected = np.array(upper + [(x, -y) for x, y in upper])
    np.testing.assert_allclose(s.corners, expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_corners_are_on_the_section(case: tuple[str, str, float]) -> None:
    s = _make(case, TUBES[0])
    assert s.corners.shape == (8, 2)
    limits = _limits(s.pattern, s.walls, R_O, R_I, s.depth)
    assert _inside(limits, s.corners[:, 0], s.corners[:, 1], tol=1e-9).all()
    radius = np.hypot(s.corners[:, 0], s.corners[:, 1])
    np.testing.assert_allclose(radius[[0, 1, 4, 5]], R_O, rtol=1e-14)  # A, B on the OD
    if s.pattern == "bilateral":
        assert np.all(s.corners[:4, 1] >= 0.0) and np.all(s.corners[4:, 1] <= 0.0)
        np.testing.assert_allclose(s.corners[4:], s.corners[:4] * [1.0, -1.0])
    else:
        np.testing.assert_array_equal(s.corners[4:], s.corners[:4])


@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_extreme_fibre_is_the_farthest_point(case: tuple[str, str, float]) -> None:
    """c_max against a dense sampling of the region (independent of the closed forms)."""
    s = _make(case, TUBES[0])
    lo, hi, _ = _limits(s.pattern, s.walls, R_O, R_I, s.depth)
    xs = np.linspace(-R_O, R_O, 60001)
    filled = np.array([hi(x) >= lo(x) and hi(x) > 0.0 for x in xs])
    reach = np.abs(xs[filled] - s.neutral_x).max()
    assert s.extreme_fibre == pytest.approx(reach, abs=1e-4)
    assert np.abs(s.points[:, 0] - s.neutral_x).max() < s.extreme_fibre


def test_d1_closure_angle_and_strain() -> None:
    s = notch_section(R_O, R_I, D1_EXACT, "bilateral")
    assert s.closure_angle(0.25) == pytest.approx(0.25 / R_O, rel=1e-15)
    assert s.closure_angle(0.25, stop_gap=0.05) == pytest.approx(0.05 / R_O, rel=1e-15)
    assert s.closure_angle(0.25, stop_gap=0.25) == s.closure_angle(0.25)
    assert s.closure_strain() == pytest.approx(math.sin(math.radians(4.0)), rel=1e-14)
    assert f"{s.closure_strain():.4f}" == "0.0698"
    assert s.closure_strain() > 450.0 / 50000.0  # far past first yield, whatever the width


def test_unilateral_closes_about_its_neutral_axis() -> None:
    s = notch_section(R_O, R_I, 2.2, "unilateral")
    y_bar = -s.neutral_x
    assert y_bar > 0.0
    assert s.contact_radius == pytest.approx(R_O + y_bar, rel=1e-15)
    assert s.closure_angle(0.4) == pytest.approx(0.4 / (R_O + y_bar), rel=1e-15)
    assert s.extreme_fibre == pytest.approx(max(R_O - y_bar, -R_I * math.cos(s.half_angle) + y_bar))
    assert s.closure_strain() == pytest.approx(s.extreme_fibre / (R_O + y_bar), rel=1e-15)


@pytest.mark.parametrize("width, gap", [(0.0, 0.0), (-0.1, 0.0), (0.2, -0.01), (0.2, 0.3)])
def test_closure_angle_rejects_bad_gaps(width: float, gap: float) -> None:
    with pytest.raises(ValueError, match=r"width|stop_gap"):
        notch_section(R_O, R_I, 1.0, "bilateral").closure_angle(width, gap)


# ----------------------------------------------------------------------------------------
# Validation, caching, design convenience
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args, key",
    [
        ((1.5, 1.5, 1.0, "bilateral"), "inner_radius"),
        ((1.5, 0.0, 1.0, "bilateral"), "inner_radius"),
        ((1.5, 1.25, 1.5, "bilateral"), "depth"),
        ((1.5, 1.25, -0.1, "bilateral"), "depth"),
        ((1.5, 1.25, 0.0, "unilateral"), "depth"),
        ((1.5, 1.25, 3.0, "unilateral"), "depth"),
        ((1.5, 1.25, 1.0, "tube"), "pattern"),
        ((1.5, 1.25, 1.0, "bilateral", "slanted"), "walls"),
        ((1.5, 1.25, 1.0, "bilateral", "radial", 1), "quadrature"),
    ],
)
def test_bad_inputs_name_the_argument(args: tuple, key: str) -> None:
    with pytest.raises(ValueError, match=key):
        notch_section(*args)


def test_sections_are_cached_hashable_and_read_only() -> None:
    a = notch_section(R_O, R_I, 1.0, "bilateral", "parallel")
    assert notch_section(R_O, R_I, 1.0, "bilateral", "parallel") is a
    assert a == notch_section(R_O, R_I, 1.0, "bilateral", walls="parallel")
    assert hash(a) == hash(notch_section(R_O, R_I, 1.0, "bilateral", walls="parallel"))
    assert a != notch_section(R_O, R_I, 1.0, "bilateral", "radial")
    assert a != notch_section(R_O, R_I, 1.0, "bilateral", "parallel", quadrature=12)
    for array in (a.points, a.weights, a.corners):
        with pytest.raises(ValueError):
            array[0] = 0.0


def test_section_for_uses_the_design_tube_pattern_and_walls() -> None:
    design = Design.default().with_values(
        {"notches.pattern": "unilateral", "notches.depth": 2.2, "notches.walls": "parallel"}
    )
    s = section_for(design, 2.2)
    assert s is notch_section(R_O, R_I, 2.2, "unilateral", "parallel")
    assert (s.pattern, s.walls, s.outer_radius, s.inner_radius) == (
        "unilateral",
        "parallel",
        R_O,
        R_I,
    )


# -- cut geometry owned by the section module (validation, optimiser and mesh call it) ------


@pytest.mark.parametrize("pattern", ["bilateral", "unilateral"])
@pytest.mark.parametrize("walls", ["radial", "parallel"])
def test_depth_range_ends_where_the_beam_at_the_id_reaches_the_minimum(
    pattern: str, walls: str
) -> None:
    from notchtube.solvers.sections import beam_width_at_id, depth_range

    r_o, r_i, w = 1.5, 1.25, 0.1
    lowest, deepest = depth_range(r_o, r_i, pattern, walls, w)
    assert lowest == (0.0 if pattern == "bilateral" else r_o - r_i)
    assert beam_width_at_id(r_o, r_i, deepest, pattern, walls) == pytest.approx(w, abs=1e-12)
    assert beam_width_at_id(r_o, r_i, deepest + 1e-6, pattern, walls) < w
    # The deepest valid cut still has a section whose spine crosses the mid-wall radius.
    section = notch_section(r_o, r_i, deepest, pattern, walls)
    assert section.area > 0.0 and section.i_bend > 0.0
    if pattern == "unilateral" and walls == "parallel":
        assert deepest - r_o < r_i  # the chord cut stays inside the bore


def test_window_and_beam_half_angles_are_complementary() -> None:
    from notchtube.solvers.sections import beam_half_angle, window_half_angle

    for pattern, full in (("bilateral", 0.5 * math.pi), ("unilateral", math.pi)):
        for walls in ("radial", "parallel"):
            depth = 1.2 if pattern == "bilateral" else 2.2
            s = notch_section(1.5, 1.25, depth, pattern, walls)
            assert s.half_angle == pytest.approx(beam_half_angle(1.5, depth, pattern, walls))
            assert window_half_angle(1.5, depth, pattern, walls) == pytest.approx(
                full - s.half_angle
            )
