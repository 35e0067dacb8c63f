"""Gripper-cable path through the bent lumen: tangent points, wrap, Capstan, moments.

The cable runs on the shortest path from the centred actuator B (below the base) to the
anchor A (beyond the tip), wrapping on the concave wall when the chord A-B leaves the
lumen. Pure numpy; no mesh or UI imports.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from notchtube.solvers.chain import Chain
from notchtube.solvers.statics import force_moment


def _unit(v: np.ndarray) -> np.ndarray:
    norm = float(np.hypot(v[0], v[1]))
    return v / norm if norm > 0.0 else np.array([0.0, -1.0])


@dataclass(frozen=True)
class WallPoint:
    """A point of the concave wall curve W(s): piece index, fraction, position, heading."""

    piece: int
    """Index of the chain piece (odd = notch)."""
    fraction: float
    """Position within the piece, 0 ... 1."""
    point: np.ndarray
    """(x, z) mm."""
    heading: float
    """rad, tangent direction (rotation about y)."""

    @property
    def s(self) -> float:
        """Monotone path parameter along the segment (piece + fraction)."""
        return self.piece + self.fraction


@dataclass(frozen=True)
class CablePath:
    """Shortest gripper-cable path and its tension (loading: cable pulled proximally)."""

    anchor: np.ndarray
    """(x, z) mm, anchor A at the gripper (on the axis, e_A beyond the tip)."""
    actuator: np.ndarray
    """(x, z) mm, actuator B (on the axis, L_B below the base)."""
    tension: float
    """F_g, N at the actuator."""
    friction: float
    """mu of the cable on the wall."""
    wall_offset: float
    """r_w, mm: cable centreline offset from the tube axis when on the wall."""
    proximal: WallPoint | None
    """Proximal tangent point (None when the cable does not wrap)."""
    distal: WallPoint | None
    """Distal tangent point (None when the cable does not wrap)."""
    chain: Chain

    @property
    def wrapped(self) -> bool:
        """True when the cable bears on the concave wall."""
        return self.proximal is not None

    @property
    def wrap_angle(self) -> float:
        """rad, angle the cable turns while on the wall (>= 0: the Capstan loss only ever
        lowers the tension along the wrap, whichever way the segment bends)."""
        if self.proximal is None or self.distal is None:
            return 0.0
        return abs(self.distal.heading - self.proximal.heading)

    @property
    def tip_tension(self) -> float:
        """N, tension at the anchor after the Capstan loss on the wrap."""
        return self.tension * math.exp(-self.friction * self.wrap_angle)

    def moments(self, mid: np.ndarray) -> np.ndarray:
        """Bending moment (N mm, positive towards +x) the cable adds at each notch middle
        `mid` (N, 2): the cut cable's pull on the distal body, docs/model.md §6."""
        if self.proximal is None or self.distal is None:
            return force_moment(self.anchor, self.tension * _unit(self.actuator - self.anchor), mid)
        chain = self.chain
        n = len(mid)
        # Notch j's middle sits at path parameter 2j + 1.5 (0-based j).
        first_inside = min(max(math.ceil((self.proximal.s - 1.5) / 2.0), 0), n)
        first_distal = min(max(math.ceil((self.distal.s - 1.5) / 2.0), 0), n)
        if self.proximal.s == 2 * first_inside + 1.5:
            first_inside += 1  # a middle exactly at the tangent point is proximal
        first_inside = min(first_inside, first_distal)
        out = np.empty(n)
        if first_inside:
            force = self.tension * _unit(self.actuator - self.proximal.point)
            out[:first_inside] = force_moment(self.actuator, force, mid[:first_inside])
        if first_distal < n:
            force = self.tip_tension * _unit(self.distal.point - self.anchor)
            out[first_distal:] = force_moment(self.anchor, force, mid[first_distal:])
        if first_distal > first_inside:
            inside = slice(2 * first_inside + 1, 2 * first_distal + 1, 2)
            wrap = np.abs(
                chain.headings[inside] + 0.5 * chain.angles[inside] - self.proximal.heading
            )
            arm = self.wall_offset - chain.neutral_x[inside]
            out[first_inside:first_distal] = self.tension * np.exp(-self.friction * wrap) * arm
        return out

    def points(self, samples_per_notch: int = 6) -> np.ndarray:
        """(K, 3) mm polyline B -> wall -> A in the segment frame (for drawing)."""
        pts = [self.actuator]
        if self.wrapped:
            assert self.proximal is not None and self.distal is not None
            s = _wall_samples(self.chain, self.proximal.s, self.distal.s, samples_per_notch)
            pieces = np.minimum(np.floor(s).astype(int), len(self.chain.lengths) - 1)
            frac = s - pieces
            wall = self.chain.map_local(
                pieces, np.full(len(s), self.wall_offset), frac * self.chain.lengths[pieces]
            )
            pts.extend(wall)
        pts.append(self.anchor)
        xz = np.array(pts)
        return np.column_stack([xz[:, 0], np.zeros(len(xz)), xz[:, 1]])

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly summary of the path."""
        return {
            "wrapped": self.wrapped,
            "wrap_angle_deg": math.degrees(self.wrap_angle),
            "tension_n": self.tension,
            "tip_tension_n": self.tip_tension,
            "proximal_tangent_mm": None
            if self.proximal is None
            else [float(self.proximal.point[0]), 0.0, float(self.proximal.point[1])],
            "distal_tangent_mm": None
            if self.distal is None
            else [float(self.distal.point[0]), 0.0, float(self.distal.point[1])],
        }


def _wall_samples(chain: Chain, s0: float, s1: float, per_notch: int) -> np.ndarray:
    """Path parameters from s0 to s1: every piece boundary plus samples inside notches."""
    pieces = np.arange(math.floor(s0), math.floor(s1) + 1)
    notches = pieces[pieces % 2 == 1]
    rings = pieces[pieces % 2 == 0]
    s = np.concatenate(
        (
            [s0],
            (notches[:, None] + np.linspace(0.0, 1.0, per_notch + 1)[None, :]).ravel(),
            rings,
            rings + 1.0,
            [s1],
        )
    )
    s = s[(s >= s0) & (s <= s1)]
    return np.unique(s)


def _tangent_on_arc(
    chain: Chain, piece: int, wall_offset: float, external: np.ndarray, ahead: bool
) -> WallPoint:
    """Tangent point on a notch's wall arc from an external point (closed form).

    `ahead`: the external point lies distal of the tangent point (the anchor A), else
    proximal (the actuator B). Solves t(s) x (P - W(s)) = 0 on that arc exactly: the wall
    of a notch is a circle of radius rho - (r_w - x_n) about the notch's centre of curvature.
    """
    h = float(chain.lengths[piece])
    theta = float(chain.angles[piece])
    head = float(chain.headings[piece])
    origin = complex(chain.points[piece])
    ox, oz = origin.imag, origin.real
    xn = float(chain.neutral_x[piece])
    px, pz = float(external[0]), float(external[1])
    if abs(theta) < 1e-12:
        point = chain.map_local(np.array([piece]), np.array([wall_offset]), np.array([0.5 * h]))
        return WallPoint(piece, 0.5, point[0], head)
    rho = h / theta
    radius = rho - (wall_offset - xn)
    cx = ox + (xn + rho) * math.cos(head)
    cz = oz - (xn + rho) * math.sin(head)
    dx, dz = px - cx, pz - cz
    alpha = math.atan2(dz, -dx)
    spread = math.acos(min(1.0, radius / math.hypot(dx, dz)))
    middle = head + 0.5 * theta
    best: WallPoint | None = None
    best_err = math.inf
    for raw in (alpha + spread, alpha - spread):
        phi = raw + 2.0 * math.pi * round((middle - raw) / (2.0 * math.pi))
        frac = (phi - head) / theta
        wx, wz = cx - radius * math.cos(phi), cz + radius * math.sin(phi)
        along = (px - wx) * math.sin(phi) + (pz - wz) * math.cos(phi)
        if (along > 0.0) != ahead:
            continue
        err = max(0.0, -frac, frac - 1.0)
        if err < best_err:
            best_err = err
            f = min(max(frac, 0.0), 1.0)
            best = WallPoint(piece, f, np.array([wx, wz]), head + f * theta)
    if best is None:  # numerically tangent at an end of the arc
        f = 1.0 if ahead else 0.0
        point = chain.map_local(np.array([piece]), np.array([wall_offset]), np.array([f * h]))
        best = WallPoint(piece, f, point[0], head + f * theta)
    return best


def gripper_cable_path(chain: Chain, design: Any, tension: float) -> CablePath:
    """Shortest path of the gripper cable for the chain's shape (docs/model.md §6).

    Tangent points: a sign-change scan of t(s) x (A - W(s)) (distal) and
    t(s) x (W(s) - B) (proximal) over the notch arcs (on rigid rings the product is
    constant), then the exact circle tangent on the bracketing arc.
    """
    cables = design.cables
    wall = design.tube.inner_radius - 0.5 * cables.cable_diameter
    tip_rot = complex(chain.rotations[-1])
    anchor_c = (
        complex(chain.points[-1])
        + (float(chain.lengths[-1]) + cables.gripper_anchor_offset) * tip_rot
    )
    actuator_c = complex(-cables.gripper_actuator_distance, 0.0)
    anchor = np.array([anchor_c.imag, anchor_c.real])
    actuator = np.array([0.0, -cables.gripper_actuator_distance])
    # Wall points at the start of every piece, as z + i x: W = origin + i r_w rotation
    # (the end of notch j is the start of the ring after it).
    rot = chain.rotations
    t_conj = rot.conjugate()
    bounds = chain.points + (1j * wall) * rot
    # t x (A - W) and t x (W - B), t = rotation; for u = z + i x, a x b = -Im(conj(a) b)
    f_a = (t_conj * (bounds - anchor_c)).imag
    f_b = (t_conj * (actuator_c - bounds)).imag
    dist_cands = np.flatnonzero((f_a[1::2] < 0.0) & (f_a[2::2] >= 0.0))
    prox_cands = np.flatnonzero((f_b[1::2] < 0.0) & (f_b[2::2] >= 0.0))
    proximal = distal = None
    if len(dist_cands) and len(prox_cands):
        d = _tangent_on_arc(chain, 2 * int(dist_cands[-1]) + 1, wall, anchor, ahead=True)
        p = _tangent_on_arc(chain, 2 * int(prox_cands[0]) + 1, wall, actuator, ahead=False)
        if p.s < d.s:
            proximal, distal = p, d
    return CablePath(
        anchor=anchor,
        actuator=actuator,
        tension=float(tension),
        friction=cables.friction,
        wall_offset=wall,
        proximal=proximal,
        distal=distal,
        chain=chain,
    )
