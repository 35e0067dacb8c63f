"""The sweep over the reachable poses (both friction branches, plus any extra poses) and
`evaluate`, the constraint values the optimiser needs (docs/model.md §7, §10).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from notchtube.solvers.bending import segment_model
from notchtube.solvers.design import Design
from notchtube.solvers.sections import bending_strain
from notchtube.solvers.stress._field import Field, load_field
from notchtube.solvers.stress._poses import BRANCHES, POSES_PER_BRANCH, sample_poses
from notchtube.solvers.stress._segment import Segment, segment


class Sweep(NamedTuple):
    branch: np.ndarray
    """(P,) index into `names`."""
    names: tuple[str, ...]
    tensions: np.ndarray
    angles: np.ndarray
    field: Field
    utilisation: np.ndarray
    """(P, N, 2, Q)."""


def sweep(
    seg: Segment,
    samples: int,
    extra: np.ndarray | None = None,
    points: np.ndarray | None = None,
    tube: bool = True,
) -> Sweep:
    """Both friction branches (one when mu = 0), plus `extra` poses (M, N) labelled
    "current"; `points` and `tube` as in `load_field`."""
    names = BRANCHES if seg.design.cables.friction > 0.0 else BRANCHES[:1]
    branch, tensions, angles = sample_poses(seg, names, samples)
    if extra is not None:
        extra = np.atleast_2d(extra)
        names = (*names, "current")
        branch = np.concatenate([branch, np.full(len(extra), len(names) - 1)])
        tensions = np.concatenate([tensions, np.full(len(extra), np.nan)])
        angles = np.vstack([angles, extra])
    fld = load_field(seg, angles, points, tube)
    utilisation = fld.stress.von_mises / seg.design.allowable_stress
    return Sweep(branch, names, tensions, angles, fld, utilisation)


def closure_strain(seg: Segment) -> np.ndarray:
    """(N,) extreme-fibre strain when each notch closes (c_max / r_t for a plain notch)."""
    return bending_strain(seg.closure, seg.rest, seg.widths, seg.extreme_fibre)


@dataclass(frozen=True)
class Evaluation:
    """The numbers the optimiser constrains (a check without messages or current pose)."""

    utilisation: float
    """Max σ_vm / allowable over both branches, every notch, face and check point."""
    tip_deflection: float
    """mm, max over the sweep."""
    closure_strain: float
    """Max over notches of the strain at closure."""
    closing_tension: float
    """N, bending tension that closes every notch on the loading branch (inf: cannot)."""
    bending_angle_max: float
    """rad, Theta with every notch closed."""
    stress_knock_down: float = 1.0
    """Factor the verdict applies to `utilisation` (1 + the corrections' stress band)."""
    deflection_knock_down: float = 1.0
    """Factor the verdict applies to `tip_deflection`."""
    validity_margin: float = 1.0
    """Smallest distance of a notch inside the corrections' validated range (< 0 outside;
    `NotchCorrection.validity_margin`)."""

    @property
    def judged_utilisation(self) -> float:
        """The stress utilisation the check judges (knock-down applied)."""
        return self.utilisation * self.stress_knock_down

    @property
    def judged_tip_deflection(self) -> float:
        """mm, the tip deflection the check judges (knock-down applied)."""
        return self.tip_deflection * self.deflection_knock_down


def evaluate(design: Design, samples: int = POSES_PER_BRANCH) -> Evaluation:
    """Constraint values of a design over its reachable poses (no gripper tension)."""
    seg = segment(design)
    run = sweep(seg, samples, points=seg.primary, tube=seg.rings_elastic)
    corr = segment_model(design).correction
    stress_kd, deflection_kd = corr.knock_downs
    return Evaluation(
        utilisation=float(run.utilisation.max()),
        tip_deflection=float(run.field.deflection.max()),
        closure_strain=float(closure_strain(seg).max()),
        closing_tension=seg.closing_tension["loading"],
        bending_angle_max=float(np.sum(seg.closure)),
        stress_knock_down=stress_kd,
        deflection_knock_down=deflection_kd,
        validity_margin=corr.validity_margin,
    )
