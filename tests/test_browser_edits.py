"""What you see is what you export, in a real browser (Debian chromium via Playwright): a
rejected edit snaps back and is outlined while a later valid edit applies, and the panel,
the readout and every download agree; per-notch editing; Change tube; an upload the
project rejects never shows viser's "File uploaded successfully." toast."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import pytest
from notchtube.solvers.design import Design, parse_design_text, retube

from tests.support.browser import number_box, type_value, wait_for_text

pytestmark = [pytest.mark.filterwarnings("ignore::DeprecationWarning")]

UPLOAD_LABEL = "Upload design (TOML/JSON, ≤ 1 MB)"


def folder(page: Any, title: str) -> None:
    """Open a folded GUI folder by its title."""
    page.get_by_text(title, exact=True).first.click()


def wait_for_box(page: Any, label: str, value: float, timeout_ms: int = 10_000) -> None:
    """Until the box labelled `label` shows `value` (to 1e-4)."""
    box = number_box(page, label)
    box.wait_for(timeout=timeout_ms)
    page.wait_for_function(
        "([el, v]) => Math.abs(parseFloat(el.value) - v) < 1e-4",
        arg=[box.element_handle(), value],
        timeout=timeout_ms,
    )


def download(page: Any, name: str, folder_path: Path) -> Path:
    """Click the button `name` and save what the browser downloads."""
    button = page.get_by_role("button", name=name)
    with page.expect_download(timeout=60_000) as info:
        button.click()
    target = folder_path / info.value.suggested_filename
    info.value.save_as(str(target))
    return target


def downloaded_design(page: Any, folder_path: Path) -> Design:
    path = download(page, "Download design (TOML)", folder_path)
    return Design.from_dict(parse_design_text(path.read_bytes(), json_format=False))


def test_rejected_edit_snaps_back_and_a_later_valid_edit_applies(
    page: Any, tmp_path: Path, d1: Design
) -> None:
    """The issue's sequence: OD 2.0 on D1 (ID 2.5 must be < OD), then notch count 20."""
    import trimesh
    from notchtube.geometry import tube_mesh

    folder(page, "Tube")
    type_value(page, "Outer diameter (mm)", "2")
    wait_for_text(page, "Outer diameter (mm) 2 was not applied")
    text = page.locator("body").inner_text()
    assert "tube.inner_diameter: 2.5 is out of range" in text and "outer_diameter 2 mm" in text
    wait_for_box(page, "Outer diameter (mm)", 3.0)  # the field shows the design again
    assert page.locator("[data-notchtube-rejected]").count() >= 1  # and is outlined

    type_value(page, "Notch count", "20")
    wait_for_text(page, "of 20")
    wait_for_box(page, "Outer diameter (mm)", 3.0)
    assert number_box(page, "Notch count").input_value() == "20"
    assert "was not applied" not in page.locator("body").inner_text()

    folder(page, "Files")
    design = downloaded_design(page, tmp_path)
    assert design == d1.with_values({"notches.count": 20})
    stl = trimesh.load(str(download(page, "Download STL", tmp_path)), file_type="stl")
    assert stl.volume == pytest.approx(tube_mesh(design).volume_mm3, rel=1e-6)
    assert stl.is_watertight


def test_per_notch_editing(page: Any, tmp_path: Path, d1: Design) -> None:
    folder(page, "Per-notch values")
    type_value(page, "Notch number", "3")
    wait_for_box(page, "Value at this notch", 1.3954)
    type_value(page, "Value at this notch", "1.2")
    wait_for_text(page, "Set the depth of notch 3 to 1.2 mm")
    mean = (11 * 1.3954 + 1.2) / 12
    wait_for_box(page, "Notch depth (mm)", round(mean, 4))  # the slider shows the mean
    assert "Per-notch list, notch 1 → 12 (mm)" in page.locator("body").inner_text()
    folder(page, "Files")
    design = downloaded_design(page, tmp_path)
    depths = [1.3954] * 12
    depths[2] = 1.2
    assert design == d1.with_values({"notches.depth": depths})

    # The scalar slider now shifts the graded list instead of flattening it.
    type_value(page, "Notch depth (mm)", f"{mean - 0.01:.4f}")
    wait_for_text(page, "Shifted all 12 per-notch depth values by")
    shifted = downloaded_design(page, tmp_path).notches.depth
    assert isinstance(shifted, tuple) and len(set(shifted)) == 2
    assert shifted[3] - shifted[2] == pytest.approx(1.3954 - 1.2, abs=1e-9)


def test_change_tube_applies_both_diameters_at_once(page: Any, tmp_path: Path, d1: Design) -> None:
    folder(page, "Tube")
    type_value(page, "New outer diameter (mm)", "2")
    type_value(page, "New inner diameter (mm)", "1.6")
    page.get_by_role("button", name="Change tube").click()
    wait_for_text(page, "rescaled notches.depth 1.3954 → 0.9303 mm")
    wait_for_box(page, "Outer diameter (mm)", 2.0)
    wait_for_box(page, "Inner diameter (mm)", 1.6)
    wait_for_box(page, "Notch depth (mm)", 0.9303)
    folder(page, "Cables")
    wait_for_box(page, "Bending cable offset (mm)", 0.7)
    folder(page, "Files")
    assert downloaded_design(page, tmp_path) == retube(d1, 2.0, 1.6).design


def _upload(page: Any, name: str, content: bytes) -> None:
    button = page.get_by_role("button", name=UPLOAD_LABEL)
    uuid = button.get_attribute("id")
    page.locator(f"[id='file_upload_{uuid}']").set_input_files(
        files=[{"name": name, "mimeType": "text/plain", "buffer": content}]
    )


def test_rejected_upload_shows_the_verdict_not_a_success_toast(page: Any) -> None:
    folder(page, "Files")
    # Record every text the page ever shows in a toast after the project's observer ran.
    page.evaluate(
        """() => {
          window.__toastTexts = [];
          new MutationObserver(() => {
            for (const n of document.querySelectorAll('.mantine-Notification-root'))
              window.__toastTexts.push(n.innerText);
          }).observe(document.body, {childList: true, subtree: true, characterData: true});
        }"""
    )
    _upload(page, "bad.toml", b"[tube]\nouter_diameter = -1.0\n")
    verdict = page.locator(".mantine-Notification-root", has_text="Upload rejected: bad.toml")
    verdict.first.wait_for(timeout=15_000)
    assert "tube.outer_diameter: -1 is out of range" in verdict.first.inner_text()
    seen = " | ".join(page.evaluate("() => window.__toastTexts"))
    assert "Received; checking…" in seen  # viser's own toast, rewritten
    assert "File uploaded successfully." not in seen
    assert "File uploaded successfully." not in page.locator("body").inner_text()
    wait_for_text(page, "Could not load uploaded")  # the status line says it too

    _upload(page, "ok.toml", io.BytesIO(b"[notches]\ncount = 7\n").getvalue())
    page.locator(".mantine-Notification-root", has_text="Loaded ok.toml").first.wait_for(
        timeout=15_000
    )
    wait_for_text(page, "of 7")
    assert "File uploaded successfully." not in " | ".join(
        page.evaluate("() => window.__toastTexts")
    )
