"""Grip compensation: the bending tension that holds a target angle while gripping.

Inverts the monotone map F_b -> Theta(F_b, F_g) with brentq, and tabulates F_b*(Theta*, F_g)
for controllers (CSV). Pure numpy/scipy; no mesh or UI imports.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from notchtube.solvers.bending import segment_model, solve
from notchtube.solvers.design import (
    MAX_TENSION_N,
    Design,
    DesignError,
    atomic_write_text,
    check_value,
)
from scipy.optimize import brentq


@dataclass(frozen=True)
class Compensation:
    """Result of `compensate`: tensions in N, angles in rad."""

    target_angle: float
    """Theta*, rad."""
    gripper_tension: float
    """F_g, N."""
    bending_tension: float
    """F_b*, N: holds Theta* with the gripper cable tensioned."""
    uncompensated_tension: float
    """F_b0, N: reaches Theta* without the gripper cable."""
    uncompensated_angle: float
    """rad, Theta(F_b0, F_g): where the segment goes if nobody compensates."""
    compensated_angle: float
    """rad, Theta(F_b*, F_g)."""

    def to_dict(self) -> dict[str, Any]:
        """The keys of `notchtube compensate --json`."""
        return {
            "bending_tension_n": self.bending_tension,
            "uncompensated_angle_deg": math.degrees(self.uncompensated_angle),
            "compensated_angle_deg": math.degrees(self.compensated_angle),
            "target_angle_deg": math.degrees(self.target_angle),
            "gripper_tension_n": self.gripper_tension,
            "uncompensated_bending_tension_n": self.uncompensated_tension,
            "gripper_influence_deg": math.degrees(self.uncompensated_angle - self.target_angle),
            "tension_change_n": self.bending_tension - self.uncompensated_tension,
        }


def reachable_angle(design: Design) -> float:
    """rad, total angle with every notch at closure (upper bound of any target)."""
    model = segment_model(design)
    return float(np.sum(model.closure))


def tension_for_angle(
    design: Design,
    target_rad: float,
    gripper_tension: float = 0.0,
    *,
    unloading: bool = False,
    xtol: float = 1e-7,
) -> float:
    """Bending tension (N) with Theta(F_b, F_g) = target (rad); raises DesignError when the
    target cannot be held with a tension in [0, 1000] N."""

    def angle(f_b: float) -> float:
        return solve(
            design, f_b, gripper_tension, unloading=unloading, with_influence=False
        ).bending_angle

    low = angle(0.0)
    if target_rad < low - 1e-12:
        raise DesignError(
            "target_angle",
            f"{math.degrees(target_rad):.3g} deg is below the {math.degrees(low):.3g} deg the "
            f"segment already has at zero bending tension with gripper_tension {gripper_tension:g} N",
        )
    if abs(target_rad - low) <= 1e-12:
        return 0.0
    high_f = 1.0
    high = angle(high_f)
    while high < target_rad and high_f < MAX_TENSION_N:
        high_f = min(2.0 * high_f, MAX_TENSION_N)
        high = angle(high_f)
    if high < target_rad:
        raise DesignError(
            "target_angle",
            f"{math.degrees(target_rad):.4g} deg is not reached with {MAX_TENSION_N:g} N "
            f"(reaches {math.degrees(high):.4g} deg; all notches closed at "
            f"{math.degrees(reachable_angle(design)):.4g} deg)",
        )
    return float(brentq(lambda f: angle(f) - target_rad, 0.0, high_f, xtol=xtol, rtol=1e-12))


def compensate(
    design: Design, target_angle_deg: float, gripper_tension: float, *, unloading: bool = False
) -> Compensation:
    """Bending tension holding Theta* (deg) while the gripper cable carries F_g (N)."""
    if not math.isfinite(target_angle_deg) or not 0.0 < target_angle_deg < 360.0:
        raise DesignError("target_angle", f"{target_angle_deg:g} deg must be in (0, 360)")
    check_value(design, "cables.gripper_tension", gripper_tension, "gripper_tension")
    target = math.radians(target_angle_deg)
    limit = reachable_angle(design)
    if target >= limit:
        raise DesignError(
            "target_angle",
            f"{target_angle_deg:g} deg is beyond the segment's range: all notches close at "
            f"{math.degrees(limit):.4g} deg",
        )
    f_b0 = tension_for_angle(design, target, 0.0, unloading=unloading)
    drift = solve(design, f_b0, gripper_tension, unloading=unloading, with_influence=False)
    f_b = tension_for_angle(design, target, gripper_tension, unloading=unloading)
    held = solve(design, f_b, gripper_tension, unloading=unloading, with_influence=False)
    return Compensation(
        target_angle=target,
        gripper_tension=float(gripper_tension),
        bending_tension=f_b,
        uncompensated_tension=f_b0,
        uncompensated_angle=drift.bending_angle,
        compensated_angle=held.bending_angle,
    )


@dataclass(frozen=True)
class CompensationTable:
    """Look-up table F_b*(Theta*, F_g); NaN where the target cannot be held."""

    target_angles_deg: np.ndarray
    """(A,) deg."""
    gripper_tensions_n: np.ndarray
    """(G,) N."""
    bending_tensions_n: np.ndarray
    """(A, G) N."""

    def to_csv(self) -> str:
        """Long format: one row per (target, gripper tension); empty cell = unreachable."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(["target_angle_deg", "gripper_tension_n", "bending_tension_n"])
        for i, angle in enumerate(self.target_angles_deg):
            for j, grip in enumerate(self.gripper_tensions_n):
                value = self.bending_tensions_n[i, j]
                writer.writerow(
                    [f"{angle:.6g}", f"{grip:.6g}", "" if np.isnan(value) else f"{value:.6f}"]
                )
        return buffer.getvalue()

    def save(self, path: str) -> None:
        """Write the CSV atomically."""
        atomic_write_text(path, self.to_csv())


def compensation_table(
    design: Design,
    target_angles_deg: Sequence[float],
    gripper_tensions_n: Sequence[float],
    *,
    unloading: bool = False,
) -> CompensationTable:
    """F_b* for every (target, gripper tension) pair; unreachable pairs are NaN."""
    angles = np.asarray(target_angles_deg, dtype=float)
    grips = np.asarray(gripper_tensions_n, dtype=float)
    table = np.full((len(angles), len(grips)), np.nan)
    for j, grip in enumerate(grips):
        for i, angle in enumerate(angles):
            try:
                table[i, j] = tension_for_angle(
                    design, math.radians(angle), float(grip), unloading=unloading
                )
            except DesignError:
                continue
    return CompensationTable(angles, grips, table)
