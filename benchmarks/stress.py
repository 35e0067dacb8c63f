"""`notchtube bench` entry of the stress check."""

from __future__ import annotations

from notchtube.solvers.design import Design
from notchtube.solvers.stress import check


def benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """`notchtube bench` entry: the full check of a 20-notch design (D1 stretched, friction
    on), sweep of both branches, every notch, face and check point (target 20 ms median)."""
    from notchtube.solvers.timing import timeit

    design = Design.default().with_values({"notches.count": 20, "cables.friction": 0.15})
    check(design)  # builds the section tables once, as the dashboard does on a geometry edit
    row = timeit(lambda: check(design), 20 if quick else 100)
    return {"check_20_notches": {**row, "target_ms": 20.0}}
