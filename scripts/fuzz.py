"""Fuzz a larger budget of random designs through solve, check, gripper, meshes and exports.

    python scripts/fuzz.py 3000 [--seed 1] [--jobs 2] [--mesh-every 10]

Uses the sampler and the per-design pipeline of tests/test_fuzz.py (one copy), drawing with
`random.Random`. Prints: designs tried and accepted, failures by kind (exception type and
first line), and the distribution of warm solve times (median, p95, p99, max, ms).
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import random
import sys
import time
import traceback
from collections import Counter
from collections.abc import Sequence
from multiprocessing import Pool
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


def _suite() -> Any:
    spec = importlib.util.spec_from_file_location("fuzz_suite", ROOT / "tests" / "test_fuzz.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class RandomDraw:
    """`Draw` on `random.Random`, with 5 % of floats on a bound (where bugs live)."""

    def __init__(self, rng: random.Random) -> None:
        self.rng = rng

    def uniform(self, lo: float, hi: float) -> float:
        u = self.rng.random()
        if u < 0.025:
            return lo
        if u < 0.05:
            return hi
        return self.rng.uniform(lo, hi)

    def integer(self, lo: int, hi: int) -> int:
        return self.rng.randint(lo, hi)

    def choice(self, options: Sequence[Any]) -> Any:
        return self.rng.choice(list(options))

    def boolean(self, p: float = 0.5) -> bool:
        return self.rng.random() < p


def _run(job: tuple[int, int, int]) -> tuple[int, str, dict[str, float] | None, dict[str, Any]]:
    """One design: (index, outcome "ok"/"rejected"/failure kind, timings, values)."""
    index, seed, mesh_every = job
    suite = _suite() if "suite" not in globals() else globals()["suite"]
    globals()["suite"] = suite
    values = suite.sample_values(RandomDraw(random.Random(seed * 1_000_003 + index)))
    try:
        timings = suite.exercise(values, meshes=mesh_every > 0 and index % mesh_every == 0)
    except Exception as exc:
        first = (str(exc).splitlines() or [""])[0][:120]
        where = traceback.extract_tb(exc.__traceback__)[-1]
        kind = f"{type(exc).__name__}: {first} [{Path(where.filename).name}:{where.lineno}]"
        return index, kind, None, values
    return index, "ok" if timings else "rejected", timings, values


def _percentile(sorted_values: list[float], q: float) -> float:
    if not sorted_values:
        return math.nan
    k = min(len(sorted_values) - 1, max(0, math.ceil(q * len(sorted_values)) - 1))
    return sorted_values[k]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("designs", type=int, nargs="?", default=500)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=1, help="worker processes")
    parser.add_argument(
        "--mesh-every", type=int, default=10, help="mesh and export every k-th design (0: never)"
    )
    parser.add_argument("--slow-ms", type=float, default=50.0, help="list warm solves above this")
    args = parser.parse_args(argv)
    jobs = [(i, args.seed, args.mesh_every) for i in range(args.designs)]
    start = time.perf_counter()
    if args.jobs > 1:
        with Pool(args.jobs) as pool:
            results = pool.map(_run, jobs, chunksize=8)
    else:
        results = [_run(job) for job in jobs]
    elapsed = time.perf_counter() - start
    outcomes = Counter(kind for _, kind, _, _ in results)
    failures = {k: n for k, n in outcomes.items() if k not in ("ok", "rejected")}
    warm = sorted(t["solve_warm_ms"] for _, _, t, _ in results if t)
    print(f"designs tried: {args.designs} in {elapsed:.1f} s (seed {args.seed})")
    print(
        f"  valid (ran everything): {outcomes['ok']}, rejected by validation: "
        f"{outcomes['rejected']}, failures: {sum(failures.values())}"
    )
    for kind, n in sorted(failures.items(), key=lambda kv: -kv[1]):
        print(f"  {n:5d}  {kind}")
    if warm:
        print(
            f"warm solve ms over {len(warm)} designs: median {_percentile(warm, 0.5):.2f}, "
            f"p95 {_percentile(warm, 0.95):.2f}, p99 {_percentile(warm, 0.99):.2f}, "
            f"max {warm[-1]:.2f}; above {args.slow_ms:g} ms: "
            f"{sum(t > args.slow_ms for t in warm)}"
        )
    slow = sorted(
        (
            (t["solve_warm_ms"], i)
            for i, _, t, _ in results
            if t and t["solve_warm_ms"] > args.slow_ms
        ),
        reverse=True,
    )[:5]
    for ms, i in slow:
        print(f"  slow design #{i}: {ms:.1f} ms")
    shown = 0
    for i, kind, _, values in results:
        if kind not in ("ok", "rejected") and shown < 3:
            print(f"  failing design #{i}: {kind}\n    {values}")
            shown += 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
