"""Notch cross-sections (docs/model.md §2, §4): closed-form properties, quadrature points, closure.
Pure numpy geometry of one section; no material law, no bending chain, no mesh or UI imports.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from notchtube.solvers.design import Design

PATTERNS = ("bilateral", "unilateral")
"""Notch patterns `notch_section` accepts ("tube" comes from `tube_section`)."""
WALLS = ("radial", "parallel")
"""Cut-wall models: radial planes (laser perpendicular to the surface) or one direction."""


@dataclass(frozen=True, eq=False)
class NotchSection:
    """Properties of one notch cross-section, in tube-axis coordinates (x, y), mm.

    Equality and hashing use the defining inputs (pattern, walls, radii, depth, quadrature),
    so a section can key caches; every other field is derived from them.
    """

    pattern: str
    """"bilateral", "unilateral" or "tube" (the uncut annulus)."""
    walls: str
    """"radial" or "parallel" ("radial" for the tube, where it has no meaning)."""
    outer_radius: float
    """r_o, mm."""
    inner_radius: float
    """r_i, mm."""
    depth: float
    """Notch depth, mm: d per side (bilateral), g from the +x surface (unilateral), 0 (tube)."""
    area: float
    """Whole section area, mm^2 (both beams for bilateral)."""
    neutral_x: float
    """x_n, mm: elastic neutral axis (centroid) rel. the tube axis; docs/model.md ȳ = -x_n."""
    i_bend: float
    """I_y,tot, mm^4: second moment about the neutral axis for bending in the x-z plane."""
    i_transverse: float
    """I_x,tot, mm^4: second moment about the x axis through the tube centre (integral y^2)."""
    beam_area: float
    """A_b, mm^2: one beam (bilateral), the spine (unilateral), the area (tube)."""
    beam_centroid: float
    """ȳ_b, mm: |y| of one beam's centroid (bilateral); 0 otherwise."""
    beam_i_soft: float
    """I_y,b, mm^4: one beam about the y axis through the tube centre (bilateral); else i_bend."""
    half_angle: float
    """rad: alpha (bilateral; parallel walls: asin(c/r_o)), phi/2 (unilateral), pi/2 (tube)."""
    corners: np.ndarray
    """(8, 2) mm: A, B, C, D of the +y beam, then A'-D' of the -y beam (`notch_section`)."""
    contact_radius: float
    """r_t = r_o - x_n, mm: distance from the neutral axis to where the notch faces touch."""
    extreme_fibre: float
    """c_max, mm: max |x - x_n| over the section."""
    points: np.ndarray
    """(K, 2) mm: quadrature points (x, y) in tube-axis coordinates."""
    weights: np.ndarray
    """(K,) mm^2: quadrature area weights (sum = area)."""
    quadrature: int = 24
    """Gauss-Legendre nodes per direction (radius and angle) in every polar piece."""

    @property
    def key(self) -> tuple[str, str, float, float, float, int]:
        """The defining inputs; equal keys mean identical sections."""
        return (
            self.pattern,
            self.walls,
            self.outer_radius,
            self.inner_radius,
            self.depth,
            self.quadrature,
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, NotchSection):
            return NotImplemented
        return self.key == other.key

    def __hash__(self) -> int:
        return hash(self.key)

    def closure_angle(self, width: float, stop_gap: float = 0.0) -> float:
        """Notch angle at contact, rad: h / r_t for a plain notch, s / r_t with a stop gap s.

        `width` h and `stop_gap` s in mm; s = 0 means a plain notch, otherwise 0 < s <= h.
        """
        return notch_closure_angle(width, stop_gap, self.contact_radius)

    def closure_strain(
        self, width: float = 1.0, stop_gap: float = 0.0, rest_angle: float = 0.0
    ) -> float:
        """Extreme-fibre strain when the notch closes: `bending_strain` at the closure
        angle (docs/model.md §4). A plain notch from straight gives c_max / r_t, whatever its
        width h (mm); a stop gap s (mm) scales it by s / h; a rest angle (rad) moves it.
        For the uncut tube it is 1 (a tube has no gap that closes).
        """
        closed = self.closure_angle(width, stop_gap)
        return float(bending_strain(closed, rest_angle, width, self.extreme_fibre))


# ----------------------------------------------------------------------------------------
# Cut geometry (docs/model.md §2, §2.4): wall offsets and angles, beam width at the ID, and the
# depth range validation allows. The one copy: design validation, the optimiser's bounds,
# the closed forms and geometry/notchcut.py all call these.
# ----------------------------------------------------------------------------------------


def cut_offset(outer_radius: float, depth: float) -> float:
    """x of the cut wall nearest the section's material (parallel walls), mm.

    Bilateral: c = r_o - d (the cuts are |x| >= c); unilateral: -d' = r_o - g (the cut is
    x >= r_o - g, d' = g - r_o as in docs/model.md §2.2). For radial walls it is where the cut
    walls meet the outer surface projected on x.
    """
    return outer_radius - depth


def beam_half_angle(outer_radius: float, depth: float, pattern: str, walls: str) -> float:
    """rad, polar half-angle of each beam (bilateral, about ±y) or of the spine
    (unilateral, about -x) at the outer surface.

    Bilateral: sin alpha = 1 - d/r_o (both wall types: a radial wall through the outer
    corner at x = r_o - d). Unilateral: cos(phi/2) = (g - r_o)/r_o (both wall types).
    """
    r_o = outer_radius
    if pattern == "bilateral":
        return math.asin(max(-1.0, min(1.0, 1.0 - depth / r_o)))
    return math.acos(max(-1.0, min(1.0, (depth - r_o) / r_o)))


def window_half_angle(outer_radius: float, depth: float, pattern: str, walls: str) -> float:
    """rad, half the polar angle each cut window spans on the outer surface (centred on +x,
    and on -x for bilateral): pi/2 - alpha (bilateral) or pi - phi/2 (unilateral)."""
    half = beam_half_angle(outer_radius, depth, pattern, walls)
    return (0.5 * math.pi if pattern == "bilateral" else math.pi) - half


def beam_width_at_id(
    outer_radius: float, inner_radius: float, depth: float, pattern: str, walls: str
) -> float:
    """mm, width of the narrowest beam (bilateral) or of the spine (unilateral) measured
    across it at the inner diameter; 0 when the spine does not reach the bore.

    Bilateral radial 2 r_i sin alpha; bilateral parallel 2 min(c, r_i); unilateral radial
    2 r_i sin(phi/2); unilateral parallel the chord 2 sqrt(r_i^2 - d'^2) of the bore at the
    cut plane, and for both unilateral walls at most the spine's depth 2 r_o - g on -x
    (docs/model.md §2.4: "g < 2 r_o - minimum spine").
    """
    r_o, r_i = outer_radius, inner_radius
    if pattern == "bilateral":
        if walls == "radial":
            return 2.0 * r_i * (1.0 - depth / r_o)
        return 2.0 * min(r_o - depth, r_i)
    spine = 2.0 * r_o - depth
    if walls == "radial":
        return min(2.0 * r_i * math.sin(beam_half_angle(r_o, depth, pattern, walls)), spine)
    offset = depth - r_o
    chord = 2.0 * math.sqrt(r_i * r_i - offset * offset) if abs(offset) < r_i else 0.0
    return min(chord, spine)


def depth_range(
    outer_radius: float, inner_radius: float, pattern: str, walls: str, min_beam_width: float
) -> tuple[float, float]:
    """(lowest, deepest) depth, mm: a valid depth is > lowest and <= deepest.

    lowest: 0 (bilateral) or the wall r_o - r_i (unilateral: the cut must open the bore).
    deepest: the depth at which `beam_width_at_id` falls to `min_beam_width` (mm); it is
    below r_o (bilateral) and keeps the unilateral parallel cut inside the bore, so the
    spine always crosses the mid-wall radius (the open-arc torsion model needs it). When
    no depth leaves the minimum width, deepest <= lowest.
    """
    r_o, r_i, w = outer_radius, inner_radius, min_beam_width
    half = 0.5 * w
    lowest = 0.0 if pattern == "bilateral" else r_o - r_i
    if half >= r_i:  # no beam at the ID can be that wide
        return lowest, lowest
    if pattern == "bilateral":
        return lowest, (r_o * (1.0 - half / r_i) if walls == "radial" else r_o - half)
    if walls == "radial":  # 2 r_i sin(phi/2) = w with cos(phi/2) = (g - r_o) / r_o
        chord_limit = r_o + r_o * math.sqrt(1.0 - (half / r_i) ** 2)
    else:  # 2 sqrt(r_i^2 - d'^2) = w
        chord_limit = r_o + math.sqrt(r_i * r_i - half * half)
    return lowest, min(chord_limit, 2.0 * r_o - w)


def bending_strain(angle: Any, rest_angle: Any, width: Any, extreme_fibre: Any) -> Any:
    """Extreme-fibre bending strain of notches at angle theta (rad): |theta - theta_rest|
    c_max / h. The notch turns by theta - theta_rest about its neutral axis over its width
    h (mm), so its curvature is (theta - theta_rest) / h and the fibre c_max (mm) from the
    neutral axis strains by that times c_max (docs/model.md §2.2, §4). Arrays broadcast.

    The one formula of the actuation strain (solvers/bending.py `State.strains`, shown on
    the review mesh) and the closure strain (stress check, optimiser).
    """
    return np.abs(angle - rest_angle) / width * extreme_fibre


def tube_second_moment(outer_radius: float, inner_radius: float) -> float:
    """I = pi (r_o^4 - r_i^4) / 4, mm^4: second moment of area of the uncut tube about a
    diameter (radii in mm)."""
    return 0.25 * math.pi * (outer_radius**4 - inner_radius**4)


def notch_closure_angle(width: float, stop_gap: float, contact_radius: float) -> float:
    """Notch angle at contact, rad: h / r_t for a plain notch (stop_gap 0), s / r_t with a
    stop gap s (docs/model.md §4); width h, stop_gap s and contact_radius r_t in mm, 0 < s <= h."""
    if not width > 0.0:
        raise ValueError(f"width: {width!r} must be > 0 mm")
    if not 0.0 <= stop_gap <= width:
        raise ValueError(f"stop_gap: {stop_gap!r} must be 0 or in (0, width {width:g}] mm")
    gap = stop_gap if stop_gap > 0.0 else width
    return gap / contact_radius


# ----------------------------------------------------------------------------------------
# Closed forms (docs/model.md §2). Each returns the region's properties about the tube centre.
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Shape:
    area: float
    """mm^2."""
    centroid_x: float
    """mm, x of the centroid."""
    ixx_centre: float
    """mm^4, integral of x^2 over the section (about the y axis through the tube centre)."""
    iyy_centre: float
    """mm^4, integral of y^2 over the section."""
    beam_area: float
    """mm^2, A_b."""
    beam_centroid: float
    """mm, ȳ_b."""
    beam_i_soft: float | None
    """mm^4, I_y,b; None for "the same as i_bend" (known only after the neutral-axis shift)."""
    half_angle: float
    """rad."""
    corners: np.ndarray
    """(8, 2) mm."""
    x_min: float
    """mm, smallest x of the section."""
    x_max: float
    """mm, largest x of the section."""


def _sector(r_o: float, r_i: float, half_angle: float) -> tuple[float, float, float, float]:
    """Annular sector of half-angle a: (area, centroid distance, I along, I across) about
    the centre; "along" integrates the coordinate on the symmetry axis squared (r^4 (2a +
    sin 2a)/8), "across" the perpendicular one (r^4 (2a - sin 2a)/8)."""
    a = half_angle
    area = a * (r_o**2 - r_i**2)
    centroid = 2.0 * (r_o**3 - r_i**3) * math.sin(a) / (3.0 * area)
    quartic = r_o**4 - r_i**4
    along = quartic * (2.0 * a + math.sin(2.0 * a)) / 8.0
    across = quartic * (2.0 * a - math.sin(2.0 * a)) / 8.0
    return area, centroid, along, across


def _strip_area(r: float, k: float) -> float:
    """F_A(r, k): area of the half disc y > 0 of radius r within |x| <= k (k <= r)."""
    return k * math.sqrt(r * r - k * k) + r * r * math.asin(k / r)


def _strip_ixx(r: float, k: float) -> float:
    """G(r, k): integral of x^2 over that region."""
    root = math.sqrt(r * r - k * k)
    return 0.25 * (k * (2.0 * k * k - r * r) * root + r**4 * math.asin(k / r))


def _strip_iyy(r: float, k: float) -> float:
    """H(r, k): integral of y^2 over that region."""
    root = math.sqrt(r * r - k * k)
    return (k * (5.0 * r * r - 2.0 * k * k) * root + 3.0 * r**4 * math.asin(k / r)) / 12.0


def _strip_first_moment(r: float, k: float) -> float:
    """Integral of y over that region: r^2 k - k^3 / 3."""
    return r * r * k - k**3 / 3.0


def _segment(r: float, offset: float) -> tuple[float, float, float, float]:
    """Disc segment {x <= -offset} of radius r (York, docs/model.md §2.2, with d' = offset).

    Returns (area, first moment of -x, integral x^2, integral y^2) about the centre; the
    segment angle phi = 2 acos(d'/r) is clipped to [0, 2 pi] (line outside the disc)."""
    phi = 2.0 * math.acos(min(1.0, max(-1.0, offset / r)))
    half = 0.5 * phi
    area = r * r * (phi - math.sin(phi)) / 2.0
    first = 2.0 * r**3 * math.sin(half) ** 3 / 3.0  # = area * 4 r sin^3(phi/2) / (3(phi - sin phi))
    ixx = r**4 * (phi - math.sin(phi) + 2.0 * math.sin(phi) * math.sin(half) ** 2) / 8.0
    iyy = r**4 * ((phi - math.sin(phi)) / 8.0 - math.cos(half) * math.sin(half) ** 3 / 6.0)
    return area, first, ixx, iyy


def _mirror(four: list[tuple[float, float]]) -> np.ndarray:
    """Corners A-D of the +y beam followed by their mirror images in y (A'-D')."""
    upper = np.array(four, dtype=float)
    return np.vstack([upper, upper * np.array([1.0, -1.0])])


def _bilateral_radial(r_o: float, r_i: float, depth: float) -> _Shape:
    alpha = beam_half_angle(r_o, depth, "bilateral", "radial")
    a_b, y_b, along, across = _sector(r_o, r_i, alpha)
    s, c = math.sin(alpha), math.cos(alpha)
    return _Shape(
        area=2.0 * a_b,
        centroid_x=0.0,
        ixx_centre=2.0 * across,
        iyy_centre=2.0 * along,
        beam_area=a_b,
        beam_centroid=y_b,
        beam_i_soft=across,
        half_angle=alpha,
        corners=_mirror(
            [(r_o * s, r_o * c), (-r_o * s, r_o * c), (r_i * s, r_i * c), (-r_i * s, r_i * c)]
        ),
        x_min=-r_o * s,
        x_max=r_o * s,
    )


def _bilateral_parallel(r_o: float, r_i: float, depth: float) -> _Shape:
    c = cut_offset(r_o, depth)
    c_i = min(c, r_i)
    a_b = _strip_area(r_o, c) - _strip_area(r_i, c_i)
    i_soft = _strip_ixx(r_o, c) - _strip_ixx(r_i, c_i)
    y_o, y_i = math.sqrt(r_o * r_o - c * c), math.sqrt(max(r_i * r_i - c * c, 0.0))
    return _Shape(
        area=2.0 * a_b,
        centroid_x=0.0,
        ixx_centre=2.0 * i_soft,
        iyy_centre=2.0 * (_strip_iyy(r_o, c) - _strip_iyy(r_i, c_i)),
        beam_area=a_b,
        beam_centroid=(_strip_first_moment(r_o, c) - _strip_first_moment(r_i, c_i)) / a_b,
        beam_i_soft=i_soft,
        half_angle=beam_half_angle(r_o, depth, "bilateral", "parallel"),
        corners=_mirror([(c, y_o), (-c, y_o), (c, y_i), (-c, y_i)]),
        x_min=-c,
        x_max=c,
    )


def _unilateral_radial(r_o: float, r_i: float, depth: float) -> _Shape:
    beta = beam_half_angle(r_o, depth, "unilateral", "radial")
    area, dist, along, across = _sector(r_o, r_i, beta)
    s, c = math.sin(beta), math.cos(beta)
    spine = [(-r_o * c, r_o * s), (-r_o * c, -r_o * s), (-r_i * c, r_i * s), (-r_i * c, -r_i * s)]
    return _Shape(
        area=area,
        centroid_x=-dist,
        ixx_centre=along,
        iyy_centre=across,
        beam_area=area,
        beam_centroid=0.0,
        beam_i_soft=None,
        half_angle=beta,
        corners=np.array(spine + spine, dtype=float),
        x_min=-r_o,
        x_max=max(-r_o * c, -r_i * c),
    )


def _unilateral_parallel(r_o: float, r_i: float, depth: float) -> _Shape:
    offset = -cut_offset(r_o, depth)  # d': the cut plane is x = -d'
    a_o, q_o, ixx_o, iyy_o = _segment(r_o, offset)
    a_i, q_i, ixx_i, iyy_i = _segment(r_i, offset)
    area = a_o - a_i
    y_o, y_i = math.sqrt(r_o * r_o - offset**2), math.sqrt(max(r_i * r_i - offset**2, 0.0))
    spine = [(-offset, y_o), (-offset, -y_o), (-offset, y_i), (-offset, -y_i)]
    return _Shape(
        area=area,
        centroid_x=-(q_o - q_i) / area,
        ixx_centre=ixx_o - ixx_i,
        iyy_centre=iyy_o - iyy_i,
        beam_area=area,
        beam_centroid=0.0,
        beam_i_soft=None,
        half_angle=beam_half_angle(r_o, depth, "unilateral", "parallel"),
        corners=np.array(spine + spine, dtype=float),
        x_min=-r_o,
        x_max=-offset,
    )


_CLOSED_FORMS = {
    ("bilateral", "radial"): _bilateral_radial,
    ("bilateral", "parallel"): _bilateral_parallel,
    ("unilateral", "radial"): _unilateral_radial,
    ("unilateral", "parallel"): _unilateral_parallel,
}


# ----------------------------------------------------------------------------------------
# Quadrature: polar Gauss-Legendre over the y >= 0 half, mirrored to y < 0. Each piece is an
# angular interval on which the radial limits are smooth: circles r_i, r_o, or the cut
# lines x = x_lo, x = x_hi (r = x_line / cos theta).
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Region:
    """Annulus ∩ {x_lo <= x <= x_hi}, restricted in y >= 0 to the angles in `intervals`."""

    x_lo: float
    x_hi: float
    intervals: tuple[tuple[float, float], ...]


def _radial_limits(
    theta: np.ndarray, r_o: float, r_i: float, x_lo: float, x_hi: float
) -> tuple[np.ndarray, np.ndarray]:
    """Radial range [r_lo, r_hi] of annulus ∩ {x_lo <= r cos theta <= x_hi}, mm."""
    cos = np.cos(theta)
    lo = np.full_like(theta, r_i)
    hi = np.full_like(theta, r_o)
    pos, neg = cos > 0.0, cos < 0.0
    safe = np.where(cos == 0.0, 1.0, cos)
    if math.isfinite(x_hi):  # r cos <= x_hi
        hi = np.where(pos, np.minimum(hi, x_hi / safe), hi)
        lo = np.where(neg, np.maximum(lo, x_hi / safe), lo)
    if math.isfinite(x_lo):  # r cos >= x_lo
        lo = np.where(pos, np.maximum(lo, x_lo / safe), lo)
        hi = np.where(neg, np.minimum(hi, x_lo / safe), hi)
    return lo, np.maximum(hi, lo)


def _strip_region(r_o: float, r_i: float, x_lo: float, x_hi: float) -> _Region:
    """Split [0, pi] into smooth pieces wherever a cut line meets a circle, and at pi/2
    (the symmetry axis, as for sectors: finer resolution in x for yielding stress fields)."""
    breaks = {0.0, 0.5 * math.pi, math.pi}
    for line in (x_lo, x_hi):
        if math.isfinite(line):
            breaks.update(math.acos(line / r) for r in (r_i, r_o) if abs(line) < r)
    edges = sorted(breaks)
    intervals = []
    for a, b in itertools.pairwise(edges):
        lo, hi = _radial_limits(np.array([0.5 * (a + b)]), r_o, r_i, x_lo, x_hi)
        if b - a > 1e-15 and hi[0] > lo[0]:
            intervals.append((a, b))
    return _Region(x_lo, x_hi, tuple(intervals))


def _region(pattern: str, walls: str, r_o: float, r_i: float, shape: _Shape) -> _Region:
    inf = math.inf
    if pattern == "tube":
        return _strip_region(r_o, r_i, -inf, inf)
    if walls == "parallel":
        if pattern == "bilateral":
            return _strip_region(r_o, r_i, shape.x_min, shape.x_max)
        return _strip_region(r_o, r_i, -inf, shape.x_max)
    # Sectors are split at their symmetry axis: it doubles the resolution in x, which is
    # what a yielding (kinked) stress field needs.
    a, axis = shape.half_angle, (0.5 * math.pi if pattern == "bilateral" else math.pi)
    halves = ((axis - a, axis), (axis, axis + a)) if pattern == "bilateral" else ((axis - a, axis),)
    return _Region(-inf, inf, halves)


@functools.lru_cache(maxsize=16)
def _gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1] (cached: numpy recomputes them)."""
    nodes, weights = np.polynomial.legendre.leggauss(n)
    nodes.flags.writeable = False
    weights.flags.writeable = False
    return nodes, weights


def _quadrature(region: _Region, r_o: float, r_i: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Tensor Gauss-Legendre points (K, 2) and weights (K,) of the region, mm and mm^2."""
    nodes, gauss = _gauss_legendre(n)
    xs, ys, ws = [], [], []
    for a, b in region.intervals:
        theta = 0.5 * (b - a) * nodes + 0.5 * (a + b)
        r_lo, r_hi = _radial_limits(theta, r_o, r_i, region.x_lo, region.x_hi)
        half = 0.5 * (r_hi - r_lo)[:, None]
        r = half * nodes[None, :] + 0.5 * (r_hi + r_lo)[:, None]
        w = (0.5 * (b - a) * gauss)[:, None] * half * gauss[None, :] * r
        xs.append(r * np.cos(theta)[:, None])
        ys.append(r * np.sin(theta)[:, None])
        ws.append(w)
    x = np.concatenate([v.ravel() for v in xs])
    y = np.concatenate([v.ravel() for v in ys])
    w = np.concatenate([v.ravel() for v in ws])
    points = np.column_stack([np.concatenate([x, x]), np.concatenate([y, -y])])
    return points, np.concatenate([w, w])


# ----------------------------------------------------------------------------------------
# Public constructors
# ----------------------------------------------------------------------------------------


def _check_radii(outer_radius: float, inner_radius: float, quadrature: int) -> None:
    if not (math.isfinite(outer_radius) and math.isfinite(inner_radius)):
        raise ValueError("outer_radius/inner_radius: must be finite numbers")
    if not 0.0 < inner_radius < outer_radius:
        raise ValueError(
            f"inner_radius: {inner_radius!r} must be > 0 and < outer_radius {outer_radius!r} mm"
        )
    if isinstance(quadrature, bool) or not isinstance(quadrature, int) or quadrature < 2:
        raise ValueError(f"quadrature: {quadrature!r} must be a whole number >= 2")


def _check_depth(outer_radius: float, depth: float, pattern: str, walls: str) -> None:
    if pattern not in PATTERNS:
        raise ValueError(f"pattern: {pattern!r} must be one of {PATTERNS} (tube: tube_section)")
    if walls not in WALLS:
        raise ValueError(f"walls: {walls!r} must be one of {WALLS}")
    if pattern == "bilateral" and not 0.0 <= depth < outer_radius:
        raise ValueError(f"depth: {depth!r} must be in [0, outer radius {outer_radius:g}) mm")
    if pattern == "unilateral" and not 0.0 < depth < 2.0 * outer_radius:
        raise ValueError(f"depth: {depth!r} must be in (0, outer diameter {2 * outer_radius:g}) mm")


def _build(
    pattern: str, walls: str, r_o: float, r_i: float, depth: float, shape: _Shape, n: int
) -> NotchSection:
    x_n = shape.centroid_x
    points, weights = _quadrature(_region(pattern, walls, r_o, r_i, shape), r_o, r_i, n)
    for array in (points, weights, shape.corners):
        array.setflags(write=False)
    i_bend = shape.ixx_centre - shape.area * x_n * x_n
    return NotchSection(
        pattern=pattern,
        walls=walls,
        outer_radius=r_o,
        inner_radius=r_i,
        depth=depth,
        area=shape.area,
        neutral_x=x_n,
        i_bend=i_bend,
        i_transverse=shape.iyy_centre,
        beam_area=shape.beam_area,
        beam_centroid=shape.beam_centroid,
        beam_i_soft=i_bend if shape.beam_i_soft is None else shape.beam_i_soft,
        half_angle=shape.half_angle,
        corners=shape.corners,
        contact_radius=r_o - x_n,
        extreme_fibre=max(shape.x_max - x_n, x_n - shape.x_min),
        points=points,
        weights=weights,
        quadrature=n,
    )


@lru_cache(maxsize=4096)
def contact_radius(
    outer_radius: float, inner_radius: float, depth: float, pattern: str, walls: str = "radial"
) -> float:
    """r_t = r_o - x_n, mm: where the faces of a notch of `depth` (mm) touch, measured from
    the section's neutral axis; the closed form only (no quadrature), for validation."""
    r_o, r_i, depth = float(outer_radius), float(inner_radius), float(depth)
    _check_radii(r_o, r_i, 24)
    _check_depth(r_o, depth, pattern, walls)
    return r_o - _CLOSED_FORMS[(pattern, walls)](r_o, r_i, depth).centroid_x


@lru_cache(maxsize=1024)
def notch_section(
    outer_radius: float,
    inner_radius: float,
    depth: float,
    pattern: str,
    walls: str = "radial",
    quadrature: int = 24,
) -> NotchSection:
    """Section of one notch (docs/model.md §2); radii and depth in mm.

    Bilateral: `depth` d per side, 0 <= d < r_o (d = 0 is the uncut limit, two half
    annuli). Radial walls give two annular sectors of half-angle alpha, sin alpha = 1 - d/r_o;
    parallel walls give annulus ∩ {|x| <= r_o - d}. Unilateral: `depth` g from the +x
    surface, 0 < g < 2 r_o; radial walls give an annular sector on -x of half-angle phi/2,
    cos(phi/2) = (g - r_o)/r_o; parallel walls give annulus ∩ {x <= r_o - g}.

    Corners: bilateral A, B = outer ends of the +y beam's cut faces at +x, -x; C, D = their
    inner ends (at the ID, or at y = 0 of the cut face when the cut misses the lumen);
    then the mirrored -y beam. Unilateral: the spine's outer ends at +y, -y, then the inner
    ends likewise, the four repeated.

    `quadrature` Gauss nodes per direction in every smooth polar piece. Results are cached.
    """
    r_o, r_i, depth = float(outer_radius), float(inner_radius), float(depth)
    _check_radii(r_o, r_i, quadrature)
    _check_depth(r_o, depth, pattern, walls)
    shape = _CLOSED_FORMS[(pattern, walls)](r_o, r_i, depth)
    return _build(pattern, walls, r_o, r_i, depth, shape, quadrature)


@lru_cache(maxsize=64)
def tube_section(outer_radius: float, inner_radius: float, quadrature: int = 24) -> NotchSection:
    """The uncut annulus (radii in mm), pattern "tube"; cached.

    Corners: (±r_o, 0), (±r_i, 0), then (0, ±r_o), (0, ±r_i).
    """
    r_o, r_i = float(outer_radius), float(inner_radius)
    _check_radii(r_o, r_i, quadrature)
    area = math.pi * (r_o**2 - r_i**2)
    inertia = tube_second_moment(r_o, r_i)
    on_x = [(r_o, 0.0), (-r_o, 0.0), (r_i, 0.0), (-r_i, 0.0)]
    shape = _Shape(
        area=area,
        centroid_x=0.0,
        ixx_centre=inertia,
        iyy_centre=inertia,
        beam_area=area,
        beam_centroid=0.0,
        beam_i_soft=None,
        half_angle=0.5 * math.pi,
        corners=np.array(on_x + [(y, x) for x, y in on_x]),
        x_min=-r_o,
        x_max=r_o,
    )
    return _build("tube", "radial", r_o, r_i, 0.0, shape, quadrature)


def section_for(design: Design, depth: float) -> NotchSection:
    """Section of a notch of `depth` (mm) cut in the design's tube with its pattern and walls.

    Cached through `notch_section` on the hashable inputs (radii, depth, pattern, walls).
    """
    tube, notches = design.tube, design.notches
    return notch_section(
        tube.outer_radius, tube.inner_radius, float(depth), notches.pattern, notches.walls
    )
