"""One tube's continuous problem (docs/model.md §10): maximise Theta_max over (depth, width)
at a fixed notch count, constraints from the stress evaluation, one scipy method per run.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from notchtube.solvers.corrections import ring_range
from notchtube.solvers.design import Design, DesignError
from notchtube.solvers.sections import depth_range, section_for
from notchtube.solvers.stress import Evaluation, evaluate
from scipy.optimize import brentq, minimize

Progress = Callable[[float, str], None]
"""progress(fraction in [0, 1], message) — the dashboard's progress bar."""

METHODS = ("SLSQP", "COBYLA")
"""Gradient-based SQP (finite-difference gradients) and derivative-free linear-approximation
trust region: two different algorithms, as the paper ran two solvers."""
SWEEP_POSES = 24
"""Poses per friction branch inside the optimiser (the final check uses its default 48)."""
CONSTRAINTS = (
    "stress utilisation",
    "closure strain",
    "tip deflection",
    "closing tension",
    "validated range",
)
"""Names of the nonlinear constraints, in the order of the constraint vector. Stress
utilisation and tip deflection are the values the check judges (the FEA-corrected
model's knock-down applied); "validated range" keeps every notch inside the domain the
FEA corrections were validated on (`NotchCorrection.domain_margin`; always met with the
paper model), so the optimiser cannot walk into a design the check refuses to pass."""
CONSTRAINT_KEYS = {
    "stress utilisation": "load.transverse_tip_force",
    "closure strain": "material.recoverable_strain",
    "tip deflection": "optimisation.max_tip_deflection",
    "closing tension": "optimisation.max_bending_tension",
    "validated range": "model.correction",
}
"""Design key named when a constraint cannot be met."""
FEASIBLE_TOL = 1e-6
"""Largest constraint violation (relative) that still counts as feasible."""


@dataclass(frozen=True)
class SolverRun:
    """The optimum one method found (best over the notch counts it tried)."""

    method: str
    count: int
    """Notch count N."""
    depth: float
    """mm."""
    width: float
    """mm."""
    spacing: float
    """mm, (notched_length - N h) / (N - 1)."""
    bending_angle_max: float
    """rad, Theta with every notch closed (the objective)."""
    converged: bool
    """scipy reported success and the optimum is feasible."""
    feasible: bool
    evaluations: int
    elapsed_ms: float
    message: str
    constraints: tuple[float, ...] = ()
    """Constraint margins at the optimum (>= 0 feasible), in `CONSTRAINTS` order."""

    def to_dict(self) -> dict[str, Any]:
        """JSON keys with units."""
        return {
            "method": self.method,
            "converged": self.converged,
            "feasible": self.feasible,
            "bending_angle_max_deg": math.degrees(self.bending_angle_max),
            "notches.count": self.count,
            "notches.depth": self.depth,
            "notches.width": self.width,
            "notches.spacing": self.spacing,
            "evaluations": self.evaluations,
            "elapsed_ms": self.elapsed_ms,
            "message": self.message,
            "constraint_margins": dict(zip(CONSTRAINTS, self.constraints, strict=False)),
        }


class Problem:
    """Maximise Theta_max over (depth, width) for each notch count N of one tube; the
    spacing follows from the notched length N h + (N - 1) u = L. Evaluations are memoised
    (SLSQP asks for the objective and constraints at the same points)."""

    def __init__(self, base: Design) -> None:
        self.base = base
        t, n, mf, op = base.tube, base.notches, base.manufacturing, base.optimisation
        self.length = op.notched_length
        self.r_o, self.r_i = t.outer_radius, t.inner_radius
        self.res = mf.laser_resolution
        lowest, d_hi = depth_range(self.r_o, self.r_i, n.pattern, n.walls, mf.min_beam_width)
        d_lo = 0.3 * self.r_o if n.pattern == "bilateral" else lowest + self.res
        self.depth_bounds = (d_lo, d_hi - 1e-9)
        self.h_lo = max(mf.kerf + self.res, n.stop_gap)
        u_lo, u_hi = ring_range(base)
        self.spacing_bounds = (max(op.min_spacing, u_lo), u_hi)
        """mm: the minimum spacing and the rings the corrections' validated range allows
        (its "validated range" constraint on the ring, as bounds on the width); the
        minimum spacing alone when no count has a width inside that range (then the
        constraint says why)."""
        if not self._fitting():
            self.spacing_bounds = (op.min_spacing, math.inf)
        self.memo: dict[tuple[int, float, float], tuple[Evaluation | None, np.ndarray]] = {}
        self.evaluations = 0

    # -- variables ----------------------------------------------------------------------
    def width_bounds(self, count: int) -> tuple[float, float]:
        """(h_lo, h_hi) mm for N notches: kerf (or stop gap) to max_width, and the spacings
        within the notched length that `spacing_bounds` allows (the minimum spacing, the
        validated range's shortest ring: the widest notches; its longest ring: the
        narrowest). Empty (h_lo > h_hi) when no width fits."""
        op = self.base.optimisation
        u_lo, u_hi = self.spacing_bounds
        room = (self.length - (count - 1) * u_lo) / count
        long = (self.length - (count - 1) * u_hi) / count if math.isfinite(u_hi) else -math.inf
        return max(self.h_lo, long), min(op.max_width, room)

    def _top(self) -> int:
        """The most notches of the narrowest width that the shortest spacing fits (>= 2)."""
        u_lo = self.spacing_bounds[0]
        return max(2, int((self.length + u_lo) / (self.h_lo + u_lo)))

    def _fitting(self) -> list[int]:
        """Notch counts N >= 2 with a non-empty width range under `spacing_bounds`."""
        return [c for c in range(2, self._top() + 1) if np.subtract(*self.width_bounds(c)) < 0]

    def counts(self) -> range:
        """Notch counts for which some width fits (N >= 2: one ring at least; up to `_top`
        when none does, the bounds then the minimum spacing alone: the constraints say
        why)."""
        fits = self._fitting()
        return range(fits[0], fits[-1] + 1) if fits else range(2, self._top() + 1)

    def spacing(self, count: int, width: float) -> float:
        """u = (L - N h) / (N - 1), mm."""
        return (self.length - count * width) / (count - 1)

    def values(self, count: int, depth: float, width: float) -> dict[str, Any]:
        """Design keys of a point."""
        return {
            "notches.count": count,
            "notches.depth": float(depth),
            "notches.width": float(width),
            "notches.spacing": float(self.spacing(count, width)),
        }

    def to_x(self, count: int, depth: float, width: float) -> np.ndarray:
        """Scaled variables z in [0, 1]^2."""
        (d_lo, d_hi), (h_lo, h_hi) = self.depth_bounds, self.width_bounds(count)
        return np.array([(depth - d_lo) / (d_hi - d_lo), (width - h_lo) / (h_hi - h_lo)])

    def from_x(self, count: int, z: np.ndarray) -> tuple[float, float]:
        """(depth, width) mm of scaled variables (clipped to the bounds)."""
        (d_lo, d_hi), (h_lo, h_hi) = self.depth_bounds, self.width_bounds(count)
        z = np.clip(np.asarray(z, dtype=float), 0.0, 1.0)
        return d_lo + z[0] * (d_hi - d_lo), h_lo + z[1] * (h_hi - h_lo)

    # -- functions ----------------------------------------------------------------------
    def point(self, count: int, depth: float, width: float) -> tuple[Evaluation | None, np.ndarray]:
        """Evaluation and constraint margins (>= 0 feasible) of a point; None when the
        design is invalid (margins -1)."""
        key = (count, float(depth), float(width))
        hit = self.memo.get(key)
        if hit is not None:
            return hit
        self.evaluations += 1
        try:
            design = self.base.with_values(self.values(count, depth, width))
            ev = evaluate(design, SWEEP_POSES)
        except DesignError:
            out: tuple[Evaluation | None, np.ndarray] = (None, -np.ones(len(CONSTRAINTS)))
        else:
            op, eps_r = self.base.optimisation, self.base.material.recoverable_strain
            closing = ev.closing_tension if math.isfinite(ev.closing_tension) else 1e6
            margins = np.array(
                [
                    1.0 - ev.judged_utilisation,
                    1.0 - ev.closure_strain / eps_r,
                    1.0 - ev.judged_tip_deflection / op.max_tip_deflection,
                    1.0 - closing / op.max_bending_tension,
                    ev.validity_margin,
                ]
            )
            out = (ev, margins)
        self.memo[key] = out
        return out

    def objective(self, count: int, z: np.ndarray) -> float:
        """-Theta_max / pi (minimised)."""
        ev, _ = self.point(count, *self.from_x(count, z))
        if ev is None:
            return 0.0
        return -ev.bending_angle_max / math.pi

    def margins(self, count: int, z: np.ndarray) -> np.ndarray:
        """Constraint margins at scaled variables z."""
        return self.point(count, *self.from_x(count, z))[1]

    def closure_depth(self) -> float:
        """mm: the shallowest depth whose closure strain meets the recoverable strain (the
        stress favours shallow cuts, closure strain deep ones); a bound when none does."""
        eps = self.base.material.recoverable_strain * (1.0 - 1e-4)
        stop = self.base.notches.stop_gap
        width = self.width_bounds(self.counts()[0])[1]

        rests = [math.radians(r) for r in sorted(set(self.base.notches.rest_angles_deg))]

        def excess(depth: float) -> float:
            sec = section_for(self.base, depth)
            return max(sec.closure_strain(width, stop, rest) for rest in rests) - eps

        lo, hi = self.depth_bounds
        f_lo, f_hi = excess(lo), excess(hi)
        if f_lo * f_hi > 0.0:
            return lo if abs(f_lo) < abs(f_hi) and f_lo <= 0.0 else hi
        return float(brentq(excess, lo, hi, xtol=1e-9))


def feasible(margins: np.ndarray) -> bool:
    return bool(np.min(margins) >= -FEASIBLE_TOL)


def solve_count(problem: Problem, count: int, method: str, depth0: float) -> SolverRun:
    """One method on the continuous (depth, width) problem at a fixed notch count."""
    start = time.perf_counter()
    calls = problem.evaluations
    h_lo, h_hi = problem.width_bounds(count)
    z0 = problem.to_x(count, depth0, h_lo + 0.25 * (h_hi - h_lo))

    def fun(z: np.ndarray) -> float:
        return problem.objective(count, z)

    def con(z: np.ndarray) -> np.ndarray:
        return problem.margins(count, z)

    if method == "SLSQP":
        res = minimize(
            fun,
            z0,
            method="SLSQP",
            bounds=[(0.0, 1.0), (0.0, 1.0)],
            constraints=[{"type": "ineq", "fun": con}],
            options={"ftol": 1e-8, "maxiter": 30, "eps": 1e-6},
        )
    elif method == "COBYLA":
        res = minimize(
            fun,
            z0,
            method="COBYLA",
            bounds=[(0.0, 1.0), (0.0, 1.0)],
            constraints=[{"type": "ineq", "fun": con}],
            options={"rhobeg": 0.2, "tol": 1e-7, "maxiter": 200},
        )
    else:
        raise ValueError(f"method: {method!r} must be one of {METHODS}")
    depth, width = problem.from_x(count, res.x)
    ev, margins = problem.point(count, depth, width)
    ok = ev is not None and feasible(margins)
    return SolverRun(
        method=method,
        count=count,
        depth=depth,
        width=width,
        spacing=problem.spacing(count, width),
        bending_angle_max=ev.bending_angle_max if ev is not None else 0.0,
        converged=bool(res.success) and ok,
        feasible=ok,
        evaluations=problem.evaluations - calls,
        elapsed_ms=(time.perf_counter() - start) * 1e3,
        message=str(res.message),
        constraints=tuple(float(m) for m in margins),
    )
