"""`notchtube bench` entries of the FEA: wall time and peak memory of `verify` (three
notches) and of one notch cell on design D1. Each runs in a fresh child process so its peak
RSS is the FEA's own; measures only, asserts nothing.
"""

from __future__ import annotations

import resource
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

import numpy as np

TARGET_MS = 60000.0
"""Performance target: three notches at the default refinement within 60 s."""
AS_CUT_TARGET_MS = 60000.0
"""Performance target (issue 12): the as-cut study of three notches converged (levels 1
and 2 within 5 %) within 60 s and 4 GiB."""
AS_CUT_LEVELS = (1, 2)
"""Levels of the as-cut benchmark: the two a converged study needs."""
CELL_TARGET_MS = 10000.0
"""Performance target: one notch cell (solvers.fea.cell) at its default refinement in 10 s."""
QUICK_REFINEMENT = 1
"""Coarse mesh of the quick benchmark."""


def _run(task: str, refinement: int, repeat: int) -> tuple[list[float], float, int]:
    """In a fresh child process (so the peak RSS is this task's): wall times (ms) of
    `repeat` runs of `task` on D1 ("verify": three notches; "cell": the first notch cell,
    periodic ends), the peak RSS (MB) and the element count."""
    from notchtube.solvers.design import Design
    from notchtube.solvers.fea.cell import characterise_cell
    from notchtube.solvers.fea.verify import verify

    design = Design.default()
    samples, elements = [], 0
    for _ in range(repeat):
        start = time.perf_counter()
        if task == "verify":
            elements = verify(design, 3, refinement).elements
        elif task == "as-cut":
            from notchtube.solvers.fea.ascut import refinement_study

            study = refinement_study(design, 3, AS_CUT_LEVELS)
            elements = study.levels[-1].unknowns if study.converged else -1
        else:
            elements = characterise_cell(design, 0, refinement).elements
        samples.append((time.perf_counter() - start) * 1e3)
    return samples, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, elements


def benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """`fea_3_notches`: D1, three notches, default refinement, 3 runs (quick: once, coarse);
    `fea_one_notch_cell`: D1's first notch cell (periodic ends), same refinement and runs;
    `fea_as_cut_3_notches_converged` (not with quick): D1's as-cut study at levels 1 and 2,
    once ("elements" holds the finest level's unknowns, -1 when it did not converge)."""
    from notchtube.solvers.fea.mesh import DEFAULT_REFINEMENT

    refinement, repeat = (QUICK_REFINEMENT, 1) if quick else (DEFAULT_REFINEMENT, 3)
    out = {}
    tasks = [
        ("fea_one_notch_cell", "cell", CELL_TARGET_MS, repeat),
        ("fea_3_notches", "verify", TARGET_MS, repeat),
    ]
    if not quick:
        tasks.append(("fea_as_cut_3_notches_converged", "as-cut", AS_CUT_TARGET_MS, 1))
    for name, task, target, runs in tasks:
        with ProcessPoolExecutor(1, mp_context=get_context("spawn")) as pool:
            samples, peak_mb, elements = pool.submit(_run, task, refinement, runs).result()
        out[name] = {
            "median_ms": float(np.median(samples)),
            "p95_ms": float(np.percentile(samples, 95)),
            "runs": len(samples),
            "target_ms": target,
            "peak_memory_mb": peak_mb,
            "refinement": AS_CUT_LEVELS[-1] if task == "as-cut" else refinement,
            "elements": elements,
        }
    return out
