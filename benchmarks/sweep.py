"""Sweep throughput for `notchtube bench`: points per second of `check` on a LocalCluster
of 1 and of 2 worker processes, and of `fea-cell` on 2.

Each cluster is started once and warmed up (imports, section tables) before the timed
sweeps; points are fresh Latin-hypercube designs (no cache hits). Rows: ``median_ms`` and
``p95_ms`` are wall ms per point over the repeats, ``points_per_s`` the median throughput.
"""

from __future__ import annotations

import logging
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from notchtube.app.sweep import SweepSpec, parse_spec, run_sweep


def _spec(task: str, samples: int, seed: int, settings: dict[str, Any] | None = None) -> SweepSpec:
    return parse_spec(
        {
            "sweep": {"task": task, "sampling": "lhs", "samples": samples, "seed": seed},
            "task": settings or {},
            "axes": {
                "notches": {"depth": {"min": 1.0, "max": 1.39}, "width": {"min": 0.2, "max": 0.4}}
            },
        }
    )


def _throughput(
    client: Any,
    folder: Path,
    task: str,
    points: int,
    repeat: int,
    settings: dict[str, Any] | None = None,
) -> dict[str, float]:
    """ms per point over `repeat` sweeps of `points` points (after one warm-up sweep)."""
    workers = len(client.scheduler_info()["workers"])
    run_sweep(
        _spec(task, 2 * workers, 10_000, settings), folder / f"warm-{task}.parquet", client=client
    )
    per_point = []
    for r in range(repeat):
        out = folder / f"{task}-{workers}-{r}.parquet"
        summary = run_sweep(_spec(task, points, 1 + r, settings), out, client=client)
        per_point.append(1e3 * summary.evaluate_s / max(1, summary.evaluated))
    ms = np.array(per_point)
    median = float(np.median(ms))
    return {
        "median_ms": median,
        "p95_ms": float(np.percentile(ms, 95)),
        "points_per_s": 1e3 / median if median > 0 else 0.0,
        "points": float(points),
        "workers": float(workers),
    }


def benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """Sweep throughput rows (quick: fewer and smaller sweeps)."""
    from distributed import Client, LocalCluster

    points, repeat = (40, 1) if quick else (200, 3)
    out: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory(prefix="notchtube-sweep-bench-") as tmp:
        folder = Path(tmp)
        for workers in (1, 2):
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
            try:
                with Client(cluster) as client:
                    out[f"sweep_check_{workers}_workers_per_point"] = _throughput(
                        client, folder, "check", points, repeat
                    )
                    if workers == 2:
                        settings = {"refinement": 1} if quick else {}
                        out["sweep_fea_cell_2_workers_per_point"] = _throughput(
                            client, folder, "fea-cell", 4 if quick else 8, 1, settings
                        )
            finally:
                cluster.close()
    return out
