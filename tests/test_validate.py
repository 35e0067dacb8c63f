"""`notchtube validate`: held-out designs drawn inside the corrections' validated domain and
the live model's FE / model ratios (issue 13). A small, coarse version of the report runs
here so that a regression of the corrections fails CI; the full report (20 designs,
refinement 2) is `notchtube validate`."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from notchtube.app.cli import main
from notchtube.solvers.bending import segment_model
from notchtube.solvers.corrections import load_corrections
from notchtube.solvers.design import DesignError
from notchtube.solvers.fea import verify
from notchtube.solvers.fea.validate import (
    FAMILY,
    NOTCH_COUNT,
    TARGETS,
    held_out_designs,
    summarise,
    validate,
)


def test_held_out_designs_are_inside_the_domain_off_the_table_grid_and_reproducible() -> None:
    designs = held_out_designs(8, seed=3)
    assert [d.to_dict() for d in designs] == [d.to_dict() for d in held_out_designs(8, seed=3)]
    assert [d.to_dict() for d in designs] != [d.to_dict() for d in held_out_designs(8, seed=4)]
    corr = load_corrections()
    table = corr.table(FAMILY, "periodic")
    assert table is not None
    stress = corr.domain[FAMILY]["stress"]
    for design in designs:
        c = segment_model(design).correction
        assert c.valid and c.validity_margin >= 0.0 and design.notches.count == NOTCH_COUNT
        assert np.all(c.slenderness >= stress["slenderness"][0] - 1e-9)
        assert 1.0 <= design.tube.outer_diameter <= 4.0
        # not a campaign grid point: some group is off its table axis
        for row in c.groups:
            off = [
                np.min(np.abs(np.asarray(table.axes[a]) - value)) > 1e-6
                for a, value in zip(("wall", "cut", "width", "ring"), row, strict=True)
            ]
            assert any(off)
    with pytest.raises(DesignError, match="--designs"):
        held_out_designs(0)


def test_coarse_validation_holds_the_rotation_and_reports_what_it_misses() -> None:
    """Two held-out designs at refinement 1 (seconds): the bending rotation of every notch
    (base, interior and tip cells; the FE ties the gripper to the tip face, as the tip cell
    does) agrees with the FE within the 5 % target; the report's ratios are verify's, and
    its summary is the worst |FE / model - 1| over every notch. Twist and stress per notch
    miss their targets (the notes of issue 13 and docs/model.md §13 carry the refinement-2
    figures)."""
    report = validate(2, seed=0, refinement=1, references=False)
    assert len(report.held_out) == 2 and report.references == ()
    for row in report.held_out:
        assert all(abs(r - 1.0) < TARGETS["rotation"] for r in row.rotation), row.rotation
        fe_all = verify(row.design, NOTCH_COUNT, 1).to_dict()
        fe = fe_all["notches"]
        assert [n["rotation_ratio"] for n in fe] == pytest.approx(list(row.rotation))
        assert [n["stress_ratio_check_bound"] for n in fe] == pytest.approx(row.stress_bound)
        together = sum(n["twist_fea_deg"] for n in fe) / sum(n["twist_analytic_deg"] for n in fe)
        assert row.twist_total == pytest.approx((together,))
        assert row.deflection == pytest.approx((fe_all["tip_deflection_ratio"],))
    summary = {s.quantity: s for s in report.summary}
    worst = max(abs(r - 1.0) for row in report.held_out for r in row.twist)
    assert summary["twist"].worst == pytest.approx(worst)
    assert summary["rotation"].met is (summary["rotation"].worst <= 0.05)
    data = report.to_dict()
    assert data["all_met"] is all(s["met"] for s in data["summary"])
    assert summarise(report.held_out) == report.summary


def test_validate_command_exit_codes_and_json(tmp_path, capsys) -> None:
    out = tmp_path / "v.json"
    code = main(
        ["validate", "--designs", "1", "--refinement", "1", "--no-references", "--json",
         "--out", str(out)]
    )  # fmt: skip
    data = json.loads(capsys.readouterr().out)
    assert code == (0 if data["all_met"] else 1)
    assert json.loads(out.read_text())["summary"] == data["summary"]
    assert {s["quantity"] for s in data["summary"]} == {
        "rotation",
        "twist",
        "twist_total",
        "deflection",
        "stress",
    }
    assert all(math.isfinite(r) for r in data["held_out"][0]["rotation_ratio"])
    assert main(["validate", "--designs", "0"]) == 2
    assert main(["validate", "--refinement", "4"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0].startswith("error: --designs: 0 is out of range")
    assert err[1].startswith("error: --refinement: 4 is out of range")


def test_held_out_corner_stress_at_the_tables_refinement() -> None:
    """The corner stress of two held-out designs (one of them the thinnest wall, t/r_o 0.08,
    whose analytic σ_z is 0.29-1.93x the FE) at refinement 2, the corrections' own: at every
    notch FE / model within 10 % (the FE chains' corner stresses, §13.4), and the check's
    value (times the knock-down) above the FE. At refinement 1 the FE corner differs by up
    to 25 %, so the coarse test above does not hold the stress."""
    report = validate(2, seed=0, refinement=2, references=False)
    for row in report.held_out:
        assert all(abs(r - 1.0) < TARGETS["stress"] for r in row.stress), row.stress
        assert all(r <= 1.0 + 1e-9 for r in row.stress_bound), row.stress_bound
