"""Text of the live Results panel: bending angle, per-notch table, convergence, check.

Pure formatting of solver outputs into Markdown; computes nothing and never invents a
number (a missing analysis is reported as not available).
"""

from __future__ import annotations

import math
from typing import Any

from solvers.bending import State
from solvers.design import Design
from solvers.gripper import gripper_report


def summary_markdown(state: State, check: dict[str, Any] | None, check_note: str) -> str:
    """The Results summary for a state and an optional stress check (`check --json` keys)."""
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
        f"- Max strain: {100 * data['max_strain']:.2f} % (first yield {yield_pct:.2f} %)",
        f"- Gripper influence: {data['gripper_influence_deg']:+.2f}°",
        f"- Tip position: x {data['tip_position_mm'][0]:.2f}, z {data['tip_position_mm'][2]:.2f} mm",
        f"- Solver: {'converged' if data['converged'] else '**NOT converged**'} in "
        f"{data['iterations']} iterations, {data['solve_ms']:.1f} ms",
    ]
    lines.append("")
    lines.extend(check_lines(check, check_note))
    return "\n".join(lines)


def check_lines(check: dict[str, Any] | None, note: str) -> list[str]:
    """Stress-check lines: pass/fail, utilisation, governing point, tip deflection."""
    if check is None:
        return [f"*Stress check: {note}*"]
    governing = check.get("governing") or {}
    verdict = "PASS" if check.get("passes") else "FAIL"
    out = [
        f"**Stress check: {verdict}** — utilisation {check['utilisation']:.2f}"
        + (
            f" at notch {governing.get('notch')} corner {governing.get('corner')}, "
            f"Θ {governing.get('bending_angle_deg', math.nan):.1f}°"
            if governing
            else ""
        ),
    ]
    if "max_von_mises_mpa" in check:
        out.append(f"- Max von Mises: {check['max_von_mises_mpa']:.0f} MPa")
    if "tip_deflection_mm" in check:
        out.append(f"- Tip deflection under the load: {check['tip_deflection_mm']:.3f} mm")
    if "bending_angle_max_deg" in check:
        out.append(f"- Reachable bending angle: {check['bending_angle_max_deg']:.1f}°")
    out.extend(f"- {message}" for message in check.get("messages", ()))
    return out


def notch_table_markdown(state: State) -> str:
    """Per-notch angle, closure and strain as a Markdown table (base first)."""
    data = state.to_dict()
    rows = ["| notch | θ (°) | closed | strain (%) |", "|---:|---:|:---:|---:|"]
    for j, (angle, closed, strain) in enumerate(
        zip(data["notch_angles_deg"], data["notch_closed"], data["notch_strains"], strict=True)
    ):
        rows.append(f"| {j + 1} | {angle:.2f} | {'●' if closed else ''} | {100 * strain:.2f} |")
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
