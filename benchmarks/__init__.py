"""`notchtube bench`: timings of the operations that must stay fast.

Test tooling of the source checkout, not shipped in the wheel: the command line finds
this folder next to the installed package (an editable install) and imports it as the
`benchmarks` package. Each module of `MODULES` provides
`benchmarks(quick: bool) -> dict[str, dict[str, float]]` (entries with `median_ms`,
`p95_ms` and usually `runs` and `target_ms`). Measures with time.perf_counter over
repeated runs; no assertions (this is a benchmark, not a test).
"""

from __future__ import annotations

import importlib

MODULES = (
    "benchmarks.solvers",
    "benchmarks.stress",
    "benchmarks.optimise",
    "benchmarks.geometry",
    "benchmarks.dashboard",
    "benchmarks.fea",
    "benchmarks.sweep",
    "benchmarks.report",
)
"""The benchmark modules, in the order of the report."""


def run_benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """Every benchmark, keyed by operation name; a missing module is an error, never a
    silently shorter report."""
    out: dict[str, dict[str, float]] = {}
    for name in MODULES:
        out.update(importlib.import_module(name).benchmarks(quick))
    return out
