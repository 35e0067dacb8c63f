"""`notchtube bench` entries of the design-review report (`notchtube report`).

Each run reports a design not seen before (the notch depth moves by 0.1 µm per run), so
the check, the Θ sweep, the tube mesh and the three software renderings are all computed,
as after an edit in the dashboard. Measures wall time; asserts nothing.
"""

from __future__ import annotations

import itertools

from notchtube.app.report import ReportRequest, build_report
from notchtube.solvers.design import Design
from notchtube.solvers.timing import timeit

TARGETS_MS = {"report_html_d1": 5000.0, "report_pdf_d1": 15000.0}
"""Median targets, ms (issue 14: HTML within 5 s, PDF within 15 s)."""


def benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """The HTML report (collect + HTML) and the PDF report (collect + HTML + WeasyPrint)
    of D1 at 2 N with the default baseline pinned."""
    base = Design.default()
    step = itertools.count()

    def request() -> ReportRequest:
        depth = base.notches.depths[0] - 1e-4 * next(step)
        design = base.with_values({"notches.depth": depth, "cables.bending_tension": 2.0})
        return ReportRequest(design, baseline=base)

    repeat = 2 if quick else 5
    out = {
        "report_html_d1": timeit(lambda: build_report(request()), repeat),
        "report_pdf_d1": timeit(lambda: build_report(request(), pdf=True), repeat),
    }
    for name, row in out.items():
        row["target_ms"] = TARGETS_MS[name]
    return out
