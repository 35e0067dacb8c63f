"""The direct (SuperLU) and the iterative (CG + multigrid) solve of `verify`'s two load
cases on one elastic model, for the tests that hold them equal."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from notchtube.solvers.design import Design
from notchtube.solvers.fea.elastic import (
    ElasticModel,
    Solution,
    clamped_dofs,
    solve_clamped,
    solve_iterative,
)
from notchtube.solvers.fea.verify import _analytic, _ring_loads


class BothSolves(NamedTuple):
    fixed: np.ndarray
    """Clamped dofs of the segment base."""
    loads: np.ndarray
    """(3N, 2) nodal loads: case (a) the bending cable, case (b) the transverse load."""
    direct: Solution
    iterative: Solution


def both_solves(design: Design, model: ElasticModel) -> BothSolves:
    """`verify`'s cases (a) and (b) on the first notch of `model`, solved both ways."""
    analytic = _analytic(design, 1, None)
    loads = np.column_stack(
        [_ring_loads(model, analytic.bending), _ring_loads(model, analytic.transverse)]
    )
    fixed = clamped_dofs(model)
    return BothSolves(
        fixed, loads, solve_clamped(model, fixed, loads), solve_iterative(model, fixed, loads)
    )


def assert_same_displacements(solves: BothSolves, rtol: float = 1e-6) -> None:
    """Each case's iterative displacements within `rtol` of the largest direct one."""
    for case in range(solves.loads.shape[1]):
        direct = solves.direct.displacement[:, case]
        gap = np.abs(solves.iterative.displacement[:, case] - direct).max()
        assert gap < rtol * np.abs(direct).max(), case
