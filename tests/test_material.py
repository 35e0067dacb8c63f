"""Two-domain Nitinol law and tabulated moment-curvature: exact linear limit, monotonicity,
inverse accuracy, neutral-axis equilibrium, odd symmetry and an independent strip-integration
reference (docs/model.md §3, §4)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from notchtube.solvers.design import Design
from notchtube.solvers.material import MomentCurvature, TwoDomainLaw, moment_curvature
from notchtube.solvers.sections import NotchSection, notch_section, tube_section
from scipy.integrate import quad
from scipy.optimize import brentq

R_O, R_I = 1.5, 1.25
D1_DEPTH = 1.3954
SUPERELASTIC = TwoDomainLaw(
    youngs_modulus=50000.0, first_yield_stress=450.0, plateau_modulus=2500.0
)
LINEAR = TwoDomainLaw(youngs_modulus=50000.0, first_yield_stress=450.0, plateau_modulus=50000.0)
SECTIONS = {
    "bilateral-radial": (D1_DEPTH, "bilateral", "radial"),
    "bilateral-parallel": (D1_DEPTH, "bilateral", "parallel"),
    "bilateral-wide": (0.4, "bilateral", "radial"),
    "unilateral-radial": (2.2, "unilateral", "radial"),
    "unilateral-parallel": (2.2, "unilateral", "parallel"),
    "unilateral-shallow": (1.0, "unilateral", "parallel"),
    "unilateral-thin": (2.85, "unilateral", "parallel"),
}


def _section(name: str) -> NotchSection:
    return tube_section(R_O, R_I) if name == "tube" else notch_section(R_O, R_I, *SECTIONS[name])


ALL = [*SECTIONS, "tube"]
UNILATERAL = [name for name in SECTIONS if name.startswith("unilateral")]


# ----------------------------------------------------------------------------------------
# The law
# ----------------------------------------------------------------------------------------


def test_law_values_slopes_continuity_and_symmetry() -> None:
    law = SUPERELASTIC
    ey = law.yield_strain
    assert ey == pytest.approx(0.009, rel=1e-15)
    assert law.stress(np.array(0.02)) == pytest.approx(450.0 + 2500.0 * (0.02 - 0.009), rel=1e-14)
    assert law.stress(np.array(ey)) == pytest.approx(450.0, rel=1e-14)
    h = 1e-7
    for eps, slope in [
        (0.5 * ey, 50000.0),
        (3.0 * ey, 2500.0),
        (-0.5 * ey, 50000.0),
        (-3.0 * ey, 2500.0),
    ]:
        fd = (law.stress(np.array(eps + h)) - law.stress(np.array(eps - h))) / (2 * h)
        assert fd == pytest.approx(slope, rel=1e-6)
        assert law.tangent_modulus(np.array(eps)) == slope
    for edge in (ey, -ey):  # continuous at first yield
        jump = law.stress(np.array(edge + 1e-12)) - law.stress(np.array(edge - 1e-12))
        assert abs(jump) < 50000.0 * 3e-12
    eps = np.linspace(-0.1, 0.1, 2001)
    np.testing.assert_array_equal(law.stress(-eps), -law.stress(eps))
    assert np.all(np.diff(law.stress(eps)) > 0.0)


def test_linear_law_is_exactly_hookean() -> None:
    eps = np.linspace(-0.1, 0.1, 101)
    np.testing.assert_array_equal(LINEAR.stress(eps), 50000.0 * eps)
    assert LINEAR.is_linear and not SUPERELASTIC.is_linear


def test_law_from_the_design_material() -> None:
    assert TwoDomainLaw.from_material(Design.default().material) == SUPERELASTIC


@pytest.mark.parametrize(
    "e1, sy, e2, key",
    [
        (0.0, 450.0, 0.0, "youngs_modulus"),
        (5e4, 0.0, 2500.0, "first_yield_stress"),
        (5e4, math.inf, 2500.0, "first_yield_stress"),
        (5e4, 450.0, 6e4, "plateau_modulus"),
        (5e4, 450.0, -1.0, "plateau_modulus"),
    ],
)
def test_law_rejects_bad_values(e1: float, sy: float, e2: float, key: str) -> None:
    with pytest.raises(ValueError, match=key):
        TwoDomainLaw(e1, sy, e2)


# ----------------------------------------------------------------------------------------
# Linear limit: M = E1 I kappa and its inverse, exactly
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ALL)
def test_linear_material_gives_e_i_kappa_exactly(name: str) -> None:
    s = _section(name)
    table = moment_curvature(s, LINEAR)
    ei = 50000.0 * s.i_bend
    kappa = np.linspace(-2.0, 2.0, 41) / s.contact_radius  # inside and beyond the table
    np.testing.assert_allclose(table.moment_at(kappa), ei * kappa, rtol=1e-15, atol=0)
    np.testing.assert_allclose(table.curvature_at(ei * kappa), kappa, rtol=1e-15, atol=0)
    np.testing.assert_allclose(table.moment, ei * table.kappa, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(table.neutral_x, s.neutral_x)


@pytest.mark.parametrize("name", ALL)
def test_unyielding_material_gives_e_i_kappa(name: str) -> None:
    """sigma_y so high that nothing yields in the table: the same E1 I kappa."""
    s = _section(name)
    law = TwoDomainLaw(50000.0, 1.0e7, 2500.0)
    table = moment_curvature(s, law)
    kappa = np.linspace(0.0, table.kappa[-1], 17)
    np.testing.assert_allclose(table.moment_at(kappa), 50000.0 * s.i_bend * kappa, rtol=1e-14)


@pytest.mark.parametrize("name", ALL)
def test_quadrature_moment_is_e_i_kappa_below_first_yield(name: str) -> None:
    """The tabulated (quadrature) values below kappa_y equal E1 I kappa to round-off."""
    s = _section(name)
    table = moment_curvature(s, SUPERELASTIC)
    elastic = (table.kappa > 0.0) & (table.kappa <= table.yield_curvature)
    assert elastic.sum() >= 2
    np.testing.assert_allclose(
        table.moment[elastic], 50000.0 * s.i_bend * table.kappa[elastic], rtol=1e-12
    )
    np.testing.assert_allclose(table.neutral_x[elastic], s.neutral_x, rtol=0, atol=1e-12)


# ----------------------------------------------------------------------------------------
# Superelastic tables
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ALL)
def test_moment_is_monotone_and_between_the_two_moduli(name: str) -> None:
    s = _section(name)
    table = moment_curvature(s, SUPERELASTIC)
    assert table.kappa.size == 241
    assert table.kappa[0] == 0.0 and table.moment[0] == 0.0
    assert table.kappa[-1] == pytest.approx(1.25 / s.contact_radius, rel=1e-15)
    assert np.all(np.diff(table.kappa) > 0.0) and np.all(np.diff(table.moment) > 0.0)
    k, m = table.kappa[1:], table.moment[1:]
    assert np.all(m <= 50000.0 * s.i_bend * k * (1 + 1e-12))  # never stiffer than elastic
    assert np.all(m >= 2500.0 * s.i_bend * k)  # never softer than the plateau
    plastic = k > 1.5 * table.yield_curvature
    assert np.all(m[plastic] < 0.999 * 50000.0 * s.i_bend * k[plastic])


@pytest.mark.parametrize("name", ALL)
def test_inverse_at_the_table_points(name: str) -> None:
    table = moment_curvature(_section(name), SUPERELASTIC)
    np.testing.assert_allclose(table.curvature_at(table.moment), table.kappa, rtol=1e-12, atol=0)
    np.testing.assert_allclose(table.moment_at(table.kappa), table.moment, rtol=1e-12, atol=0)


@pytest.mark.parametrize("name", ALL)
def test_inverse_between_the_table_points(name: str) -> None:
    """Interpolation error of kappa(M) < 1e-4 relative, against directly computed values."""
    s = _section(name)
    table = moment_curvature(s, SUPERELASTIC)
    direct = moment_curvature(s, SUPERELASTIC, samples=3001)  # every entry computed, not read
    k = direct.kappa[1:]
    error = np.abs(table.curvature_at(direct.moment[1:]) / k - 1.0)
    assert error.max() < 1e-4
    assert error[k <= table.yield_curvature].max() < 1e-12


@pytest.mark.parametrize("name", ALL)
def test_stress_field_is_in_equilibrium_and_gives_the_moment(name: str) -> None:
    """sum sigma w = 0 (the neutral axis) and -sum sigma (x - x_n) w = M at every table point."""
    s = _section(name)
    table = moment_curvature(s, SUPERELASTIC)
    x, w = s.points[:, 0], s.weights
    for kappa, x_n, moment in zip(
        table.kappa[1:], table.neutral_x[1:], table.moment[1:], strict=True
    ):
        sigma = table.stress_at(s.points, kappa)
        assert abs(sigma @ w) <= 1e-11 * (np.abs(sigma) @ w)
        assert -(sigma * (x - x_n)) @ w == pytest.approx(moment, rel=1e-11)
        np.testing.assert_array_equal(sigma, SUPERELASTIC.stress(table.strain_at(s.points, kappa)))


@pytest.mark.parametrize("name", [n for n in ALL if n not in UNILATERAL])
def test_symmetric_sections_keep_the_neutral_axis_on_the_tube_axis(name: str) -> None:
    np.testing.assert_array_equal(moment_curvature(_section(name), SUPERELASTIC).neutral_x, 0.0)


@pytest.mark.parametrize("name", UNILATERAL)
def test_unilateral_neutral_axis_moves_away_from_the_side_that_yields_first(name: str) -> None:
    """The farther fibre yields first and carries less stress, so x_n moves off that side."""
    s = _section(name)
    table = moment_curvature(s, SUPERELASTIC)
    x = s.points[:, 0]
    back, front = s.neutral_x - x.min(), x.max() - s.neutral_x  # spine back / cut face
    just_past = (table.kappa > 1.05 * table.yield_curvature) & (
        table.kappa < 1.5 * table.yield_curvature
    )
    shift = table.neutral_x[just_past] - s.neutral_x
    assert np.all(np.sign(shift) == np.sign(back - front))
    assert np.abs(table.neutral_x - s.neutral_x).max() > 1e-3  # it does move, by > 1 um


def test_both_shift_directions_occur() -> None:
    shifts = []
    for name in ("unilateral-parallel", "unilateral-thin"):
        table = moment_curvature(_section(name), SUPERELASTIC)
        shifts.append(table.neutral_x[-1] - table.neutral_x[0])
    assert shifts[0] < 0.0 < shifts[1]


# ----------------------------------------------------------------------------------------
# Independent reference: strip integration of the law over the exact width b(x)
# ----------------------------------------------------------------------------------------


def _width_bilateral_radial(x: float, alpha: float) -> float:
    """Chord of both beams at abscissa x (wedges |x| <= |y| tan alpha of the annulus)."""
    outer = math.sqrt(max(R_O**2 - x * x, 0.0))
    inner = max(math.sqrt(max(R_I**2 - x * x, 0.0)), abs(x) / math.tan(alpha))
    return 2.0 * max(outer - inner, 0.0)


def _width_unilateral_parallel(x: float, depth: float) -> float:
    """Chord of annulus ∩ {x <= r_o - g}."""
    if x > R_O - depth:
        return 0.0
    return 2.0 * (math.sqrt(max(R_O**2 - x * x, 0.0)) - math.sqrt(max(R_I**2 - x * x, 0.0)))


def _strip_reference(width, extent, kinks, kappa: float, law: TwoDomainLaw, x_n: float | None):
    """(x_n, M) by adaptive quadrature over x in `extent`; x_n from brentq on the axial force
    when None."""
    half = law.yield_strain / kappa
    lo, hi = extent

    def integrate(f, centre: float) -> float:
        points = sorted(p for p in {*kinks, centre - half, centre + half} if lo < p < hi)
        return quad(f, lo, hi, points=points, limit=400, epsabs=1e-10, epsrel=1e-12)[0]

    def force(c: float) -> float:
        return integrate(lambda x: float(law.stress(np.array(-kappa * (x - c)))) * width(x), c)

    if x_n is None:
        x_n = brentq(force, lo, hi, xtol=1e-12)
    moment = integrate(
        lambda x: -float(law.stress(np.array(-kappa * (x - x_n)))) * (x - x_n) * width(x), x_n
    )
    return x_n, moment


def test_bilateral_moment_against_strip_integration() -> None:
    alpha = math.asin(1.0 - D1_DEPTH / R_O)
    kinks = [0.0, -R_I * math.sin(alpha), R_I * math.sin(alpha)]
    extent = (-R_O * math.sin(alpha), R_O * math.sin(alpha))
    errors = {}
    for quadrature in (24, 48):
        s = notch_section(R_O, R_I, D1_DEPTH, "bilateral", quadrature=quadrature)
        table = moment_curvature(s, SUPERELASTIC)
        worst = 0.0
        for factor in (1.2, 2.0, 4.0, 9.0):
            kappa = factor * table.yield_curvature
            _, ref = _strip_reference(
                lambda x: _width_bilateral_radial(x, alpha), extent, kinks, kappa, SUPERELASTIC, 0.0
            )
            worst = max(worst, abs(table.moment_at(kappa) / ref - 1.0))
        errors[quadrature] = worst
    assert errors[24] < 2e-4
    assert errors[48] < 0.5 * errors[24]  # converges with the quadrature


def test_unilateral_neutral_axis_and_moment_against_strip_integration() -> None:
    depth = 2.2
    kinks = [-R_I, R_I]
    s = notch_section(R_O, R_I, depth, "unilateral", "parallel")
    table = moment_curvature(s, SUPERELASTIC)
    for factor in (1.0, 3.0, 10.0, 20.0):
        kappa = factor * table.yield_curvature
        x_n, ref = _strip_reference(
            lambda x: _width_unilateral_parallel(x, depth),
            (-R_O, R_O - depth),
            kinks,
            kappa,
            SUPERELASTIC,
            None,
        )
        assert table.neutral_axis_at(kappa) == pytest.approx(x_n, abs=3e-4)
        assert table.moment_at(kappa) == pytest.approx(ref, rel=1e-4)


# ----------------------------------------------------------------------------------------
# Signs, extrapolation, closure, degenerate plateau
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["bilateral-radial", "unilateral-radial"])
def test_odd_symmetry(name: str) -> None:
    s = _section(name)
    table = moment_curvature(s, SUPERELASTIC)
    m = np.linspace(0.0, 1.5 * table.moment[-1], 50)
    np.testing.assert_array_equal(table.curvature_at(-m), -table.curvature_at(m))
    k = np.linspace(0.0, 1.5 * table.kappa[-1], 50)
    np.testing.assert_array_equal(table.moment_at(-k), -table.moment_at(k))
    np.testing.assert_array_equal(table.stress_at(s.points, -0.3), -table.stress_at(s.points, 0.3))


def test_beyond_the_table_extrapolates_with_the_last_slope() -> None:
    table = moment_curvature(_section("bilateral-radial"), SUPERELASTIC)
    slope = (table.moment[-1] - table.moment[-2]) / (table.kappa[-1] - table.kappa[-2])
    extra = np.array([0.1, 1.0, 10.0]) * table.moment[-1]
    np.testing.assert_allclose(
        table.curvature_at(table.moment[-1] + extra), table.kappa[-1] + extra / slope, rtol=1e-12
    )
    kappa = table.kappa[-1] * np.array([1.5, 3.0])
    np.testing.assert_allclose(table.curvature_at(table.moment_at(kappa)), kappa, rtol=1e-12)
    assert table.neutral_axis_at(10.0 * table.kappa[-1]) == table.neutral_x[-1]


def test_scalars_in_scalars_out() -> None:
    table = moment_curvature(_section("bilateral-radial"), SUPERELASTIC)
    assert isinstance(table.curvature_at(0.5), float)
    assert isinstance(table.moment_at(0.1), float)
    assert table.curvature_at(np.ones((2, 3))).shape == (2, 3)
    assert table.curvature_at(0.0) == 0.0 and table.moment_at(0.0) == 0.0


def test_first_yield_and_closure_strain_at_the_corners() -> None:
    """kappa_y puts the extreme fibre (corner A) at eps_y; 1/r_t puts it at c_max / r_t."""
    s = notch_section(R_O, R_I, D1_DEPTH, "bilateral")
    table = moment_curvature(s, SUPERELASTIC)
    assert table.yield_curvature == pytest.approx(SUPERELASTIC.yield_strain / s.extreme_fibre)
    strain = table.strain_at(s.corners, table.yield_curvature)
    assert np.abs(strain).max() == pytest.approx(SUPERELASTIC.yield_strain, rel=1e-14)
    closed = table.strain_at(s.corners, s.closure_angle(0.25) / 0.25)
    assert closed[0] == pytest.approx(-s.closure_strain(), rel=1e-14)  # A: +x, compression
    assert closed[1] == pytest.approx(s.closure_strain(), rel=1e-14)  # B: -x, tension
    assert s.closure_strain() == pytest.approx(1.0 - D1_DEPTH / R_O, rel=1e-14)  # sin(alpha)


def test_perfectly_plastic_plateau_stays_invertible() -> None:
    """E2 = 0 is allowed by the design; the table stays strictly increasing, never NaN."""
    s = notch_section(R_O, R_I, 0.4, "bilateral")  # wide beams: the quadrature fully yields
    table = moment_curvature(s, TwoDomainLaw(50000.0, 450.0, 0.0))
    assert np.all(np.diff(table.moment) > 0.0)
    kappa = table.curvature_at(np.linspace(0.0, 3.0 * table.moment[-1], 100))
    assert np.all(np.isfinite(kappa)) and np.all(np.diff(kappa) >= 0.0)
    assert kappa[-1] > 1e3 * table.kappa[-1]  # past the plastic moment the notch just closes


def test_perfectly_plastic_unilateral_far_past_full_yield() -> None:
    """Every quadrature point yielded with E2 = 0: the axial force is a step function of
    x_n; the solve still ends, in equilibrium to within one point's weight."""
    s = notch_section(R_O, R_I, 1.0, "unilateral", "parallel", quadrature=4)
    table = moment_curvature(s, TwoDomainLaw(50000.0, 450.0, 0.0), kappa_max=1e5)
    assert np.all(np.isfinite(table.neutral_x)) and np.all(np.diff(table.moment) > 0.0)
    sigma = table.stress_at(s.points, table.kappa[-1])
    assert abs(sigma @ s.weights) <= 450.0 * s.weights.max() * (1 + 1e-9)


def test_frictionless_d1_reference_angle() -> None:
    """docs/model.md §5: D1, d_c = 1.15, E1 = 60 GPa linear, F_b = 4 N -> Theta ~ 44.4 deg."""
    s = notch_section(R_O, R_I, D1_DEPTH, "bilateral")
    table = moment_curvature(s, TwoDomainLaw(60000.0, 450.0, 60000.0))
    theta = min(table.curvature_at(4.0 * (1.15 + 0.0)) * 0.25, s.closure_angle(0.25))
    assert math.degrees(12 * theta) == pytest.approx(44.4, abs=0.1)


def test_tables_are_cached() -> None:
    s = _section("bilateral-radial")
    table = moment_curvature(s, SUPERELASTIC)
    assert moment_curvature(s, SUPERELASTIC) is table
    assert moment_curvature(s, SUPERELASTIC, kappa_max=1.25 / s.contact_radius) is table
    assert moment_curvature(s, SUPERELASTIC, samples=121) is not table
    with pytest.raises(ValueError):
        table.kappa[0] = 1.0


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"kappa_max": 0.0}, "kappa_max"),
        ({"kappa_max": math.nan}, "kappa_max"),
        ({"samples": 2}, "samples"),
    ],
)
def test_bad_table_arguments(kwargs: dict, key: str) -> None:
    with pytest.raises(ValueError, match=key):
        moment_curvature(_section("bilateral-radial"), SUPERELASTIC, **kwargs)


def test_speed() -> None:
    """Building a table stays in tens of ms; the inverse is a bare vectorised interp."""
    s = notch_section(R_O, R_I, 2.345, "unilateral", "parallel")  # not cached elsewhere
    start = time.perf_counter()
    table: MomentCurvature = moment_curvature(s, SUPERELASTIC)
    assert time.perf_counter() - start < 0.25
    moments = np.linspace(0.0, 1.2 * table.moment[-1], 20)
    runs = []
    for _ in range(7):
        start = time.perf_counter()
        for _ in range(200):
            table.curvature_at(moments)
        runs.append((time.perf_counter() - start) / 200)
    assert sorted(runs)[3] < 1e-4
