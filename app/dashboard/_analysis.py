"""Stress results for the dashboard: the transverse-load response at the shown pose and
the full check over the reachable poses (`solvers.stress`), the check cached per design.

No viser calls, no formatting.
"""

from __future__ import annotations

from notchtube.geometry.cache import BuildCache
from notchtube.solvers.bending import State
from notchtube.solvers.design import Design
from notchtube.solvers.stress import CheckResult, LoadResponse, check, load_response


def pose_stress(state: State) -> LoadResponse:
    """Transverse-load effects at the state's pose (its branch and gripper tension).

    The stress segment is cached on `Design.mechanics_key()` (tensions left out): the
    response of a pose depends on its notch angles, not on the tensions that made them."""
    return load_response(state.design, state.angles)


_CHECKS: BuildCache[CheckResult] = BuildCache(16)


def stress_check(design: Design) -> CheckResult:
    """`check(design)` (its `to_dict()` is the `notchtube check --json` object), cached per
    design: its mechanics key and the two tensions, which set the current pose."""
    cables = design.cables
    key = (design.mechanics_key(), cables.bending_tension, cables.gripper_tension)
    return _CHECKS.get(key, lambda: check(design))
