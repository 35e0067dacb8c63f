"""What you see is what you export (server side, probe tabs): rejected edits revert their
input, valid edits apply on top of the last good design, graded lists shift, per-notch
values and a new tube apply in one step, slider ranges follow the design, downloads are
refused while the panel differs from the design, and DXF/SVG carry the CLI's sidecar."""

from __future__ import annotations

import html
import io
import json
import math
import re
import zipfile
from pathlib import Path

import pytest
from notchtube.app.dashboard._controls import Edit
from notchtube.app.dashboard._edits import apply_edits
from notchtube.app.dashboard._feedback import UPLOAD_TOAST_JS, mark_inputs_js
from notchtube.solvers.design import (
    Design,
    check_value,
    limits_for,
    mean_range,
    mean_value,
    parse_design_text,
    retube,
)

from tests.support.tabs import Tab

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

GRADED = [round(1.30 + 0.01 * j, 4) for j in range(12)]
GUID = re.compile(r"\{[0-9A-F]{8}(-[0-9A-F]{4}){3}-[0-9A-F]{12}\}")
STAMP = re.compile(r"\d+\.\d+\.\d+ @ \d{4}-")


def _downloaded_design(tab: Tab, name: str = "D1-reference-segment.toml") -> Design:
    tab.probe.downloads.pop(name, None)
    tab.session.download_design(False)
    assert tab.probe.wait_for(lambda p: name in p.downloads), tab.session.panels.files_status
    return Design.from_dict(parse_design_text(tab.probe.downloads[name], json_format=False))


def _handle(tab: Tab, key: str) -> object:
    return tab.session.panels.controls[key].handle.value


# -- the pure part ---------------------------------------------------------------------------
def test_apply_edits_keeps_the_valid_ones_and_names_the_invalid(d1: Design) -> None:
    od = Edit("tube.outer_diameter", "Outer diameter (mm)", 2.0, 2.0)
    count = Edit("notches.count", "Notch count", 20, 20)
    outcome = apply_edits(d1, [od, count])
    assert outcome.design == d1.with_values({"notches.count": 20})
    assert outcome.applied == (count,)
    (rejected,) = outcome.rejected
    assert rejected.key == "tube.outer_diameter" and rejected.error.key == "tube.inner_diameter"
    text = html.unescape(rejected.text())
    assert "Outer diameter (mm) 2 was not applied" in text
    assert "tube.inner_diameter: 2.5 is out of range" in text and "outer_diameter 2 mm" in text


def test_apply_edits_retries_an_edit_that_needs_a_later_one(d1: Design) -> None:
    """ID 2.8 needs OD 3.2 first: the second pass applies it."""
    inner = Edit("tube.inner_diameter", "Inner diameter (mm)", 3.1, 3.1)
    outer = Edit("tube.outer_diameter", "Outer diameter (mm)", 3.2, 3.2)
    outcome = apply_edits(d1, [inner, outer])
    assert outcome.rejected == ()
    assert (outcome.design.tube.outer_diameter, outcome.design.tube.inner_diameter) == (3.2, 3.1)


# -- 1. invalid intermediate edits -----------------------------------------------------------
def test_invalid_edit_is_reverted_and_a_later_valid_edit_applies(tab: Tab) -> None:
    """The issue's sequence: OD 2.0 (ID 2.5 must be < OD), then notch count 20."""
    good = tab.session.design
    tab.set("tube.outer_diameter", 2.0)
    status = tab.status
    assert "Outer diameter (mm) 2 was not applied" in status
    assert "tube.inner_diameter: 2.5 is out of range" in status and "outer_diameter 2 mm" in status
    assert "kept the last good design" in status and "Change tube" in status
    assert _handle(tab, "tube.outer_diameter") == 3.0  # the panel shows the design again
    assert tab.session.design == good
    assert "data-notchtube-rejected" in tab.session.panels.marks.script
    assert "Outer diameter (mm)" in tab.session.panels.marks.script

    tab.set("notches.count", 20)
    design = tab.session.design
    assert design.notches.count == 20 and design.tube.outer_diameter == 3.0
    assert _handle(tab, "notches.count") == 20 and _handle(tab, "tube.outer_diameter") == 3.0
    assert "of 20" in tab.results and "Error" not in tab.status
    assert _downloaded_design(tab) == design  # panel, readouts and download agree


def test_downloads_are_refused_while_the_panel_differs_from_the_design(tab: Tab) -> None:
    """An input whose value the worker has not applied yet (set without its callback,
    as between a browser event and the next update): nothing is sent, the reason is."""
    control = tab.session.panels.controls["notches.count"]
    control.handle._impl.value = 15  # what the panel shows; no update has run
    files = tab.session.panels.files_status
    tab.session.download_design(False)
    assert "Not sent" in files.content and "Notch count" in files.content
    tab.session.export("stl")
    assert "Not sent" in files.content
    assert not tab.session.tools.tasks.running
    tab.session.changed()  # the update runs: the design follows the panel, downloads work
    assert tab.session.wait_idle()
    assert _downloaded_design(tab).notches.count == 15


# -- 3. per-notch lists ----------------------------------------------------------------------
def _load_graded(tab: Tab) -> Design:
    tab.session.upload_design("graded.json", json.dumps({"notches": {"depth": GRADED}}).encode())
    assert tab.session.wait_idle()
    design = tab.session.design
    assert design.notches.depth == tuple(GRADED)
    return design


def test_depth_slider_over_a_graded_list_shifts_it(tab: Tab) -> None:
    graded = _load_graded(tab)
    mean = mean_value(graded, "notches.depth")
    assert _handle(tab, "notches.depth") == pytest.approx(mean)
    handle = tab.session.panels.controls["notches.depth"].handle
    lo, hi = limits_for(graded, "notches.depth")[:2]
    # The slider's range is the means a shift can reach: the deepest notch at the limit
    # (shown to the 0.0001 mm step, past the exact range by float round-off at most).
    exact = mean_range(graded, "notches.depth", lo, hi)
    assert exact[0] - 1e-12 <= handle.min < exact[0] + 1e-4
    assert exact[1] - 1e-4 < handle.max <= exact[1] + 1e-12
    assert handle.max == pytest.approx(hi - (max(GRADED) - mean), abs=1e-4)
    tab.set("notches.depth", round(mean + 0.01, 4))
    depths = tab.session.design.notches.depth
    assert isinstance(depths, tuple)
    assert [b - a for a, b in zip(GRADED, depths, strict=True)] == pytest.approx(
        [round(mean + 0.01, 4) - mean] * 12, abs=1e-9
    )
    assert "Shifted all 12 per-notch depth values by +0.01" in tab.status
    assert "grading is kept" in tab.status


def test_crafted_values_are_rejected_and_reverted(tab: Tab) -> None:
    """What a crafted client can send through viser's casting: inf on a slider, NaN on the
    slider of a graded list (which is shifted, so it must be a finite number)."""
    for label, value, words in (
        ("Notch count", 10**6, "Notch count 1000000 was not applied: notches.count: 1e+06 is"),
        ("Notch width (mm)", float("inf"), "Notch width (mm) inf was not applied: notches.width"),
    ):
        tab.probe.set_value(label, value)
        assert tab.probe.wait_for(lambda p, w=words: w in html.unescape(str(p.markdown)))
        assert tab.session.wait_idle()
        assert "the field shows its value again" in tab.status
    assert _handle(tab, "notches.width") == 0.25 and _handle(tab, "notches.count") == 12
    graded = _load_graded(tab)
    tab.probe.set_value("Notch depth (mm)", float("nan"))
    assert tab.probe.wait_for(lambda p: "not a finite number" in html.unescape(str(p.markdown)))
    assert tab.session.wait_idle()
    assert tab.session.design == graded
    assert _handle(tab, "notches.depth") == pytest.approx(mean_value(graded, "notches.depth"))


def test_notch_count_resamples_a_graded_list(tab: Tab) -> None:
    _load_graded(tab)
    tab.set("notches.count", 20)
    design = tab.session.design
    assert design.notches.count == 20 and len(design.notches.depth) == 20
    assert design.notches.depth[0] == GRADED[0] and design.notches.depth[-1] == GRADED[-1]
    assert "Resampled the per-notch depth list to 20 notches" in tab.status
    assert "of 20" in tab.results


def test_one_notch_value_is_set_in_place(tab: Tab) -> None:
    editor = tab.session.panels.notch_editor
    assert editor.which.value == "Depth (mm)"
    editor.index.value = 3
    assert editor.value.value == 1.3954  # the box shows notch 3 at once
    editor.value.value = 1.2
    assert tab.session.wait_idle()
    depths = tab.session.design.notches.depths
    assert depths[2] == 1.2 and depths[:2] == (1.3954,) * 2 and depths[3:] == (1.3954,) * 9
    assert "Set the depth of notch 3 to 1.2 mm" in tab.status
    assert "**1.2**" in editor.values.content and "Per-notch list" in editor.values.content
    # The depth slider shows the mean of the list now.
    assert _handle(tab, "notches.depth") == round(sum(depths) / 12, 4)  # shown to the step
    editor.which.value = "Width (mm)"  # another key: the box follows, no edit
    assert editor.value.value == 0.25
    assert tab.session.wait_idle() and tab.session.design.notches.depths[2] == 1.2


def test_an_invalid_notch_value_is_rejected_and_reverted(tab: Tab) -> None:
    editor = tab.session.panels.notch_editor
    editor.index.value = 5
    editor.value.value = 1.49  # beyond the min-beam limit 1.44 mm
    assert tab.session.wait_idle()
    assert "notches.depth[5]" in tab.status and "min_beam_width" in tab.status
    assert editor.value.value == 1.3954 and tab.session.design.notches.depth == 1.3954


# -- 2. change tube --------------------------------------------------------------------------
def test_change_tube_applies_both_diameters_and_rescales(tab: Tab, d1: Design) -> None:
    panels = tab.session.panels
    panels.new_od.value, panels.new_id.value = 2.0, 1.6
    tab.session.change_tube(panels.new_od.value, panels.new_id.value)
    assert tab.session.wait_idle()
    design = tab.session.design
    assert design == retube(d1, 2.0, 1.6).design
    assert _handle(tab, "tube.outer_diameter") == 2.0
    assert _handle(tab, "notches.depth") == design.notches.depth
    assert _handle(tab, "cables.bending_cable_offset") == pytest.approx(0.7)
    assert "rescaled notches.depth 1.3954 → 0.9303 mm" in tab.status
    assert "cables.bending_cable_offset 1.15 → 0.7 mm" in tab.status
    # The ranges follow the new tube: depth up to its minimum-beam limit.
    depth = panels.controls["notches.depth"].handle
    assert depth.max == pytest.approx(limits_for(design, "notches.depth").hi)
    assert depth.max == pytest.approx(1.0 * (1 - 0.05 / 0.8))
    assert _downloaded_design(tab) == design


def test_change_tube_with_bad_diameters_names_the_key(tab: Tab) -> None:
    good = tab.session.design
    tab.session.change_tube(2.0, 2.5)
    assert tab.session.wait_idle()
    assert "tube.inner_diameter: 2.5 is out of range" in tab.status
    tab.session.change_tube("wide", 1.0)
    assert "tube.outer_diameter" in tab.status and "not a finite number" in tab.status
    assert tab.session.design == good


# -- 4. ranges from the design ---------------------------------------------------------------
def test_slider_ranges_follow_every_design_change(tab: Tab) -> None:
    controls = tab.session.panels.controls
    tab.set("tube.inner_diameter", 2.6)
    design = tab.session.design
    for key in ("notches.depth", "tube.outer_diameter", "cables.bending_cable_offset"):
        rng = limits_for(design, key)
        handle = controls[key].handle  # the exact range, its ends on the step grid inside it
        assert rng.lo - 1e-9 * rng.step <= handle.min < rng.lo + rng.step, key
        assert rng.hi - rng.step < handle.max <= rng.hi + 1e-9 * rng.step, key
    assert controls["tube.outer_diameter"].handle.min == 2.61  # shown exactly round
    assert controls["cables.bending_cable_offset"].handle.max == 1.2
    tab.set("notches.width", 0.5)  # fewer notches fit in 360 deg
    count = controls["notches.count"].handle
    assert count.max == int(limits_for(tab.session.design, "notches.count").hi) < 37


def _decimals(step: float) -> int:
    """Decimal places of a step as written (0.005 -> 3, 500.0 -> 0)."""
    text = f"{step:.12f}".rstrip("0")
    return len(text.split(".")[1])


def _round_to_step(value: float, step: float) -> bool:
    """`value` is a multiple of `step` written with no more decimals than the step."""
    return value == round(value, _decimals(step)) and abs(value / step - round(value / step)) < 1e-9


def test_rounded_bounds_stay_inside_what_validation_accepts() -> None:
    from notchtube.app.dashboard._controls import rounded_bounds

    noisy = 1.65 - 0.1  # 1.5499999999999998: inner radius minus cable radius
    assert noisy < 1.55
    assert rounded_bounds(0.0, noisy, 0.01) == (0.0, 1.54)  # 1.55 would be past the bound
    assert rounded_bounds(0.0, noisy, 0.01, lambda v: v <= 1.55) == (0.0, 1.55)  # it validates
    assert rounded_bounds(0.2 + 0.1, 1.0, 0.1) == (0.4, 1.0)  # 0.3 < 0.30000000000000004
    assert rounded_bounds(0.2 + 0.1, 1.0, 0.1, lambda v: v > 0.2) == (0.3, 1.0)
    assert rounded_bounds(0.03, math.pi / 4, 0.005) == (0.03, 0.785)  # not 0.7853981633966629
    assert rounded_bounds(0.1234, 0.1236, 0.01) == (0.1234, 0.1236)  # narrower than a step
    assert rounded_bounds(1.2448559, 1.2448559, 0.0001) == (1.2449, 1.2449)  # one point


def test_slider_ends_are_shown_round_and_inside_the_limits(tab: Tab) -> None:
    controls = tab.session.panels.controls
    design = tab.session.design
    width, cable = limits_for(design, "notches.width"), limits_for(design, "cables.cable_diameter")
    assert width.hi == pytest.approx(math.pi / 4) and width.hi != 0.785
    assert cable.hi != 0.2 and cable.hi == pytest.approx(0.2)  # 0.20000000000000018
    assert controls["notches.width"].handle.max == 0.785  # floor(pi/4 / 0.005) steps
    assert controls["cables.cable_diameter"].handle.max == 0.2
    for tube in (None, (2.7, 2.33), (4.1, 3.3)):
        if tube is not None:
            tab.session.change_tube(*tube)
            assert tab.session.wait_idle()
        retubed = tab.session.design
        for key, control in controls.items():
            if control.spec.kind != "slider":
                continue
            rng, handle = limits_for(retubed, key), control.handle
            value = control.shown(retubed)  # a range always holds the design's own value
            assert _round_to_step(handle.min, rng.step) or handle.min == value, key
            assert _round_to_step(handle.max, rng.step) or handle.max == value, key
            assert handle.max - handle.min <= rng.hi - rng.lo + 1e-9 * rng.step, key
            for end in (handle.min, handle.max):  # what the slider offers validates
                check_value(retubed, key, end)  # the key's own rule (tube keys: no more)
                if not key.startswith("tube."):
                    retubed.with_values({key: end})  # and every cross-key rule
    offset = limits_for(tab.session.design, "cables.bending_cable_offset")
    assert offset.hi == 1.65 - 0.1 < 1.55  # float round-off below the 1.55 mm limit
    assert controls["cables.bending_cable_offset"].handle.max == 1.55  # kept: it validates


def test_a_shifted_graded_list_is_shown_to_the_step_and_kept_exact(tab: Tab) -> None:
    graded = [1.2, 1.2345678, *GRADED[2:]]
    tab.session.upload_design("g.json", json.dumps({"notches": {"depth": graded}}).encode())
    assert tab.session.wait_idle()
    design = tab.session.design
    mean = sum(graded) / 12
    control = tab.session.panels.controls["notches.depth"]
    assert round(mean, 4) != mean and control.handle.value == round(mean, 4)
    exact = mean_range(design, "notches.depth", *limits_for(design, "notches.depth")[:2])
    handle = control.handle
    assert (handle.min, handle.max) == (math.ceil(exact[0] * 1e4) / 1e4, int(exact[1] * 1e4) / 1e4)
    editor = tab.session.panels.notch_editor
    assert "1.2346" in editor.values.content and "1.23457" not in editor.values.content

    tab.set("notches.depth", handle.max)  # the deepest notch to (just below) its limit
    depths = tab.session.design.notches.depth
    assert [b - a for a, b in zip(graded, depths, strict=True)] == pytest.approx(
        [handle.max - mean] * 12, abs=1e-9
    )  # the design holds the exact shift: only the display is rounded
    assert max(depths) <= limits_for(design, "notches.depth").hi
    shown = re.findall(r"\d+\.\d+", editor.values.content.split(":", 1)[1])
    assert shown == [f"{d:.4f}".rstrip("0").rstrip(".") for d in depths]
    assert any(len(repr(d).split(".")[1]) > 4 for d in depths)  # exact values are longer
    assert control.handle.value == round(sum(depths) / 12, 4)

    # Validation keeps the exact limit: a mean past the slider's end shifts only up to it.
    tab.probe.set_value("Notch depth (mm)", 1.5)
    words = "would take a value past its limit"
    assert tab.probe.wait_for(lambda p: words in html.unescape(str(p.markdown)))
    assert tab.session.wait_idle()
    assert max(tab.session.design.notches.depth) == pytest.approx(1.44, abs=1e-12)
    assert "would take a value past its limit" in tab.status


# -- 5. the same default pose and the same file set as the CLI --------------------------------
def test_dxf_and_svg_downloads_are_the_cli_file_set(tab: Tab, tmp_path: Path) -> None:
    from notchtube.geometry.export import export_files

    design = tab.session.design
    (tmp_path / "svg").mkdir()
    export_files(design, dxf=tmp_path / "D1-reference-segment.dxf")  # `notchtube export`
    export_files(design, svg=tmp_path / "svg" / "D1-reference-segment.svg")

    def normalised(member: str, data: bytes) -> bytes:
        """ezdxf stamps each DXF with creation times and GUIDs: masked."""
        if not member.endswith(".dxf"):
            return data
        lines = data.decode().split("\n")
        for i, line in enumerate(lines):
            stamped = i >= 2 and lines[i - 2].startswith("$TD")  # $TDCREATE etc.: a date
            if stamped or GUID.fullmatch(line.strip()) or STAMP.search(line):
                lines[i] = "*"
        return "\n".join(lines).encode()

    for fmt, folder in (("dxf", tmp_path), ("svg", tmp_path / "svg")):
        tab.session.export(fmt)
        assert tab.session.tools.tasks.join(60)
        name = f"D1-reference-segment-{fmt}.zip"
        assert tab.probe.wait_for(lambda p, n=name: n in p.downloads, 30)
        with zipfile.ZipFile(io.BytesIO(tab.probe.downloads[name])) as archive:
            members = archive.namelist()
            assert members == [f"D1-reference-segment.{fmt}", "D1-reference-segment.json"]
            for member in members:
                ours, cli = archive.read(member), (folder / member).read_bytes()
                assert normalised(member, ours) == normalised(member, cli), member
        sidecar = json.loads((folder / "D1-reference-segment.json").read_text())
        assert Design.from_dict(sidecar["design"]) == design


# -- 6. honest messages ----------------------------------------------------------------------
def test_upload_verdicts_are_notifications(tab: Tab, monkeypatch: pytest.MonkeyPatch) -> None:
    shown: list[tuple[str, str, str]] = []

    def record(title: str, body: str, **kwargs: object) -> None:
        shown.append((title, body, str(kwargs.get("color"))))

    monkeypatch.setattr(tab.session.client, "add_notification", record)
    tab.session.upload_design("bad.toml", b"[tube]\nouter_diameter = -1.0\n")
    assert tab.session.wait_idle()
    title, body, colour = shown[-1]
    assert title == "Upload rejected: bad.toml" and colour == "red"
    assert "tube.outer_diameter: -1 is out of range" in body and "&#" not in body
    tab.session.upload_design("huge.toml", b"#" * (2 << 20))
    assert shown[-1][0] == "Upload rejected: huge.toml" and "limited to 1 MB" in shown[-1][1]
    tab.session.upload_design("seven.json", b'{"notches": {"count": 7}}')
    assert tab.session.wait_idle()
    assert shown[-1] == ("Loaded seven.json", "“D1 reference segment”", "green")


def test_page_scripts_carry_data_only_through_js_string() -> None:
    script = mark_inputs_js(['a"b</label><img src=x onerror=alert(1)>'])
    assert "</label>" not in script and "<img" not in script
    assert "\\u003c" in script
    assert "File uploaded successfully." in UPLOAD_TOAST_JS
    assert "Received; checking\\u2026" in UPLOAD_TOAST_JS
