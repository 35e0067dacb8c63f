"""Plain-text renderings of the typed results for the command line (one summary per
command; numbers from the same `to_dict()` keys the `--json` output has)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from notchtube.app.present._badge import verdict
from notchtube.app.present._rows import (
    fitted_label,
    fitted_rows,
    knock_down_note,
    needle_rows,
    notch_rows,
)

if TYPE_CHECKING:
    from notchtube.solvers.bending import State
    from notchtube.solvers.calibrate import Calibration
    from notchtube.solvers.compensation import Compensation
    from notchtube.solvers.fea.cell import CellResult
    from notchtube.solvers.fea.validate import ValidationReport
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
    head = verdict(data).text.split(" — ", 1)
    why = head[1] if len(head) > 1 else "every criterion met"
    stress = "max von Mises" if data["model"]["correction"] == "none" else "max corner σ_z"
    lines = [
        f"{'PASSES' if data['passes'] else 'FAILS'}: {why}",
        f"stress utilisation {100 * data['utilisation']:.1f} % of the model "
        f"({stress} {data['max_von_mises_mpa']:.1f} MPa, allowable "
        f"{data['allowable_stress_mpa']:.1f} MPa{knock_down_note(data)})",
        f"governing: notch {gov['notch']}, corner {gov['corner']} at bending angle {gov['bending_angle_deg']:.1f} deg ({gov['branch']})",
        f"bending range {data['bending_angle_max_deg']:.1f} deg; closure strain {100 * data['closure_strain']:.2f} %; "
        f"tip deflection {data['tip_deflection_mm']:.4f} mm"
        f"{knock_down_note(data, 'tip deflection', 'tip_deflection_mm', ' mm', '.4f')}",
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
        label = f"{fitted_label(row.name)} [{row.name}]"
        if isinstance(row.value, list):
            lines.append(f"  {label}: " + ", ".join(f"{v:.3f}" for v in row.value))
        else:
            lines.append(f"  {label}: {row.value:.6g} (was {row.initial:.6g})")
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
    """`notchtube fea` (and `fea --cell`): the comparison or cell table."""
    from notchtube.solvers.fea.cell import CellResult

    return _cell_table(result) if isinstance(result, CellResult) else _fea_table(result)


def _fea_table(result: FeaResult) -> str:
    """`notchtube fea`: plain tube, case (a) rotations, case (b) corner stresses, as-cut
    study, messages."""
    g = result.governing
    lines = [
        f"FEA of the {result.notches} proximal notches of {result.design.name!r}: "
        f"{result.elements} hexahedra (27-node), {result.dofs} unknowns, {result.solve_s:.1f} s",
        f"plain tube vs beam theory: bending {100 * result.plain_tube.bending_error:+.3f} %, "
        f"torsion {100 * result.plain_tube.torsion_error:+.3f} %",
        f"(a) bending cable, F_b = {result.bending_tension:.3g} N ({result.tension_source})",
        "  notch  moment N·mm   paper deg   model deg   FEA deg   FEA/model  FEA/paper",
    ]
    for c in result.comparisons:
        lines.append(
            f"  {c.notch:5d}  {c.moment:11.4g}  {math.degrees(c.rotation_paper):10.4g}  "
            f"{math.degrees(c.rotation_model):10.4g}  {math.degrees(c.rotation_fea):8.4g}   "
            f"{_ratio(c.rotation_fea, c.rotation_model):9s}  "
            f"{_ratio(c.rotation_fea, c.rotation_paper):9s}"
        )
    lines += [
        f"(b) transverse tip load at Θ = {math.degrees(g.bending_angle):.1f}° ({g.branch}), "
        f"governing: notch {g.notch} corner {g.corner}",
        "  twist:  notch   paper deg   model deg   FEA deg   FEA/model  FEA/paper",
    ]
    for c in result.comparisons:
        lines.append(
            f"  {c.notch:13d}  {math.degrees(c.twist_paper):10.4g}  "
            f"{math.degrees(c.twist_model):10.4g}  {math.degrees(c.twist_fea):8.4g}   "
            f"{_ratio(c.twist_fea, c.twist_model):9s}  {_ratio(c.twist_fea, c.twist_paper):9s}"
        )
    lines.append(
        "  stress: notch  corner          paper MPa  model MPa  check bound  FEA MPa  "
        "FEA/model  FEA/bound   peak MPa"
    )
    for c in result.comparisons:
        k = c.governing
        lines.append(
            f"  {c.notch:13d}  {k.corner} {k.beam:>5s} {k.face:8s} {k.paper:9.0f}  "
            f"{k.analytic:9.0f}  {k.bound:11.0f}  {k.fea:7.0f}  {_ratio(k.fea, k.analytic):9s}  "
            f"{_ratio(k.fea, k.bound):9s}  {c.stress_fea_peak:9.0f}"
        )
    if result.study is not None:
        lines.append(
            "as-cut model (10-node tetrahedra, fillet "
            f"{result.study.fillet_radius:g} mm): governing corner von Mises per refinement"
        )
        lines.append("  level  unknowns  stress MPa  solver       s")
        for lv in result.study.levels:
            flag = "  (singular)" if result.study.singular else ""
            lines.append(
                f"  {lv.refinement:5d}  {lv.unknowns:8d}  {lv.governing_stress:10.0f}  "
                f"{lv.method:9s} {lv.seconds:5.1f}{flag}"
            )
        lines.append("  converged" if result.converged else "  NOT converged")
    else:
        lines.append(
            "as-cut refinement study not run (notchtube fea --as-cut): the hex model's "
            "corners are sharp, so its corner stresses are mesh-dependent, not converged"
        )
    lines += [f"- {m}" for m in result.messages]
    return "\n".join(lines)


def _ratio(value: float, reference: float) -> str:
    """value / reference to 3 decimals, "-" when the reference is 0."""
    return f"{value / reference:.3f}" if reference else "-"


def _cell_table(result: CellResult) -> str:
    """`notchtube fea --cell`: notch compliances against the analytic model, the 6 x 6
    compliance and the governing corner per unit load."""
    from notchtube.solvers.fea.cell import END_TEXT

    c, a = result.compliance, result.analytic
    deg = math.degrees(1.0)
    rows = [
        ("θ_y / M_y  bending (actuation)", c[4, 4] * deg, "deg/(N·mm)", a["theta_y_per_m_y"]),
        ("θ_x / M_x  bending (transverse)", c[3, 3] * deg, "deg/(N·mm)", a["theta_x_per_m_x"]),
        ("θ_z / M_z  torsion", c[5, 5] * deg, "deg/(N·mm)", a["theta_z_per_m_z"]),
        ("u_z / F_z  axial", c[2, 2] * 1e3, "µm/N", a["u_z_per_f_z"]),
        ("u_x / F_x  shear", c[0, 0] * 1e3, "µm/N", None),
        ("u_y / F_y  shear", c[1, 1] * 1e3, "µm/N", None),
    ]
    lines = [
        f"notch cell {result.notch + 1} of {result.design!r}: h = {result.width:g} mm, ring halves "
        f"{result.rings[0]:g} / {result.rings[1]:g} mm, L = {result.length:g} mm; "
        f"{result.elements} hexahedra, {result.dofs} unknowns, {result.solve_s:.1f} s",
        f"ends {result.ends}: {END_TEXT[result.ends]}",
        "  compliance                         FEA            unit         FEA/analytic",
    ]
    for name, value, unit, ref in rows:
        scale = deg if "deg" in unit else 1e3
        ratio = f"{value / (ref * scale):8.2f}" if ref else "       -"
        lines.append(f"  {name:32s} {value:12.4g}   {unit:11s}  {ratio}")
    lines.append("  6x6 compliance [u mm, θ rad] per [F N, M N·mm]:")
    lines += ["    " + " ".join(f"{v:11.3e}" for v in row) for row in c]
    lines.append("  governing corner per unit load (structural σ_zz, MPa):")
    for name, i, value in result.governing():
        lines.append(f"    {name:4s} {result.corner_labels[i]:22s} {value:+10.4g}")
    return "\n".join(lines)


def validate_text(report: ValidationReport) -> str:
    """`notchtube validate`: the summary against the targets, then one row per design
    (held-out first, D1 and the optimised preset after them), FE / model per notch."""
    lines = [
        f"Live model (corrections {report.to_dict()['corrections_version']}) against the FEA: "
        f"{len(report.held_out)} held-out designs (seed {report.seed}), every notch and the tip "
        f"piece, refinement {report.refinement}, {report.seconds:.0f} s",
        "  quantity     median |FE/model - 1|   worst          target   met",
    ]
    for s in report.summary:
        lines.append(
            f"  {s.quantity:11s}  {100 * s.median:19.1f} %   {100 * s.worst:6.1f} % "
            f"({s.worst_label:>12s})  {100 * s.target:4.0f} %   {'yes' if s.met else 'NO'}"
        )
    lines.append(
        "  design         OD     ID     depth  width  spacing   FE/model rotation | twist "
        "(all) | tip deflection | stress     FE/check bound"
    )

    def ratios(values: tuple[float, ...]) -> str:
        return " ".join(f"{v:.2f}" for v in values)

    for row in (*report.held_out, *report.references):
        t, n = row.design.tube, row.design.notches
        lines.append(
            f"  {row.label:12s} {t.outer_diameter:5.3g}  {t.inner_diameter:5.3g}  "
            f"{n.depth:6.4g} {n.width:6.4g} {n.spacing:7.4g}   {ratios(row.rotation)} | "
            f"{ratios(row.twist)} ({row.twist_total[0]:.2f}) | {ratios(row.deflection) or '-'} | "
            f"{ratios(row.stress)}   "
            f"{ratios(row.stress_bound)}"
        )
    lines.append(
        "- stress: the FE corner-edge stress (hexahedra, sharp corners: mesh-dependent) over "
        "the model's σ_z; the check judges the model x its knock-down, so FE/check bound "
        "<= 1 is conservative. twist (all): the modelled notches together. D1 and the "
        "optimised preset model their 3 proximal notches."
    )
    return "\n".join(lines)
