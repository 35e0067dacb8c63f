"""Wall-clock timing of solver operations for the `benchmarks(quick)` hooks of solvers/.
Median and p95 over repeated runs with time.perf_counter; measures only, asserts nothing.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np


def timeit(func: Callable[[], Any], repeat: int, warmup: int = 1) -> dict[str, float]:
    """Median and p95 wall time of `func` in ms over `repeat` runs after `warmup` runs."""
    for _ in range(warmup):
        func()
    samples = np.empty(max(1, int(repeat)))
    for i in range(len(samples)):
        start = time.perf_counter()
        func()
        samples[i] = (time.perf_counter() - start) * 1e3
    return {
        "median_ms": float(np.median(samples)),
        "p95_ms": float(np.percentile(samples, 95)),
        "runs": len(samples),
    }
