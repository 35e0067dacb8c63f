"""Plain-text renderings of the typed results for the command line (one summary per
command; numbers from the same `to_dict()` keys the `--json` output has)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from notchtube.app.present._rows import fitted_rows, knock_down_note, needle_rows, notch_rows

if TYPE_CHECKING:
    from notchtube.solvers.bending import State
    from notchtube.solvers.calibrate import Calibration
    from notchtube.solvers.compensation import Compensation
    from notchtube.solvers.fea.cell import CellResult
    from notchtube.solvers.fea.verify import FeaResult
    from notchtube.solvers.gripper import GripperReport
    from notchtube.solvers.optimise import OptimisationResult
    from notchtube.solvers.stress import CheckResult


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def model_line(model: dict[str, Any]) -> str:
    """One line naming the notch model that produced a result (the `model` JSON key)."""
    if model.get("correction") == "none":
        return "paper model (uncorrected Euler-Bernoulli notches, guided-beam torsion)"
    valid = "inside" if model.get("valid") else "OUTSIDE"
    return (
        f"FEA-corrected notches (corrections {model.get('corrections_version')}), design "
        f"{valid} the validated range"
    )


def solve_text(state: State) -> str:
    """`notchtube solve`: angle, influence, tip, strain, convergence, per-notch table."""
    data = state.to_dict()
    design = state.design
    tip = data["tip_position_mm"]
    lines = [
        f"design            {design.name}",
        f"tensions          bending {state.bending_tension:g} N, gripper {state.gripper_tension:g} N ({data['branch']})",
        f"bending angle     {data['bending_angle_deg']:.3f} deg",
        f"gripper influence {data['gripper_influence_deg']:.3f} deg",
        f"tip position      x {tip[0]:.3f}, y {tip[1]:.3f}, z {tip[2]:.3f} mm",
        f"max strain        {100 * data['max_strain']:.2f} % (first yield {100 * design.material.yield_strain:.2f} %, recoverable {100 * design.material.recoverable_strain:.1f} %)",
        f"converged         {data['converged']} in {data['iterations']} iterations (residual {data['residual_rad']:.1e} rad, {data['solve_ms']:.2f} ms)",
        f"model             {model_line(data['model'])}",
        "notch  angle_deg  closed  moment_Nmm  tension_in_N",
    ]
    for row in notch_rows(state):
        lines.append(
            f"{row.notch:5d}  {row.angle_deg:9.4f}  {_yes(row.closed):>6}  "
            f"{row.moment_nmm:10.4f}  {row.tension_in_n:12.4f}"
        )
    return "\n".join(lines)


def check_text(result: CheckResult) -> str:
    """`notchtube check`: verdict, governing point, range, deflection, messages."""
    data = result.to_dict()
    gov = data["governing"]
    lines = [
        f"{'PASSES' if data['passes'] else 'FAILS'}: utilisation {100 * data['utilisation']:.1f} % "
        f"(max von Mises {data['max_von_mises_mpa']:.1f} MPa, allowable {data['allowable_stress_mpa']:.1f} MPa{knock_down_note(data)})",
        f"governing: notch {gov['notch']}, corner {gov['corner']} at bending angle {gov['bending_angle_deg']:.1f} deg ({gov['branch']})",
        f"bending range {data['bending_angle_max_deg']:.1f} deg; closure strain {100 * data['closure_strain']:.2f} %; "
        f"tip deflection {data['tip_deflection_mm']:.4f} mm",
    ]
    lines += [f"- {m}" for m in data["messages"]]
    return "\n".join(lines)


def compensate_text(result: Compensation, table: str | None = None) -> str:
    """`notchtube compensate`: without and with compensation (and the table written)."""
    data = result.to_dict()
    lines = [
        f"target angle        {data['target_angle_deg']:.3f} deg with gripper tension {data['gripper_tension_n']:g} N",
        f"without compensation: bending tension {data['uncompensated_bending_tension_n']:.4f} N -> {data['uncompensated_angle_deg']:.3f} deg (drift {data['gripper_influence_deg']:+.3f} deg)",
        f"compensated:          bending tension {data['bending_tension_n']:.4f} N -> {data['compensated_angle_deg']:.3f} deg",
    ]
    if table:
        lines.append(f"look-up table written to {table}")
    return "\n".join(lines)


def calibrate_text(result: Calibration, out: str | None = None) -> str:
    """`notchtube calibrate`: fit quality and each fitted value (and the file written)."""
    lines = [
        f"calibrated on {result.points} points: RMSE {result.rmse_deg:.4f} deg, "
        f"model error {100 * result.model_error:.2f} % ({'converged' if result.success else result.message})"
    ]
    for row in fitted_rows(result):
        if isinstance(row.value, list):
            lines.append(f"  {row.name}: " + ", ".join(f"{v:.3f}" for v in row.value))
        else:
            lines.append(f"  {row.name}: {row.value:.6g} (was {row.initial:.6g})")
    if out:
        lines.append(f"calibrated design written to {out}")
    return "\n".join(lines)


def gripper_text(report: GripperReport) -> str:
    """`notchtube gripper`: jaw force, stroke, needle seating table."""
    data = report.to_dict()
    lines = [
        f"jaw force   {data['jaw_force_n']:.4f} N for {data['input_force_n']:g} N input at {data['jaw_angle_deg']:g} deg (ratio {data['force_ratio']:.4f})",
        f"cable stroke open -> closed {data['stroke_mm']:.4f} mm",
        "needle_mm  seated  contact_jaw_angle_deg",
    ]
    for row in needle_rows(report):
        lines.append(
            f"{row.diameter_mm:9.3f}  {_yes(row.seated):>6}  {row.contact_jaw_angle_deg:21.3f}"
        )
    return "\n".join(lines)


def optimise_text(result: OptimisationResult, out: str | None = None) -> str:
    """`notchtube optimise`: the best design's keys, each solver's optimum, messages."""
    data = result.to_dict()
    lines = [f"best: {data['name']}: bending range {data['bending_angle_max_deg']:.2f} deg"]
    lines += [f"  {k} = {v}" for k, v in data["best"].items()]
    for run in data["solvers"]:
        lines.append(
            f"  solver {run.get('method')}: {run.get('bending_angle_max_deg', float('nan')):.3f} deg, converged {run.get('converged')}"
        )
    lines += [f"- {m}" for m in data["messages"]]
    if out:
        lines.append(f"design written to {out}")
    return "\n".join(lines)


def fea_text(result: FeaResult | CellResult) -> str:
    """`notchtube fea` (and `fea --cell`): the comparison or cell table. For now this is
    the result's own `table()` (solvers/fea/ keeps it callable)."""
    return result.table()
