"""`notchtube bench` entries of the optimiser."""

from __future__ import annotations

from notchtube.solvers.design import Design
from notchtube.solvers.optimise import optimise, optimise_tube


def benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """`notchtube bench` entries: one stock-tube optimisation (both methods, rounding and
    re-check; target 3 s) and, unless `quick`, the whole shipped catalogue (target 30 s).
    Section tables cached by earlier runs make repeats faster than a first run.

    Runs on the FE-corrected model (the default, docs/model.md §13), the live model the
    budget is about. The one tube is the `optimised` preset's 4.0 x 3.5 tube, the catalogue's
    only one with a feasible design for the default 1 N problem (an infeasible search is
    not the operation the target is about)."""
    from notchtube.solvers.timing import timeit

    design = Design.preset("optimised")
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
