"""Superelastic Nitinol as two linear domains and the tabulated moment-curvature law of a section.
Pure numpy on NotchSection quadrature points (docs/model.md §3); no bending chain, design I/O, mesh or UI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from notchtube.solvers.sections import NotchSection

if TYPE_CHECKING:
    from notchtube.solvers.design import Material

RESIDUAL_STIFFNESS = 1e-9
"""Floor of the table's slope dM/dkappa as a fraction of E1 I: only a perfectly plastic
plateau (E2 = 0) on a fully yielded quadrature ever reaches it, and it keeps the inverse
finite there (the notch then bends on to closure, as it should)."""


FAR = 1e6
"""Tables extrapolate with their last slope out to FAR x kappa_max, then clamp."""


@dataclass(frozen=True)
class TwoDomainLaw:
    """Odd-symmetric bilinear stress-strain law (docs/model.md §3), equal in tension and compression."""

    youngs_modulus: float
    """E1, MPa: first (austenite) domain."""
    first_yield_stress: float
    """sigma_y, MPa: onset of the stress-induced martensite plateau."""
    plateau_modulus: float
    """E2, MPa: slope beyond first yield, 0 <= E2 <= E1 (E2 = E1 is a linear material)."""

    def __post_init__(self) -> None:
        e1, sy, e2 = self.youngs_modulus, self.first_yield_stress, self.plateau_modulus
        if not (math.isfinite(e1) and e1 > 0.0):
            raise ValueError(f"youngs_modulus: {e1!r} must be a finite number > 0 MPa")
        if not (math.isfinite(sy) and sy > 0.0):  # "never yields": a large finite value
            raise ValueError(f"first_yield_stress: {sy!r} must be a finite number > 0 MPa")
        if not 0.0 <= e2 <= e1:
            raise ValueError(f"plateau_modulus: {e2!r} must be in [0, youngs_modulus {e1:g}] MPa")

    @classmethod
    def from_material(cls, material: Material) -> TwoDomainLaw:
        """The law of a design's `solvers.design.Material` section."""
        return cls(
            youngs_modulus=material.youngs_modulus,
            first_yield_stress=material.first_yield_stress,
            plateau_modulus=material.plateau_modulus,
        )

    @property
    def yield_strain(self) -> float:
        """eps_y = sigma_y / E1 (dimensionless)."""
        return self.first_yield_stress / self.youngs_modulus

    @property
    def is_linear(self) -> bool:
        """True when E2 == E1: sigma = E1 eps at every strain."""
        return self.plateau_modulus == self.youngs_modulus

    def stress(self, strain: np.ndarray) -> np.ndarray:
        """sigma(eps), MPa: E1 eps up to |eps| = eps_y, then sign(eps)(sigma_y + E2(|eps| - eps_y)).

        Written as E2 eps + (E1 - E2) clip(eps, -eps_y, eps_y): continuous, odd, and exactly
        E1 eps when E2 = E1.
        """
        eps = np.asarray(strain, dtype=float)
        e1, e2, ey = self.youngs_modulus, self.plateau_modulus, self.yield_strain
        return e2 * eps + (e1 - e2) * np.clip(eps, -ey, ey)

    def tangent_modulus(self, strain: np.ndarray) -> np.ndarray:
        """d sigma / d eps, MPa: E1 inside |eps| < eps_y, E2 beyond."""
        eps = np.asarray(strain, dtype=float)
        return np.where(np.abs(eps) < self.yield_strain, self.youngs_modulus, self.plateau_modulus)


@dataclass(frozen=True, eq=False)
class MomentCurvature:
    """Tabulated bending moment M(kappa) of one section under one law, and its inverse.

    Sign convention: kappa > 0 bends towards +x, strain eps = -kappa (x - x_n), and
    M = -sum sigma (x - x_n) w > 0. The law is odd, so M(-kappa) = -M(kappa) and the
    neutral axis is the same for +-kappa: the odd extension to negative values is exact for
    every pattern, unilateral included. Beyond the table both directions extrapolate with
    the last tabulated slope (up to FAR x kappa_max, where they clamp); the neutral axis
    holds its last value.
    """

    section: NotchSection
    """The section the table belongs to."""
    law: TwoDomainLaw
    """The stress-strain law."""
    kappa: np.ndarray
    """Curvature table, 1/mm, from 0 to kappa_max."""
    moment: np.ndarray
    """Bending moment at each kappa, N·mm, strictly increasing."""
    neutral_x: np.ndarray
    """x_n at each kappa, mm (from sum sigma w = 0; moves once a unilateral section yields)."""
    yield_curvature: float
    """kappa_y = eps_y / c_max, 1/mm: first yield at the extreme fibre."""
    _kappa_ext: np.ndarray = field(init=False, repr=False)
    _moment_ext: np.ndarray = field(init=False, repr=False)
    _stiffness: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        # The table extended with its last slope out to FAR x kappa_max, so that the
        # hot-loop inverse is np.interp on |M| and a copysign (exactly odd), no branches.
        k, m = self.kappa, self.moment
        for array in (k, m, self.neutral_x):
            array.setflags(write=False)
        slope = (m[-1] - m[-2]) / (k[-1] - k[-2])
        k_far = FAR * k[-1]
        object.__setattr__(self, "_kappa_ext", np.append(k, k_far))
        object.__setattr__(self, "_moment_ext", np.append(m, m[-1] + slope * (k_far - k[-1])))
        object.__setattr__(self, "_stiffness", self.law.youngs_modulus * self.section.i_bend)

    def moment_at(self, kappa: np.ndarray | float) -> np.ndarray | float:
        """M(kappa), N·mm, for kappa in 1/mm (vectorised; exactly E1 I kappa when linear)."""
        if self.law.is_linear:
            out = np.multiply(kappa, self._stiffness)
        else:
            out = np.copysign(np.interp(np.abs(kappa), self._kappa_ext, self._moment_ext), kappa)
        return float(out) if np.ndim(out) == 0 else out

    def curvature_at(self, moment: np.ndarray | float) -> np.ndarray | float:
        """kappa(M), 1/mm, for M in N·mm: the inverse of `moment_at`, one vectorised
        np.interp on |M| (exactly M / (E1 I) when linear)."""
        if self.law.is_linear:
            out = np.divide(moment, self._stiffness)
        else:
            out = np.copysign(np.interp(np.abs(moment), self._moment_ext, self._kappa_ext), moment)
        return float(out) if np.ndim(out) == 0 else out

    def neutral_axis_at(self, kappa: float) -> float:
        """x_n at curvature kappa (1/mm), mm."""
        return float(np.interp(abs(kappa), self.kappa, self.neutral_x))

    def strain_at(self, points: np.ndarray, kappa: float) -> np.ndarray:
        """Axial strain at (K, 2) section points (x, y) in mm for curvature kappa (1/mm)."""
        x = np.asarray(points, dtype=float)[..., 0]
        return -kappa * (x - self.neutral_axis_at(kappa))

    def stress_at(self, points: np.ndarray, kappa: float) -> np.ndarray:
        """Axial stress, MPa, at (K, 2) section points (x, y) in mm for curvature kappa (1/mm)."""
        return self.law.stress(self.strain_at(points, kappa))


def _curvature_grid(kappa_y: float, kappa_max: float, samples: int) -> np.ndarray:
    """Starting abscissae for 0 < kappa_y < kappa_max, 1/mm: linear over the elastic range
    [0, kappa_y], geometric beyond (a constant ratio q between neighbours keeps the relative
    interpolation error of the inverse near 3 (q-1)^2 / 8 for a rectangle-like section)."""
    elastic = max(2, samples // 20)
    plastic = np.geomspace(kappa_y, kappa_max, samples - elastic + 1)
    grid = np.concatenate([np.linspace(0.0, kappa_y, elastic), plastic[1:]])
    grid[-1] = kappa_max
    return grid


@dataclass(frozen=True)
class _AxialDistribution:
    """A section's quadrature reduced to what a uniaxial law needs: strain depends on x
    only, so the points sorted by x with prefix sums of w, x w, x^2 w give the sum of the
    stress (or moment) over any band of x in O(log K) instead of O(K)."""

    origin: float
    """mm, the centroid x; the coordinates below are relative to it (less cancellation)."""
    x: np.ndarray
    """Sorted point abscissae minus origin, mm."""
    prefix: np.ndarray
    """(3, K + 1): cumulative sums of w, x w, x^2 w in sorted order, leading 0."""

    @classmethod
    def of(cls, section: NotchSection) -> _AxialDistribution:
        order = np.argsort(section.points[:, 0], kind="stable")
        x = section.points[order, 0] - section.neutral_x
        w = section.weights[order]
        terms = np.vstack([w, x * w, x * x * w])
        prefix = np.concatenate([np.zeros((3, 1)), np.cumsum(terms, axis=1)], axis=1)
        return cls(section.neutral_x, x, prefix)

    def bands(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, ...]:
        """Sums (3, S) of w, x w, x^2 w over points left of lo, in [lo, hi], right of hi."""
        i = np.searchsorted(self.x, lo, side="left")
        j = np.searchsorted(self.x, hi, side="right")
        p = self.prefix
        return p[:, i], p[:, j] - p[:, i], p[:, -1:] - p[:, j]


def _force_and_moment(
    dist: _AxialDistribution, law: TwoDomainLaw, kappa: np.ndarray, u: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Axial force (N), its derivative in x_n (N/mm) and moment (N·mm) at curvatures
    kappa > 0 with the neutral axis at x_n = origin + u: exactly the sums over the points of
    sigma w, d(sigma w)/dx_n and -sigma (x - x_n) w for sigma = E2 eps + (E1-E2) clip(eps)."""
    e2, ey = law.plateau_modulus, law.yield_strain
    d = law.youngs_modulus - e2
    half = ey / kappa  # elastic half-band, mm
    left, band, right = dist.bands(u - half, u + half)
    total = dist.prefix[:, -1:]

    def first(s: np.ndarray) -> np.ndarray:  # sum of (x - x_n) w
        return s[1] - u * s[0]

    def second(s: np.ndarray) -> np.ndarray:  # sum of (x - x_n)^2 w
        return s[2] - 2.0 * u * s[1] + u * u * s[0]

    force = -e2 * kappa * first(total) + d * (ey * (left[0] - right[0]) - kappa * first(band))
    slope = kappa * (e2 * total[0] + d * band[0])
    moment = e2 * kappa * second(total) + d * (
        kappa * second(band) - ey * first(left) + ey * first(right)
    )
    return force, slope, moment


def _solve(
    dist: _AxialDistribution, section: NotchSection, law: TwoDomainLaw, kappa: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Neutral axis x_n (mm, from sum sigma w = 0) and moment (N·mm) at every kappa >= 0.

    The force is piecewise linear and non-decreasing in x_n: Newton steps kept inside the
    bracket [min x, max x] (else bisection) end in a few iterations. A bracket that shrinks
    to round-off also ends the search: with E2 = 0 and every point yielded the force is a
    step function of x_n and the step is the best balance there is.
    """
    k = np.maximum(kappa, np.finfo(float).tiny)
    u = np.zeros_like(k)
    lo = np.full_like(k, dist.x[0])
    hi = np.full_like(k, dist.x[-1])
    scale = 1e-13 * np.abs(law.stress(k * section.extreme_fibre)) * section.area
    collapsed = 1e-13 * (dist.x[-1] - dist.x[0])
    for _ in range(200):
        force, slope, moment = _force_and_moment(dist, law, k, u)
        done = (np.abs(force) <= scale) | (hi - lo <= collapsed)
        if done.all():
            return dist.origin + u, np.where(kappa > 0.0, moment, 0.0)
        lo = np.where(force < 0.0, u, lo)
        hi = np.where(force > 0.0, u, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = u - force / slope
        u = np.where(done, u, np.where((step > lo) & (step < hi), step, 0.5 * (lo + hi)))
    raise RuntimeError("neutral axis did not converge")  # pragma: no cover - bracketed


def _tabulate(
    section: NotchSection, law: TwoDomainLaw, kappa_y: float, kappa_max: float, samples: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(kappa, neutral_x, moment) on `samples` points adapted to the inverse.

    Start from the linear + geometric grid, then split, round by round, the intervals where
    interpolating kappa(M) misses the midpoint most, until the table has `samples` points.
    """
    dist = _AxialDistribution.of(section)
    kappa = _curvature_grid(kappa_y, kappa_max, max(3, samples // 4))
    neutral, moment = _solve(dist, section, law, kappa)
    while kappa.size < samples:
        mid = 0.5 * (kappa[:-1] + kappa[1:])
        mid_neutral, mid_moment = _solve(dist, section, law, mid)
        miss = np.abs(np.interp(mid_moment, moment, kappa) - mid) / mid
        take = np.sort(np.argsort(miss)[-min(samples - kappa.size, max(1, mid.size // 4)) :])
        kappa = np.insert(kappa, take + 1, mid[take])
        neutral = np.insert(neutral, take + 1, mid_neutral[take])
        moment = np.insert(moment, take + 1, mid_moment[take])
    return kappa, neutral, moment


def moment_curvature(
    section: NotchSection,
    law: TwoDomainLaw,
    kappa_max: float | None = None,
    samples: int = 241,
) -> MomentCurvature:
    """Tabulate M(kappa) on [0, kappa_max] (1/mm) by quadrature over the section's points.

    Default kappa_max = 1.25 / r_t, a quarter beyond plain-notch closure. `samples` table
    points (>= 3). Linear laws are tabulated as E1 I kappa exactly. Cached per arguments.
    """
    if kappa_max is None:
        kappa_max = 1.25 / section.contact_radius
    return _moment_curvature(section, law, float(kappa_max), int(samples))


@lru_cache(maxsize=256)
def _moment_curvature(
    section: NotchSection, law: TwoDomainLaw, kappa_max: float, samples: int
) -> MomentCurvature:
    if not (math.isfinite(kappa_max) and kappa_max > 0.0):
        raise ValueError(f"kappa_max: {kappa_max!r} must be a finite number > 0 1/mm")
    if samples < 3:
        raise ValueError(f"samples: {samples!r} must be >= 3")
    kappa_y = law.yield_strain / section.extreme_fibre
    if law.is_linear or not kappa_y < kappa_max:
        kappa = np.linspace(0.0, kappa_max, samples)
        neutral = np.full(kappa.shape, section.neutral_x)
        moment = law.youngs_modulus * section.i_bend * kappa
    else:
        kappa, neutral, moment = _tabulate(section, law, kappa_y, kappa_max, samples)
        steps = np.diff(moment)
        floor = RESIDUAL_STIFFNESS * law.youngs_modulus * section.i_bend * np.diff(kappa)
        if np.any(steps < floor):
            moment = np.concatenate([[0.0], np.cumsum(np.maximum(steps, floor))])
    return MomentCurvature(section, law, kappa, moment, neutral, kappa_y)
