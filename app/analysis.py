"""Stress results for the dashboard: the transverse-load response at the shown pose and
the full check over the reachable poses, if `solvers.stress` is available.

Imports the stress module lazily and reports its absence instead of inventing numbers;
no viser calls, no formatting.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import numpy as np
from notchtube.geometry.cache import BuildCache
from notchtube.solvers.bending import State
from notchtube.solvers.design import Design

UNAVAILABLE = "not available (solvers/stress.py is not installed)"
"""Shown where stress numbers would be when the module cannot be imported."""


def stress_module() -> ModuleType | None:
    """`solvers.stress`, or None when it does not exist (yet)."""
    try:
        return importlib.import_module("notchtube.solvers.stress")
    except ImportError:
        return None


@dataclass(frozen=True)
class PoseStress:
    """Transverse-load effects at the pose on screen."""

    utilisation: np.ndarray
    """(N,) per-notch max σ_vm / (σ_y / SF) over the notch's check points."""
    tip_deflection_mm: float
    """mm under the transverse tip load (notches; rings and gripper rigid)."""
    force_n: float
    """N, the transverse tip force."""


def pose_stress(state: State) -> PoseStress | None:
    """Stress at the state's pose (its branch and gripper tension), or None."""
    module = stress_module()
    if module is None:
        return None
    # The stress segment is cached on `Design.mechanics_key()` (tensions left out): the
    # response of a pose depends on its notch angles, not on the tensions that made them.
    response = module.load_response(state.design, state.angles)
    return PoseStress(
        utilisation=np.asarray(response.utilisation, dtype=float),
        tip_deflection_mm=float(response.tip_deflection),
        force_n=state.design.load.transverse_tip_force,
    )


_CHECKS: BuildCache[dict[str, Any]] = BuildCache(16)


def stress_check(design: Design) -> dict[str, Any] | None:
    """`check(design).to_dict()` (the `notchtube check --json` keys), cached per design
    (its mechanics key and the two tensions, which set the current pose); None when the
    stress module is missing."""
    module = stress_module()
    if module is None:
        return None
    cables = design.cables
    key = (design.mechanics_key(), cables.bending_tension, cables.gripper_tension)
    return _CHECKS.get(key, lambda: module.check(design).to_dict())
