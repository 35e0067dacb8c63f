"""Text of the live Results panel: bending angle, per-notch table, convergence, check.

Pure formatting of solver outputs into Markdown; computes nothing and never invents a
number (a missing analysis is reported as not available).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from notchtube.app.analysis import PoseStress
from notchtube.solvers.bending import State
from notchtube.solvers.design import Design
from notchtube.solvers.gripper import gripper_report


def summary_markdown(state: State, pose: PoseStress | None, note: str) -> str:
    """The live Results summary: angle, closure, strain, stress at this pose, solver."""
    data = state.to_dict()
    design = state.design
    closed = sum(data["notch_closed"])
    count = len(data["notch_closed"])
    yield_pct = 100.0 * design.material.yield_strain
    lines = [
        f"**Bending angle Θ: {data['bending_angle_deg']:.2f}°** ({data['branch']}, "
        f"F_b {state.bending_tension:.2f} N, F_g {state.gripper_tension:.2f} N)",
        "",
        f"- Notches closed: {closed} of {count}",
        f"- Max strain: {100 * data['max_strain']:.2f} % (first yield {yield_pct:.2f} %, "
        f"recoverable {100 * design.material.recoverable_strain:.1f} %)",
    ]
    if pose is None:
        lines.append(f"- Utilisation and tip deflection at this pose: {note}")
    else:
        worst = int(np.argmax(pose.utilisation))
        lines += [
            f"- Utilisation at this pose: {pose.utilisation[worst]:.2f} (notch {worst + 1}) "
            f"under {pose.force_n:g} N transverse",
            f"- Tip deflection under {pose.force_n:g} N: {pose.tip_deflection_mm:.3f} mm",
        ]
    lines += [
        f"- Gripper influence: {data['gripper_influence_deg']:+.2f}°",
        f"- Tip position: x {data['tip_position_mm'][0]:.2f}, z {data['tip_position_mm'][2]:.2f} mm",
        f"- Solver: {'converged' if data['converged'] else '**NOT converged**'} in "
        f"{data['iterations']} iterations, {data['solve_ms']:.1f} ms",
    ]
    return "\n".join(lines)


def check_markdown(check: dict[str, Any] | None, note: str) -> str:
    """The stress check over the reachable poses (`check --json` keys): pass/fail,
    governing notch/corner/pose, tip deflection, criteria and the check's messages."""
    if check is None:
        return f"*Stress check: {note}*"
    g = check["governing"]
    verdict = "PASS" if check["passes"] else "FAIL"
    lines = [
        f"**Stress check: {verdict}** — max utilisation {check['utilisation']:.2f} "
        f"({check['max_von_mises_mpa']:.0f} MPa vs {check['allowable_stress_mpa']:.0f} MPa "
        "allowed)",
        f"- Governing: notch {g['notch']}, corner {g['corner']} ({g['beam']} beam, "
        f"{g['face']} face), Θ {g['bending_angle_deg']:.1f}° on {g['branch']}",
        f"- Tip deflection under the load: up to {check['tip_deflection_mm']:.3f} mm over "
        "the bending range",
        f"- Reachable Θ: {check['bending_angle_max_deg']:.1f}° (all notches closed)",
    ]
    for criterion in check["criteria"]:
        value = criterion["value"]
        shown = "unreachable" if value is None else f"{value:.4g}"
        mark = "ok" if criterion["ok"] else "**fails**"
        lines.append(
            f"- {criterion['name']}: {shown} (limit {criterion['limit']:.4g}"
            f"{' ' + criterion['unit'] if criterion['unit'] else ''}) {mark}"
        )
    lines += ["", "**Check messages:**"]
    lines.extend(f"- {message}" for message in check["messages"])
    return "\n".join(lines)


def notch_table_markdown(state: State) -> str:
    """Per-notch angle, closure and strain as a Markdown table (base first)."""
    data = state.to_dict()
    rows = ["| notch | θ (°) | closed | strain (%) |", "|---:|---:|:---:|---:|"]
    for j, (angle, closed, strain) in enumerate(
        zip(data["notch_angles_deg"], data["notch_closed"], data["notch_strains"], strict=True)
    ):
        rows.append(f"| {j + 1} | {angle:.2f} | {'yes' if closed else ''} | {100 * strain:.2f} |")
    return "\n".join(rows)


def gripper_markdown(design: Design) -> str:
    """Jaw force at the design's input force and jaw angle, and needle seating."""
    report = gripper_report(design.gripper).to_dict()
    lines = [
        f"**Jaw force: {report['jaw_force_n']:.2f} N** at F_in {report['input_force_n']:g} N, "
        f"jaw {report['jaw_angle_deg']:g}° (ratio {report['force_ratio']:.3f})",
        f"- Pull-rod stroke: {report['stroke_mm']:.2f} mm",
    ]
    for needle in report["needles"]:
        seat = (
            f"seated, contact at jaw {needle['contact_jaw_angle_deg']:.1f}°, "
            f"{needle['jaw_force_n']:.2f} N"
            if needle["seated"]
            else "**not seated**"
        )
        lines.append(f"- Needle ⌀{needle['diameter_mm']:g} mm: {seat}")
    return "\n".join(lines)
