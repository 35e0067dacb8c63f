"""Rounding to the laser resolution, the full re-check, and the results: one tube
(`optimise_tube`) and the ranked catalogue (`optimise`)."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from notchtube.solvers.design import Design, DesignError
from notchtube.solvers.optimise._problem import (
    CONSTRAINT_KEYS,
    CONSTRAINTS,
    METHODS,
    Problem,
    Progress,
    SolverRun,
)
from notchtube.solvers.optimise._search import Plan, plan_counts, search, strength_ok
from notchtube.solvers.optimise._stock import StockTube, load_stock
from notchtube.solvers.stress import CheckResult, check

MAX_ROUNDING_STEPS = 16
"""Laser-resolution steps the width may drop while rounding before giving up."""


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


def _rounded(problem: Problem, run: SolverRun) -> _Rounded:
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


def _judged(result: CheckResult) -> str:
    """ " (x 1.94 knock-down: 0.99)" when the check judges the utilisation with a
    knock-down, else ""."""
    row = next((c for c in result.criteria if c.name == "stress utilisation"), None)
    if row is None or abs(row.value - result.utilisation) <= 1e-12 * max(1.0, row.value):
        return ""
    return f" (x {row.value / result.utilisation:.3g} knock-down: {row.value:.2f})"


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


def _infeasible_message(problem: Problem, runs: Sequence[SolverRun]) -> str:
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


def _hopeless_message(problem: Problem, plan: Plan, depth: float) -> str:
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
        problem = Problem(_tube_design(design, tube))
    except DesignError as exc:
        return TubeOptimum(tube, False, None, 0.0, (), (), None, str(exc), 0, 0.0)
    depth0 = problem.closure_depth()
    plan = plan_counts(problem, depth0)
    done = [0]
    expected = 4 * len(methods)

    def tick(message: str) -> None:
        done[0] += 1
        report(min(0.9, done[0] / expected), f"{tube.name}: {message}")

    best_runs, history = [], []
    if strength_ok(plan.favourable):
        for method in methods:
            best, runs = search(problem, method, plan, depth0, tick)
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
            f"{result.utilisation:.3f}{_judged(result)}"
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
    """Maximise Theta_max (docs/model.md §10) for the design's tube (`stock` None), a catalogue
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
        where = "no stock tube gives" if stock is not None else "the design's tube gives no"
        raise DesignError(key, f"{where} feasible design: {top.message}")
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
