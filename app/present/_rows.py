"""The rows both renderings show: per-notch, per-needle, per-criterion, per-fitted-value
and per-FE-notch values of the typed results, in the units of their JSON keys.

Pure data (no formatting, no escaping); `_text.py` and `_markdown.py` format them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

if TYPE_CHECKING:
    from notchtube.solvers.bending import State
    from notchtube.solvers.calibrate import Calibration
    from notchtube.solvers.gripper import GripperReport
    from notchtube.solvers.stress import CheckResult


class NotchRow(NamedTuple):
    """One notch of a `State` (base first)."""

    notch: int
    """1-based."""
    angle_deg: float
    closed: bool
    strain: float
    """Max bending strain (fraction)."""
    moment_nmm: float
    tension_in_n: float
    """Bending-cable tension entering the notch, N."""


class NeedleRow(NamedTuple):
    """One needle of a `GripperReport`."""

    diameter_mm: float
    seated: bool
    contact_jaw_angle_deg: float
    jaw_force_n: float


class CriterionRow(NamedTuple):
    """One pass/fail criterion of a `CheckResult`."""

    name: str
    value: float | None
    """None when it cannot be reached."""
    limit: float
    unit: str
    ok: bool

    @property
    def margin(self) -> float | None:
        """1 - value / limit (every criterion is an upper limit): the share of the limit
        left, negative when it is exceeded; None when unreachable or the limit is 0."""
        if self.value is None or self.limit == 0.0:
            return None
        return 1.0 - self.value / self.limit


class FittedRow(NamedTuple):
    """One fitted constant of a `Calibration`."""

    name: str
    value: float | list[float]
    initial: float | list[float]


def notch_rows(state: State) -> list[NotchRow]:
    """Per-notch angle, closure, strain, moment and tension of a solved state."""
    data = state.to_dict()
    return [
        NotchRow(j + 1, a, c, s, m, t)
        for j, (a, c, s, m, t) in enumerate(
            zip(
                data["notch_angles_deg"],
                data["notch_closed"],
                data["notch_strains"],
                data["notch_moments_nmm"],
                data["cable_tension_in_n"],
                strict=True,
            )
        )
    ]


def needle_rows(report: GripperReport) -> list[NeedleRow]:
    """Seating of each needle of the gripper report."""
    return [
        NeedleRow(n["diameter_mm"], n["seated"], n["contact_jaw_angle_deg"], n["jaw_force_n"])
        for n in report.to_dict()["needles"]
    ]


def criterion_rows(result: CheckResult | dict[str, Any]) -> list[CriterionRow]:
    """The check's criteria (a `CheckResult` or its `to_dict()`)."""
    data = result if isinstance(result, dict) else result.to_dict()
    return [
        CriterionRow(c["name"], c["value"], c["limit"], c["unit"], c["ok"])
        for c in data["criteria"]
    ]


def knock_down_note(
    check: dict[str, Any],
    criterion: str = "stress utilisation",
    model_key: str = "utilisation",
    unit: str = "",
    fmt: str = ".2f",
) -> str:
    """`knock_down_suffix` of a check's `criterion` against the model's own value
    `check[model_key]` (the check JSON keys)."""
    from notchtube.solvers.stress import knock_down_suffix  # the solvers' one formatting

    row = next((c for c in check["criteria"] if c["name"] == criterion), None)
    return knock_down_suffix(check[model_key], None if row is None else row["value"], unit, fmt)


def fitted_rows(result: Calibration) -> list[FittedRow]:
    """Each fitted constant with its starting value."""
    return [FittedRow(k, v, result.initial[k]) for k, v in result.fitted.items()]


def fitted_label(name: str) -> str:
    """Human name and unit of a calibration parameter (`notchtube calibrate --fit` name),
    e.g. "Young's modulus E1 (MPa)", from the design-key table; the name itself when it
    is not a parameter."""
    from notchtube.solvers.calibrate import PARAMETERS
    from notchtube.solvers.design import key_label

    return key_label(PARAMETERS[name][0]) if name in PARAMETERS else name


def fea_notch_rows(report: dict[str, Any]) -> list[dict[str, Any]]:
    """Per-notch analytic vs FE rows of `FeaResult.to_dict()` (ratios None when
    undefined)."""
    return [
        {
            "notch": n["notch"],
            "rotation_analytic_deg": n["rotation_analytic_deg"],
            "rotation_fea_deg": n["rotation_fea_deg"],
            "rotation_ratio": n.get("rotation_ratio"),
            "stress_analytic_mpa": n["stress_analytic_mpa"],
            "stress_fea_mpa": n["stress_fea_mpa"],
            "stress_ratio": n.get("stress_ratio"),
            "stress_fea_peak_mpa": n["stress_fea_peak_mpa"],
            "twist_analytic_deg": n["twist_analytic_deg"],
            "twist_fea_deg": n["twist_fea_deg"],
            "twist_ratio": n.get("twist_ratio"),
            "corner": n["corner"],
            "beam": n["beam"],
            "face": n["face"],
        }
        for n in report["notches"]
    ]
