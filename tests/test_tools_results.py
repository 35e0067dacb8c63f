"""Server tests of the Tools results against the design shown (a real viser server on port
0 and a probe tab): results of an earlier design are marked stale and cannot be applied,
fresh again on that design; an applied optimum or calibration renames the design and its
download files."""

from __future__ import annotations

import html
import math

import numpy as np
import pytest
from notchtube.app.dashboard._downloads import design_file
from notchtube.solvers.bending import solve

from tests.support.tabs import Tab

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def _text(handle: object) -> str:
    return html.unescape(handle.content)  # type: ignore[attr-defined]


def test_fea_result_goes_stale_on_an_edit_and_fresh_on_the_way_back(tab: Tab) -> None:
    tools = tab.session.tools
    tools.fea_notches.value = 1
    tools.fea_refinement.value = "1"
    tools.verify_fea()
    assert tools.fea.join(60.0)
    assert tab.session.wait_idle(30)
    design = tab.session.design
    assert tools.result_status("fea") == "fresh"
    assert tools.fea_report_for(design) is not None
    fresh = tools.fea_text.content
    assert "FEA of 1 proximal notch(es)" in fresh and "Stale" not in fresh
    count = design.notches.count
    tab.set("notches.count", count - 1)
    text = _text(tools.fea_text)
    assert tools.result_status("fea") == "stale"
    assert text.startswith(f"**Stale:** computed for “{design.name}”, before notches.count")
    assert "FEA of 1 proximal notch(es)" in text and 'style="opacity' in text
    assert tools.fea_report_for(tab.session.design) is None
    assert not tab.session.scene.fea_skin_shown  # the geometry changed
    tab.set("cables.bending_tension", 1.5)  # a tension is the pose: still stale, no resend
    assert tools.result_status("fea") == "stale"
    tab.set("notches.count", count)
    assert tools.result_status("fea") == "fresh" and tools.fea_text.content == fresh


def test_applied_optimum_renames_the_design_and_its_files(tab: Tab) -> None:
    tools = tab.session.tools
    session = tab.session
    # the paper model: the FEA-corrected one finds no feasible D1 tube today
    session.load(lambda: session.design.with_values({"model.correction": "none"}), "paper")
    assert session.wait_idle(30)
    name = session.design.name
    tools.optimise()
    assert tools.optimiser.join(120.0)
    assert tools.result_status("optimum") == "fresh", tools.optimise_text.content
    assert not tools.apply_optimum.disabled
    tools._apply("optimum")
    assert tab.session.wait_idle(30)
    design = tab.session.design
    assert design.name == f"{name} (optimised)"
    assert tools.result_status("optimum") == "applied"
    assert _text(tools.optimise_text).startswith(f"**Applied:** the design is now “{design.name}”")
    assert tools.apply_optimum.disabled
    filename, _ = design_file(design, json_format=False)
    assert filename.endswith("-optimised.toml") and name.split()[0] in filename
    tab.set("notches.width", float(np.min(design.notches.widths)) * 0.9)
    assert tools.result_status("optimum") == "stale" and tools.apply_optimum.disabled
    tools._apply("optimum")  # a stale result is not applied
    assert tab.session.wait_idle(30)
    assert tab.session.design.notches.widths != design.notches.widths


def test_applied_calibration_renames_and_compensation_keeps_the_name(tab: Tab) -> None:
    tools = tab.session.tools
    design = tab.session.design
    name = design.name
    truth = design.with_values({"cables.friction": 0.3})
    rows = ["tension_n,total_deg"]
    for f in np.linspace(0.5, 2.0, 5):
        state = solve(truth, float(f), with_influence=False)
        rows.append(f"{f:.4f},{math.degrees(state.bending_angle):.5f}")
    for key, box in tools.fit.items():
        box.value = key == "friction"
    tools.calibrate("loop.csv", ("\n".join(rows) + "\n").encode())
    assert tools.tasks.join(60.0)
    assert tools.result_status("calibrated") == "fresh", tools.calibrate_text.content
    assert "Friction coefficient μ" in _text(tools.calibrate_text)
    tools._apply("calibrated")
    assert tab.session.wait_idle(30)
    assert tab.session.design.name == f"{name} (calibrated)"
    assert tab.session.design.cables.friction == pytest.approx(0.3, abs=0.01)
    assert tools.result_status("calibrated") == "applied"
    tools.target.value, tools.grip.value = 40.0, 0.5
    tools.compensate()
    assert tools.tasks.join(30.0)
    tools._apply("compensated")
    assert tab.session.wait_idle(30)
    assert tab.session.design.name == f"{name} (calibrated)"  # tensions only: same design
    assert tools.result_status("compensated") == "fresh"
    assert tools.result_status("calibrated") == "applied"
