"""Quasi-static bending of a notched segment: Capstan cable friction, moments, fixed point.

Turns a design plus cable tensions into a `State` (notch angles, tensions, wall forces,
moments, convergence). Pure numpy; no mesh or UI imports.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from notchtube.solvers.cache import BuildCache
from notchtube.solvers.chain import Chain, ChainLayout
from notchtube.solvers.corrections import notch_correction
from notchtube.solvers.design import MAX_TENSION_N, Design, check_value
from notchtube.solvers.gripper_cable import CablePath, gripper_cable_path
from notchtube.solvers.material import TwoDomainLaw, moment_curvature
from notchtube.solvers.sections import NotchSection, bending_strain, section_for
from notchtube.solvers.statics import load_moments
from scipy.optimize import root


@dataclass(frozen=True)
class SegmentModel:
    """Everything about a design that does not change with the tensions (built once).

    Cached on `Design.mechanics_key()` (the design without its cable tensions): `design`
    is the first design that built it, so read the tensions from the caller's design.
    """

    design: Design
    sections: tuple[NotchSection, ...]
    """One section per notch, base first."""
    widths: np.ndarray
    """(N,) mm, notch widths h."""
    starts: np.ndarray
    """(N,) mm, straight z of each notch's proximal face."""
    neutral_x: np.ndarray
    """(N,) mm, neutral-axis x of each notch (0 bilateral, < 0 unilateral)."""
    closure: np.ndarray
    """(N,) rad, closure angle theta_max of each notch."""
    rest: np.ndarray
    """(N,) rad, unloaded notch angles."""
    arm: np.ndarray
    """(N,) mm, bending-cable moment arm d_c - x_n about each notch's neutral axis."""
    extreme_fibre: np.ndarray
    """(N,) mm, largest distance of section material from the neutral axis."""
    length: float
    """mm, straight segment length."""
    groups: tuple[tuple[np.ndarray, Any], ...]
    """(notch indices, MomentCurvature) per distinct depth: vectorised curvature inverse."""
    root: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """(N,) rad/(N mm), elastic rotation of each notch's beam roots into the rings per unit
    moment, k b / (E1 I_y) (solvers/corrections.py, model.md §13; 0 for the paper model)."""
    correction: Any = None
    """`NotchCorrection` of the design (model.correction)."""

    @property
    def count(self) -> int:
        """Number of notches."""
        return len(self.widths)

    def angle(self, moment: np.ndarray) -> np.ndarray:
        """(N,) rad, unclipped notch angle for bending moments (N mm): rest + h kappa(M)
        + root M (model.md §5.5, §13)."""
        return self.rest + self.widths * self.curvature(moment) + self.root * moment

    def curvature(self, moment: np.ndarray) -> np.ndarray:
        """Curvature (1/mm) of every notch for its bending moment (N mm)."""
        if len(self.groups) == 1:
            return self.groups[0][1].curvature_at(moment)
        out = np.empty_like(moment)
        for index, table in self.groups:
            out[index] = table.curvature_at(moment[index])
        return out

    @functools.cached_property
    def layout(self) -> ChainLayout:
        """The angle-independent part of the chain."""
        return ChainLayout.of(self.starts, self.widths, self.neutral_x, self.length)

    def chain(self, angles: np.ndarray) -> Chain:
        """Kinematic chain for notch angles (rad)."""
        return self.layout.chain(np.asarray(angles, dtype=float))


_MODELS: BuildCache[SegmentModel] = BuildCache(64)


def segment_model(design: Design) -> SegmentModel:
    """The tension-independent model of a design (cached on `Design.mechanics_key()`)."""
    return _MODELS.get(design.mechanics_key(), lambda: _build_model(design))


def _build_model(design: Design) -> SegmentModel:
    n = design.notches
    depths = np.array(n.depths)
    sections = tuple(section_for(design, float(d)) for d in depths)
    widths = np.array(n.widths)
    law = TwoDomainLaw.from_material(design.material)
    groups = []
    for depth in np.unique(depths):
        index = np.flatnonzero(depths == depth)
        groups.append((index, moment_curvature(sections[index[0]], law)))
    closure = np.array(
        [s.closure_angle(h, n.stop_gap) for s, h in zip(sections, widths, strict=True)]
    )
    neutral = np.array([s.neutral_x for s in sections])
    correction = notch_correction(design, sections)
    return SegmentModel(
        design=design,
        sections=sections,
        widths=widths,
        starts=np.array(n.notch_starts),
        neutral_x=neutral,
        closure=closure,
        rest=np.radians(np.array(n.rest_angles_deg)),
        arm=design.cables.bending_cable_offset - neutral,
        extreme_fibre=np.array([s.extreme_fibre for s in sections]),
        length=n.segment_length,
        groups=tuple(groups),
        root=correction.bend_root,
        correction=correction,
    )


@dataclass(frozen=True)
class CableForces:
    """Bending-cable tensions and the wall forces lumped at every notch middle."""

    tension_in: np.ndarray
    """(N,) N, tension entering notch j from the base side."""
    tension_out: np.ndarray
    """(N,) N, tension leaving notch j towards the tip."""
    normal: np.ndarray
    """(N,) N, wall normal force N_j = (T_in + T_out) sin(theta/2)."""
    friction: np.ndarray
    """(N,) N, wall friction f_j = (T_in - T_out) cos(theta/2) (signed)."""

    @property
    def mean(self) -> np.ndarray:
        """(N,) N, mean tension across each notch."""
        return 0.5 * (self.tension_in + self.tension_out)


def _tension_out(
    tension: float, angles: np.ndarray, friction: float, unloading: bool
) -> np.ndarray:
    """(N,) N, tension leaving each notch: T_out = T_in exp(-/+ mu |theta|) from the base."""
    return tension * np.exp((friction if unloading else -friction) * np.cumsum(np.abs(angles)))


def capstan(tension: float, angles: np.ndarray, friction: float, unloading: bool) -> CableForces:
    """Capstan tensions along the notches (docs/model.md §5).

    Loading (cable sliding proximally): T_out = T_in exp(-mu |theta|); unloading reverses
    the exponent's sign. `tension` is the actuator force F_b in N.
    """
    tension_out = _tension_out(tension, angles, friction, unloading)
    tension_in = np.concatenate(([tension], tension_out[:-1]))
    half = 0.5 * np.abs(angles)
    return CableForces(
        tension_in=tension_in,
        tension_out=tension_out,
        normal=(tension_in + tension_out) * np.sin(half),
        friction=(tension_in - tension_out) * np.cos(half),
    )


def _mean_tension(
    tension: float, angles: np.ndarray, friction: float, unloading: bool
) -> np.ndarray:
    """(N,) N, mean bending-cable tension across each notch: the hot-loop part of `capstan`."""
    out = _tension_out(tension, angles, friction, unloading)
    mean = 0.5 * out
    mean[0] += 0.5 * tension
    mean[1:] += 0.5 * out[:-1]
    return mean


@dataclass(frozen=True)
class State:
    """Quasi-static equilibrium of the segment for given cable tensions."""

    design: Design
    bending_tension: float
    """F_b, N at the actuator."""
    gripper_tension: float
    """F_g, N at the actuator."""
    unloading: bool
    """True on the unloading branch (friction reversed on the bending cable)."""
    angles: np.ndarray
    """(N,) rad, notch angles, base first."""
    closed: np.ndarray
    """(N,) bool, notch at its closure (teeth contact) angle."""
    moments: np.ndarray
    """(N,) N mm, total bending moment at every notch middle."""
    gripper_moments: np.ndarray
    """(N,) N mm, the gripper cable's share of `moments`."""
    curvatures: np.ndarray
    """(N,) 1/mm, notch curvature from the moment-curvature law."""
    strains: np.ndarray
    """(N,) max actuation strain in each notch (extreme fibre, dimensionless)."""
    cable: CableForces
    gripper_path: CablePath | None
    """Gripper-cable path, wrap and tension (None when F_g = 0)."""
    chain: Chain
    converged: bool
    iterations: int
    residual: float
    """rad, last max |theta_new - theta|."""
    solve_ms: float
    """Wall time of the solve, ms."""
    gripper_influence: float = 0.0
    """rad, Theta(F_b, F_g) - Theta(F_b, 0)."""
    tip_load: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """(3,) N, external force at the jaw contact point (only x, z bend the segment)."""

    @property
    def bending_angle(self) -> float:
        """Total bending angle Theta, rad."""
        return float(np.sum(self.angles))

    @property
    def tip_position(self) -> np.ndarray:
        """(3,) mm, centre of the segment's distal face."""
        return self.chain.tip_frame()[:3, 3]

    @property
    def max_strain(self) -> float:
        """Largest actuation strain over the notches."""
        return float(np.max(self.strains)) if len(self.strains) else 0.0

    def to_dict(self) -> dict[str, Any]:
        """The keys of `notchtube solve --json` (interfaces.md) plus diagnostics."""
        gp = self.gripper_path
        out: dict[str, Any] = {
            "converged": bool(self.converged),
            "iterations": int(self.iterations),
            "residual_rad": float(self.residual),
            "bending_angle_deg": math.degrees(self.bending_angle),
            "notch_angles_deg": [math.degrees(a) for a in self.angles],
            "notch_closed": [bool(c) for c in self.closed],
            "tip_position_mm": [float(v) for v in self.tip_position],
            "max_strain": self.max_strain,
            "gripper_influence_deg": math.degrees(self.gripper_influence),
            "bending_tension_n": float(self.bending_tension),
            "gripper_tension_n": float(self.gripper_tension),
            "branch": "unloading" if self.unloading else "loading",
            "notch_moments_nmm": [float(m) for m in self.moments],
            "notch_strains": [float(s) for s in self.strains],
            "cable_tension_in_n": [float(t) for t in self.cable.tension_in],
            "cable_tension_tip_n": float(self.cable.tension_out[-1]),
            "wall_normal_force_n": [float(v) for v in self.cable.normal],
            "wall_friction_force_n": [float(v) for v in self.cable.friction],
            "yield_strain": self.design.material.yield_strain,
            "recoverable_strain": self.design.material.recoverable_strain,
            "solve_ms": float(self.solve_ms),
        }
        out["model"] = segment_model(self.design).correction.to_dict()
        out["gripper_cable"] = gp.to_dict() if gp is not None else None
        return out


def jaw_point(chain: Chain, gripper_length: float) -> np.ndarray:
    """(x, z) mm of the jaw contact point: gripper length beyond the tip along its tangent."""
    return chain.map_local(
        np.array([len(chain.lengths) - 1]),
        np.array([0.0]),
        np.array([chain.lengths[-1] + gripper_length]),
    )[0]


def solve(
    design: Design,
    bending_tension: float | None = None,
    gripper_tension: float | None = None,
    *,
    unloading: bool = False,
    tip_load: np.ndarray | None = None,
    initial: np.ndarray | None = None,
    with_influence: bool = True,
) -> State:
    """Quasi-static shape for cable tensions (N; default: the design's `cables` values).

    `tip_load` is an optional (3,) force in N at the jaw contact point (its x and z
    components bend the segment). `initial` seeds the iteration (rad, e.g. the previous
    slider state). The gripper influence needs a second solve without the gripper cable;
    `with_influence=False` skips it (the field is then 0).
    """
    start = time.perf_counter()
    cables = design.cables
    f_b = cables.bending_tension if bending_tension is None else float(bending_tension)
    f_g = cables.gripper_tension if gripper_tension is None else float(gripper_tension)
    check_value(design, "cables.bending_tension", f_b)  # the design-key table's range
    check_value(design, "cables.gripper_tension", f_g)
    load = np.zeros(3) if tip_load is None else np.asarray(tip_load, dtype=float)
    model = segment_model(design)
    state = _equilibrium(design, model, f_b, f_g, unloading, load, initial)
    influence = 0.0
    if with_influence and f_g > 0.0:
        reference = _equilibrium(design, model, f_b, 0.0, unloading, load, state.angles)
        influence = state.bending_angle - reference.bending_angle
    elapsed = (time.perf_counter() - start) * 1e3
    return dataclasses.replace(state, gripper_influence=influence, solve_ms=elapsed)


def solve_path(
    design: Design,
    bending_tensions: Sequence[float] | np.ndarray,
    gripper_tensions: float | Sequence[float] | np.ndarray | None = None,
    unloading: bool | Sequence[bool] | np.ndarray = False,
    pause: Callable[[], None] | None = None,
) -> tuple[State, ...]:
    """Equilibria along a path of cable tensions (N), each solve seeded with the shape of
    the one before, so a path costs about one solve per point and follows the branch.

    `gripper_tensions` and `unloading` are one value for the whole path or one per point
    (default: the design's gripper tension, loading branch). `pause` runs before every
    solve (the dashboard yields the CPU there). No gripper-influence solve is made.
    The one seeded-path loop of the project: Θ–tension curves, the dashboard plots and
    calibration use it.
    """
    tensions = np.asarray(bending_tensions, dtype=float).ravel()
    grip = design.cables.gripper_tension if gripper_tensions is None else gripper_tensions
    grips = np.broadcast_to(np.asarray(grip, dtype=float), tensions.shape)
    branches = np.broadcast_to(np.asarray(unloading, dtype=bool), tensions.shape)
    states: list[State] = []
    seed: np.ndarray | None = None
    for tension, f_g, unload in zip(tensions, grips, branches, strict=True):
        if pause is not None:
            pause()
        state = solve(
            design,
            float(tension),
            float(f_g),
            unloading=bool(unload),
            initial=seed,
            with_influence=False,
        )
        seed = state.angles
        states.append(state)
    return tuple(states)


def _fixed_point(
    update: Any,
    theta: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    omega: float,
    tol: float,
    budget: int,
    memory: int = 3,
) -> tuple[np.ndarray, float, int, bool]:
    """Fixed point theta = update(theta) by Anderson acceleration (type II, `memory`
    previous steps), clipped to [lo, hi]; `omega` relaxes the plain step. When the residual
    grows the history is dropped and omega halved (docs/model.md §5's oscillation guard).
    Returns (theta, residual rad, iterations, converged)."""
    xs: list[np.ndarray] = []
    rs: list[np.ndarray] = []
    previous = math.inf
    residual = math.inf
    iterations = 0
    for iterations in range(1, budget + 1):
        r = update(theta) - theta
        residual = float(np.max(np.abs(r))) if len(r) else 0.0
        if not math.isfinite(residual):
            break
        if residual < tol:
            return theta, residual, iterations, True
        if residual > previous:
            xs.clear()
            rs.clear()
            omega = max(0.5 * omega, 0.02)
        previous = residual
        xs.append(theta)
        rs.append(r)
        if len(xs) > memory + 1:
            del xs[0], rs[0]
        step = omega * r
        if len(xs) > 1:
            d_r = np.diff(np.array(rs), axis=0).T
            d_x = np.diff(np.array(xs), axis=0).T
            normal = d_r.T @ d_r
            normal.flat[:: len(normal) + 1] += 1e-30 + 1e-12 * np.trace(normal)
            gamma = np.linalg.solve(normal, d_r.T @ r)
            step = step - (d_x + omega * d_r) @ gamma
        theta = np.clip(theta + step, lo, hi)
    return theta, residual, iterations, False


def _newton_fallback(
    update: Any, theta: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float
) -> tuple[np.ndarray, float, int]:
    """Solve update(theta) = theta with scipy's hybrid Powell method (finite-difference
    Jacobian); returns the clipped solution, its residual (rad) and the evaluations used."""
    result = root(lambda t: update(t) - t, theta, method="hybr", options={"xtol": 1e-13})
    best = np.clip(result.x, lo, hi)
    residual = float(np.max(np.abs(update(best) - best))) if len(best) else 0.0
    if not math.isfinite(residual):
        return theta, math.inf, int(result.nfev)
    polished = update(best)  # one plain step from a converged point tightens the residual
    return polished, float(np.max(np.abs(update(polished) - polished))), int(result.nfev) + 2


def _equilibrium(
    design: Design,
    model: SegmentModel,
    f_b: float,
    f_g: float,
    unloading: bool,
    load: np.ndarray,
    initial: np.ndarray | None,
) -> State:
    mu = design.cables.friction
    settings = design.model
    gripper_length = design.gripper.length
    in_plane = np.array([load[0], load[2]])
    has_load = bool(np.any(in_plane != 0.0))
    needs_geometry = f_g > 0.0 or has_load
    lo, hi = np.minimum(model.rest, 0.0), model.closure
    last: dict[str, Any] = {}
    """The forces of the last evaluated pose: theta, moment, grip, path, chain."""

    def moments_of(theta: np.ndarray) -> np.ndarray:
        moment = _mean_tension(f_b, theta, mu, unloading) * model.arm
        grip = np.zeros_like(moment)
        path = chain = None
        if needs_geometry:
            chain = model.chain(theta)
            mid, _ = chain.notch_midpoints()
            if f_g > 0.0:
                path = gripper_cable_path(chain, design, f_g)
                grip = path.moments(mid)
            if has_load:
                jaw = jaw_point(chain, gripper_length)
                moment = moment + load_moments(jaw[None, :], in_plane[None, :], mid)
        last.update(theta=theta, moment=moment + grip, grip=grip, path=path, chain=chain)
        return moment + grip

    def update(theta: np.ndarray) -> np.ndarray:
        moment = moments_of(theta)
        return np.clip(model.angle(moment), lo, hi)

    # Start from the frictionless, straight-geometry solution (or the caller's seed).
    if initial is not None and len(initial) == model.count:
        theta = np.clip(np.asarray(initial, dtype=float), lo, hi)
    else:
        moment0 = f_b * model.arm
        theta = np.clip(model.angle(moment0), lo, hi)

    tol = settings.tolerance
    budget = settings.max_iterations
    first = min(budget, 120) if needs_geometry else budget
    theta, residual, iterations, converged = _fixed_point(
        update, theta, lo, hi, settings.relaxation, tol, first
    )
    if not converged and needs_geometry:
        # Past a fold of the small-angle branch (a gripper-cable pull near the segment's
        # buckling load) that branch no longer exists: restart from the half-closed
        # shape, which relaxes onto the wrapped branch the segment snaps to.
        retry = _fixed_point(update, 0.5 * hi, lo, hi, settings.relaxation, tol, budget)
        iterations += retry[2]
        if retry[1] < residual:
            theta, residual, _, converged = retry
    if not converged:
        # Powell's hybrid method (finite-difference Jacobian) finishes a stalled iteration.
        theta, residual, extra = _newton_fallback(update, theta, lo, hi, tol)
        iterations += extra
        converged = residual < tol

    if last.get("theta") is not theta:  # the iteration stopped on an unevaluated step
        moments_of(theta)
    moment, grip, path, chain = last["moment"], last["grip"], last["path"], last["chain"]
    cable = capstan(f_b, theta, mu, unloading)
    kappa = model.curvature(moment)
    closed = np.abs(theta) >= model.closure * (1.0 - 1e-9)
    strains = bending_strain(theta, model.rest, model.widths, model.extreme_fibre)
    return State(
        design=design,
        bending_tension=f_b,
        gripper_tension=f_g,
        unloading=unloading,
        angles=theta,
        closed=closed,
        moments=moment,
        gripper_moments=grip,
        curvatures=kappa,
        strains=strains,
        cable=cable,
        gripper_path=path,
        chain=chain if chain is not None else model.chain(theta),
        converged=converged,
        iterations=iterations,
        residual=residual,
        solve_ms=0.0,
        tip_load=load,
    )


def bend_points(state: State) -> np.ndarray:
    """(N, 2) bent (x, z) mm where the bending cable turns at each notch (lumped bend).

    The cable runs parallel to the axis at offset d_c in every ring; the lines of two
    neighbouring rings meet on the notch's bisector at local (d_c, (h/theta - a) tan(theta/2)),
    a = d_c - x_n, which is the point where the wall force of notch j acts.
    """
    chain = state.chain
    model = segment_model(state.design)
    d_c = state.design.cables.bending_cable_offset
    pieces = np.arange(1, len(chain.lengths), 2)
    theta = state.angles
    half_tan = np.tan(0.5 * theta)
    ratio = np.where(np.abs(theta) > 1e-12, half_tan / np.where(theta == 0, 1, theta), 0.5)
    z_local = model.widths * ratio - model.arm * half_tan
    origin = chain.origins[pieces]
    head = chain.headings[pieces]
    c, s = np.cos(head), np.sin(head)
    return np.column_stack(
        [origin[:, 0] + c * d_c + s * z_local, origin[:, 1] - s * d_c + c * z_local]
    )


def bending_cable_points(state: State) -> np.ndarray:
    """(K, 3) mm polyline of the bending cable from the base to its anchor (for drawing)."""
    chain = state.chain
    d_c = state.design.cables.bending_cable_offset
    base = np.array([[d_c, 0.0]])
    anchor = chain.map_local(
        np.array([len(chain.lengths) - 1]), np.array([d_c]), np.array([chain.lengths[-1]])
    )
    xz = np.vstack([base, bend_points(state), anchor])
    return np.column_stack([xz[:, 0], np.zeros(len(xz)), xz[:, 1]])


def backbone_moments(state: State) -> np.ndarray:
    """Route (b) of docs/model.md §5: the moment at each notch middle (N mm) from cutting the
    backbone only and summing, from the tip down, the bending cable's anchor force and
    every distal wall normal and friction force at its bend point (deformed geometry),
    plus the external tip load and the gripper cable's moments.

    At the cut notch itself only the part of its wall force distal of the cut counts
    (T_out t_out - T_mean t_mid), the rest acts on the proximal body.
    """
    chain = state.chain
    cable = state.cable
    n = len(state.angles)
    mid, mid_heading = chain.notch_midpoints()
    points = bend_points(state)
    pieces = np.arange(1, len(chain.lengths), 2)
    t_in = np.stack([np.sin(chain.headings[pieces]), np.cos(chain.headings[pieces])], axis=1)
    after = chain.headings[pieces] + state.angles
    t_out = np.stack([np.sin(after), np.cos(after)], axis=1)
    t_mid = np.stack([np.sin(mid_heading), np.cos(mid_heading)], axis=1)
    wall = cable.tension_out[:, None] * t_out - cable.tension_in[:, None] * t_in
    own = cable.tension_out[:, None] * t_out - cable.mean[:, None] * t_mid
    d_c = state.design.cables.bending_cable_offset
    anchor = chain.map_local(
        np.array([len(chain.lengths) - 1]), np.array([d_c]), np.array([chain.lengths[-1]])
    )[0]
    tip_heading = chain.headings[-1]
    anchor_force = -cable.tension_out[-1] * np.array([np.sin(tip_heading), np.cos(tip_heading)])
    out = np.empty(n)
    for j in range(n):
        forces = np.vstack([own[j : j + 1], wall[j + 1 :], anchor_force[None, :]])
        where = np.vstack([points[j : j + 1], points[j + 1 :], anchor[None, :]])
        out[j] = load_moments(where, forces, mid[j : j + 1])[0]
    in_plane = np.array([state.tip_load[0], state.tip_load[2]])
    if np.any(in_plane != 0.0):
        jaw = jaw_point(chain, state.design.gripper.length)
        out = out + load_moments(jaw[None, :], in_plane[None, :], mid)
    return out + state.gripper_moments


@dataclass(frozen=True)
class TensionSweep:
    """Theta vs bending tension on the loading and unloading branches (for plots)."""

    tensions: np.ndarray
    """(K,) N bending-cable tension."""
    loading: np.ndarray
    """(K,) rad total angle on the loading branch."""
    unloading: np.ndarray
    """(K,) rad total angle on the unloading branch."""


def tension_sweep(
    design: Design,
    max_tension: float,
    samples: int = 41,
    gripper_tension: float = 0.0,
    pause: Callable[[], None] | None = None,
) -> TensionSweep:
    """The loading/unloading loop Theta(F_b) from 0 to `max_tension` N at a gripper tension
    (N), by `solve_path` on each branch (about one solve per sample)."""
    tensions = np.linspace(0.0, float(max_tension), samples)
    branches = [
        np.array(
            [s.bending_angle for s in solve_path(design, tensions, gripper_tension, unload, pause)]
        )
        for unload in (False, True)
    ]
    return TensionSweep(tensions, branches[0], branches[1])


def closing_tension(
    design: Design,
    gripper_tension: float | None = None,
    rtol: float = 0.02,
    pause: Callable[[], None] | None = None,
) -> float:
    """N, the bending tension at which every notch is closed on the loading branch (at
    the design's gripper tension by default), bracketed by doubling from 0.25 N and
    bisected to `rtol`; `MAX_TENSION_N` when the segment never closes below it."""

    def closed(tension: float) -> bool:
        if pause is not None:
            pause()
        return bool(np.all(solve(design, tension, gripper_tension, with_influence=False).closed))

    lo, hi = 0.0, 0.25
    while not closed(hi):
        if hi >= MAX_TENSION_N:
            return MAX_TENSION_N
        lo, hi = hi, min(2.0 * hi, MAX_TENSION_N)
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if closed(mid) else (mid, hi)
    return hi
