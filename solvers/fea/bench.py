"""`notchtube bench` entry of the FEA: wall time and peak memory of `verify` on design D1.
Runs in a fresh child process so its peak RSS is the FEA's own; measures only, asserts nothing.
"""

from __future__ import annotations

import resource
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

import numpy as np

TARGET_MS = 60000.0
"""Performance target: three notches at the default refinement within 60 s."""
QUICK_REFINEMENT = 1
"""Coarse mesh of the quick benchmark."""


def _run(refinement: int, repeat: int) -> tuple[list[float], float, int]:
    """In the child: wall times (ms) of `repeat` verifications, peak RSS (MB), elements."""
    from notchtube.solvers.design import Design
    from notchtube.solvers.fea.verify import verify

    design = Design.default()
    samples, elements = [], 0
    for _ in range(repeat):
        start = time.perf_counter()
        elements = verify(design, 3, refinement).elements
        samples.append((time.perf_counter() - start) * 1e3)
    return samples, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, elements


def benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """`fea_3_notches`: D1, three notches, default refinement, 3 runs (quick: once, coarse)."""
    from notchtube.solvers.fea.mesh import DEFAULT_REFINEMENT

    refinement, repeat = (QUICK_REFINEMENT, 1) if quick else (DEFAULT_REFINEMENT, 3)
    with ProcessPoolExecutor(1, mp_context=get_context("spawn")) as pool:
        samples, peak_mb, elements = pool.submit(_run, refinement, repeat).result()
    return {
        "fea_3_notches": {
            "median_ms": float(np.median(samples)),
            "p95_ms": float(np.percentile(samples, 95)),
            "runs": len(samples),
            "target_ms": TARGET_MS,
            "peak_memory_mb": peak_mb,
            "refinement": refinement,
            "elements": elements,
        }
    }
