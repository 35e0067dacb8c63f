"""The design-review report (app/report, `notchtube report`): the HTML parsed and held to
the results it reports, self-contained and escaped; the PDF rasterised page by page; the
CLI's exit codes, JSON and atomic writes."""

from __future__ import annotations

import builtins
import importlib.abc
import io
import json
import math
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from notchtube.app.cli import main
from notchtube.app.report import SECTIONS, ReportRequest, build_report, html_to_pdf
from notchtube.app.report._svg import nice_ticks
from notchtube.solvers import Design, check, solve
from notchtube.solvers.design import key_rows
from PIL import Image

EVIL = '<script>alert(1)</script> & "D1"'
"""A design name that must appear as text, never as markup."""


class Page(HTMLParser):
    """The parts of an HTML document the tests look at."""

    def __init__(self, text: str) -> None:
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.sections: list[str] = []
        self.text: list[str] = []
        self.styles: list[str] = []
        self._stack: list[str] = []
        self.tables: list[list[list[str]]] = []
        self._row: list[str] | None = None
        self._cell: list[str] | None = None
        self.feed(text)
        self.close()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        self.tags.append((tag, a))
        self._stack.append(tag)
        if tag == "section":
            self.sections.append(str(a.get("id")))
        elif tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag: str) -> None:
        if self._stack:
            self._stack.pop()
        if tag in ("td", "th") and self._cell is not None and self._row is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.tables[-1].append(self._row)
            self._row = None

    def handle_data(self, data: str) -> None:
        if self._stack and self._stack[-1] == "style":
            self.styles.append(data)
        self.text.append(data)
        if self._cell is not None:
            self._cell.append(data)

    def table_after(self, heading: str) -> list[list[str]]:
        """The first table whose header row starts with `heading`."""
        return next(t for t in self.tables if t and t[0] and t[0][0] == heading)


@pytest.fixture(scope="module")
def design() -> Design:
    return Design.default().with_values({"cables.bending_tension": 2.0, "name": EVIL})


@pytest.fixture(scope="module")
def report(design: Design) -> Any:
    return build_report(ReportRequest(design, source="tests", baseline=Design.default()), pdf=True)


@pytest.fixture(scope="module")
def page(report: Any) -> Page:
    return Page(report.html)


def test_every_section_is_present_in_order(page: Page) -> None:
    assert page.sections == [ident for ident, _ in SECTIONS]


def test_self_contained_no_script_no_external_reference(page: Page) -> None:
    names = [tag for tag, _ in page.tags]
    assert "script" not in names and "link" not in names and "iframe" not in names
    for tag, attrs in page.tags:
        for key, value in attrs.items():
            assert not key.startswith("on"), (tag, key)  # no event handlers
            if key in ("src", "href", "xlink:href", "srcset", "poster", "data"):
                assert str(value).startswith("data:"), (tag, key, str(value)[:40])
    css = "".join(page.styles)
    assert "url(" not in css and "@import" not in css
    images = [a for tag, a in page.tags if tag == "img"]
    assert len(images) >= 5  # three views, the legend and the cut pattern


def test_design_name_is_text_never_markup(page: Page, report: Any) -> None:
    text = "".join(page.text)
    assert EVIL in text  # shown literally (title, heading, design table)
    assert "<script>" not in report.html
    title = next(i for i, (tag, _) in enumerate(page.tags) if tag == "title")
    assert page.tags[title][0] == "title"
    assert f"Design review: {EVIL}" in text


def test_verdict_and_criteria_match_the_check_with_margins(page: Page, design: Design) -> None:
    result = check(design).to_dict()
    badge = next(a for tag, a in page.tags if tag == "span" and a.get("id") == "verdict")
    assert ("pass" in str(badge["class"])) == result["passes"]
    rows = page.table_after("criterion")[1:]
    assert [r[0] for r in rows] == [c["name"] for c in result["criteria"]]
    for row, c in zip(rows, result["criteria"], strict=True):
        margin = 1.0 - c["value"] / c["limit"]
        assert row[3] == f"{100 * margin:+.1f} %"
        assert row[4] == ("ok" if c["ok"] else "fails")
        assert (margin >= 0.0) == c["ok"] or abs(margin) < 1e-6
    text = "".join(page.text)
    governing = result["governing"]
    assert f"governing: notch {governing['notch']}, corner {governing['corner']}" in text
    for message in result["messages"]:
        assert message in text  # every message in full


def test_model_section_names_the_model_and_its_knock_down(page: Page, design: Design) -> None:
    result = check(design).to_dict()
    table = page.table_after("property")
    rows = dict(tuple(r) for r in table[1:])
    assert rows["notch correction (model.correction)"] == result["model"]["correction"]
    stress = next(c for c in result["criteria"] if c["name"] == "stress utilisation")
    factor = stress["value"] / result["utilisation"]
    assert f"stress utilisation × {factor:.3g}" in rows["knock-down applied before the verdict"]
    assert rows["validated range"] == ("inside" if result["model"]["valid"] else "OUTSIDE")


def test_per_notch_table_is_the_solved_pose(page: Page, design: Design) -> None:
    state = solve(design).to_dict()
    result = check(design).to_dict()
    rows = page.table_after("notch")[1:]
    assert len(rows) == design.notches.count
    for j, row in enumerate(rows):
        assert row[0] == str(j + 1)
        assert row[3] == f"{state['notch_angles_deg'][j]:.2f}"
        assert row[4] == ("yes" if state["notch_closed"][j] else "")
        assert row[5] == f"{100 * state['notch_strains'][j]:.2f}"
        assert row[9] == f"{result['notch_utilisation_max'][j]:.2f}"
    # the per-notch angles add up to the bending angle the pose section states
    assert sum(state["notch_angles_deg"]) == pytest.approx(state["bending_angle_deg"])
    assert f"{state['bending_angle_deg']:.2f}°" in "".join(page.text)


def test_design_table_lists_every_key_with_its_unit(page: Page) -> None:
    rows = page.table_after("key")[1:]
    assert [r[0] for r in rows] == [k for k, _, _, _ in key_rows()]
    units = {r[0]: r[2] for r in rows}
    assert units["tube.outer_diameter"] == "mm" and units["material.youngs_modulus"] == "MPa"
    values = {r[0]: r[1] for r in rows}
    assert values["cables.bending_tension"] == "2" and values["name"] == EVIL


def test_plots_are_the_four_dashboard_charts(page: Page, design: Design) -> None:
    figures = [a.get("id") for tag, a in page.tags if tag == "figure" and a.get("class") == "chart"]
    assert figures == ["plot-theta", "plot-notches", "plot-deflection", "plot-jaw"]
    text = "".join(page.text)
    for title in ("Θ vs bending tension", "Utilisation per notch", "Jaw force vs jaw angle"):
        assert title in text
    # the baseline is overlaid on the Θ plot (grey), with its own legend entries
    assert "baseline loading" in text and "baseline unloading" in text


def test_rendered_views_show_the_coloured_bent_tube(report: Any) -> None:
    views = report.data.views
    assert len(views) == 3
    for view in views:
        with Image.open(io.BytesIO(view.png)) as image:
            rgb = np.asarray(image.convert("RGB"), dtype=int)
        assert rgb.shape == (480, 640, 3)
        drawn = np.any(rgb != 255, axis=2)
        assert 0.05 < drawn.mean() < 0.9  # the assembly fills a good part of the frame
        chroma = rgb.max(axis=2) - rgb.min(axis=2)
        assert (chroma[drawn] > 40).mean() > 0.05  # coloured, not only grey


def test_cut_pattern_is_the_exported_svg(page: Page, design: Design) -> None:
    """The shown cut pattern has exactly the paths of `notchtube export --svg`, with
    strokes the PDF can draw (no screen-unit strokes)."""
    import base64
    import xml.etree.ElementTree as ET

    from notchtube.geometry.cutpattern import cut_pattern, svg_bytes

    image = next(a for tag, a in page.tags if tag == "img" and a.get("class") == "cut")
    src = str(image["src"])
    assert src.startswith("data:image/svg+xml;base64,")
    shown = ET.fromstring(base64.b64decode(src.split(",", 1)[1]))
    exported = ET.fromstring(svg_bytes(cut_pattern(design), design.name))

    def paths(root: ET.Element) -> list[str]:
        return [str(e.get("d")) for e in root.iter() if e.tag.endswith("path")]

    assert paths(shown) == paths(exported)
    assert len(paths(shown)) >= len(cut_pattern(design).windows) + 1  # + the stock outline
    assert all("vector-effect" not in e.attrib for e in shown.iter())
    assert shown.get("viewBox") == exported.get("viewBox")


def test_baseline_comparison_lists_what_differs(page: Page, design: Design) -> None:
    diffs = page.table_after("changed key")
    assert diffs[0] == ["changed key", "unit", "baseline", "this design"]
    keys = {r[0]: r for r in diffs[1:]}
    assert set(keys) == {"name", "cables.bending_tension"}
    assert keys["cables.bending_tension"][2:] == ["0", "2"]
    results = page.table_after("result")[1:]
    theta = {r[0]: r for r in results}["Θ at the pose"]
    expected = math.degrees(solve(design).bending_angle)
    assert float(theta[3]) == pytest.approx(expected, rel=1e-3) and float(theta[2]) == 0.0


def test_without_fea_or_baseline_the_sections_say_so() -> None:
    html = build_report(ReportRequest(Design.default())).html
    page = Page(html)
    assert page.sections == [ident for ident, _ in SECTIONS]
    text = "".join(page.text)
    assert "No FEA verification was run" in text and "No baseline pinned" in text


def test_report_html_renders_within_five_seconds(design: Design) -> None:
    """Issue 14's budget, for a design no cache has seen (check, Θ sweep, mesh, views)."""
    import time

    fresh = design.with_values({"notches.depth": 1.3901, "notches.count": 13})
    start = time.perf_counter()
    build_report(ReportRequest(fresh))
    assert time.perf_counter() - start < 5.0


# -- PDF ---------------------------------------------------------------------------------
def rasterise(pdf: bytes, folder: Path) -> list[np.ndarray]:
    """Every page of `pdf` as RGB pixels (pdftoppm, 40 dpi)."""
    tool = shutil.which("pdftoppm")
    assert tool, "pdftoppm is missing: scripts/test installs poppler-utils"
    source = folder / "report.pdf"
    source.write_bytes(pdf)
    subprocess.run([tool, "-r", "40", "-png", str(source), str(folder / "page")], check=True)
    pages = []
    for png in sorted(folder.glob("page-*.png")):
        with Image.open(png) as image:
            pages.append(np.asarray(image.convert("RGB"), dtype=int))
    return pages


def test_pdf_pages_are_all_non_blank(report: Any, tmp_path: Path) -> None:
    assert report.pdf.startswith(b"%PDF-")
    pages = rasterise(report.pdf, tmp_path)
    assert len(pages) >= 3
    for k, rgb in enumerate(pages):
        ink = np.any(rgb < 200, axis=2).mean()
        assert ink > 0.005, f"page {k + 1} is blank ({ink:.4f} inked)"
    coloured = [np.mean((rgb.max(axis=2) - rgb.min(axis=2)) > 60) for rgb in pages]
    assert max(coloured) > 0.01  # the rendered views and the plots are in colour


def test_pdf_text_names_the_design_and_sections(report: Any, tmp_path: Path) -> None:
    tool = shutil.which("pdftotext")
    assert tool, "pdftotext is missing: scripts/test installs poppler-utils"
    source = tmp_path / "r.pdf"
    source.write_bytes(report.pdf)
    text = subprocess.run(
        [tool, str(source), "-"], check=True, capture_output=True, text=True
    ).stdout
    assert EVIL in text
    for _, heading in SECTIONS:
        assert heading in text


def pdf_destinations(pdf: bytes, folder: Path) -> dict[str, int]:
    """Element id -> page number (1-based) of every named destination in `pdf` (WeasyPrint
    writes one per id, at the element's top), read back with poppler's pdfinfo."""
    tool = shutil.which("pdfinfo")
    assert tool, "pdfinfo is missing: scripts/test installs poppler-utils"
    source = folder / "dests.pdf"
    source.write_bytes(pdf)
    out = subprocess.run(
        [tool, "-dests", str(source)], check=True, capture_output=True, text=True
    ).stdout
    found = {}
    for line in out.splitlines()[1:]:
        page, _, rest = line.strip().partition(" ")
        if page.isdigit() and rest.endswith('"'):
            found[rest[rest.rindex('"', 0, -1) + 1 : -1]] = int(page)
    return found


def pdf_page_text(pdf: Path, page: int) -> str:
    tool = shutil.which("pdftotext")
    assert tool, "pdftotext is missing: scripts/test installs poppler-utils"
    args = [tool, "-f", str(page), "-l", str(page), str(pdf), "-"]
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


@pytest.mark.parametrize("variant", ["fixture", "no-baseline", "20-notches"])
def test_pdf_keeps_each_figure_heading_on_the_page_of_its_figure(
    variant: str, report: Any, tmp_path: Path
) -> None:
    """The cut-pattern, views and plots headings never end a page whose figures follow on
    the next (three layouts: the sections fall at different heights)."""
    if variant == "fixture":
        pdf = report.pdf
    else:
        base = None if variant == "no-baseline" else Design.default()
        d = Design.default().with_values({"notches.count": 20} if base else {})
        pdf = build_report(ReportRequest(d, source="tests", baseline=base), pdf=True).pdf
    dests = pdf_destinations(pdf, tmp_path)
    views = sorted(name for name in dests if name.startswith("view-"))
    plots = sorted(name for name in dests if name.startswith("plot-"))
    assert len(views) >= 2 and len(plots) == 4
    for section, figures, heading in (
        ("cut-pattern", ["cut-pattern-figure"], "Cut pattern"),
        ("views", views, "Rendered views"),
        ("plots", plots, "Plots"),
    ):
        assert {dests[f] for f in figures} == {dests[section]}, (variant, section, dests)
        assert heading in pdf_page_text(tmp_path / "dests.pdf", dests[section]).splitlines()


# -- CLI ---------------------------------------------------------------------------------
def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_writes_both_files_and_json(tmp_path: Path, capsys) -> None:
    html, pdf = tmp_path / "r.html", tmp_path / "r.pdf"
    code, out, err = run(
        ["report", "--html", str(html), "--pdf", str(pdf), "--bending-tension", "1.5", "--json"],
        capsys,
    )
    assert code == 0, err
    data = json.loads(out)
    assert data["files"] == {str(html): html.stat().st_size, str(pdf): pdf.stat().st_size}
    assert data["passes"] is check(Design.default(), 1.5).passes
    assert data["sections"] == [ident for ident, _ in SECTIONS]
    assert "F_b 1.5 N" in html.read_text(encoding="utf-8")
    assert pdf.read_bytes().startswith(b"%PDF-")


def test_cli_errors_are_one_line_exit_2(tmp_path: Path, capsys) -> None:
    design = tmp_path / "d.toml"
    Design.default().save(design)
    cases = [
        (["report"], "report: name at least one file"),
        (["report", str(design), "--html", str(design)], "--html:"),
        (["report", "--html", str(tmp_path / "no" / "r.html")], "--html:"),
        (["report", "--html", str(tmp_path / "a.html"), "--baseline", "nope"], "--baseline:"),
        (["report", "--html", str(tmp_path / "a.html"), "--fea", str(design)], "--fea:"),
        (["report", "--html", str(tmp_path / "a.html"), "--set", "notches.count=0"], "notches"),
    ]
    for args, start in cases:
        code, out, err = run(args, capsys)
        assert code == 2, args
        assert out == "" and err.startswith(f"error: {start}") and err.count("\n") == 1, err
    assert not (tmp_path / "a.html").exists()


def test_a_failing_pdf_writes_no_file(tmp_path: Path, capsys, monkeypatch) -> None:
    """Nothing is written unless every file was made: an old PDF stays as it was."""
    from notchtube.app import report as report_module
    from notchtube.app.report import ReportError

    html, pdf = tmp_path / "r.html", tmp_path / "r.pdf"
    pdf.write_bytes(b"old")

    def broken(_html: str) -> bytes:
        raise ReportError("--pdf", "could not write the PDF: no space left on device")

    monkeypatch.setattr(report_module, "html_to_pdf", broken)
    code, _, err = run(["report", "--html", str(html), "--pdf", str(pdf)], capsys)
    assert code == 2 and err == "error: --pdf: could not write the PDF: no space left on device\n"
    assert not html.exists() and pdf.read_bytes() == b"old"
    assert list(tmp_path.iterdir()) == [pdf]  # no temporary file left behind


def test_missing_pdf_libraries_are_a_clear_error(monkeypatch) -> None:
    """WeasyPrint that cannot load Pango (its import raises OSError) or is not installed."""
    from notchtube.app.report import ReportError

    class NoPango(importlib.abc.MetaPathFinder):
        def find_spec(self, name: str, *_: Any) -> None:
            if name == "weasyprint" or name.startswith("weasyprint."):
                raise OSError("cannot load library 'libpango-1.0-0': not found")

    for module in [m for m in sys.modules if m == "weasyprint" or m.startswith("weasyprint.")]:
        monkeypatch.delitem(sys.modules, module)
    monkeypatch.setattr(sys, "meta_path", [NoPango(), *sys.meta_path])
    with pytest.raises(ReportError) as info:
        html_to_pdf("<p>x</p>")
    message = str(info.value)
    assert message.startswith("--pdf: WeasyPrint cannot load its system libraries")
    assert "libpango" in message and "apt-get install" in message and "\n" not in message

    real_import = builtins.__import__

    def no_weasyprint(name: str, *args: Any, **kwargs: Any) -> Any:
        if name == "weasyprint":
            raise ImportError("No module named 'weasyprint'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_weasyprint)
    with pytest.raises(ReportError, match=r"^--pdf: the PDF needs the WeasyPrint package"):
        html_to_pdf("<p>x</p>")


@pytest.fixture(scope="module")
def fea_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real, small FEA report (1 notch, refinement 1; ~5 s) saved by `notchtube fea`."""
    path = tmp_path_factory.mktemp("fea") / "fea.json"
    assert main(["fea", "--notches", "1", "--refinement", "1", "--out", str(path), "--json"]) == 0
    return path


def test_saved_fea_is_reported(fea_file: Path, tmp_path: Path, capsys) -> None:
    capsys.readouterr()
    saved = json.loads(fea_file.read_text())
    html = tmp_path / "r.html"
    code, _, err = run(["report", "--html", str(html), "--fea", str(fea_file)], capsys)
    assert code == 0, err
    page = Page(html.read_text(encoding="utf-8"))
    text = "".join(page.text)
    assert "No FEA verification was run" not in text
    assert f"saved FEA report {fea_file}" in text
    assert f"{saved['elements']} hexahedra" in text
    notch = saved["notches"][0]
    # the FE corner stress and peak of notch 1, as the dashboard's FEA tables show them
    assert f"{notch['stress_fea_mpa']:.0f}" in text
    assert f"FE peak von Mises per notch: {notch['stress_fea_peak_mpa']:.0f} MPa" in text


def test_malformed_fea_report_names_what_is_missing(fea_file: Path, tmp_path: Path, capsys):
    capsys.readouterr()
    data = json.loads(fea_file.read_text())
    del data["notches"][0]["rotation_fea_deg"]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    code, _, err = run(["report", "--html", str(tmp_path / "r.html"), "--fea", str(bad)], capsys)
    assert code == 2
    assert err.startswith("error: --fea:") and "rotation_fea_deg" in err
    assert not (tmp_path / "r.html").exists()


def test_nice_ticks_are_round_and_inside_the_range() -> None:
    for lo, hi in ((0.0, 1.0), (-3.2, 17.9), (0.5, 12.5), (1e-3, 2.7e-3), (83.0, 114.6)):
        ticks = nice_ticks(lo, hi)
        assert 3 <= len(ticks) <= 11
        assert lo - 1e-12 <= ticks[0] and ticks[-1] <= hi + 1e-12
        steps = np.diff(ticks)
        assert np.allclose(steps, steps[0])
        mantissa = steps[0] / 10 ** math.floor(math.log10(steps[0]))
        assert any(math.isclose(mantissa, m) for m in (1.0, 2.0, 2.5, 5.0))
    assert all(t == int(t) for t in nice_ticks(0.5, 12.5, integer=True))


def test_chart_svg_places_points_on_its_axes() -> None:
    """A marker at the middle of a straight line is drawn at the middle of its polyline,
    and every label is escaped."""
    import xml.etree.ElementTree as ET

    from notchtube.app.dashboard._plots import line, marker
    from notchtube.app.report._svg import Chart, chart_svg

    chart = Chart(
        "a <b> & c",
        "x (mm)",
        "y (N)",
        (line([0.0, 10.0], [2.0, 12.0], "ramp <i>", "#1f5fd0"), marker(5.0, 7.0, "middle")),
    )
    svg = ET.fromstring(chart_svg(chart))
    ns = "{http://www.w3.org/2000/svg}"
    (poly,) = svg.iter(f"{ns}polyline")
    (x0, y0), (x1, y1) = (tuple(map(float, p.split(","))) for p in poly.get("points").split())
    circles = [c for c in svg.iter(f"{ns}circle") if c.get("r") != "4"]  # not the legend's
    assert len(circles) == 1
    assert float(circles[0].get("cx")) == pytest.approx((x0 + x1) / 2, abs=0.1)
    assert float(circles[0].get("cy")) == pytest.approx((y0 + y1) / 2, abs=0.1)
    assert y1 < y0  # y grows upwards on the page
    texts = [t.text for t in svg.iter(f"{ns}text")]
    assert "a <b> & c" in texts and "ramp <i>" in texts  # parsed back: it was escaped


def test_pdf_never_fetches_an_external_resource(tmp_path: Path) -> None:
    """Only data: URIs are loaded when typesetting: an http image (a server on this
    machine that counts requests) and a file: image are refused, the PDF is still made."""
    import http.server
    import threading

    hits: list[str] = []

    class Counter(http.server.BaseHTTPRequestHandler):
        def do_GET(self) -> None:
            hits.append(self.path)
            self.send_response(404)
            self.end_headers()

        def log_message(self, *_: Any) -> None:
            pass

    server = http.server.HTTPServer(("127.0.0.1", 0), Counter)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        secret = tmp_path / "secret.png"
        Image.new("RGB", (4, 4), (255, 0, 0)).save(secret)
        html = (
            f'<p>x</p><img src="http://127.0.0.1:{server.server_port}/x.png">'
            f'<img src="{secret.as_uri()}">'
        )
        pdf = html_to_pdf(html)
    finally:
        server.shutdown()
        thread.join(5)
    assert pdf.startswith(b"%PDF-") and hits == []


def test_a_stale_fea_is_named_not_reported_as_never_run() -> None:
    """The dashboard passes the name of the design its last FEA was for when that FEA is
    stale: the report says so (escaped), instead of "No FEA verification was run"."""
    from notchtube.app.report import report_file
    from notchtube.app.report._dashboard import dashboard_request

    state = solve(Design.default(), 1.0)
    stale = dashboard_request(state, "governing", fea_stale_for="<b>old</b> D1")
    name, data = report_file(stale, "html")
    text = data.decode()
    assert name.endswith(".html")
    assert "computed for an earlier design (&lt;b&gt;old&lt;/b&gt; D1)" in text
    assert "No FEA verification was run" not in text
    _, fresh = report_file(dashboard_request(state, "governing"), "html")
    assert "No FEA verification was run" in fresh.decode()
