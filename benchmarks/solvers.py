"""Solver timings for `notchtube bench`: `solve` at 20 and 40 notches."""

from __future__ import annotations

from notchtube.solvers.bending import solve
from notchtube.solvers.design import Design
from notchtube.solvers.timing import timeit


def bench_design(count: int) -> Design:
    """The benchmark design: D1 stretched to `count` bilateral notches, friction on. Beyond
    20 notches the notches are narrowed so the segment closes below a full turn (40 D1
    notches of 0.25 mm would close through 382 deg, which validation rejects): 40 notches
    of 0.2 mm close through 306 deg."""
    values: dict[str, object] = {"notches.count": count, "cables.friction": 0.15}
    if count > 20:
        values["notches.width"] = 0.2
    return Design.default().with_values(values)


def benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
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
