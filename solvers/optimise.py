"""Structural optimisation of the notched segment over stock tubes (model.md §10).
Pure numpy/scipy on solvers/stress.py's evaluation and check; never imports geometry/ or app/.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from notchtube.solvers.design import (
    MAX_DESIGN_BYTES,
    STATIC_DIR,
    Design,
    DesignError,
    csv_rows,
    excerpt,
    parse_design_text,
    read_bounded,
)
from notchtube.solvers.sections import depth_range, section_for
from notchtube.solvers.stress import CheckResult, Evaluation, check, evaluate
from scipy.optimize import brentq, minimize

Progress = Callable[[float, str], None]
"""progress(fraction in [0, 1], message) — the dashboard's progress bar."""

STOCK_FILE = STATIC_DIR / "stock_tubes.toml"
"""The shipped catalogue of superelastic Nitinol tubes."""
METHODS = ("SLSQP", "COBYLA")
"""Gradient-based SQP (finite-difference gradients) and derivative-free linear-approximation
trust region: two different algorithms, as the paper ran two solvers."""
SWEEP_POSES = 24
"""Poses per friction branch inside the optimiser (the final check uses its default 48)."""
CONSTRAINTS = ("stress utilisation", "closure strain", "tip deflection", "closing tension")
"""Names of the nonlinear constraints, in the order of the constraint vector."""
CONSTRAINT_KEYS = {
    "stress utilisation": "load.transverse_tip_force",
    "closure strain": "material.recoverable_strain",
    "tip deflection": "optimisation.max_tip_deflection",
    "closing tension": "optimisation.max_bending_tension",
}
"""Design key named when a constraint cannot be met."""
MAX_ROUNDING_STEPS = 16
"""Laser-resolution steps the width may drop while rounding before giving up."""
FEASIBLE_TOL = 1e-6
"""Largest constraint violation (relative) that still counts as feasible."""


@dataclass(frozen=True)
class StockTube:
    """One tube of the catalogue."""

    name: str
    outer_diameter: float
    """mm."""
    inner_diameter: float
    """mm."""

    @property
    def wall(self) -> float:
        """mm."""
        return 0.5 * (self.outer_diameter - self.inner_diameter)


MAX_STOCK_TUBES = 1000
"""Tubes a stock catalogue may list (each is optimised in turn)."""


def load_stock(path: str | Path | None = None) -> tuple[StockTube, ...]:
    """Read a catalogue: TOML with `[[tube]]` tables (name, outer_diameter, inner_diameter
    in mm) or CSV with the same columns; None reads the shipped catalogue. Read with the
    design-file limits (size, nesting, integer digits) and at most MAX_STOCK_TUBES tubes;
    anything else is a `DesignError("stock" or "stock[i]", ...)`."""
    path = Path(path) if path is not None else STOCK_FILE
    raw = read_bounded(path, MAX_DESIGN_BYTES, "stock")
    source = repr(str(path))
    rows: list[Any]
    if path.suffix.lower() == ".csv":
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError:
            raise DesignError("stock", f"{source} is not UTF-8 text") from None
        table = csv_rows(text, key="stock", max_rows=MAX_STOCK_TUBES, max_columns=16)
        header = [h.lower() for h in table[0][1]] if table else []
        rows = [dict(zip(header, cells, strict=False)) for _, cells in table[1:]]
    else:
        tubes_value = parse_design_text(raw, json_format=False, source=source, key="stock").get(
            "tube", []
        )
        if not isinstance(tubes_value, list):
            raise DesignError(
                "stock.tube", f"{_show(tubes_value)} must be an array of [[tube]] tables"
            )
        rows = tubes_value
        if len(rows) > MAX_STOCK_TUBES:
            raise DesignError(
                "stock", f"{source} lists {len(rows)} tubes; the limit is {MAX_STOCK_TUBES}"
            )
    tubes = []
    for i, row in enumerate(rows, start=1):
        if not isinstance(row, dict):
            raise DesignError(f"stock[{i}]", f"{_show(row)} must be a table")
        try:
            od, inner = _stock_mm(row["outer_diameter"]), _stock_mm(row["inner_diameter"])
        except (KeyError, TypeError, ValueError, OverflowError):
            raise DesignError(
                f"stock[{i}]", "needs finite numeric outer_diameter and inner_diameter (mm)"
            ) from None
        if not 0.0 < inner < od <= 50.0:
            raise DesignError(
                f"stock[{i}]", f"inner_diameter {inner:g} must be in (0, {od:g}), OD <= 50 mm"
            )
        name = row.get("name")
        if name is not None and not isinstance(name, str):
            raise DesignError(f"stock[{i}].name", f"{_show(name)} is not a string")
        tubes.append(StockTube(str(name or f"{od:g} x {inner:g}")[:200], od, inner))
    if not tubes:
        raise DesignError("stock", f"{str(path)!r} lists no tubes")
    return tuple(tubes)


def _stock_mm(value: Any) -> float:
    """A catalogue diameter, mm: a finite number (TOML) or numeric text (CSV)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise TypeError(type(value).__name__)
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(value)
    return number


def _show(value: Any) -> str:
    """A short excerpt of a bad catalogue value for a message."""
    if isinstance(value, str):
        return excerpt(value)
    text = repr(value)
    return text if len(text) <= 40 else text[:40] + "..."


# ----------------------------------------------------------------------------------------
# One tube: the continuous problem per notch count
# ----------------------------------------------------------------------------------------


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


class _Problem:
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
        self.memo: dict[tuple[int, float, float], tuple[Evaluation | None, np.ndarray]] = {}
        self.evaluations = 0

    # -- variables ----------------------------------------------------------------------
    def width_bounds(self, count: int) -> tuple[float, float]:
        """(h_lo, h_hi) mm for N notches: kerf (or stop gap) to max_width, and the minimum
        spacing within the notched length."""
        op = self.base.optimisation
        room = (self.length - (count - 1) * op.min_spacing) / count
        return self.h_lo, min(op.max_width, room)

    def counts(self) -> range:
        """Notch counts for which some width fits (N >= 2: one ring at least)."""
        op = self.base.optimisation
        top = int((self.length + op.min_spacing) / (self.h_lo + op.min_spacing))
        return range(2, max(2, top) + 1)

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
                    1.0 - ev.utilisation,
                    1.0 - ev.closure_strain / eps_r,
                    1.0 - ev.tip_deflection / op.max_tip_deflection,
                    1.0 - closing / op.max_bending_tension,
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

        def excess(depth: float) -> float:
            sec = section_for(self.base, depth)
            scale = stop / width if stop > 0.0 else 1.0
            return sec.closure_strain() * scale - eps

        lo, hi = self.depth_bounds
        f_lo, f_hi = excess(lo), excess(hi)
        if f_lo * f_hi > 0.0:
            return lo if abs(f_lo) < abs(f_hi) and f_lo <= 0.0 else hi
        return float(brentq(excess, lo, hi, xtol=1e-9))


def _feasible(margins: np.ndarray) -> bool:
    return bool(np.min(margins) >= -FEASIBLE_TOL)


def _solve_count(problem: _Problem, count: int, method: str, depth0: float) -> SolverRun:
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
    feasible = ev is not None and _feasible(margins)
    return SolverRun(
        method=method,
        count=count,
        depth=depth,
        width=width,
        spacing=problem.spacing(count, width),
        bending_angle_max=ev.bending_angle_max if ev is not None else 0.0,
        converged=bool(res.success) and feasible,
        feasible=feasible,
        evaluations=problem.evaluations - calls,
        elapsed_ms=(time.perf_counter() - start) * 1e3,
        message=str(res.message),
        constraints=tuple(float(m) for m in margins),
    )


def _better(a: SolverRun | None, b: SolverRun) -> bool:
    """True when run b beats run a (feasible first, then the larger Theta_max)."""
    if a is None:
        return True
    if a.feasible != b.feasible:
        return b.feasible
    if b.feasible:
        return b.bending_angle_max > a.bending_angle_max * (1.0 + 1e-9)
    return min(b.constraints) > min(a.constraints)


def _first(ok: Callable[[int], bool], lo: int, hi: int) -> int | None:
    """Smallest i in [lo, hi] with ok(i), for ok monotone False...True (None: never)."""
    if not ok(hi):
        return None
    while lo < hi:
        mid = (lo + hi) // 2
        if ok(mid):
            hi = mid
        else:
            lo = mid + 1
    return lo


@dataclass(frozen=True)
class _Plan:
    """Where to look for the best notch count (shared by both methods)."""

    start: int | None
    """Hill-climb from here: the fewest notches whose widest fitting notches (minimum
    spacing) meet every constraint. Theta_max falls beyond it (the spacing eats the length)
    and rises towards it (the stress forces narrower notches with fewer of them)."""
    top: int
    """Largest count worth trying: beyond it even the narrowest notches fail (stress or
    closure strain) at the shallowest depth the closure strain allows."""
    favourable: np.ndarray
    """Constraint margins of the most favourable point (N = 2, narrowest notches)."""


def _plan(problem: _Problem, depth: float) -> _Plan:
    counts = problem.counts()

    def spacing_ok(i: int) -> bool:
        count = counts[i]
        return _feasible(problem.point(count, depth, problem.width_bounds(count)[1])[1])

    def narrow_fails(i: int) -> bool:
        return not _strength_ok(problem.point(counts[i], depth, problem.h_lo)[1])

    start = _first(spacing_ok, 0, len(counts) - 1)
    fails = _first(narrow_fails, 0, len(counts) - 1)
    top = counts[-1] if fails is None else counts[max(fails - 1, 0)]
    favourable = problem.point(counts[0], depth, problem.h_lo)[1]
    return _Plan(None if start is None else counts[start], top, favourable)


def _strength_ok(margins: np.ndarray) -> bool:
    """Stress and closure strain met (the two that narrow, shallow notches cannot fix)."""
    return bool(min(margins[0], margins[1]) >= -FEASIBLE_TOL)


def _score(run: SolverRun) -> float:
    """Theta_max when feasible, else the (negative) worst margin minus 10."""
    return run.bending_angle_max if run.feasible else min(run.constraints, default=-1.0) - 10.0


def _search(
    problem: _Problem, method: str, plan: _Plan, depth0: float, tick: Callable[[str], None]
) -> tuple[SolverRun, list[SolverRun]]:
    """Best notch count for one method. Theta*(N) is unimodal: with a start count, walk
    from it while it improves (usually 3 solves); otherwise golden-section search [2, top]."""
    runs: dict[int, SolverRun] = {}

    def run(count: int) -> SolverRun:
        if count not in runs:
            runs[count] = _solve_count(problem, count, method, depth0)
            tick(f"{method}: N = {count}, Θ_max {math.degrees(runs[count].bending_angle_max):.1f}°")
        return runs[count]

    lo, hi = problem.counts()[0], plan.top
    if plan.start is not None:
        best = run(min(max(plan.start, lo), hi))
        for step in (-1, 1):
            count = best.count + step
            while lo <= count <= hi and _score(run(count)) > _score(best) * (1.0 + 1e-9):
                best = runs[count]
                count += step
    else:
        ratio = (math.sqrt(5.0) - 1.0) / 2.0
        a, b = lo, hi
        while b - a > 2:
            c = b - max(1, round(ratio * (b - a)))
            d = a + max(1, round(ratio * (b - a)))
            if c >= d:
                c, d = (a + b) // 2, (a + b) // 2 + 1
            if _score(run(c)) >= _score(run(d)):
                b = d
            else:
                a = c
        best = max((run(count) for count in range(a, b + 1)), key=_score)
    return best, [runs[c] for c in sorted(runs)]


# ----------------------------------------------------------------------------------------
# Rounding, re-check, results
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TubeOptimum:
    """The optimised, rounded and re-checked design for one stock tube."""

    tube: StockTube
    feasible: bool
    """A rounded design passes the full check."""
    design: Design | None
    bending_angle_max: float
    """rad, of the rounded design (0 when infeasible)."""
    runs: tuple[SolverRun, ...]
    """Best run of each method."""
    history: tuple[SolverRun, ...]
    """Every (method, N) solve."""
    check: CheckResult | None
    message: str
    evaluations: int
    elapsed_ms: float

    @property
    def agreement(self) -> float:
        """Relative spread of Theta_max between the methods (0 = identical)."""
        angles = [r.bending_angle_max for r in self.runs if r.feasible]
        if len(angles) < 2 or max(angles) <= 0.0:
            return math.inf
        return (max(angles) - min(angles)) / max(angles)

    def to_dict(self) -> dict[str, Any]:
        """JSON form of one candidate."""
        out: dict[str, Any] = {
            "tube": self.tube.name,
            "outer_diameter_mm": self.tube.outer_diameter,
            "inner_diameter_mm": self.tube.inner_diameter,
            "feasible": self.feasible,
            "bending_angle_max_deg": math.degrees(self.bending_angle_max),
            "message": self.message,
            "solvers": [r.to_dict() for r in self.runs],
            "evaluations": self.evaluations,
            "elapsed_ms": self.elapsed_ms,
        }
        if self.design is not None:
            out["design"] = _design_keys(self.design)
        if self.check is not None:
            out["utilisation"] = self.check.utilisation
            out["passes"] = self.check.passes
            out["tip_deflection_mm"] = self.check.tip_deflection
            out["closure_strain"] = self.check.closure_strain
            out["closing_tension_n"] = (
                self.check.closing_tension if math.isfinite(self.check.closing_tension) else None
            )
        return out


def _design_keys(design: Design) -> dict[str, Any]:
    """The optimised design keys (dotted) and values."""
    n = design.notches
    return {
        "tube.outer_diameter": design.tube.outer_diameter,
        "tube.inner_diameter": design.tube.inner_diameter,
        "cables.bending_cable_offset": design.cables.bending_cable_offset,
        "notches.count": n.count,
        "notches.depth": n.depth,
        "notches.width": n.width,
        "notches.spacing": n.spacing,
        "notched_length_mm": sum(n.widths) + sum(n.spacings),
    }


def _grid(value: float, res: float, up: bool) -> float:
    """Round to the laser resolution (mm), up or down, without float dust."""
    steps = math.ceil(value / res - 1e-9) if up else math.floor(value / res + 1e-9)
    return round(steps * res, 9)


@dataclass(frozen=True)
class _Rounded:
    """Outcome of rounding one optimum to the laser resolution."""

    design: Design | None
    check: CheckResult | None
    failures: tuple[str, ...]
    """Per rounded depth tried without success: which criterion failed."""


def _rounded(problem: _Problem, run: SolverRun) -> _Rounded:
    """Round to the laser resolution and re-check with the full `check`: for the depth
    rounded up and down, the widest grid width (from the optimum's, rounded up, stepping
    down) whose design passes; the spacing is the nearest grid value that keeps the notched
    length and the minimum spacing. The candidate with the larger Theta_max wins."""
    res, n = problem.res, run.count
    u_min = _grid(problem.base.optimisation.min_spacing, res, True)
    best: tuple[float, Design, CheckResult] | None = None
    failures = []
    for depth in sorted({_grid(run.depth, res, True), _grid(run.depth, res, False)}):
        width = _grid(run.width, res, True)
        last: CheckResult | None = None
        for _ in range(MAX_ROUNDING_STEPS):
            if width < problem.h_lo - 1e-12:
                break
            spacing = max(round(round(problem.spacing(n, width) / res) * res, 9), u_min)
            values = {**problem.values(n, depth, width), "notches.spacing": spacing}
            try:
                result = check(problem.base.with_values(values))
            except DesignError:
                result = None
            if result is not None and result.passes:
                if best is None or result.bending_angle_max > best[0]:
                    best = (result.bending_angle_max, result.design, result)
                break
            last = result or last
            width_free = problem.base.notches.stop_gap == 0.0
            if last is not None and width_free and not last.criteria[1].ok:
                break  # a plain notch's closure strain does not depend on its width
            width = round(width - res, 9)
        else:
            last = None
        if last is not None and (best is None or best[1].notches.depth != depth):
            failed = ", ".join(c.name for c in last.criteria if not c.ok)
            failures.append(f"depth {depth:g} mm fails {failed} at every width")
    if best is None:
        return _Rounded(None, None, tuple(failures))
    return _Rounded(best[1], best[2], tuple(failures))


def _tube_design(design: Design, tube: StockTube) -> Design:
    """The design moved onto a stock tube: the bending cable on the new inner wall and a
    depth valid in any wall (a start only: the optimiser sets it)."""
    if (tube.outer_diameter, tube.inner_diameter) == (
        design.tube.outer_diameter,
        design.tube.inner_diameter,
    ):
        return design
    r_o, r_i = 0.5 * tube.outer_diameter, 0.5 * tube.inner_diameter
    # Bilateral: beam half-angle 30 deg; unilateral: a cut just past the axis.
    depth = 0.5 * r_o if design.notches.pattern == "bilateral" else r_o + 0.5 * (r_o - r_i)
    return design.with_values(
        {
            "tube.outer_diameter": tube.outer_diameter,
            "tube.inner_diameter": tube.inner_diameter,
            "cables.bending_cable_offset": r_i - 0.5 * design.cables.cable_diameter,
            "notches.depth": depth,
        }
    )


def _infeasible_message(problem: _Problem, runs: Sequence[SolverRun]) -> str:
    """Names the constraint that cannot be met (the worst margin of the least-violating run)."""
    valid = [r for r in runs if r.constraints]
    if not valid:
        return "no valid design in the variable bounds"
    least = max(valid, key=lambda r: min(r.constraints))
    worst = int(np.argmin(least.constraints))
    name = CONSTRAINTS[worst]
    return (
        f"{name} cannot be met ({CONSTRAINT_KEYS[name]}): the best design found misses it by "
        f"{100 * -least.constraints[worst]:.1f} % (N = {least.count}, depth {least.depth:.3f} mm, "
        f"width {least.width:.3f} mm)"
    )


def _hopeless_message(problem: _Problem, plan: _Plan, depth: float) -> str:
    """Why even the most favourable design (two notches of the narrowest width, cut to the
    shallowest depth the closure strain allows) fails."""
    margins = plan.favourable
    name = CONSTRAINTS[int(np.argmin(margins[:2]))]
    width = problem.h_lo
    if name == "closure strain":
        deepest = problem.depth_bounds[1]
        return (
            f"closure strain cannot be met ({CONSTRAINT_KEYS[name]}): even the deepest notch "
            f"manufacturing.min_beam_width allows (depth {deepest:.3f} mm) closes "
            f"{100 * -margins[1]:.1f} % beyond the recoverable strain"
        )
    return (
        f"stress utilisation cannot be met ({CONSTRAINT_KEYS[name]}): even two notches of the "
        f"narrowest width {width:.3f} mm at depth {depth:.3f} mm reach utilisation "
        f"{1.0 - margins[0]:.2f} under the transverse load"
    )


def optimise_tube(
    design: Design,
    tube: StockTube | None = None,
    progress: Progress | None = None,
    methods: Sequence[str] = METHODS,
) -> TubeOptimum:
    """Optimise the segment for one tube (the design's own when None) with every method,
    then round the best optimum to the laser resolution and re-check it with `check`."""
    start = time.perf_counter()
    tube = tube or StockTube("design tube", design.tube.outer_diameter, design.tube.inner_diameter)
    report = progress or (lambda fraction, message: None)
    try:
        problem = _Problem(_tube_design(design, tube))
    except DesignError as exc:
        return TubeOptimum(tube, False, None, 0.0, (), (), None, str(exc), 0, 0.0)
    depth0 = problem.closure_depth()
    plan = _plan(problem, depth0)
    done = [0]
    expected = 4 * len(methods)

    def tick(message: str) -> None:
        done[0] += 1
        report(min(0.9, done[0] / expected), f"{tube.name}: {message}")

    best_runs, history = [], []
    if _strength_ok(plan.favourable):
        for method in methods:
            best, runs = _search(problem, method, plan, depth0, tick)
            best_runs.append(best)
            history.extend(runs)
    winner = max(best_runs, key=lambda r: (r.feasible, r.bending_angle_max), default=None)
    rounded, result = (None, None)
    if winner is None:
        message = _hopeless_message(problem, plan, depth0)
    elif winner.feasible:
        report(0.95, f"{tube.name}: rounding to {problem.res:g} mm and re-checking")
        outcome = _rounded(problem, winner)
        rounded, result = outcome.design, outcome.check
    if winner is None:
        pass
    elif rounded is not None and result is not None:
        message = (
            f"N = {rounded.notches.count}, depth {rounded.notches.depth:g} mm, width "
            f"{rounded.notches.width:g} mm, spacing {rounded.notches.spacing:g} mm: "
            f"Θ_max {math.degrees(result.bending_angle_max):.1f}°, utilisation "
            f"{result.utilisation:.3f}"
        )
    elif winner.feasible:
        message = (
            f"the optimum (Θ_max {math.degrees(winner.bending_angle_max):.1f}°, depth "
            f"{winner.depth:.4f} mm) does not survive rounding to the "
            f"{problem.res:g} mm laser resolution: " + "; ".join(outcome.failures)
        )
    else:
        message = _infeasible_message(problem, history)
    report(1.0, f"{tube.name}: {message}")
    return TubeOptimum(
        tube=tube,
        feasible=rounded is not None,
        design=rounded,
        bending_angle_max=result.bending_angle_max if result is not None else 0.0,
        runs=tuple(best_runs),
        history=tuple(history),
        check=result,
        message=message,
        evaluations=problem.evaluations,
        elapsed_ms=(time.perf_counter() - start) * 1e3,
    )


@dataclass(frozen=True)
class OptimisationResult:
    """Result of `optimise`: the best design over the stock tubes and every candidate."""

    design: Design
    """The best rounded, re-checked design."""
    bending_angle_max: float
    """rad, its Theta with every notch closed."""
    solvers: tuple[SolverRun, ...]
    """Each method's optimum for the best tube (before rounding)."""
    candidates: tuple[TubeOptimum, ...]
    """Every tube, ranked: feasible first, then the larger Theta_max, then the smaller OD."""
    messages: tuple[str, ...] = field(default=())
    elapsed_ms: float = 0.0

    @property
    def best(self) -> TubeOptimum:
        """The top candidate."""
        return self.candidates[0]

    def to_dict(self) -> dict[str, Any]:
        """The keys of `notchtube optimise --json` (interfaces.md)."""
        best = self.best
        return {
            "best": _design_keys(self.design),
            "name": self.design.name,
            "bending_angle_max_deg": math.degrees(self.bending_angle_max),
            "solvers": [r.to_dict() for r in self.solvers],
            "solver_agreement": best.agreement if math.isfinite(best.agreement) else None,
            "candidates": [c.to_dict() for c in self.candidates],
            "check": best.check.to_dict() if best.check is not None else None,
            "design": self.design.to_dict(),
            "messages": list(self.messages),
            "elapsed_ms": self.elapsed_ms,
        }


def _rank_key(c: TubeOptimum) -> tuple[bool, float, float]:
    return (not c.feasible, -c.bending_angle_max, c.tube.outer_diameter)


def optimise(
    design: Design,
    stock: str | Path | Sequence[StockTube] | None = None,
    progress: Progress | None = None,
) -> OptimisationResult:
    """Maximise Theta_max (model.md §10) for the design's tube (`stock` None), a catalogue
    file ("default" = the shipped static/stock_tubes.toml) or a list of tubes; every tube is
    optimised with both methods, rounded to the laser resolution, re-checked and ranked.

    Raises DesignError naming the constraint that cannot be met when no tube works.
    """
    start = time.perf_counter()
    if stock is None:
        tubes: tuple[StockTube, ...] = (
            StockTube("design tube", design.tube.outer_diameter, design.tube.inner_diameter),
        )
    elif isinstance(stock, (str, Path)):
        tubes = load_stock(None if str(stock) == "default" else stock)
    else:
        tubes = tuple(stock)
    report = progress or (lambda fraction, message: None)
    results = []
    for i, tube in enumerate(tubes):

        def sub(fraction: float, message: str, i: int = i) -> None:
            report((i + fraction) / len(tubes), message)

        results.append(optimise_tube(design, tube, sub))
    ranked = tuple(sorted(results, key=_rank_key))
    top = ranked[0]
    if top.design is None:
        key = next((CONSTRAINT_KEYS[n] for n in CONSTRAINTS if n in top.message), "optimisation")
        raise DesignError(key, f"no stock tube gives a feasible design: {top.message}")
    name = f"Optimised (passes {design.load.transverse_tip_force:g} N)"
    if len(tubes) > 1:
        name += f", {top.tube.name}"
    best = top.design.with_values({"name": name})
    messages = [f"{c.tube.name}: {c.message}" for c in ranked]
    if math.isfinite(top.agreement):
        messages.append(
            f"methods {', '.join(r.method for r in top.runs)} agree on Θ_max within "
            f"{100 * top.agreement:.2f} %"
        )
    return OptimisationResult(
        design=best,
        bending_angle_max=top.bending_angle_max,
        solvers=top.runs,
        candidates=ranked,
        messages=tuple(messages),
        elapsed_ms=(time.perf_counter() - start) * 1e3,
    )


def benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """`notchtube bench` entries: one stock-tube optimisation (both methods, rounding and
    re-check; target 3 s) and, unless `quick`, the whole shipped catalogue (target 30 s).
    Section tables cached by earlier runs make repeats faster than a first run."""
    from notchtube.solvers.timing import timeit

    design = Design.default()
    out = {
        "optimise_one_tube": {
            **timeit(lambda: optimise_tube(design), 1 if quick else 3, warmup=0),
            "target_ms": 3000.0,
        }
    }
    if not quick:
        out["optimise_catalogue"] = {
            **timeit(lambda: optimise(design, "default"), 1, warmup=0),
            "target_ms": 30000.0,
        }
    return out
