"""The stress check (docs/model.md §7): sweep both branches, add the current pose, find the
governing point, evaluate the criteria, and the result types with their JSON keys.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from notchtube.solvers.bending import segment_model, solve
from notchtube.solvers.design import Design
from notchtube.solvers.stress._field import corner_normal
from notchtube.solvers.stress._messages import LIMIT_TOLERANCE, check_messages
from notchtube.solvers.stress._poses import POSES_PER_BRANCH
from notchtube.solvers.stress._segment import FACES, Segment, segment
from notchtube.solvers.stress._sweep import Sweep, closure_strain, sweep
from notchtube.solvers.stress._torsion import CORNERS, TORSION_MODELS


@dataclass(frozen=True)
class BranchCurve:
    """Transverse-load results along one friction branch, evenly spaced in Theta."""

    branch: str
    """"loading" (cable pulled in) or "unloading" (cable let out)."""
    bending_tension: np.ndarray
    """(P,) N at the actuator."""
    bending_angle: np.ndarray
    """(P,) rad, Theta."""
    utilisation: np.ndarray
    """(P,) max over notches and check points."""
    tip_deflection: np.ndarray
    """(P,) mm under the transverse load (paper model: notches, rings and gripper rigid;
    FEA-corrected: notches plus the elastic base, rings and tip, gripper rigid)."""
    governing_notch: np.ndarray
    """(P,) 0-based notch of the max utilisation."""

    def to_dict(self) -> dict[str, Any]:
        """Plot data with units in the keys."""
        return {
            "bending_tension_n": self.bending_tension.tolist(),
            "bending_angle_deg": np.degrees(self.bending_angle).tolist(),
            "utilisation": self.utilisation.tolist(),
            "tip_deflection_mm": self.tip_deflection.tolist(),
            "governing_notch": (self.governing_notch + 1).tolist(),
        }


@dataclass(frozen=True)
class Governing:
    """Where and when the utilisation peaks."""

    notch: int
    """1-based, base first."""
    corner: str
    """"A"-"D": the worst corner of that notch face (even when the mid-plane governs)."""
    location: str
    """"corner A" ... "corner D" or "mid-plane": the check point with the peak."""
    beam: str
    """"+y", "-y" (bilateral beams) or "spine"."""
    face: str
    """"proximal" or "distal" face of the notch."""
    branch: str
    """"loading", "unloading" or "current"."""
    bending_angle: float
    """rad, Theta of the governing pose."""
    bending_tension: float | None
    """N, actuator tension of that pose (None for the current pose with a gripper)."""
    von_mises: float
    """MPa."""
    utilisation: float
    normal_stress: float
    """MPa, σ_z at the governing point."""
    torsion_normal_stress: float
    """MPa, the torsion (guided-beam / warping) part of σ_z: with the FE chains' corners
    ("chains"), the share of every notch's torque."""
    bending_normal_stress: float
    """MPa, the rest of σ_z: transverse bending (with "chains", every notch's M_x and the
    transverse force)."""
    shear_stress: float
    """MPa."""
    torsion: float
    """N·mm at that face."""
    transverse_moment: float
    """N·mm at that face."""

    def to_dict(self) -> dict[str, Any]:
        """JSON keys with units."""
        return {
            "notch": self.notch,
            "corner": self.corner,
            "location": self.location,
            "beam": self.beam,
            "face": self.face,
            "branch": self.branch,
            "bending_angle_deg": math.degrees(self.bending_angle),
            "bending_tension_n": self.bending_tension,
            "von_mises_mpa": self.von_mises,
            "utilisation": self.utilisation,
            "normal_stress_mpa": self.normal_stress,
            "torsion_normal_stress_mpa": self.torsion_normal_stress,
            "bending_normal_stress_mpa": self.bending_normal_stress,
            "shear_stress_mpa": self.shear_stress,
            "torsion_nmm": self.torsion,
            "transverse_moment_nmm": self.transverse_moment,
        }


@dataclass(frozen=True)
class Criterion:
    """One pass/fail criterion of the check."""

    name: str
    value: float
    limit: float
    unit: str
    ok: bool

    def to_dict(self) -> dict[str, Any]:
        """JSON form (a value that cannot be reached is null)."""
        value = self.value if math.isfinite(self.value) else None
        return {"name": self.name, "value": value, "limit": self.limit, "unit": self.unit,
                "ok": self.ok}  # fmt: skip


@dataclass(frozen=True)
class CheckResult:
    """Stress check of a design under its transverse tip load over the reachable poses."""

    design: Design
    passes: bool
    """Every criterion met."""
    utilisation: float
    """Max σ_vm / (σ_y / SF) over the sweep and the current pose."""
    max_von_mises: float
    """MPa."""
    allowable_stress: float
    """MPa, σ_y / SF."""
    governing: Governing
    bending_angle_max: float
    """rad, Theta with every notch closed (geometric range)."""
    bending_angle_reached: float
    """rad, largest Theta of the sweep (less when closing needs more than 1000 N)."""
    closure_strain: float
    """Max strain at notch closure."""
    actuation_strain: float
    """Max bending strain at the current pose."""
    closing_tension: float
    """N, bending tension that closes every notch on the loading branch (inf: cannot)."""
    tip_deflection: float
    """mm, max over the sweep (paper model: notches only; FEA-corrected: notches plus the
    elastic uncut tube pieces; gripper rigid)."""
    tip_deflection_current: float
    """mm, at the current pose."""
    tube_deflection: float
    """mm, the uncut tube pieces' share at the pose of max tip deflection (included in
    `tip_deflection` by the FEA-corrected model, what they would add to the paper's)."""
    notch_utilisation: np.ndarray
    """(N,) at the governing pose."""
    notch_utilisation_max: np.ndarray
    """(N,) max over every pose."""
    current_utilisation: np.ndarray
    """(N,) at the current pose."""
    current_bending_angle: float
    """rad."""
    curves: tuple[BranchCurve, ...]
    criteria: tuple[Criterion, ...]
    messages: tuple[str, ...]
    sweep_resolution: float
    """rad, largest Theta step between neighbouring sampled poses."""
    elapsed_ms: float

    def to_dict(self) -> dict[str, Any]:
        """The keys of `notchtube check --json` (interfaces.md) and plot data."""
        closing = self.closing_tension if math.isfinite(self.closing_tension) else None
        material = self.design.material
        return {
            "passes": self.passes,
            "utilisation": self.utilisation,
            "max_von_mises_mpa": self.max_von_mises,
            "allowable_stress_mpa": self.allowable_stress,
            "governing": self.governing.to_dict(),
            "bending_angle_max_deg": math.degrees(self.bending_angle_max),
            "bending_angle_reached_deg": math.degrees(self.bending_angle_reached),
            "closure_strain": self.closure_strain,
            "actuation_strain": self.actuation_strain,
            "yield_strain": material.yield_strain,
            "recoverable_strain": material.recoverable_strain,
            "closing_tension_n": closing,
            "tip_deflection_mm": self.tip_deflection,
            "tip_deflection_current_mm": self.tip_deflection_current,
            "tube_deflection_mm": self.tube_deflection,
            "notch_utilisation": self.notch_utilisation.tolist(),
            "notch_utilisation_max": self.notch_utilisation_max.tolist(),
            "current": {
                "bending_angle_deg": math.degrees(self.current_bending_angle),
                "utilisation": float(self.current_utilisation.max()),
                "notch_utilisation": self.current_utilisation.tolist(),
                "tip_deflection_mm": self.tip_deflection_current,
            },
            "curves": {c.branch: c.to_dict() for c in self.curves},
            "criteria": [c.to_dict() for c in self.criteria],
            "messages": list(self.messages),
            "sweep_resolution_deg": math.degrees(self.sweep_resolution),
            "torsion_model": TORSION_MODELS[self.design.notches.pattern],
            "model": segment_model(self.design).correction.to_dict(),
            "elapsed_ms": self.elapsed_ms,
        }


def check(
    design: Design,
    bending_tension: float | None = None,
    gripper_tension: float | None = None,
    *,
    samples: int = POSES_PER_BRANCH,
) -> CheckResult:
    """Stress check under the design's transverse tip load (docs/model.md §7).

    Sweeps Theta from the unloaded pose to every notch closed on the loading and the
    unloading branch (friction makes them differ: the poses between them are what the
    robot can reach), `samples` poses each, plus the current pose for the given tensions
    (N; default the design's `cables` values, gripper cable included). Criteria: stress
    utilisation <= 1, closure strain <= recoverable strain, tip deflection <= the
    optimisation limit, closing tension <= the optimisation limit.
    """
    start = time.perf_counter()
    seg = segment(design)
    state = solve(design, bending_tension, gripper_tension, with_influence=False)
    run = sweep(seg, samples, extra=state.angles)
    util = run.utilisation
    flat = int(np.argmax(util))
    p, j, f, q = np.unravel_index(flat, util.shape)
    governing = _governing(seg, run, int(p), int(j), int(f), int(q))
    current = util[-1].max(axis=(1, 2))
    sampled = run.branch < len(run.names) - 1
    curves = _curves(run, sampled)
    defl = run.field.deflection[sampled]
    worst = int(np.argmax(defl))
    totals = run.angles[sampled].sum(axis=1)
    steps = [np.diff(c.bending_angle) for c in curves]
    result = dict(
        design=design,
        utilisation=float(util.max()),
        max_von_mises=float(run.field.stress.von_mises.max()),
        allowable_stress=design.allowable_stress,
        governing=governing,
        bending_angle_max=float(np.sum(seg.closure)),
        bending_angle_reached=float(totals.max()),
        closure_strain=float(closure_strain(seg).max()),
        actuation_strain=state.max_strain,
        closing_tension=seg.closing_tension["loading"],
        tip_deflection=float(defl[worst]),
        tip_deflection_current=float(run.field.deflection[-1]),
        tube_deflection=float(run.field.tube_deflection[sampled][worst]),
        notch_utilisation=util[p].max(axis=(1, 2)),
        notch_utilisation_max=util.max(axis=(0, 2, 3)),
        current_utilisation=current,
        current_bending_angle=state.bending_angle,
        curves=curves,
        sweep_resolution=float(max(s.max() if len(s) else 0.0 for s in steps)),
    )
    corr = segment_model(design).correction
    criteria = _criteria(design, result, corr)
    messages = check_messages(design, seg, state, result, criteria)
    messages += _model_messages(corr)
    if not state.converged:
        messages.append(
            f"the current pose did not converge ({state.iterations} iterations); its "
            "stresses are approximate"
        )
    validated = corr.valid or corr.correction == "none"
    return CheckResult(
        passes=all(c.ok for c in criteria) and validated,
        criteria=criteria,
        messages=tuple(messages),
        elapsed_ms=(time.perf_counter() - start) * 1e3,
        **result,
    )


def _governing(seg: Segment, run: Sweep, p: int, j: int, f: int, q: int) -> Governing:
    stress = run.field.stress
    corners = [i for i, label in enumerate(seg.labels) if label in CORNERS]
    corner = corners[int(np.argmax(run.utilisation[p, j, f, corners]))]
    torque = float(run.field.torque[p, j, f])
    moment = float(run.field.moment[p, j, f])
    label = seg.labels[q]
    tension = float(run.tensions[p])
    torsion_part = torque * seg.coefficients[0][j, f, q]
    bending_part = moment * seg.coefficients[1][j, f, q]
    if seg.corner_influence is not None and seg.corner_points[q]:  # FE chains' corners
        fld = run.field
        normal, twist = corner_normal(
            seg,
            fld.torque[p : p + 1],
            fld.moment[p : p + 1],
            fld.mid_torque[p : p + 1],
            fld.mid_moment[p : p + 1],
            seg.design.load.transverse_tip_force,
        )
        torsion_part = twist[0, j, f, q]
        bending_part = normal[0, j, f, q] - torsion_part
    return Governing(
        notch=j + 1,
        corner=seg.labels[corner],
        location=f"corner {label}" if label in CORNERS else label,
        beam=seg.beams[q],
        face=FACES[f],
        branch=run.names[int(run.branch[p])],
        bending_angle=float(run.angles[p].sum()),
        bending_tension=tension if math.isfinite(tension) else None,
        von_mises=float(stress.von_mises[p, j, f, q]),
        utilisation=float(run.utilisation[p, j, f, q]),
        normal_stress=float(stress.normal[p, j, f, q]),
        torsion_normal_stress=float(torsion_part),
        bending_normal_stress=float(bending_part),
        shear_stress=float(stress.shear[p, j, f, q]),
        torsion=torque,
        transverse_moment=moment,
    )


def _curves(run: Sweep, sampled: np.ndarray) -> tuple[BranchCurve, ...]:
    per_pose = run.utilisation.max(axis=(2, 3))
    out = []
    for index, name in enumerate(run.names):
        rows = np.flatnonzero((run.branch == index) & sampled)
        if len(rows):
            out.append(
                BranchCurve(
                    branch=name,
                    bending_tension=run.tensions[rows],
                    bending_angle=run.angles[rows].sum(axis=1),
                    utilisation=per_pose[rows].max(axis=1),
                    tip_deflection=run.field.deflection[rows],
                    governing_notch=np.argmax(per_pose[rows], axis=1),
                )
            )
    return tuple(out)


def _criteria(design: Design, r: dict[str, Any], corr: Any) -> tuple[Criterion, ...]:
    """The four criteria; with the FEA correction the stress utilisation and the tip
    deflection carry the corrections' validation band as a knock-down (docs/model.md §13)."""
    opt = design.optimisation
    stress_kd, deflection_kd = corr.knock_downs
    rows = (
        ("stress utilisation", r["utilisation"] * stress_kd, 1.0, ""),
        ("closure strain", r["closure_strain"], design.material.recoverable_strain, ""),
        ("tip deflection", r["tip_deflection"] * deflection_kd, opt.max_tip_deflection, "mm"),
        ("closing tension", r["closing_tension"], opt.max_bending_tension, "N"),
    )
    # A value on its limit up to rounding (e.g. a depth cut exactly to the strain limit) passes.
    return tuple(
        Criterion(name, value, limit, unit, value <= limit * (1.0 + LIMIT_TOLERANCE))
        for name, value, limit, unit in rows
    )


def _model_messages(corr: Any) -> list[str]:
    """Which model produced the verdict, its knock-down and its validity (§13)."""
    out = [corr.label()]
    if corr.band:
        stress, deflection = corr.knock_downs
        why = (
            "the FE-measured bound of FE / analytic corner σ_z over the held-out multi-notch "
            "FEA (the FEA stress tables are not validated, docs/model.md §13.4)"
            if corr.stress_model == "bound"
            else "the corner stress's validation error against the held-out FEA"
        )
        out.append(
            "the FEA-corrected model's measured error is applied as a knock-down before the "
            f"verdict: stress utilisation x {stress:.3g} ({why}), tip deflection x "
            f"{deflection:.3g}"
        )
    out += list(corr.messages)
    if corr.messages and corr.correction != "none":
        out.append("passes is not granted on the model alone outside the validated range")
    return out
