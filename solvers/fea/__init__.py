"""Finite-element verification of the analytic notch model: linear elasticity with scikit-fem.
Structured 27-node hexahedral mesh, solve, comparison; never imports geometry/, app/ or a mesher.
"""

from notchtube.solvers.fea.cell import CellResult, ChainCheck, chain_check, characterise_cell
from notchtube.solvers.fea.mesh import DEFAULT_REFINEMENT, Divisions, HexMesh, build_mesh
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
    "CellResult",
    "ChainCheck",
    "CornerStress",
    "Divisions",
    "FeaResult",
    "FeaSurface",
    "HexMesh",
    "NotchComparison",
    "PlainTubeCheck",
    "build_mesh",
    "chain_check",
    "characterise_cell",
    "plain_tube_check",
    "verify",
]
