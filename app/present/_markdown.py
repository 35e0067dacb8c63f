"""Markdown renderings of the typed results for the dashboard's readouts and tools.

Pure formatting; computes nothing and never invents a number. Strings that did not come
from this package's source (a solver's message that echoes a value) go through the
dashboard's `safe`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from notchtube.app.dashboard.text import quoted, safe
from notchtube.app.present._badge import criterion_values
from notchtube.app.present._rows import (
    criterion_rows,
    fea_notch_rows,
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
    from notchtube.solvers.design import Design
    from notchtube.solvers.fea.verify import FeaResult
    from notchtube.solvers.gripper import GripperReport
    from notchtube.solvers.optimise import OptimisationResult
    from notchtube.solvers.stress import CheckResult, LoadResponse

COMPARED_KEYS = (
    "tube.outer_diameter",
    "tube.inner_diameter",
    "notches.count",
    "notches.depth",
    "notches.width",
    "notches.spacing",
    "cables.bending_cable_offset",
)
"""Keys shown side by side for the optimum and the current design."""


OWN_MESSAGE_CHARS = 2000
"""Longest message of this package's own (the check's, the FEA's findings) shown whole:
they are sentences with numbers, and any untrusted value inside them is already an
`excerpt`; the shorter default of `safe` would cut their middle out."""


def _judged(design: Design, utilisation: float) -> str:
    """ ", x 1.94 model knock-down = 2.40" with the FEA-corrected model, "" with the paper's."""
    from notchtube.solvers.bending import segment_model

    factor = segment_model(design).correction.knock_downs[0]
    if factor == 1.0:
        return ""
    return f", x {factor:.3g} model knock-down = {utilisation * factor:.2f}"


def summary_markdown(state: State, pose: LoadResponse) -> str:
    """The live Results summary: angle, closure, strain, stress at this pose, solver."""
    data = state.to_dict()
    design = state.design
    closed = sum(data["notch_closed"])
    count = len(data["notch_closed"])
    yield_pct = 100.0 * design.material.yield_strain
    force = design.load.transverse_tip_force
    utilisation = np.asarray(pose.utilisation, dtype=float)
    worst = int(np.argmax(utilisation))
    lines = [
        f"**Bending angle Θ: {data['bending_angle_deg']:.2f}°** ({data['branch']}, "
        f"F_b {state.bending_tension:.2f} N, F_g {state.gripper_tension:.2f} N)",
        "",
        f"- Notches closed: {closed} of {count}",
        f"- Max strain: {100 * data['max_strain']:.2f} % (first yield {yield_pct:.2f} %, "
        f"recoverable {100 * design.material.recoverable_strain:.1f} %)",
        f"- Utilisation at this pose: {utilisation[worst]:.2f} (notch {worst + 1}) "
        f"under {force:g} N transverse{_judged(design, float(utilisation[worst]))}",
        f"- Tip deflection under {force:g} N: {float(pose.tip_deflection):.3f} mm",
        f"- Gripper influence: {data['gripper_influence_deg']:+.2f}°",
        f"- Tip position: x {data['tip_position_mm'][0]:.2f}, z {data['tip_position_mm'][2]:.2f} mm",
        f"- Solver: {'converged' if data['converged'] else '**NOT converged**'} in "
        f"{data['iterations']} iterations, {data['solve_ms']:.1f} ms",
    ]
    return "\n".join(lines)


def check_markdown(result: CheckResult) -> str:
    """The stress check over the reachable poses: pass/fail, governing notch/corner/pose,
    tip deflection, criteria and the check's messages."""
    check = result.to_dict()
    g = check["governing"]
    verdict = "PASS" if check["passes"] else "FAIL"
    lines = [
        f"**Stress check: {verdict}** — max utilisation {check['utilisation']:.2f} "
        f"({check['max_von_mises_mpa']:.0f} MPa vs {check['allowable_stress_mpa']:.0f} MPa "
        f"allowed{knock_down_note(check)})",
        f"- Governing: notch {g['notch']}, corner {g['corner']} ({g['beam']} beam, "
        f"{g['face']} face), Θ {g['bending_angle_deg']:.1f}° on {g['branch']}",
        f"- Tip deflection under the load: up to {check['tip_deflection_mm']:.3f} mm over "
        "the bending range"
        f"{knock_down_note(check, 'tip deflection', 'tip_deflection_mm', ' mm', '.3f')}",
        f"- Reachable Θ: {check['bending_angle_max_deg']:.1f}° (all notches closed)",
    ]
    for row in criterion_rows(check):
        shown, limit = criterion_values(row)  # units on every value (% for strains)
        mark = "ok" if row.ok else "**fails**"
        lines.append(f"- {row.name}: {shown} (limit {limit}) {mark}")
    lines += ["", "**Check messages:**"]
    lines.extend(f"- {safe(message, OWN_MESSAGE_CHARS)}" for message in check["messages"])
    return "\n".join(lines)


def notch_table_markdown(state: State) -> str:
    """Per-notch angle, closure and strain as a Markdown table (base first)."""
    rows = ["| notch | θ (°) | closed | strain (%) |", "|---:|---:|:---:|---:|"]
    for row in notch_rows(state):
        rows.append(
            f"| {row.notch} | {row.angle_deg:.2f} | {'yes' if row.closed else ''} "
            f"| {100 * row.strain:.2f} |"
        )
    return "\n".join(rows)


def gripper_markdown(report: GripperReport) -> str:
    """Jaw force at the report's input force and jaw angle, and needle seating."""
    data = report.to_dict()
    lines = [
        f"**Jaw force: {data['jaw_force_n']:.2f} N** at F_in {data['input_force_n']:g} N, "
        f"jaw {data['jaw_angle_deg']:g}° (ratio {data['force_ratio']:.3f})",
        f"- Pull-rod stroke: {data['stroke_mm']:.2f} mm",
    ]
    for row in needle_rows(report):
        seat = (
            f"seated, contact at jaw {row.contact_jaw_angle_deg:.1f}°, {row.jaw_force_n:.2f} N"
            if row.seated
            else "**not seated**"
        )
        lines.append(f"- Needle ⌀{row.diameter_mm:g} mm: {seat}")
    return "\n".join(lines)


def compensate_markdown(result: Compensation) -> str:
    """The compensating bending tension and what happens without it."""
    data = result.to_dict()
    return (
        f"**Bending tension {data['bending_tension_n']:.3f} N** holds "
        f"{data['compensated_angle_deg']:.2f}° with {data['gripper_tension_n']:g} N on the "
        "gripper cable.\n\n"
        f"Without compensation ({data['uncompensated_bending_tension_n']:.3f} N) the "
        f"segment goes to {data['uncompensated_angle_deg']:.2f}° "
        f"(change {data['tension_change_n']:+.3f} N)."
    )


def number_text(value: float) -> str:
    """A fitted or design value as a person reads it: whole numbers from 1000 up
    (41235, not 4.124e+04), else 4 significant digits."""
    return f"{value:.0f}" if abs(value) >= 1000.0 else f"{value:.4g}"


def _fitted_cell(value: float | list[float]) -> str:
    if isinstance(value, list):
        mean = sum(value) / len(value) if value else 0.0
        return f"{len(value)} values, mean {mean:.3g}"
    return number_text(float(value))


def calibrate_markdown(result: Calibration) -> str:
    """Fit quality, then each fitted constant by its human name and unit (from the
    design-key table) with its starting value."""
    state = "converged" if result.success else "not converged: " + safe(result.message)
    rows = ["| constant | fitted | was |", "|---|---:|---:|"]
    for row in fitted_rows(result):
        rows.append(
            f"| {fitted_label(row.name)} | {_fitted_cell(row.value)} "
            f"| {_fitted_cell(row.initial)} |"
        )
    return (
        f"**Fitted** over {result.points} points: RMSE {result.rmse_deg:.3f}°, model error "
        f"{100 * result.model_error:.1f} % ({state})\n\n" + "\n".join(rows)
    )


def stale_markdown(text: str, name: str, changed: list[str]) -> str:
    """A tool's result `text` marked as computed for an earlier design: a header naming
    that design (`name`, untrusted) and the dotted keys that changed since, the result
    greyed below it."""
    shown = ", ".join(changed[:3]) or "the design"
    if len(changed) > 3:
        shown += f" and {len(changed) - 3} more"
    head = (
        f"**Stale:** computed for {quoted(name)}, before {shown} changed; run it again "
        "for the design shown."
    )
    return f'{head}\n\n<div style="opacity:0.45">\n\n{text}\n\n</div>'


def applied_markdown(text: str, name: str) -> str:
    """A tool's result `text` after it was applied: the design it produced (`name`)."""
    return f"**Applied:** the design is now {quoted(name)}.\n\n{text}"


def _value(design: Design, key: str) -> Any:
    section, _, name = key.partition(".")
    return getattr(getattr(design, section), name)


def _show(value: Any) -> str:
    if isinstance(value, tuple):
        return f"list of {len(value)} (mean {sum(value) / len(value):.4g})"
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def comparison_markdown(
    current: Design, best: Design, angle_deg: float, current_deg: float | None
) -> str:
    """Optimum beside the current design: key | current | optimised, and Θ_max."""
    rows = ["| key | current | optimised |", "|---|---:|---:|"]
    for key in COMPARED_KEYS:
        rows.append(f"| {key} | {_show(_value(current, key))} | {_show(_value(best, key))} |")
    now = "—" if current_deg is None else f"{current_deg:.1f}"
    rows.append(f"| Θ_max (deg) | {now} | {angle_deg:.1f} |")
    return "\n".join(rows)


def optimise_markdown(current: Design, result: OptimisationResult, current_deg: float) -> str:
    """The optimum beside the current design, then the optimiser's messages."""
    table = comparison_markdown(
        current, result.design, math.degrees(result.bending_angle_max), current_deg
    )
    return table + "\n\n" + "\n\n".join(f"- {safe(m, OWN_MESSAGE_CHARS)}" for m in result.messages)


def _fmt(value: float | None, spec: str) -> str:
    return "—" if value is None else format(value, spec)


def _ratio_table(caption: str, rows: list[dict[str, Any]], key: str, spec: str) -> str:
    """One quantity of the FEA comparison: a caption with the unit, then one row per
    notch: notch | model (the live model: the design's `model.correction`) | FEA | FEA /
    model."""
    lines = [caption, "", "| notch | model | FEA | FEA / model |", "|---:|---:|---:|---:|"]
    unit = UNITS[key]
    for n in rows:
        lines.append(
            f"| {n['notch']} | {n[f'{key}_analytic_{unit}']:{spec}} "
            f"| {n[f'{key}_fea_{unit}']:{spec}} | {_fmt(n[f'{key}_ratio'], '.2f')} |"
        )
    return "\n".join(lines)


def corners_line(rows: list[dict[str, Any]]) -> str:
    """Which corner governs each notch's stress row (one phrase when they all agree)."""
    where = [f"{n['corner']} ({n['beam']} beam, {n['face']} face)" for n in rows]
    if len(set(where)) == 1:
        return f"Governing corner: {where[0]} in every notch compared."
    return (
        "Governing corners: "
        + "; ".join(f"notch {n['notch']} {w}" for n, w in zip(rows, where, strict=True))
        + "."
    )


UNITS = {"rotation": "deg", "twist": "deg", "stress": "mpa"}
"""Unit suffix of each compared quantity's keys in `fea_notch_rows`."""


def fea_markdown(result: FeaResult) -> str:
    """`fea_report_markdown` of an FEA verification."""
    return fea_report_markdown(result.to_dict())


def fea_report_markdown(report: dict[str, Any]) -> str:
    """The FEA verification (`FeaResult.to_dict()`) for the narrow panel: a heading, then
    one small table per quantity (rows per notch, units in the captions) — rotation under
    the bending cable (°), twist and governing corner stress under the transverse load
    (°, MPa) — the FE peak stresses, the plain-tube check and the findings."""
    rows = fea_notch_rows(report)
    g = report["governing"]
    model = report.get("model", {}).get("correction")
    which = {"fea": "the FEA-corrected model", "none": "the paper's model"}.get(model, "")
    head = (
        f"**FEA of {report['notches_modelled']} proximal notch(es)**: refinement "
        f"{report['refinement']}, {report['elements']} hexahedra, {report['solve_s']:.1f} s."
        + (
            f" *model* = {which} (the paper's values are in the findings and the JSON)."
            if which
            else ""
        )
    )
    rotation = _ratio_table(
        f"*Notch rotation under the bending cable, °* (F_b {report['bending_tension_n']:.3g} "
        f"N, {safe(report['bending_tension_source'])})",
        rows,
        "rotation",
        ".3g",
    )
    load = f"at Θ {g['bending_angle_deg']:.1f}° ({safe(g['branch'])})"
    twist = _ratio_table(
        f"*Notch twist under the transverse load, °* ({load})", rows, "twist", ".3g"
    )
    stress = _ratio_table(
        f"*Governing corner stress under the transverse load, MPa* ({load})",
        rows,
        "stress",
        ".0f",
    )
    peaks = ", ".join(f"{n['stress_fea_peak_mpa']:.0f}" for n in rows)
    peak = (
        f"FE peak von Mises per notch: {peaks} MPa (at the sharp re-entrant corners; grows "
        "with refinement)."
    )
    plain = report["plain_tube"]
    tube = (
        f"Plain tube vs beam theory: bending error {100 * plain['bending_error']:+.3f} %, "
        f"torsion error {100 * plain['torsion_error']:+.3f} %."
    )
    findings = "\n".join(f"- {safe(m, OWN_MESSAGE_CHARS)}" for m in report["messages"])
    parts = (head, rotation, twist, stress, corners_line(rows), peak, tube, findings)
    return "\n\n".join(part for part in parts if part)
