"""The dashboard's report downloads (a real server, a probe tab): the report is of the
pose and colour mode on screen, with the pinned baseline, and a download is refused while
the panel shows edits the design does not have yet."""

from __future__ import annotations

import html
import math
import re

from notchtube.app.report import SECTIONS
from notchtube.solvers import check

from tests.support.tabs import Tab


def report_download(tab: Tab, fmt: str) -> bytes:
    session = tab.session
    before = set(tab.probe.downloads)
    session.export(f"report-{fmt}")
    assert session.tools.tasks.join(120)
    assert tab.probe.wait_for(lambda p: set(p.downloads) - before, 30), (
        session.panels.files_status.content
    )
    (name,) = set(tab.probe.downloads) - before
    assert name.endswith(f"-review.{fmt}")
    return tab.probe.downloads[name]


def test_report_is_the_pose_on_screen_with_the_baseline(tab: Tab) -> None:
    s = tab.session
    tab.set("cables.bending_tension", 2.0)
    s.pin_baseline()
    tab.set("cables.bending_tension", 1.25)
    text = report_download(tab, "html").decode("utf-8")
    sections = re.findall(r'<section id="([^"]+)"', text)
    assert sections == [ident for ident, _ in SECTIONS]
    plain = html.unescape(re.sub(r"<[^>]+>", " ", text))
    assert "pose F_b 1.25 N, F_g 0 N, loading branch" in plain
    theta = math.degrees(s.state.bending_angle)
    assert f"Θ {theta:.2f}°" in plain  # the views' caption states the pose solved on screen
    mode = s.options_shown().colour_mode
    assert f"coloured by {mode} as in the review GLB" in plain
    # the pinned baseline (2 N) against this design (1.25 N)
    assert "pinned in the dashboard: D1 reference segment" in plain
    changed = re.search(r"cables\.bending_tension\s+N\s+2\s+1\.25", plain)
    assert changed, "the baseline's differing key is listed"
    verdict = "PASS" if check(s.design).passes else "FAIL"
    assert f'id="verdict">{verdict}<' in text


def test_report_pdf_download_is_a_pdf(tab: Tab) -> None:
    data = report_download(tab, "pdf")
    assert data.startswith(b"%PDF-") and data.rstrip().endswith(b"%%EOF")
    assert "Sent" in tab.session.panels.files_status.content


def test_report_refused_while_an_edit_is_pending(tab: Tab) -> None:
    s = tab.session
    # a value typed into the panel that the design has not taken yet
    s.panels.controls["notches.count"].handle._impl.value = 13  # no callback: not applied
    s.export("report-html")
    assert "**Not sent:**" in s.panels.files_status.content
    assert "Notch count" in html.unescape(s.panels.files_status.content)
    assert not s.tools.tasks.running  # nothing was started
