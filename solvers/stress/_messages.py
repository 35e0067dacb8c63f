"""Plain-language findings of the stress check, each with what to change when a
criterion fails (docs/model.md §4, §7)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from notchtube.solvers.bending import State
from notchtube.solvers.design import MAX_TENSION_N, Design
from notchtube.solvers.stress._segment import Segment

if TYPE_CHECKING:
    from notchtube.solvers.stress._check import Criterion, Governing

LIMIT_TOLERANCE = 1e-9
"""Relative slack of the pass/fail comparisons (floating-point round-off only)."""


def knock_down_suffix(model_value: float, judged: float | None, unit: str, fmt: str) -> str:
    """ ", x K model knock-down: V" when a criterion's judged value V differs from the
    model's own value (the corrected model's knock-down K = V / model value, which the
    verdict uses), else "". `fmt` formats V, `unit` follows it."""
    if judged is None or model_value <= 0.0 or abs(judged / model_value - 1.0) < 1e-9:
        return ""
    return f", x {judged / model_value:.3g} model knock-down: {judged:{fmt}}{unit}"


def _pct(value: float) -> str:
    return f"{100.0 * value:.2f} %"


def check_messages(
    design: Design,
    seg: Segment,
    state: State,
    r: dict[str, Any],
    criteria: tuple[Criterion, ...],
) -> list[str]:
    """Plain-language findings, each with what to change when a criterion fails."""
    g: Governing = r["governing"]
    ok = {c.name: c.ok for c in criteria}
    value = {c.name: c.value for c in criteria}

    def knocked(name: str, model_value: float, unit: str, fmt: str) -> str:
        return knock_down_suffix(model_value, value.get(name), unit, fmt)

    force = design.load.transverse_tip_force
    sf = design.load.safety_factor
    of = "of first yield" if sf == 1.0 else f"of first yield / safety factor {sf:g}"
    beam = "spine" if g.beam == "spine" else f"{g.beam} beam"
    where = f"notch {g.notch}, {g.location} ({beam}, {g.face} face)"
    at = f"at Θ = {math.degrees(g.bending_angle):.0f}° ({g.branch})"
    parts = (
        f"torsion gives {abs(g.torsion_normal_stress):.0f} MPa of the normal stress and "
        f"transverse bending {abs(g.bending_normal_stress):.0f} MPa, shear {g.shear_stress:.0f} MPa"
    )
    out = []
    stress_kd = knocked("stress utilisation", g.utilisation, "", ".2f")
    if ok["stress utilisation"]:
        out.append(
            f"stress: peak {g.von_mises:.0f} MPa at {where} {at}, {100 * g.utilisation:.0f} % "
            f"{of}{stress_kd}: passes under {force:g} N"
        )
    else:
        out.append(
            f"{where}: {g.von_mises:.0f} MPa {at}, {100 * g.utilisation:.0f} % {of}"
            f"{stress_kd}; {parts}; "
            "reduce the notch width or the gripper length, or cut shallower notches (wider beams)"
        )
    out.append(_strain_message(design, seg, r["closure_strain"]))
    eps = state.max_strain
    if eps > design.material.yield_strain:
        zone = (
            "within the recoverable strain (superelastic plateau)"
            if eps <= design.material.recoverable_strain
            else "BEYOND the recoverable strain (permanent set)"
        )
        out.append(
            f"actuation: at the current pose (Θ = {math.degrees(state.bending_angle):.0f}°) the "
            f"largest bending strain is {_pct(eps)}, past first yield "
            f"({_pct(design.material.yield_strain)}), {zone}"
        )
    limit = design.optimisation.max_tip_deflection
    tube = r["tube_deflection"]
    if seg.rings_elastic:  # FEA-corrected model: the rings are in the deflection (§13)
        shear = abs(force) * float(seg.shear_compliance.sum())
        what = (
            f"FEA-corrected notches, their lateral shear {shear:.3f} mm of it, plus elastic "
            f"base, rings and tip ({tube:.3f} mm of it); gripper rigid"
        )
        extra = ""
    else:  # the paper's model: rigid rings; say what elastic ones would add
        what = "notches only, rings and gripper rigid"
        extra = f"; elastic rings would add about {tube:.3f} mm"
    deflection_kd = knocked("tip deflection", r["tip_deflection"], " mm", ".3f")
    if ok["tip deflection"]:
        out.append(
            f"tip deflection under {force:g} N: up to {r['tip_deflection']:.3f} mm"
            f"{deflection_kd} over the bending range (limit {limit:g} mm; {what}{extra})"
        )
    else:
        out.append(
            f"tip deflection under {force:g} N reaches {r['tip_deflection']:.3f} mm"
            f"{deflection_kd}, above the {limit:g} mm limit ({what}): use narrower notches or "
            f"shallower cuts (stiffer beams){extra}"
        )
    closing = r["closing_tension"]
    cap = design.optimisation.max_bending_tension
    if not math.isfinite(closing):
        out.append("the bending cable has no moment arm: the cable cannot bend the segment")
    elif not ok["closing tension"]:
        out.append(
            f"closing every notch takes {closing:.1f} N of bending tension, above the "
            f"{cap:g} N limit: cut deeper notches (more flexible beams) or lower the friction"
        )
    if math.isfinite(closing) and r["bending_angle_reached"] < r["bending_angle_max"] - 1e-9:
        out.append(
            f"the sweep stops at {MAX_TENSION_N:g} N, Θ = "
            f"{math.degrees(r['bending_angle_reached']):.0f}° of the "
            f"{math.degrees(r['bending_angle_max']):.0f}° the notches allow"
        )
    return out


def _strain_message(design: Design, seg: Segment, closure: float) -> str:
    """Closure strain against first yield and the recoverable strain (docs/model.md §4)."""
    material = design.material
    eps_y, eps_r = material.yield_strain, material.recoverable_strain
    text = f"closure strain {_pct(closure)}"
    # Stop gap s that keeps the worst notch at a strain limit: strain = c_max s / (r_t h).
    per_gap = closure / np.where(design.notches.stop_gap > 0, design.notches.stop_gap, seg.widths)
    gap_y, gap_r = eps_y / float(per_gap.max()), eps_r / float(per_gap.max())
    kerf = design.manufacturing.kerf

    def gap(value: float, goal: str) -> str:
        if value < kerf:
            return (
                f"a stop gap to {goal} would have to be {value:.3f} mm, narrower than the "
                f"{kerf:g} mm kerf"
            )
        return f"a stop gap of {value:.3f} mm or less would {goal}"

    slack = 1.0 + LIMIT_TOLERANCE
    if closure <= eps_y * slack:
        return f"{text} stays below first yield ({_pct(eps_y)}): the notches close elastically"
    if closure <= eps_r * slack:
        return (
            f"{text} is past first yield ({_pct(eps_y)}) but within the recoverable strain "
            f"({_pct(eps_r)}): fully closed notches work in the superelastic plateau, as plain "
            f"notches usually do (docs/model.md §4) — recoverable, with hysteresis; "
            f"{gap(gap_y, 'close them before first yield')}"
        )
    return (
        f"{text} exceeds the recoverable strain ({_pct(eps_r)}): closing the notches fully would "
        f"leave permanent set; cut deeper notches (the closure strain of a plain notch, "
        f"c_max / r_t, is set by the depth alone); {gap(gap_r, 'keep them recoverable')}"
    )
