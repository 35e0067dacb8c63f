"""Grip compensation: holding the target angle while the gripper cable is tensioned."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest
from notchtube.solvers import Design, DesignError
from notchtube.solvers.bending import solve
from notchtube.solvers.compensation import compensate, compensation_table, reachable_angle


@pytest.mark.parametrize(("target", "grip"), [(20.0, 0.5), (40.0, 1.0), (60.0, 2.0)])
def test_compensation_holds_target_within_0_05_deg(target: float, grip: float) -> None:
    design = Design.default()
    result = compensate(design, target, grip)
    held = solve(design, result.bending_tension, grip).bending_angle
    assert abs(math.degrees(held) - target) < 0.05
    assert abs(math.degrees(result.compensated_angle) - target) < 0.05
    # Gripping bends the segment further, so the compensated tension is lower.
    assert math.degrees(result.uncompensated_angle) > target
    assert result.bending_tension < result.uncompensated_tension
    plain = solve(design, result.uncompensated_tension, 0.0).bending_angle
    assert abs(math.degrees(plain) - target) < 0.05


def test_zero_grip_needs_no_change() -> None:
    result = compensate(Design.default(), 30.0, 0.0)
    assert result.bending_tension == pytest.approx(result.uncompensated_tension, rel=1e-6)


def test_unreachable_targets_are_errors() -> None:
    design = Design.default()
    top = math.degrees(reachable_angle(design))
    with pytest.raises(DesignError, match="beyond the segment's range") as info:
        compensate(design, top + 1.0, 0.5)
    assert info.value.key == "target_angle"
    # a pre-bent segment (2 deg rest angle per notch, 24 deg in all) cannot hold 10 deg
    bent = design.with_values({"notches.rest_angle": 2.0})
    with pytest.raises(DesignError, match="zero bending tension"):
        compensate(bent, 10.0, 0.5)


def test_table_matches_pointwise_solution() -> None:
    design = Design.default()
    table = compensation_table(design, [10.0, 30.0, 200.0], [0.0, 1.0])
    assert np.isnan(table.bending_tensions_n[2]).all()  # 200 deg is past closure
    rows = list(csv.DictReader(io.StringIO(table.to_csv())))
    assert len(rows) == 6 and rows[0].keys() == {
        "target_angle_deg",
        "gripper_tension_n",
        "bending_tension_n",
    }
    row = next(r for r in rows if r["target_angle_deg"] == "30" and r["gripper_tension_n"] == "1")
    angle = solve(design, float(row["bending_tension_n"]), 1.0).bending_angle
    assert math.degrees(angle) == pytest.approx(30.0, abs=0.05)
    assert next(r for r in rows if r["target_angle_deg"] == "200")["bending_tension_n"] == ""
