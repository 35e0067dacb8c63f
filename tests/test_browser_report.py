"""The dashboard's "Download report" buttons in a real browser (Debian chromium): the
report of the pose on screen arrives, its HTML parses with the design name as text, and
its PDF's pages are not blank."""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Iterator
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from notchtube.app.dashboard import Dashboard, start
from notchtube.app.report import SECTIONS
from notchtube.solvers import Design
from PIL import Image

from tests.support.browser import number_box

EVIL = '<img src=x onerror=alert(1)> <script>alert("x")</script> D1'
"""The design name: it must reach the report as text."""

pytestmark = [pytest.mark.filterwarnings("ignore::DeprecationWarning")]


@pytest.fixture(scope="module")
def dashboard() -> Iterator[Dashboard]:
    board = start(Design.default().with_values({"name": EVIL}), host="127.0.0.1", port=0)
    yield board
    board.stop()


class Parsed(HTMLParser):
    def __init__(self, text: str) -> None:
        super().__init__(convert_charrefs=True)
        self.tags: list[str] = []
        self.sections: list[str] = []
        self.heading = ""
        self._in_h1 = False
        self.text: list[str] = []
        self.feed(text)
        self.close()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append(tag)
        self._in_h1 = tag == "h1"
        if tag == "section":
            self.sections.append(str(dict(attrs).get("id")))

    def handle_endtag(self, tag: str) -> None:
        if tag == "h1":
            self._in_h1 = False

    def handle_data(self, data: str) -> None:
        self.text.append(data)
        if self._in_h1:
            self.heading += data


def download(page: Any, label: str, folder: Path) -> Path:
    """Click the Files button `label` and save the file it sends."""
    button = page.get_by_role("button", name=label)
    if not button.is_visible():
        page.get_by_text("Files", exact=True).first.click()
    button.wait_for(timeout=10_000)
    with page.expect_download(timeout=120_000) as info:
        button.click()
    target = folder / info.value.suggested_filename
    info.value.save_as(str(target))
    return target


def test_report_download_is_the_design_on_screen(page: Any, tmp_path: Path) -> None:
    box = number_box(page, "Bending tension (N)")
    box.fill("1.5")
    box.press("Enter")
    page.wait_for_function("() => document.body.innerText.includes('F_b 1.50 N')", timeout=20_000)
    html_file = download(page, "Download report (HTML)", tmp_path)
    assert html_file.name.endswith("-review.html")
    assert "<" not in html_file.name and ">" not in html_file.name
    text = html_file.read_text(encoding="utf-8")
    parsed = Parsed(text)
    assert parsed.sections == [ident for ident, _ in SECTIONS]
    assert parsed.heading == f"Design review: {EVIL}"  # the name as text ...
    assert "script" not in parsed.tags  # ... never as markup
    assert "<script>" not in text and "<img src=x" not in text
    # the pose on screen, as the readout shows it
    assert "dashboard · pose F_b 1.5 N, F_g 0 N, loading branch" in "".join(parsed.text)
    assert "Bending angle Θ" in "".join(parsed.text)

    pdf_file = download(page, "Download report (PDF)", tmp_path)
    assert pdf_file.read_bytes().startswith(b"%PDF-")
    tool = shutil.which("pdftoppm")
    assert tool, "pdftoppm is missing: scripts/test installs poppler-utils"
    subprocess.run([tool, "-r", "30", "-png", str(pdf_file), str(tmp_path / "p")], check=True)
    pages = sorted(tmp_path.glob("p-*.png"))
    assert len(pages) >= 3
    for png in pages:
        with Image.open(png) as image:
            rgb = np.asarray(image.convert("RGB"), dtype=int)
        assert np.any(rgb < 200, axis=2).mean() > 0.005, f"{png.name} is blank"
    page.wait_for_function(  # the Files status says what was sent
        f"() => document.body.innerText.includes('Sent {pdf_file.name}')", timeout=10_000
    )
