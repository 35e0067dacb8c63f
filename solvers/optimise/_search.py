"""The search over notch counts shared by both methods: where to start, how far to go,
and the hill climb or golden-section search of Theta*(N)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from notchtube.solvers.optimise._problem import (
    FEASIBLE_TOL,
    Problem,
    SolverRun,
    feasible,
    solve_count,
)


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
class Plan:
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


def plan_counts(problem: Problem, depth: float) -> Plan:
    counts = problem.counts()

    def spacing_ok(i: int) -> bool:
        count = counts[i]
        return feasible(problem.point(count, depth, problem.width_bounds(count)[1])[1])

    def narrow_fails(i: int) -> bool:  # stress and closure strain only, as `favourable`
        return not strength_ok(problem.point(counts[i], depth, problem.h_lo)[1])

    start = _first(spacing_ok, 0, len(counts) - 1)
    fails = _first(narrow_fails, 0, len(counts) - 1)
    top = counts[-1] if fails is None else counts[max(fails - 1, 0)]
    # stress and closure strain only: the validated range's rings are not the question here
    favourable = problem.point(2, depth, problem.h_lo)[1]
    return Plan(None if start is None else counts[start], top, favourable)


def strength_ok(margins: np.ndarray) -> bool:
    """Stress and closure strain met (the two that narrow, shallow notches cannot fix)."""
    return bool(min(margins[0], margins[1]) >= -FEASIBLE_TOL)


def _score(run: SolverRun) -> float:
    """Theta_max when feasible, else the (negative) worst margin minus 10."""
    return run.bending_angle_max if run.feasible else min(run.constraints, default=-1.0) - 10.0


def search(
    problem: Problem, method: str, plan: Plan, depth0: float, tick: Callable[[str], None]
) -> tuple[SolverRun, list[SolverRun]]:
    """Best notch count for one method. Theta*(N) is unimodal: with a start count, walk
    from it while it improves (usually 3 solves); otherwise golden-section search [2, top]."""
    runs: dict[int, SolverRun] = {}

    def run(count: int) -> SolverRun:
        if count not in runs:
            runs[count] = solve_count(problem, count, method, depth0)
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
