"""Calibration: CSV parsing and recovery of known constants from synthetic data."""

from __future__ import annotations

import math
import re
import time

import numpy as np
import pytest
from notchtube.solvers import Design, DesignError
from notchtube.solvers.bending import solve
from notchtube.solvers.calibrate import (
    MAX_CSV_COLUMNS,
    MAX_CSV_ROWS,
    calibrate,
    parse_measurements,
)
from notchtube.solvers.design import MAX_CSV_FIELD_CHARS

LINEAR = {"material.plateau_modulus": 50000.0}


def _loop_csv(
    design: Design, tensions: np.ndarray, noise_deg: float, seed: int, per_notch: bool = False
) -> str:
    rng = np.random.default_rng(seed)
    n = design.notches.count
    head = ["tension_n"] + (
        [f"notch{k}_deg" for k in range(1, n + 1)] if per_notch else ["total_deg"]
    )
    rows = ["# synthetic loading/unloading loop", ",".join([*head, "branch"])]
    turn = int(np.argmax(tensions))
    for i, f in enumerate(tensions):
        unloading = i > turn
        state = solve(design, float(f), unloading=unloading, with_influence=False)
        if per_notch:
            values = np.degrees(state.angles) + rng.normal(0.0, noise_deg, n)
        else:
            values = [math.degrees(state.bending_angle) + rng.normal(0.0, noise_deg)]
        cells = [f"{f:.6g}", *(f"{v:.5f}" for v in values), "unloading" if unloading else "loading"]
        rows.append(",".join(cells))
        if i == 3:
            rows.append("")  # blank lines are ignored
    return "\n".join(rows) + "\n"


@pytest.mark.parametrize("seed", [1, 2])
def test_recovers_youngs_modulus_and_friction_within_2_percent(seed: int) -> None:
    start = Design.default().with_values(LINEAR)
    truth = start.with_values(
        {
            "material.youngs_modulus": 42000.0,
            "material.plateau_modulus": 42000.0,
            "cables.friction": 0.25,
        }
    )
    tensions = np.concatenate([np.linspace(0.25, 5.0, 12), np.linspace(4.75, 0.25, 11)])
    data = parse_measurements(_loop_csv(truth, tensions, noise_deg=0.1, seed=seed))
    assert data.points == 23 and data.unloading.sum() == 11
    result = calibrate(start, data)
    assert result.fitted["youngs_modulus"] == pytest.approx(42000.0, rel=0.02)
    assert result.fitted["friction"] == pytest.approx(0.25, rel=0.02)
    assert result.rmse_deg < 0.2
    assert result.design.material.youngs_modulus == pytest.approx(result.fitted["youngs_modulus"])
    assert result.to_dict()["points"] == 23


def test_per_notch_data_fits_yield_stress() -> None:
    start = Design.default()
    truth = start.with_values({"material.first_yield_stress": 520.0, "cables.friction": 0.2})
    tensions = np.concatenate([np.linspace(0.2, 1.6, 8), np.linspace(1.4, 0.2, 7)])
    data = parse_measurements(_loop_csv(truth, tensions, noise_deg=0.0, seed=0, per_notch=True), 12)
    result = calibrate(start, data, ["first_yield_stress", "friction"])
    assert result.fitted["first_yield_stress"] == pytest.approx(520.0, rel=1e-3)
    assert result.fitted["friction"] == pytest.approx(0.2, rel=1e-3)


def test_branch_inferred_from_tension_sequence_per_trial() -> None:
    text = "tension_n,total_deg,trial\n0,0,a\n1,5,a\n2,10,a\n1,6,a\n0,1,b\n1,5,b\n"
    data = parse_measurements(text)
    assert data.unloading.tolist() == [False, False, False, True, False, False]


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("total_deg\n1\n", "needs a tension_n column"),
        ("tension_n\n1\n", "needs total_deg or notch1_deg"),
        ("tension_n,total_deg\n1,abc\n", "line 2: total_deg = 'abc' is not a number"),
        ("tension_n,total_deg\n1,2,3\n", "line 2: 3 cells"),
        ("tension_n,total_deg\n-1,2\n", "line 2: tension_n = -1 must be >= 0"),
        ("tension_n,notch1_deg,notch3_deg\n1,2,3\n", "notch1_deg ... notch3_deg"),
        ("tension_n,total_deg,colour\n1,2,red\n", "unknown column 'colour'"),
        ("# only a comment\n", "no header"),
        ("tension_n,total_deg\n", "no data rows"),
    ],
)
def test_malformed_csv_names_the_line(text: str, fragment: str) -> None:
    with pytest.raises(DesignError) as info:
        parse_measurements(text)
    assert info.value.key == "csv" and fragment in str(info.value)


def test_notch_columns_must_match_design() -> None:
    with pytest.raises(DesignError, match="design has 12 notches"):
        parse_measurements("tension_n,notch1_deg,notch2_deg\n1,2,3\n", 12)


def test_unknown_fit_parameter() -> None:
    data = parse_measurements("tension_n,total_deg\n1,5\n2,10\n")
    with pytest.raises(DesignError, match="not a fit parameter"):
        calibrate(Design.default(), data, ["stiffness"])


def test_per_notch_rest_angles_recovered() -> None:
    start = Design.default().with_values({"notches.count": 4, **LINEAR})
    rest = [0.8, -0.3, 0.5, 0.0]
    truth = start.with_values({"notches.rest_angle": rest, "cables.friction": 0.2})
    tensions = np.concatenate([np.linspace(0.0, 4.0, 6), np.linspace(3.5, 0.0, 5)])
    data = parse_measurements(_loop_csv(truth, tensions, noise_deg=0.0, seed=0, per_notch=True), 4)
    result = calibrate(start, data, ["rest_angle", "friction"])
    np.testing.assert_allclose(result.fitted["rest_angle"], rest, atol=1e-4)
    assert result.fitted["friction"] == pytest.approx(0.2, rel=1e-3)
    assert result.design.notches.rest_angles_deg == pytest.approx(tuple(rest), abs=1e-4)


# -- CSV bounds ---------------------------------------------------------------------------


def test_too_many_rows_is_refused_before_parsing_them_all() -> None:
    text = "tension_n,total_deg\n" + "0.5,5\n" * 1_000_000  # 6 MB
    start = time.perf_counter()
    with pytest.raises(DesignError, match=f"more than {MAX_CSV_ROWS} data rows"):
        parse_measurements(text.encode())
    assert time.perf_counter() - start < 5.0
    assert parse_measurements("tension_n,total_deg\n" + "0.5,5\n" * MAX_CSV_ROWS).points == 1000


def test_a_huge_notch_index_is_refused_before_allocating() -> None:
    start = time.perf_counter()
    with pytest.raises(DesignError) as info:
        parse_measurements(b"tension_n,notch100000000_deg\n", 12)
    assert time.perf_counter() - start < 0.5
    assert "notch '100000000'; the design has 12 notches" in str(info.value)
    with pytest.raises(DesignError, match="the limit is 200 notches"):
        parse_measurements("tension_n,notch201_deg\n1,2\n")
    with pytest.raises(DesignError, match="the limit is 200 notches"):
        parse_measurements("tension_n,notch" + "9" * 200 + "_deg\n1,2\n")


def test_too_many_columns() -> None:
    header = "tension_n," + ",".join(f"notch{k}_deg" for k in range(1, 301))
    with pytest.raises(DesignError, match=f"more than {MAX_CSV_COLUMNS} columns"):
        parse_measurements(header + "\n")


@pytest.mark.parametrize("size", [MAX_CSV_FIELD_CHARS + 1, 200_000])
def test_a_long_cell_is_refused(size: int) -> None:
    with pytest.raises(DesignError) as info:
        parse_measurements("tension_n,total_deg\n0.5," + "1" * size + "\n")
    message = str(info.value)
    assert info.value.key == "csv" and message.startswith("csv: line 2: ")
    assert "the limit is" in message and len(message) < 200


@pytest.mark.parametrize("ending", ["\r", "\r\n", "\n"])
def test_any_line_ending(ending: str) -> None:
    data = parse_measurements(ending.join(["tension_n,total_deg", "0.2,2.5", "0.5,6.4", ""]))
    assert data.points == 2 and data.lines == (2, 3)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("tension_n,total_deg\n0.2,1e200\n", "total_deg = 1e+200 is out of range: |value| <= 360"),
        ("tension_n,total_deg\n1e300,2\n", "tension_n = 1e+300 is out of range: |value| <= 1000"),
    ],
)
def test_absurd_values_are_refused(text: str, fragment: str) -> None:
    with pytest.raises(DesignError, match=re.escape(fragment)):
        parse_measurements(text)
