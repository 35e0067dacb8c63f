"""The dashboard's "Download report" buttons: the report of the pose and colour mode on
screen, with the pinned baseline and the last FEA of this design when there are.
Called on a background task, never on a callback thread."""

from __future__ import annotations

from typing import Any

from notchtube.app.report._collect import ReportRequest
from notchtube.solvers.bending import State

REPORT_DOWNLOADS = {"report-html": "html", "report-pdf": "pdf"}
"""Session export format -> report file format."""


def dashboard_request(
    state: State,
    colour_mode: str,
    baseline: Any = None,
    fea: dict[str, Any] | None = None,
    fea_stale_for: str = "",
) -> ReportRequest:
    """The request for the pose of `state` (its design, tensions and branch) coloured by
    `colour_mode`; `baseline` is the pinned baseline (anything with a `.design`, or None)
    and `fea` the tab's last FEA of this design (`FeaResult.to_dict()`), or None."""
    design = state.design
    fea_report = fea
    base = None if baseline is None else baseline.design
    return ReportRequest(
        design=design,
        unloading=bool(state.unloading),
        colour_mode=colour_mode,
        source="dashboard",
        baseline=base,
        baseline_source="" if base is None else f"pinned in the dashboard: {base.name}",
        fea=fea_report,
        fea_source="" if fea_report is None else "Verify with FEA in the dashboard",
        fea_stale_for="" if fea_report is not None else fea_stale_for,
    )


def report_download(
    state: State | None,
    colour_mode: str,
    fmt: str,
    baseline: Any = None,
    fea: dict[str, Any] | None = None,
    fea_stale_for: str = "",
) -> tuple[str, bytes]:
    """(file name, bytes) of the report download `fmt` ("report-html" or "report-pdf")."""
    from notchtube.app.report import report_file

    if state is None:
        raise ValueError("no pose solved yet")
    request = dashboard_request(state, colour_mode, baseline, fea, fea_stale_for)
    return report_file(request, REPORT_DOWNLOADS[fmt])
