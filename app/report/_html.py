"""The design-review report as one self-contained HTML document: every image a data: URI,
every style inline, no script and no external reference, so it opens offline and prints
(WeasyPrint makes the PDF from the same text).

Numbers and their wording come from `app/present` (the CLI's check text, the dashboard's
readouts and tables, the per-notch and criterion rows) and the plots from the dashboard's
plot code; this module lays them out. Every untrusted string (design name, file names,
messages that echo a value) goes through `html.escape`; markdown from `app/present` is
rendered with raw HTML disabled.
"""

from __future__ import annotations

import base64
import math
from html import escape
from typing import Any

from markdown_it import MarkdownIt
from notchtube.app.dashboard._plots import knock_down
from notchtube.app.present import (
    check_text,
    criterion_rows,
    fea_report_markdown,
    gripper_markdown,
    notch_rows,
    summary_markdown,
)
from notchtube.app.present._text import model_line
from notchtube.app.report._collect import DesignResults, ReportData
from notchtube.app.report._plots import PLOT_NAMES
from notchtube.app.report._svg import chart_svg
from notchtube.solvers.design import Design, key_rows

SECTIONS = (
    ("summary", "Verdict"),
    ("model", "Model and validity"),
    ("check", "Stress check"),
    ("pose", "Pose shown"),
    ("notches", "Per-notch results"),
    ("plots", "Plots"),
    ("views", "Rendered views"),
    ("cut-pattern", "Cut pattern"),
    ("gripper", "Gripper"),
    ("fea", "FEA comparison"),
    ("baseline", "Baseline comparison"),
    ("design", "Design"),
)
"""(id, heading) of every section, in order (each is a `<section id=...>`)."""
KEEP_TOGETHER = frozenset({"plots", "views", "cut-pattern"})
"""Sections of figures that the PDF keeps on one page with their heading (`section.keep`:
break-inside: avoid), so a heading never ends a page with its figures on the next. Each
is shorter than an A4 page; a longer one would still be split."""

CSS = """
@page { size: A4; margin: 14mm 12mm 16mm 12mm;
  @bottom-right { content: "page " counter(page) " of " counter(pages); font-size: 8pt; } }
body { font-family: "DejaVu Sans", Arial, sans-serif; font-size: 10pt; color: #1b1b1b;
  max-width: 1100px; margin: 0 auto; padding: 0 12px; }
h1 { font-size: 18pt; margin: 8px 0 2px; }
h2 { font-size: 13pt; border-bottom: 1px solid #bbb; margin-top: 18px; padding-bottom: 2px; }
h2, h3 { break-after: avoid; }
.meta { color: #555; font-size: 9pt; }
table { border-collapse: collapse; margin: 6px 0; font-size: 8.5pt; }
th, td { border: 1px solid #ccc; padding: 2px 6px; vertical-align: top; }
th { background: #f0f0f0; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.badge { display: inline-block; padding: 4px 14px; border-radius: 4px; color: #fff;
  font-weight: bold; font-size: 14pt; margin-right: 10px; }
.pass { background: #1e7f3c; } .fail { background: #b3202a; }
.ok { color: #1e7f3c; font-weight: bold; } .bad { color: #b3202a; font-weight: bold; }
.note { color: #555; font-style: italic; }
figure { display: inline-block; margin: 4px; vertical-align: top; break-inside: avoid; }
figure.view { width: 48%; } figure.view img { width: 100%; border: 1px solid #ddd; }
figure.chart { width: 48%; } figure.chart svg { width: 100%; height: auto; }
figcaption { font-size: 8.5pt; color: #444; text-align: center; }
img.cut { max-width: 100%; height: 120mm; border: 1px solid #ddd; background: #fff; }
section { break-inside: auto; }
section.keep { break-inside: avoid; }
p.lead { break-after: avoid; }
figure.cut { display: block; margin: 4px 0; }
"""

_MARKDOWN = MarkdownIt("commonmark", {"html": False}).enable("table")
"""Markdown of app/present to HTML; raw HTML in it is shown as text, never as markup."""


def markdown_html(text: str) -> str:
    """HTML of the markdown that `app/present` writes for the dashboard."""
    return str(_MARKDOWN.render(text))


def data_uri(mime: str, data: bytes) -> str:
    """A data: URI of `data` (base64)."""
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def fmt(value: Any, spec: str = ".6g") -> str:
    """A design or result value as the report shows it (escaped)."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return format(value, spec) if math.isfinite(value) else str(value)
    if isinstance(value, (list, tuple)):
        return ", ".join(fmt(v, spec) for v in value)
    return escape(str(value))


def _table(head: list[str], rows: list[list[str]], numeric: set[int] | None = None) -> str:
    """An HTML table; cells are HTML already (escaped by the caller)."""
    numeric = numeric or set()
    out = ["<table><thead><tr>", *(f"<th>{h}</th>" for h in head), "</tr></thead><tbody>"]
    for row in rows:
        out.append("<tr>")
        out += [
            f'<td class="num">{c}</td>' if i in numeric else f"<td>{c}</td>"
            for i, c in enumerate(row)
        ]
        out.append("</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def _section(ident: str, body: str) -> str:
    heading = dict(SECTIONS)[ident]
    keep = ' class="keep"' if ident in KEEP_TOGETHER else ""
    return f'<section id="{ident}"{keep}><h2>{escape(heading)}</h2>{body}</section>'


def _lines(text: str) -> tuple[list[str], list[str]]:
    """(headline lines, '- ' message lines) of a CLI text."""
    head, items = [], []
    for line in text.splitlines():
        (items if line.startswith("- ") else head).append(line.removeprefix("- "))
    return head, items


# -- sections ------------------------------------------------------------------------------
def _summary(data: ReportData) -> str:
    check = data.results.check
    if check is None:
        return (
            '<p><span class="badge fail">NO VERDICT</span>The stress check is not available '
            f"for this design: {escape(data.results.check_error)}</p>"
        )
    head, _ = _lines(check_text(check))
    verdict = "PASS" if check.passes else "FAIL"
    lines = "".join(f"<p>{escape(line)}</p>" for line in head)
    return (
        f'<p><span class="badge {verdict.lower()}" id="verdict">{verdict}</span>'
        f"<strong>{escape(data.request.design.name)}</strong></p>{lines}"
    )


def _model(data: ReportData) -> str:
    check = data.results.check_dict
    if check is None:
        return f'<p class="note">No stress check: {escape(data.results.check_error)}</p>'
    model = check["model"]
    band = model.get("band") or {}
    stress_kd = knock_down(check, "stress utilisation", "utilisation")
    deflection_kd = knock_down(check, "tip deflection", "tip_deflection_mm")
    rows = [
        ["model", escape(model_line(model))],
        ["notch correction (model.correction)", escape(str(model.get("correction")))],
        ["corrections version", escape(str(model.get("corrections_version") or "—"))],
        [
            "validated range",
            "inside" if model.get("valid") else '<span class="bad">OUTSIDE</span>',
        ],
        ["corner-stress model", escape(str(model.get("stress_model") or "—"))],
        [
            "knock-down applied before the verdict",
            f"stress utilisation × {stress_kd:.3g}, tip deflection × {deflection_kd:.3g}",
        ],
        [
            "validation band",
            escape(", ".join(f"{k} {100 * float(v):.1f} %" for k, v in band.items()) or "—"),
        ],
        ["torsion model", escape(str(check.get("torsion_model", "—")))],
        ["notchtube version", escape(data.version)],
    ]
    notes = model.get("messages") or []
    validity = (
        "<ul>" + "".join(f"<li>{escape(str(m))}</li>" for m in notes) + "</ul>"
        if notes
        else "<p>No validity-range messages: the design is inside the range the model was "
        "validated on.</p>"
    )
    return _table(["property", "value"], rows) + "<h3>Validity-range messages</h3>" + validity


def criterion_cells(name: str, value: float | None, limit: float, unit: str) -> tuple[str, str]:
    """(value, limit) of a criterion as shown: strains (no unit) in %, else with the unit."""
    if unit == "" and "strain" in name:
        shown = "unreachable" if value is None else f"{100 * value:.3g} %"
        return shown, f"{100 * limit:.3g} %"
    suffix = f" {unit}" if unit else ""
    return ("unreachable" if value is None else f"{value:.4g}{suffix}"), f"{limit:.4g}{suffix}"


def _check(data: ReportData) -> str:
    check = data.results.check
    if check is None:
        return f'<p class="note">Not available: {escape(data.results.check_error)}</p>'
    rows = []
    for row in criterion_rows(check):
        value, limit = criterion_cells(row.name, row.value, row.limit, row.unit)
        margin = "—" if row.margin is None else f"{100 * row.margin:+.1f} %"
        mark = '<span class="ok">ok</span>' if row.ok else '<span class="bad">fails</span>'
        rows.append([escape(row.name), value, limit, margin, mark])
    table = _table(["criterion", "value", "limit", "margin (of the limit)", ""], rows, {1, 2, 3})
    _, messages = _lines(check_text(check))
    items = "".join(f"<li>{escape(m)}</li>" for m in messages)
    return (
        f'{table}<p class="note">Margin = 1 − value / limit: positive passes, negative '
        f"exceeds the limit by that share.</p><h3>Messages of the check</h3><ul>{items}</ul>"
    )


def _pose(data: ReportData) -> str:
    r = data.results
    return markdown_html(summary_markdown(r.state, r.pose))


def _notches(data: ReportData) -> str:
    r = data.results
    check = r.check_dict
    n = r.design.notches
    worst = check["notch_utilisation_max"] if check is not None else [None] * n.count
    rows = []
    for row, u_pose, u_max, depth, width in zip(
        notch_rows(r.state), r.pose.utilisation, worst, n.depths, n.widths, strict=True
    ):
        rows.append(
            [
                str(row.notch),
                fmt(depth, ".4g"),
                fmt(width, ".4g"),
                f"{row.angle_deg:.2f}",
                "yes" if row.closed else "",
                f"{100 * row.strain:.2f}",
                f"{row.moment_nmm:.3f}",
                f"{row.tension_in_n:.3f}",
                f"{float(u_pose):.2f}",
                fmt(u_max, ".2f"),
            ]
        )
    head = [
        "notch",
        "depth (mm)",
        "width (mm)",
        "θ (°)",
        "closed",
        "strain (%)",
        "moment (N·mm)",
        "cable tension in (N)",
        "utilisation at this pose",
        "max utilisation over poses",
    ]
    return _table(head, rows, {0, 1, 2, 3, 5, 6, 7, 8, 9}) + (
        '<p class="note">Utilisation = von Mises / (first yield / safety factor) under the '
        "transverse tip load, from the model (before the check's knock-down).</p>"
    )


def _plots(data: ReportData) -> str:
    figures = []
    for name in PLOT_NAMES:
        chart = data.plots.charts.get(name)
        if chart is not None:
            figures.append(f'<figure class="chart" id="plot-{name}">{chart_svg(chart)}</figure>')
        elif name in data.plots.notes:
            figures.append(f'<p class="note">{escape(data.plots.notes[name])}</p>')
    return "".join(figures)


def _views(data: ReportData) -> str:
    r = data.results
    out = [
        '<p class="lead">'
        f"The tube bent to the pose shown (Θ {math.degrees(r.state.bending_angle):.2f}°, "
        f"F_b {r.state.bending_tension:g} N, F_g {r.state.gripper_tension:g} N, "
        f"{'unloading' if r.state.unloading else 'loading'}), coloured by "
        f"{escape(data.request.colour_mode)} as in the review GLB, with the gripper.</p>"
    ]
    for k, view in enumerate(data.views):
        out.append(
            f'<figure class="view" id="view-{k + 1}"><img src="{data_uri("image/png", view.png)}" '
            f'alt="{escape(view.caption)}" width="{view.width}" height="{view.height}">'
            f"<figcaption>{escape(view.caption)} ({view.pixels_per_mm:.0f} px/mm)"
            "</figcaption></figure>"
        )
    out.append(
        f'<figure class="legend"><img src="{data_uri("image/png", data.legend.png)}" '
        'alt="colour legend"><figcaption>colour legend</figcaption></figure>'
        f"<p>{escape(data.legend.text)}</p>"
    )
    return "".join(out)


SVG_NS = "http://www.w3.org/2000/svg"
CUT_STROKE = 0.0025
"""Stroke width of the shown cut pattern, share of its larger side."""


def display_svg(svg: bytes) -> bytes:
    """The cut-pattern SVG for the page: strokes in the drawing's own units (a share of its
    size) instead of screen units (`vector-effect`, which WeasyPrint does not know)."""
    import xml.etree.ElementTree as ET

    ET.register_namespace("", SVG_NS)
    root = ET.fromstring(svg)
    box = [float(v) for v in root.get("viewBox", "0 0 1 1").split()]
    width = f"{CUT_STROKE * max(box[2], box[3]):.6g}"
    for element in root.iter():
        element.attrib.pop("vector-effect", None)
        if "stroke-width" in element.attrib:
            element.set("stroke-width", width)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True)


def _cut_pattern(data: ReportData) -> str:
    p = data.pattern
    notches = len({w.notch for w in p.windows})
    return (
        f'<p class="lead">Unrolled outer surface: stock {p.stock_width:.3f} mm (π × OD) × '
        f"{p.stock_length:.3f} mm (segment length); {len(p.windows)} windows for {notches} "
        "notches; base at the bottom. Blue: stock outline; red: cut paths (the SVG of "
        "<code>notchtube export --svg</code>, shown enlarged).</p>"
        '<figure class="cut" id="cut-pattern-figure">'
        f'<img class="cut" src="{data_uri("image/svg+xml", display_svg(data.cut_svg))}" alt="cut pattern">'
        "</figure>"
    )


def _gripper(data: ReportData) -> str:
    if data.gripper.value is None:
        return f'<p class="note">Not available: {escape(data.gripper.error)}</p>'
    return markdown_html(gripper_markdown(data.gripper.value))


def fea_html(report: dict[str, Any]) -> str:
    """The FEA comparison of a `FeaResult.to_dict()` (the dashboard's tables)."""
    return markdown_html(fea_report_markdown(report))


def _fea(data: ReportData) -> str:
    req = data.request
    if req.fea is None and req.fea_stale_for:
        return (
            '<p class="note">The last FEA of this dashboard tab was computed for an earlier '
            f"design ({escape(req.fea_stale_for)}), not for this one, so it is not shown: "
            "run Tools → Verify with FEA again, then download the report.</p>"
        )
    if req.fea is None:
        return (
            '<p class="note">No FEA verification was run for this report (CLI: '
            "<code>notchtube report --fea 2</code> runs one, <code>--fea FILE.json</code> "
            "takes a saved <code>notchtube fea --out FILE</code> report; dashboard: Tools → "
            "Verify with FEA, then download the report).</p>"
        )
    out = []
    if req.fea_source:
        out.append(f'<p class="meta">Source: {escape(req.fea_source)}</p>')
    name = req.fea.get("design")
    if name is not None and name != req.design.name:
        out.append(
            f'<p class="bad">This FEA is of a design named {escape(repr(name))}, not '
            f"{escape(repr(req.design.name))}: check that it belongs to this design.</p>"
        )
    out.append(fea_html(req.fea))
    return "".join(out)


def _flat(design: Design) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for table, values in design.to_dict().items():
        if isinstance(values, dict):
            out.update({f"{table}.{k}": v for k, v in values.items()})
        else:
            out[table] = values
    return out


RESULT_ROWS = (
    ("verdict", ""),
    ("stress utilisation (judged)", ""),
    ("closure strain", "%"),
    ("tip deflection (judged)", "mm"),
    ("closing tension", "N"),
    ("reachable Θ", "deg"),
    ("max von Mises", "MPa"),
    ("Θ at the pose", "deg"),
)
"""Rows of the baseline comparison's results table."""


def _results_values(r: DesignResults) -> list[Any]:
    theta = math.degrees(r.state.bending_angle)
    check = r.check_dict
    if check is None:
        return ["no check", None, None, None, None, None, None, theta]
    crit = {c["name"]: c["value"] for c in check["criteria"]}
    return [
        "PASS" if check["passes"] else "FAIL",
        crit.get("stress utilisation"),
        100 * check["closure_strain"],
        crit.get("tip deflection"),
        check.get("closing_tension_n"),
        check["bending_angle_max_deg"],
        check["max_von_mises_mpa"],
        theta,
    ]


def _baseline(data: ReportData) -> str:
    base = data.baseline
    if base is None:
        return (
            '<p class="note">No baseline pinned (CLI: <code>notchtube report --baseline '
            "DESIGN</code>; dashboard: pin a baseline, then download the report).</p>"
        )
    out = []
    if data.request.baseline_source:
        out.append(f'<p class="meta">Baseline: {escape(data.request.baseline_source)}</p>')
    rows = []
    for (label, unit), b, c in zip(
        RESULT_ROWS, _results_values(base), _results_values(data.results), strict=True
    ):
        delta = f"{c - b:+.4g}" if isinstance(b, float) and isinstance(c, float) else ""
        rows.append([escape(label), escape(unit), fmt(b, ".4g"), fmt(c, ".4g"), delta])
    out.append(_table(["result", "unit", "baseline", "this design", "Δ"], rows, {2, 3, 4}))
    units = {key: unit for key, unit, _, _ in key_rows()}
    mine, theirs = _flat(data.request.design), _flat(base.design)
    diffs = [
        [f"<code>{escape(k)}</code>", escape(units.get(k, "")), fmt(theirs[k]), fmt(mine[k])]
        for k in mine
        if mine[k] != theirs.get(k)
    ]
    if diffs:
        out.append(
            "<h3>Design keys that differ</h3>"
            + _table(["changed key", "unit", "baseline", "this design"], diffs, {2, 3})
        )
    else:
        out.append("<p>The two designs have the same keys and values.</p>")
    if "theta" in data.plots.charts:
        out.append('<p class="note">The plots above overlay the baseline in grey.</p>')
    return "".join(out)


def _design(data: ReportData) -> str:
    values = _flat(data.request.design)
    rows = [
        [f"<code>{escape(key)}</code>", fmt(values.get(key)), escape(unit), escape(text)]
        for key, unit, _, text in key_rows()
    ]
    return _table(["key", "value", "unit", "meaning"], rows, {1})


_BUILDERS = {
    "summary": _summary,
    "model": _model,
    "check": _check,
    "pose": _pose,
    "notches": _notches,
    "plots": _plots,
    "views": _views,
    "cut-pattern": _cut_pattern,
    "gripper": _gripper,
    "fea": _fea,
    "baseline": _baseline,
    "design": _design,
}


def report_html(data: ReportData) -> str:
    """The whole report: one HTML document (UTF-8 text), self-contained."""
    req = data.request
    state = data.results.state
    name = escape(req.design.name)
    source = f"{escape(req.source)} · " if req.source else ""
    meta = (
        f"{source}pose F_b {state.bending_tension:g} N, F_g {state.gripper_tension:g} N, "
        f"{'unloading' if state.unloading else 'loading'} branch · made {escape(data.created)} "
        f"by notchtube {escape(data.version)}"
    )
    body = "".join(_section(ident, _BUILDERS[ident](data)) for ident, _ in SECTIONS)
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>Design review: {name}</title><style>{CSS}</style></head>"
        f'<body><header><h1>Design review: {name}</h1><p class="meta">{meta}</p></header>'
        f"{body}</body></html>\n"
    )
