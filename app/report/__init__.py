"""Design-review reports: one self-contained HTML document (and its PDF) with the design
table, the model and its validity, the stress check with every criterion's margin, the
per-notch table, the plots, rendered views of the coloured bent tube, the cut pattern and,
when given, an FEA comparison and a baseline design (`notchtube report`, and the
dashboard's "Download report" buttons).

- `_collect.py`: `ReportRequest` -> `ReportData` (every computed part);
- `_plots.py`: the dashboard's plots recorded as charts; `_svg.py`: charts as SVG;
- `_views.py`: software-rendered views (`geometry.render`) and the colour legend;
- `_html.py`: the HTML document; `_pdf.py`: the PDF (WeasyPrint).
"""

from __future__ import annotations

from dataclasses import dataclass

from notchtube.app.report._collect import (
    DesignResults,
    ReportData,
    ReportError,
    ReportRequest,
    collect,
    design_results,
)
from notchtube.app.report._dashboard import REPORT_DOWNLOADS, dashboard_request, report_download
from notchtube.app.report._html import SECTIONS, report_html
from notchtube.app.report._pdf import html_to_pdf

__all__ = [
    "REPORT_DOWNLOADS",
    "REPORT_FORMATS",
    "SECTIONS",
    "DesignResults",
    "Report",
    "ReportData",
    "ReportError",
    "ReportRequest",
    "build_report",
    "collect",
    "dashboard_request",
    "design_results",
    "html_to_pdf",
    "report_download",
    "report_file",
    "report_html",
]

REPORT_FORMATS = ("html", "pdf")
"""File formats of a report."""


@dataclass(frozen=True, eq=False)
class Report:
    """A made report: its data, the HTML text and (when asked for) the PDF bytes."""

    data: ReportData
    html: str
    pdf: bytes | None


def build_report(request: ReportRequest, pdf: bool = False) -> Report:
    """Compute and write the report of `request` in memory (HTML always, PDF when `pdf`)."""
    data = collect(request)
    html = report_html(data)
    return Report(data, html, html_to_pdf(html) if pdf else None)


def report_file(request: ReportRequest, fmt: str) -> tuple[str, bytes]:
    """(file name, bytes) of the report as "html" or "pdf" (the dashboard's download; the
    name derives from the design name reduced to safe characters)."""
    from notchtube.app.dashboard._downloads import safe_stem

    if fmt not in REPORT_FORMATS:
        raise ReportError("report", f"format {fmt!r} is not one of {', '.join(REPORT_FORMATS)}")
    report = build_report(request, pdf=fmt == "pdf")
    stem = f"{safe_stem(request.design.name)}-review"
    if fmt == "pdf":
        assert report.pdf is not None
        return f"{stem}.pdf", report.pdf
    return f"{stem}.html", report.html.encode("utf-8")
