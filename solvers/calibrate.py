"""Calibration: fit material and friction constants to measured bending data.

Parses the measured-data CSV of interfaces.md, fits by bounded least squares
(`scipy.optimize.least_squares`) and reports RMSE and the paper's error metrics.
Pure numpy/scipy; no mesh or UI imports.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from notchtube.solvers.bending import solve_path
from notchtube.solvers.design import (
    MAX_TENSION_N,
    Design,
    DesignError,
    csv_rows,
    excerpt,
)
from scipy.optimize import least_squares

MAX_CSV_BYTES = 10 * 1024 * 1024
"""bytes, the largest measured-data CSV read (file or upload)."""
MAX_CSV_ROWS = 1000
"""Data rows a CSV may hold: every fit evaluation solves every point (1000 points with
two parameters fit in ~10 s)."""
MAX_CSV_COLUMNS = 256
"""Columns a CSV may have (up to 200 notch columns plus the named ones)."""
MAX_CSV_NOTCHES = 200
"""Highest notch column index without a design to compare with (notches.count <= 200)."""
MAX_MEASURED_ANGLE_DEG = 360.0
"""deg, largest magnitude of a measured total or notch angle."""

# Fit parameter -> (dotted design key, lower bound, upper bound). Bounds are the physical
# ranges a Nitinol segment can have (and lie inside the design validation ranges).
PARAMETERS: dict[str, tuple[str, float, float]] = {
    "youngs_modulus": ("material.youngs_modulus", 5000.0, 200000.0),
    "friction": ("cables.friction", 0.0, 1.0),
    "first_yield_stress": ("material.first_yield_stress", 50.0, 3000.0),
    "plateau_modulus": ("material.plateau_modulus", 0.0, 100000.0),
    "rest_angle": ("notches.rest_angle", -10.0, 10.0),
}
DEFAULT_FIT = ("youngs_modulus", "friction")
_NOTCH_COLUMN = re.compile(r"^notch(\d+)_deg$")


@dataclass(frozen=True)
class Measurements:
    """Measured points: tension, branch, and the total and/or per-notch angles (deg)."""

    tension_n: np.ndarray
    """(P,) N bending-cable tension."""
    unloading: np.ndarray
    """(P,) bool, point on the unloading branch."""
    gripper_tension_n: np.ndarray
    """(P,) N gripper-cable tension (0 when the column is absent)."""
    trial: tuple[str, ...]
    """(P,) trial label of each point."""
    total_deg: np.ndarray | None
    """(P,) measured total angle Theta, deg (NaN where missing), or None."""
    notch_deg: np.ndarray | None
    """(P, N) measured notch angles, base first, deg, or None."""
    lines: tuple[int, ...] = field(default=())
    """Source line of every point (1-based), for messages."""

    @property
    def points(self) -> int:
        """Number of measured points."""
        return len(self.tension_n)


def _float(text: str, line: int, column: str, limit: float) -> float:
    """The number of one cell; its magnitude must be at most `limit` (units of the column)."""
    try:
        value = float(text)
    except ValueError:
        raise DesignError(
            "csv", f"line {line}: {column} = {excerpt(text)} is not a number"
        ) from None
    if not math.isfinite(value):
        raise DesignError("csv", f"line {line}: {column} = {excerpt(text)} is not a finite number")
    if abs(value) > limit:
        raise DesignError(
            "csv", f"line {line}: {column} = {value:g} is out of range: |value| <= {limit:g}"
        )
    return value


def parse_measurements(text: str | bytes, notch_count: int | None = None) -> Measurements:
    """Parse the measured-data CSV (interfaces.md): header row, `tension_n`, then
    `total_deg` and/or `notch1_deg` ... `notchN_deg`; optional `trial`, `branch`
    ("loading"/"unloading") and `gripper_tension_n`. Blank lines and `#` comments are
    ignored; LF, CRLF or CR line endings. Without a `branch` column a point whose tension
    is below the previous point's in the same trial is on the unloading branch.

    Bounds (each refused with a one-line `DesignError("csv", ...)` before any array is
    built): MAX_CSV_BYTES, MAX_CSV_ROWS data rows, MAX_CSV_COLUMNS columns, cells of
    MAX_CSV_FIELD_CHARS characters, notch columns 1 ... `notch_count` (or
    MAX_CSV_NOTCHES), tensions up to MAX_TENSION_N N, angles up to MAX_MEASURED_ANGLE_DEG."""
    if isinstance(text, bytes):
        if len(text) > MAX_CSV_BYTES:
            raise DesignError(
                "csv", f"file is {len(text)} bytes; the limit is {MAX_CSV_BYTES} bytes"
            )
        try:
            text = text.decode("utf-8-sig")
        except UnicodeDecodeError:
            raise DesignError("csv", "file is not UTF-8 text") from None
    elif len(text) > MAX_CSV_BYTES:
        raise DesignError("csv", f"text is {len(text)} characters; the limit is {MAX_CSV_BYTES}")
    rows = csv_rows(text, key="csv", max_rows=MAX_CSV_ROWS, max_columns=MAX_CSV_COLUMNS)
    if not rows:
        raise DesignError("csv", "no header row and no data")
    header_line, header = rows[0]
    header = [h.lower() for h in header]
    if "tension_n" not in header:
        raise DesignError("csv", f"line {header_line}: the header needs a tension_n column")
    if len(set(header)) != len(header):
        raise DesignError("csv", f"line {header_line}: duplicate column names")
    notch_cols: dict[int, int] = {}
    known = {"tension_n", "total_deg", "trial", "branch", "gripper_tension_n"}
    top = MAX_CSV_NOTCHES if notch_count is None else notch_count
    for index, name in enumerate(header):
        match = _NOTCH_COLUMN.match(name)
        if match:
            digits = match.group(1)
            k = int(digits) if len(digits) <= 6 else top + 1
            if not 1 <= k <= top:
                what = "the design has" if notch_count is not None else "the limit is"
                raise DesignError(
                    "csv",
                    f"line {header_line}: column {excerpt(name)} names notch {excerpt(digits, 12)}; "
                    f"{what} {top} notches",
                )
            notch_cols[k] = index
        elif name not in known:
            raise DesignError("csv", f"line {header_line}: unknown column {excerpt(name)}")
    if notch_cols:
        n = max(notch_cols)
        if sorted(notch_cols) != list(range(1, n + 1)):
            raise DesignError(
                "csv", f"line {header_line}: notch columns must be notch1_deg ... notch{n}_deg"
            )
        if notch_count is not None and n != notch_count:
            raise DesignError(
                "csv",
                f"line {header_line}: {n} notch columns but the design has {notch_count} notches",
            )
    if "total_deg" not in header and not notch_cols:
        raise DesignError(
            "csv", f"line {header_line}: needs total_deg or notch1_deg ... notchN_deg"
        )
    data = rows[1:]
    if not data:
        raise DesignError("csv", "no data rows after the header")
    col = {name: header.index(name) for name in header}
    tensions, totals, notch_rows, trials, branches, grips, lines = [], [], [], [], [], [], []
    for line, cells in data:
        if len(cells) != len(header):
            raise DesignError(
                "csv", f"line {line}: {len(cells)} cells, the header has {len(header)}"
            )
        tension = _float(cells[col["tension_n"]], line, "tension_n", MAX_TENSION_N)
        if tension < 0:
            raise DesignError("csv", f"line {line}: tension_n = {tension:g} must be >= 0")
        tensions.append(tension)
        if "total_deg" in col:
            cell = cells[col["total_deg"]]
            totals.append(
                math.nan
                if cell == "" and notch_cols
                else _float(cell, line, "total_deg", MAX_MEASURED_ANGLE_DEG)
            )
        if notch_cols:
            notch_rows.append(
                [
                    _float(cells[notch_cols[k]], line, f"notch{k}_deg", MAX_MEASURED_ANGLE_DEG)
                    for k in sorted(notch_cols)
                ]
            )
        trials.append(cells[col["trial"]] if "trial" in col else "1")
        if "branch" in col:
            branch = cells[col["branch"]].lower()
            if branch not in ("loading", "unloading"):
                raise DesignError(
                    "csv", f"line {line}: branch = {excerpt(branch)} must be loading or unloading"
                )
            branches.append(branch == "unloading")
        grip = (
            _float(cells[col["gripper_tension_n"]], line, "gripper_tension_n", MAX_TENSION_N)
            if "gripper_tension_n" in col
            else 0.0
        )
        if grip < 0:
            raise DesignError("csv", f"line {line}: gripper_tension_n = {grip:g} must be >= 0")
        grips.append(grip)
        lines.append(line)
    if not branches:
        last: dict[str, float] = {}
        state: dict[str, bool] = {}
        for trial, tension in zip(trials, tensions, strict=True):
            if trial in last and tension != last[trial]:
                state[trial] = tension < last[trial]
            branches.append(state.get(trial, False))
            last[trial] = tension
    return Measurements(
        tension_n=np.array(tensions),
        unloading=np.array(branches, dtype=bool),
        gripper_tension_n=np.array(grips),
        trial=tuple(trials),
        total_deg=np.array(totals) if totals else None,
        notch_deg=np.array(notch_rows) if notch_rows else None,
        lines=tuple(lines),
    )


@dataclass(frozen=True)
class Prediction:
    """Model angles for every measured point (deg)."""

    total_deg: np.ndarray
    """(P,) deg."""
    notch_deg: np.ndarray
    """(P, N) deg."""


def predict(design: Design, data: Measurements) -> Prediction:
    """Model total and notch angles at every measured point (each on its branch)."""
    states = solve_path(design, data.tension_n, data.gripper_tension_n, data.unloading)
    totals = np.degrees([s.bending_angle for s in states])
    notches = np.degrees(np.array([s.angles for s in states]).reshape(len(states), -1))
    return Prediction(totals, notches)


def _residuals(prediction: Prediction, data: Measurements) -> np.ndarray:
    parts = []
    if data.notch_deg is not None:
        parts.append((prediction.notch_deg - data.notch_deg).ravel())
    if data.total_deg is not None:
        diff = prediction.total_deg - data.total_deg
        parts.append(diff[np.isfinite(diff)])
    return np.concatenate(parts)


@dataclass(frozen=True)
class Calibration:
    """Fitted constants, the calibrated design and the fit quality."""

    fitted: dict[str, float | list[float]]
    """Parameter name -> fitted value (rest_angle: per-notch list, deg)."""
    initial: dict[str, float | list[float]]
    """Parameter name -> starting value."""
    design: Design
    """The input design with the fitted values."""
    rmse_deg: float
    """Root-mean-square angle residual, deg (notch angles and/or totals)."""
    model_error: float
    """Paper metric: mean |Theta_model - Theta_meas| / Theta_meas over points with Theta_meas > 0."""
    points: int
    success: bool
    message: str
    data: Measurements
    prediction: Prediction
    """Model angles of the calibrated design at the measured points."""

    def to_dict(self) -> dict[str, Any]:
        """The keys of `notchtube calibrate --json`."""
        total_meas = _measured_totals(self.data)
        return {
            "fitted": self.fitted,
            "initial": self.initial,
            "rmse_deg": self.rmse_deg,
            "model_error": self.model_error,
            "points": self.points,
            "success": self.success,
            "message": self.message,
            "tension_n": [float(t) for t in self.data.tension_n],
            "branch": ["unloading" if u else "loading" for u in self.data.unloading],
            "measured_total_deg": [float(v) for v in total_meas],
            "model_total_deg": [float(v) for v in self.prediction.total_deg],
        }


def _measured_totals(data: Measurements) -> np.ndarray:
    if data.total_deg is not None:
        total = data.total_deg.copy()
        if data.notch_deg is not None:
            missing = ~np.isfinite(total)
            total[missing] = data.notch_deg[missing].sum(axis=1)
        return total
    assert data.notch_deg is not None
    return data.notch_deg.sum(axis=1)


def _apply(design: Design, names: Sequence[str], x: np.ndarray) -> Design:
    values: dict[str, Any] = {}
    i = 0
    n = design.notches.count
    for name in names:
        key = PARAMETERS[name][0]
        if name == "rest_angle":
            values[key] = [float(v) for v in x[i : i + n]]
            i += n
        else:
            values[key] = float(x[i])
            i += 1
    modulus = values.get("material.youngs_modulus", design.material.youngs_modulus)
    material = design.material
    if "material.plateau_modulus" in values:
        values["material.plateau_modulus"] = min(values["material.plateau_modulus"], modulus)
    elif material.plateau_modulus == material.youngs_modulus:
        values["material.plateau_modulus"] = modulus  # a linear law stays linear
    elif material.plateau_modulus > modulus:
        values["material.plateau_modulus"] = modulus
    return design.with_values(values)


def calibrate(design: Design, data: Measurements, fit: Sequence[str] = DEFAULT_FIT) -> Calibration:
    """Fit `fit` parameters (names of PARAMETERS) to the measurements by bounded least
    squares on the angle residuals (deg)."""
    names = list(dict.fromkeys(fit))
    if not names:
        raise DesignError("fit", "name at least one parameter")
    for name in names:
        if name not in PARAMETERS:
            raise DesignError(
                "fit", f"{name!r} is not a fit parameter; choose from {', '.join(PARAMETERS)}"
            )
    if data.notch_deg is not None and data.notch_deg.shape[1] != design.notches.count:
        raise DesignError(
            "csv",
            f"{data.notch_deg.shape[1]} notch columns but the design has {design.notches.count} notches",
        )
    if "rest_angle" in names and data.notch_deg is None:
        raise DesignError("fit", "rest_angle needs per-notch angles (notch1_deg ... columns)")
    x0: list[float] = []
    lower: list[float] = []
    upper: list[float] = []
    scale: list[float] = []
    initial: dict[str, float | list[float]] = {}
    for name in names:
        key, lo, hi = PARAMETERS[name]
        table, _, attr = key.partition(".")
        if name == "rest_angle":
            start = list(design.notches.rest_angles_deg)
            initial[name] = start
            x0.extend(min(max(v, lo), hi) for v in start)
            lower.extend([lo] * len(start))
            upper.extend([hi] * len(start))
            scale.extend([1.0] * len(start))
            continue
        value = float(getattr(getattr(design, table), attr))
        initial[name] = value
        x0.append(min(max(value, lo), hi))
        lower.append(lo)
        upper.append(hi)
        scale.append(max(abs(value), 0.05 * (hi - lo), 1e-3))
    x0_arr = np.array(x0)
    scale_arr = np.array(scale)

    def residuals(z: np.ndarray) -> np.ndarray:
        trial = _apply(design, names, z * scale_arr)
        return _residuals(predict(trial, data), data)

    count = len(_residuals(predict(design, data), data))
    if count < len(x0_arr):
        raise DesignError("csv", f"{count} measured angles cannot fit {len(x0_arr)} parameters")
    result = least_squares(
        residuals,
        x0_arr / scale_arr,
        bounds=(np.array(lower) / scale_arr, np.array(upper) / scale_arr),
        x_scale=1.0,
        diff_step=1e-4,
        xtol=1e-10,
        ftol=1e-10,
        gtol=1e-10,
        max_nfev=200,
    )
    x = result.x * scale_arr
    fitted_design = _apply(design, names, x)
    prediction = predict(fitted_design, data)
    res = _residuals(prediction, data)
    measured = _measured_totals(data)
    valid = np.isfinite(measured) & (np.abs(measured) > 1e-9)
    model_error = (
        float(
            np.mean(np.abs(prediction.total_deg[valid] - measured[valid]) / np.abs(measured[valid]))
        )
        if np.any(valid)
        else 0.0
    )
    fitted: dict[str, float | list[float]] = {}
    i = 0
    for name in names:
        if name == "rest_angle":
            fitted[name] = [float(v) for v in x[i : i + design.notches.count]]
            i += design.notches.count
        else:
            fitted[name] = float(x[i])
            i += 1
    return Calibration(
        fitted=fitted,
        initial=initial,
        design=fitted_design,
        rmse_deg=float(np.sqrt(np.mean(res**2))),
        model_error=model_error,
        points=data.points,
        success=bool(result.success),
        message=str(result.message),
        data=data,
        prediction=prediction,
    )
