"""Finite-element verification of the analytic notch model: linear elasticity with scikit-fem.
Structured 27-node hexahedral mesh, solve, comparison; never imports geometry/, app/ or a mesher.
"""

from notchtube.solvers.fea.bench import benchmarks
from notchtube.solvers.fea.mesh import DEFAULT_REFINEMENT, Divisions, TubeMesh, build_mesh
from notchtube.solvers.fea.verify import (
    CornerStress,
    FeaResult,
    FeaSurface,
    NotchComparison,
    PlainTubeCheck,
    plain_tube_check,
    verify,
)

__all__ = [
    "DEFAULT_REFINEMENT",
    "CornerStress",
    "Divisions",
    "FeaResult",
    "FeaSurface",
    "NotchComparison",
    "PlainTubeCheck",
    "TubeMesh",
    "benchmarks",
    "build_mesh",
    "plain_tube_check",
    "verify",
]
