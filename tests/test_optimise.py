"""Structural optimisation (docs/model.md §10): two methods agree, the result passes the full
check and sits on its active constraints, rounding, catalogue ranking, infeasibility."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from notchtube.solvers import Design, DesignError
from notchtube.solvers.bending import segment_model
from notchtube.solvers.optimise import (
    CONSTRAINTS,
    METHODS,
    OptimisationResult,
    StockTube,
    load_stock,
    optimise,
    optimise_tube,
)
from notchtube.solvers.stress import check

D1 = Design.default().with_values({"model.correction": "none"})
"""The paper model's default problem (docs/model.md §10): its optimum is the `optimised`
preset. Under the FEA-corrected model that optimum is outside the validated stress range
(§13.4, tests/test_corrections.py), and re-deriving it is open (§13.7)."""


@pytest.fixture(scope="module")
def default_problem() -> tuple[OptimisationResult, list[tuple[float, str]]]:
    calls: list[tuple[float, str]] = []
    result = optimise(D1, progress=lambda fraction, message: calls.append((fraction, message)))
    return result, calls


def test_both_methods_converge_to_the_same_optimum(default_problem) -> None:
    result, _ = default_problem
    runs = result.solvers
    assert [r.method for r in runs] == list(METHODS)
    assert all(r.converged and r.feasible for r in runs)
    angles = [r.bending_angle_max for r in runs]
    assert max(angles) - min(angles) <= 0.01 * max(angles)
    assert {r.count for r in runs} == {runs[0].count}
    # An optimum, not a safe corner: the stress and the closure strain are active.
    for r in runs:
        stress, closure = r.constraints[0], r.constraints[1]
        assert abs(stress) < 1e-4 and abs(closure) < 1e-4
    # Bilateral plain notches close at h / r_o: the objective is N h / r_o.
    r = runs[0]
    assert r.bending_angle_max == pytest.approx(r.count * r.width / 1.5, rel=1e-12)
    assert r.count * r.width + (r.count - 1) * r.spacing == pytest.approx(11.25, rel=1e-12)


def test_returned_design_passes_check_and_beats_d1(default_problem) -> None:
    result, _ = default_problem
    design = result.design
    verdict = check(design)
    assert verdict.passes and not check(D1).passes
    assert verdict.utilisation > 0.97  # rounding costs less than 3 % of the margin
    assert result.bending_angle_max == pytest.approx(verdict.bending_angle_max)
    assert result.bending_angle_max > check(D1).bending_angle_max
    n = design.notches
    res, length = design.manufacturing.laser_resolution, design.optimisation.notched_length
    for value in (n.depth, n.width, n.spacing):
        assert value / res == pytest.approx(round(value / res), abs=1e-6)
    assert n.spacing >= design.optimisation.min_spacing
    assert abs(n.count * n.width + (n.count - 1) * n.spacing - length) <= (n.count - 1) * res
    # One laser step wider at the same count and depth breaks the stress limit.
    wider = design.with_values({"notches.width": n.width + 2 * res, "notches.spacing": n.spacing})
    assert check(wider).utilisation > 1.0


def test_shipped_preset_is_the_optimiser_result(default_problem) -> None:
    result, _ = default_problem
    preset = Design.preset("paper-optimised").with_values({"model.correction": "none"})
    assert result.design.name == "Optimised (passes 1 N)"  # under the paper model
    assert preset.name == "Paper-model optimum (fails the FE-corrected check)"
    assert not check(Design.preset("paper-optimised")).passes  # the default, corrected model
    for section in ("tube", "notches", "material", "load", "optimisation", "gripper"):
        assert getattr(preset, section) == getattr(result.design, section)
    assert Design.preset("d1-earlier").notches == D1.notches


def test_result_json_and_progress(default_problem) -> None:
    result, calls = default_problem
    data = result.to_dict()
    json.dumps(data, allow_nan=False)
    for key in ("best", "bending_angle_max_deg", "solvers", "candidates"):
        assert key in data
    assert data["best"]["notches.count"] == result.design.notches.count
    assert all("converged" in s and "bending_angle_max_deg" in s for s in data["solvers"])
    fractions = [f for f, _ in calls]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0 and fractions[0] >= 0.0
    assert all(isinstance(m, str) and m for _, m in calls)


def test_catalogue_ranks_tubes_and_explains_failures() -> None:
    tubes = (StockTube("small", 1.0, 0.8), StockTube("D1", 3.0, 2.5), StockTube("big", 3.5, 3.0))
    result = optimise(D1, tubes)
    names = [c.tube.name for c in result.candidates]
    assert names == ["big", "D1", "small"]  # larger tube: stiffer beams, more notch angle
    big, d1, small = result.candidates
    assert big.feasible and d1.feasible and not small.feasible
    assert big.bending_angle_max > d1.bending_angle_max
    assert result.design.tube.outer_diameter == 3.5 and check(result.design).passes
    assert result.design.cables.bending_cable_offset == pytest.approx(1.5 - 0.1)
    assert "stress utilisation cannot be met" in small.message
    assert small.design is None and small.bending_angle_max == 0.0


def test_infeasible_problem_names_the_constraint() -> None:
    with pytest.raises(DesignError) as info:
        optimise(D1.with_values({"load.transverse_tip_force": 20.0}))
    assert info.value.key == "load.transverse_tip_force"
    assert "stress utilisation cannot be met" in str(info.value)
    strict = D1.with_values(
        {
            "material.recoverable_strain": 0.02,
            "manufacturing.min_beam_width": 0.6,
            "notches.depth": 1.1,
        }
    )
    outcome = optimise_tube(strict)
    assert not outcome.feasible and "closure strain cannot be met" in outcome.message
    with pytest.raises(DesignError) as info:
        optimise(strict)
    assert info.value.key == "material.recoverable_strain"


def test_corrected_optimiser_judges_like_the_check_and_stays_in_the_validated_range() -> None:
    """Under the FEA-corrected model (the default) the optimiser constrains what the check
    judges: the stress utilisation and tip deflection with the knock-down, and every notch
    inside the corrections' validated range. On D1's own tube no design meets all of that
    (the best misses the stress by 1.9 %; narrower notches that would carry it have
    h/b < 1, outside the range where the corner stresses were validated): the optimiser
    says so and names the key, where before it returned a design the check refused. On a
    4.0 x 3.5 mm tube it finds one, the shipped `optimised` preset (8 notches, 58.4°: its
    FEA with every notch confirms it), and the check passes it on the corrected model."""
    corrected = Design.default()
    with pytest.raises(
        DesignError, match=r"the design.s tube gives no feasible design: (stress|valid)"
    ):
        optimise(corrected)
    tube = StockTube("4.00 x 3.50", 4.0, 3.5)
    found = optimise_tube(corrected, tube)
    shipped = Design.preset("optimised")  # the corrected optimum the FEA confirmed
    assert found.design is not None
    for section in ("tube", "notches", "cables", "material", "load", "optimisation"):
        assert getattr(shipped, section) == getattr(found.design, section), section
    assert found.feasible and found.design is not None and found.check is not None
    result = check(found.design)
    assert result.passes and segment_model(found.design).correction.valid
    kd_stress, kd_deflection = segment_model(found.design).correction.knock_downs
    assert kd_stress > 1.05 and result.utilisation * kd_stress <= 1.0 + 1e-6
    assert result.tip_deflection * kd_deflection <= corrected.optimisation.max_tip_deflection
    winner = max(found.runs, key=lambda r: (r.feasible, r.bending_angle_max))
    margins = dict(zip(CONSTRAINTS, winner.constraints, strict=True))
    assert winner.feasible and margins["validated range"] >= -1e-6


def test_tip_deflection_limit_binds_when_tight() -> None:
    tight = D1.with_values({"optimisation.max_tip_deflection": 0.06})
    outcome = optimise_tube(tight, methods=("SLSQP",))
    assert outcome.feasible and outcome.check is not None
    assert outcome.check.tip_deflection <= 0.06
    assert outcome.runs[0].constraints[2] == pytest.approx(0.0, abs=1e-4)  # active


def test_stock_catalogue_is_realistic_and_readable(tmp_path) -> None:
    tubes = load_stock()
    assert len(tubes) >= 10
    od = np.array([t.outer_diameter for t in tubes])
    wall = np.array([t.wall for t in tubes])
    assert od.min() <= 1.0 + 1e-9 and od.max() >= 4.0 - 1e-9
    assert np.all((wall >= 0.09) & (wall <= 0.3))
    assert any((t.outer_diameter, t.inner_diameter) == (3.0, 2.5) for t in tubes)
    path = tmp_path / "tubes.csv"
    path.write_text("# tubes\nname,outer_diameter,inner_diameter\nA,2.0,1.7\n")
    assert load_stock(path) == (StockTube("A", 2.0, 1.7),)
    path.write_text("name,outer_diameter,inner_diameter\nA,2.0,2.7\n")
    with pytest.raises(DesignError, match=r"stock\[1\]"):
        load_stock(path)
    with pytest.raises(DesignError, match="cannot read"):
        load_stock(tmp_path / "missing.toml")
    assert math.isfinite(tubes[0].wall)


@pytest.mark.parametrize(
    ("content", "key", "fragment"),
    [
        (b"tube = 5\n", "stock.tube", "must be an array of [[tube]] tables"),
        (b"\xff\xfe[[tube]]\n", "stock", "is not UTF-8 text"),
        (b"tube = " + b"[" * 1000 + b"]" * 1000 + b"\n", "stock", "nesting is deeper"),
        (b"tube = [5]\n", "stock[1]", "must be a table"),
        (b"[[tube]]\nouter_diameter = " + b"9" * 400 + b"\n", "tube[1].outer_diameter", "float"),
        (b"[[tube]]\nouter_diameter = inf\ninner_diameter = 1\n", "stock[1]", "finite"),
    ],
)
def test_bad_stock_catalogues_are_one_line_errors(
    tmp_path, content: bytes, key: str, fragment: str
) -> None:
    path = tmp_path / "tubes.toml"
    path.write_bytes(content)
    with pytest.raises(DesignError) as info:
        load_stock(path)
    assert info.value.key == key and fragment in str(info.value)
    assert "\n" not in str(info.value) and len(str(info.value)) < 300


def test_stock_csv_with_cr_line_endings(tmp_path) -> None:
    path = tmp_path / "tubes.csv"
    path.write_bytes(b"name,outer_diameter,inner_diameter\rA,2.0,1.7\r")
    assert load_stock(path) == (StockTube("A", 2.0, 1.7),)


def test_corrected_problem_bounds_the_spacing_by_the_validated_rings() -> None:
    """The corrections' validated ring range (u/r_o from the tables' shortest to their
    longest ring, and the corner stresses' shortest validated ring) bounds the width of each notch count,
    so the search never spends evaluations on rings the check refuses; the paper model
    keeps only the minimum spacing."""
    from notchtube.solvers.corrections import load_corrections
    from notchtube.solvers.optimise._problem import Problem

    problem = Problem(Design.preset("optimised"))
    dom = load_corrections().domain["bilateral-radial"]
    u_lo, u_hi = problem.spacing_bounds
    assert u_lo == pytest.approx(max(dom["ring"][0], dom["stress"]["ring"][0]) * problem.r_o)
    assert u_hi == pytest.approx(dom["ring"][1] * problem.r_o)
    counts = problem.counts()
    for count in counts:
        lo, hi = problem.width_bounds(count)
        assert lo <= hi
        assert problem.spacing(count, hi) >= u_lo - 1e-9
        assert problem.spacing(count, lo) <= u_hi + 1e-9
    for outside in (counts[0] - 1, counts[-1] + 1):
        if outside >= 2:
            lo, hi = problem.width_bounds(outside)
            assert lo > hi, outside
    paper = Problem(Design.preset("optimised").with_values({"model.correction": "none"}))
    assert paper.spacing_bounds == (paper.base.optimisation.min_spacing, math.inf)
    # no count has a width inside the validated rings (a minimum spacing beyond them): the
    # bounds fall back to the minimum spacing alone, never to an inverted width range
    tight = Problem(Design.preset("optimised").with_values({"optimisation.min_spacing": 3.5}))
    assert tight.spacing_bounds == (3.5, math.inf)
    for count in tight.counts():
        lo, hi = tight.width_bounds(count)
        assert hi <= tight.base.optimisation.max_width
        assert tight.spacing(count, hi) >= 3.5 - 1e-9
