"""`notchtube bench`: timings of the operations that must stay fast.

Measures with time.perf_counter over repeated runs and reports median and p95 in ms;
no assertions (this is a benchmark, not a test).
"""

from __future__ import annotations

import importlib

from notchtube.solvers.bending import solve
from notchtube.solvers.design import Design
from notchtube.solvers.timing import timeit


def bench_design(count: int) -> Design:
    """The benchmark design: D1 stretched to `count` bilateral notches, friction on."""
    return Design.default().with_values({"notches.count": count, "cables.friction": 0.15})


def solver_benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """Solve timings: 20 and 40 notches, friction and a tensioned gripper cable, at a
    mid-range pose (F_b = 1 N, F_g = 0.5 N: every notch open, the gripper cable wrapped)."""
    repeat = 40 if quick else 300
    out: dict[str, dict[str, float]] = {}
    for count, target in ((20, 2.0), (40, 5.0)):
        design = bench_design(count)
        solve(design, 1.0, 0.5)  # builds and caches the section tables
        row = timeit(lambda d=design: solve(d, 1.0, 0.5, with_influence=False), repeat)
        row["target_ms"] = target
        out[f"solve_{count}_notches_friction_gripper"] = row
        row = timeit(lambda d=design: solve(d, 1.0, 0.5), repeat)
        out[f"solve_{count}_notches_with_gripper_influence"] = row
    return out


BENCHMARK_MODULES = (
    "notchtube.solvers.stress",
    "notchtube.solvers.optimise",
    "notchtube.geometry.bench",
    "notchtube.app.bench_server",
    "notchtube.solvers.fea",
    "notchtube.app.sweep.bench",
)


def run_benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """Every benchmark, keyed by operation name. Each module of `BENCHMARK_MODULES`
    provides `benchmarks(quick: bool) -> dict[str, dict[str, float]]`; a missing module is
    an error, never a silently shorter report."""
    out = solver_benchmarks(quick)
    for name in BENCHMARK_MODULES:
        out.update(importlib.import_module(name).benchmarks(quick))
    return out
