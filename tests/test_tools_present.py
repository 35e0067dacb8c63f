"""Text and plot data of the dashboard's Tools and Plots (engineer F): the FEA comparison
tables for the narrow panel, calibration results by human name and unit, stale and applied
result headers, tool renames, the plot series merge and the limit lines' knock-down."""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Iterator

import numpy as np
import pytest
from notchtube.app.dashboard._plots import (
    Curve,
    assemble,
    knock_down,
    limit_label,
    line,
    marker,
    xy_scales,
)
from notchtube.app.dashboard._tools import FEA_REFINEMENTS, renamed
from notchtube.app.present import (
    calibrate_markdown,
    calibrate_text,
    fea_report_markdown,
    fitted_label,
    number_text,
    stale_markdown,
)
from notchtube.solvers import Design, check
from notchtube.solvers.bending import segment_model, solve
from notchtube.solvers.calibrate import PARAMETERS, calibrate, parse_measurements
from notchtube.solvers.design import MAX_NAME_CHARS, key_label, limit
from notchtube.solvers.fea import DEFAULT_REFINEMENT

NARROW_TABLE_CELLS = 4
"""Most cells in a row of a table in the Tools panel."""


@pytest.fixture(scope="module")
def fea_report(d1: Design) -> dict:
    """A real FEA of D1's first notch at the coarse refinement (~1.5 s)."""
    from notchtube.solvers.fea import verify

    return verify(d1, 1, 1).to_dict()


def _tables(markdown: str) -> list[list[list[str]]]:
    """Every markdown table as rows of stripped cells (separator rows dropped)."""
    tables: list[list[list[str]]] = []
    current: list[list[str]] = []
    for text in [*markdown.splitlines(), ""]:
        if text.startswith("|"):
            cells = [c.strip() for c in text.strip().strip("|").split("|")]
            if not all(re.fullmatch(r":?-+:?", c) for c in cells):
                current.append(cells)
        elif current:
            tables.append(current)
            current = []
    return tables


def test_fea_tables_are_narrow_with_units_in_captions(fea_report: dict) -> None:
    text = fea_report_markdown(fea_report)
    tables = _tables(text)
    assert len(tables) == 3  # rotation, twist, corner stress
    for table in tables:
        assert all(len(row) <= NARROW_TABLE_CELLS for row in table)
        assert len({len(row) for row in table}) == 1  # every row as wide as its header
        assert table[0][0] == "notch" and table[0][-1] == "FEA / model"
    assert "Notch rotation under the bending cable, °" in text
    assert "Notch twist under the transverse load, °" in text
    assert "Governing corner stress under the transverse load, MPa" in text
    assert "| 1 |" in text


def test_fea_table_numbers_are_the_report_values(fea_report: dict) -> None:
    """Each cell shows the report's number at its precision, and FEA / analytic is the
    ratio of the two columns beside it (to their rounding)."""
    n = fea_report["notches"][0]
    rotation, twist, stress = _tables(fea_report_markdown(fea_report))
    for table, key, spec in ((rotation, "rotation", ".3g"), (twist, "twist", ".3g")):
        row = table[1]
        analytic, fea = n[f"{key}_analytic_deg"], n[f"{key}_fea_deg"]
        assert row == ["1", f"{analytic:{spec}}", f"{fea:{spec}}", f"{n[f'{key}_ratio']:.2f}"]
        assert float(row[3]) == pytest.approx(float(row[2]) / float(row[1]), rel=0.01)
    row = stress[1]
    assert row == [
        "1",
        f"{n['stress_analytic_mpa']:.0f}",
        f"{n['stress_fea_mpa']:.0f}",
        f"{n['stress_ratio']:.2f}",
    ]
    assert float(row[3]) == pytest.approx(float(row[2]) / float(row[1]), rel=0.01)
    where = f"{n['corner']} ({n['beam']} beam, {n['face']} face)"
    assert f"Governing corner: {where} in every notch compared." in fea_report_markdown(fea_report)


def test_fea_table_shows_undefined_ratio_as_dash(fea_report: dict) -> None:
    report = copy.deepcopy(fea_report)
    report["notches"][0]["twist_ratio"] = None
    twist = _tables(fea_report_markdown(report))[1]
    assert twist[1][-1] == "—"


def test_fea_text_escapes_untrusted_strings(fea_report: dict) -> None:
    report = copy.deepcopy(fea_report)
    report["messages"] = ["<img src=x onerror=alert(1)>"]
    text = fea_report_markdown(report)
    assert "<img" not in text and "&#60;img" in text


def test_dashboard_and_cli_default_fea_refinement_are_one_constant() -> None:
    from notchtube.app.cli._parser import build_parser

    args = build_parser().parse_args(["fea"])
    assert args.refinement == DEFAULT_REFINEMENT
    assert str(DEFAULT_REFINEMENT) in FEA_REFINEMENTS


def _total_angle_csv(design: Design, tensions: np.ndarray) -> bytes:
    rows = ["tension_n,total_deg"]
    for f in tensions:
        state = solve(design, float(f), with_influence=False)
        rows.append(f"{f:.6g},{math.degrees(state.bending_angle):.6f}")
    return ("\n".join(rows) + "\n").encode()


def test_calibration_shows_human_names_units_and_plain_numbers() -> None:
    """A round trip: data made by the model with E1 = 42 000 MPa is fitted back, and the
    text names the constant by its key-table name and unit, not `youngs_modulus = 4.2e+04`."""
    linear = {"material.plateau_modulus": 50000.0}
    start = Design.default().with_values(linear)
    truth = start.with_values(
        {"material.youngs_modulus": 42000.0, "material.plateau_modulus": 42000.0}
    )
    data = parse_measurements(_total_angle_csv(truth, np.linspace(0.25, 1.5, 6)))
    result = calibrate(start, data, fit=["youngs_modulus"])
    fitted = float(result.fitted["youngs_modulus"])
    assert fitted == pytest.approx(42000.0, rel=0.01)
    text = calibrate_markdown(result)
    (table,) = _tables(text)
    assert table[0] == ["constant", "fitted", "was"]
    assert table[1] == ["Young's modulus E1 (MPa)", f"{fitted:.0f}", "50000"]
    assert "youngs_modulus" not in text and "e+0" not in text
    cli = calibrate_text(result)
    assert "Young's modulus E1 (MPa) [youngs_modulus]" in cli  # the --fit name stays visible


@pytest.mark.parametrize("name", sorted(PARAMETERS))
def test_fitted_labels_come_from_the_design_key_table(name: str) -> None:
    key = PARAMETERS[name][0]
    lim = limit(key)
    label = fitted_label(name)
    assert label == key_label(key)
    assert lim.name and label.startswith(lim.name)
    assert label.endswith(f"({lim.unit})") if lim.unit else "(" not in label


def test_number_text() -> None:
    assert number_text(41234.56) == "41235"
    assert number_text(0.123456) == "0.1235"
    assert number_text(450.0) == "450"


def test_stale_header_names_design_and_changes_and_escapes_the_name() -> None:
    text = stale_markdown("| a |", "<b>D1</b>", ["notches.count", "tube.outer_diameter"])
    head = text.split("\n\n")[0]
    assert head.startswith("**Stale:** computed for ")
    assert "<b>" not in head and "&#60;b&#62;D1" in head
    assert "notches.count, tube.outer_diameter changed" in head
    assert "| a |" in text and 'style="opacity' in text
    many = stale_markdown("x", "D1", [f"k{i}" for i in range(5)])
    assert "k0, k1, k2 and 2 more changed" in many


def test_renamed_marks_the_design_once_and_stays_a_valid_name(d1: Design) -> None:
    name = renamed(d1.name, "optimised")
    assert name == f"{d1.name} (optimised)"
    assert renamed(name, "optimised") == name
    long = renamed("x" * MAX_NAME_CHARS, "calibrated")
    assert len(long) == MAX_NAME_CHARS and long.endswith(" (calibrated)")
    assert d1.with_values({"name": long}).name == long


def test_assemble_merges_series_onto_one_x_axis() -> None:
    a = line([0.0, 2.0], [0.0, 4.0], "a", "#000")
    b = line([1.0, 3.0, 3.0], [10.0, 30.0, 31.0], "b", "#000")  # equal x: the last counts
    m = marker(2.0, 5.0, "m")
    data, series = assemble("x (mm)", [a, b, m])
    x, ya, yb, ym = data
    np.testing.assert_array_equal(x, [0.0, 1.0, 2.0, 3.0])
    np.testing.assert_allclose(ya[:3], [0.0, 2.0, 4.0])  # linear between its own points
    assert np.isnan(ya[3])  # outside its range
    assert np.isnan(yb[0]) and yb[2] == pytest.approx(20.5) and yb[3] == 31.0
    assert np.isnan(ym[[0, 1, 3]]).all() and ym[2] == 5.0
    assert [s["label"] for s in series] == ["x (mm)", "a", "b", "m"]
    assert all(s["label"] for s in series)  # no unlabelled ("--") legend entry


def test_y_axis_starts_at_zero_for_positive_data() -> None:
    data = (np.array([0.0, 1.0]), np.array([0.4, 0.6]), np.array([np.nan, 0.5]))
    lo, hi = xy_scales(data)["y"]["range"]
    assert lo == 0.0 and hi == pytest.approx(0.6 + 0.05 * 0.6)
    lo, _ = xy_scales((np.array([0.0]), np.array([-1.0])))["y"]["range"]
    assert lo < -1.0


def test_limit_lines_carry_the_checks_knock_down(d1: Design) -> None:
    """The plotted limit is limit / K, K the factor the check applies to the model's value:
    the corrections' stress and deflection bands (1 with the paper model)."""
    design = d1.with_values({"cables.bending_tension": 2.0})
    result = check(design).to_dict()
    band = segment_model(design).correction.band
    stress = knock_down(result, "stress utilisation", "utilisation")
    deflection = knock_down(result, "tip deflection", "tip_deflection_mm")
    assert stress == pytest.approx(1.0 + band.get("stress", 0.0), rel=1e-9)
    assert deflection == pytest.approx(1.0 + band.get("deflection", 0.0), rel=1e-9)
    assert stress > 1.0  # the corrected model applies one on D1
    assert limit_label(0.5, "mm", deflection) == f"limit 0.5 mm ÷ {deflection:.3g} model knock-down"
    paper = check(design.with_values({"model.correction": "none"})).to_dict()
    assert knock_down(paper, "stress utilisation", "utilisation") == pytest.approx(1.0)
    assert limit_label(1.0, "", 1.0) == "limit 1"


def test_curve_defaults_hide_point_markers_on_lines() -> None:
    c = line([0, 1], [0, 1], "a", "#000")
    assert isinstance(c, Curve) and c.style["points"] == {"show": False}
    assert marker(0.0, 0.0, "m").style["points"]["show"] is True


def test_corners_line_names_each_notch_when_they_differ(fea_report: dict) -> None:
    from notchtube.app.present._markdown import corners_line

    first = fea_report_markdown(fea_report)
    rows = [
        {"notch": 1, "corner": "B", "beam": "+y", "face": "proximal"},
        {"notch": 2, "corner": "A", "beam": "-y", "face": "distal"},
    ]
    assert corners_line(rows) == (
        "Governing corners: notch 1 B (+y beam, proximal face); notch 2 A (-y beam, distal face)."
    )
    assert "Governing corner" in first


@pytest.fixture(scope="module")
def gui() -> Iterator[object]:
    import viser

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield server.gui
    server.stop()


def test_plots_overlay_a_baseline_and_drop_it_again(gui: object, d1: Design) -> None:
    """A pinned baseline with another notch count adds grey, labelled series to each plot
    (merged onto the plot's x axis); clearing it restores the plots' own series."""
    from notchtube.app.dashboard._plots import (
        BASELINE_RGB,
        Plots,
        cached_theta_curves,
        plot_baseline,
    )
    from notchtube.solvers.stress import load_response

    design = d1.with_values({"cables.bending_tension": 2.0})
    state = solve(design)
    pose = load_response(design, state.angles)
    result = check(design).to_dict()
    other = design.with_values({"notches.count": design.notches.count - 2})
    other_state = solve(other)
    base = plot_baseline(other_state, check(other).to_dict(), "baseline: D1-2")
    plots = Plots(gui, gui.add_folder("Plots"))  # type: ignore[attr-defined]

    def draw() -> None:
        plots.update_theta(cached_theta_curves(design), state)
        plots.update_notches(state, pose, result)
        plots.update_deflection(result, pose, state, "")
        plots.update_jaw(design)

    draw()
    own = {name: plots.series_labels(name) for name in ("theta", "notches", "deflection", "jaw")}
    assert all(own.values()) and not any("baseline" in s for ls in own.values() for s in ls)
    plots.set_baseline(base)
    draw()
    theta = plots.series_labels("theta")
    assert theta[-2:] == ("baseline: D1-2 loading", "baseline: D1-2 unloading")
    assert plots.series_labels("notches")[-1] == "baseline: D1-2 max over poses"
    assert plots.series_labels("deflection")[-2:] == (
        "baseline: D1-2 loading",
        "baseline: D1-2 unloading",
    )
    assert plots.series_labels("jaw")[-1].startswith("baseline: D1-2 F_in")
    handle = plots._handles["notches"]
    assert handle.series[-1]["stroke"] == BASELINE_RGB
    x, *_, baseline = handle.data
    n_other = other.notches.count
    np.testing.assert_allclose(
        baseline[np.isin(x, np.arange(1, n_other + 1))], base.notch_utilisation_max
    )
    assert np.isnan(baseline[x > n_other]).all()  # it has fewer notches
    plots.set_baseline(None)
    draw()
    assert {name: plots.series_labels(name) for name in own} == own


def test_deflection_plot_is_hidden_while_the_check_is_unavailable(gui: object, d1: Design) -> None:
    from notchtube.app.dashboard._plots import Plots
    from notchtube.solvers.stress import load_response

    design = d1.with_values({"cables.bending_tension": 1.0})
    state = solve(design)
    pose = load_response(design, state.angles)
    plots = Plots(gui, gui.add_folder("Plots 2"))  # type: ignore[attr-defined]
    plots.update_deflection(check(design).to_dict(), pose, state, "")
    assert plots._handles["deflection"].visible
    plots.update_deflection(None, pose, state, "not available for this design")
    assert not plots._handles["deflection"].visible
    assert "not available for this design" in plots._deflection_note.content
    plots.update_deflection(check(design).to_dict(), pose, state, "")
    assert plots._handles["deflection"].visible and plots._deflection_note.content == ""
