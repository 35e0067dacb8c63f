"""The preconditioner of `elastic.solve_iterative`: a two-level p-multigrid cycle for quadratic
elements (10-node tetrahedra, 27-node hexahedra) with smoothed-aggregation AMG (pyamg) on the
linear (vertex) level; no mesh or design knowledge beyond the scikit-fem basis.

Smoothed aggregation straight on the quadratic stiffness coarsens ~30x at once and needs
~200 CG iterations on the as-cut tubes (issue 12); the cycle here takes ~40. One
application: a forward Gauss-Seidel sweep on the quadratic system, the residual restricted
to the vertices by Pᵀ (P: the linear interpolant of the vertex values at every node), one
AMG V-cycle on the Galerkin vertex system Pᵀ K P (rigid-body near-null space, a weak
strength threshold, energy-minimising prolongation smoothing, sparse LU at the coarsest
level), the correction prolonged by P, and a backward sweep. Forward then backward sweeps
around a symmetric coarse cycle make the operator symmetric positive definite, as CG needs.

Cost (issue 12: the solve was ~60 % of the as-cut study): the sweeps run on a float32 copy
of the quadratic stiffness (the sweeps are memory-bound; a preconditioner only has to be a
fixed SPD operator, its rounding at 1e-7 does not limit CG's 1e-10, and CG's own products
stay in float64); the residual after the forward sweep from zero is -U x (U the strict
upper triangle: (D + L) x = r holds by construction), half a product instead of one; the
AMG levels smooth with point Gauss-Seidel on CSR (on D1's level-2 vertex system pyamg's
3 x 3 block sweep takes 14x as long, a point sweep on BSR storage 2x). Together ~25 % less
time per CG iteration at the same iteration count; with MAX_COARSE, 36 instead of 48
iterations at level 2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from skfem import CellBasis, ElementHex1, ElementHex2, ElementTetP1, ElementTetP2

LINEAR = {ElementTetP2: ElementTetP1, ElementHex2: ElementHex1}
"""The linear element whose vertex values interpolate each quadratic element's nodes."""
STRENGTH = 0.05
"""pyamg's symmetric strength threshold on the vertex level (0 keeps all couplings; thin
walls want the weak ones dropped: 38 instead of 55 iterations on the optimised notch)."""
ENERGY_STEPS = 4
"""CG steps of pyamg's energy-minimising prolongation smoothing."""
MAX_COARSE = 5000
"""Nodes (3 x 3 blocks) at or below which the AMG stops coarsening and factorises (sparse
LU). One aggregation step of the vertex system of D1's as-cut tubes leaves ~2000-3000
nodes; aggregating those once more (to ~150) cost 48 instead of 36 CG iterations at level 2
(issue 12), while their LU is small (~7000 unknowns)."""


def linear_prolongator(basis: CellBasis) -> sp.csr_matrix:
    """(N, V) scalar interpolation from the V mesh vertices to all N nodes of the quadratic
    basis: row n holds the linear (P1 / Q1) basis functions of n's cell at n, so a vertex
    row is the unit vector of that vertex and every row sums to 1. Vertex v is node v
    (scikit-fem numbers the vertex dofs first). KeyError for another element."""
    linear = LINEAR[type(basis.elem)]()
    ref = basis.elem.doflocs.T  # (3, nodal) reference nodes
    corners = linear.doflocs.shape[0]
    phi = np.array([linear.lbasis(ref, k)[0] for k in range(corners)])  # (corners, nodal)
    cells = basis.element_dofs  # (nodal, E)
    vertices = basis.mesh.t  # (corners, E)
    rows = np.broadcast_to(cells[None, :, :], (corners, *cells.shape))
    cols = np.broadcast_to(vertices[:, None, :], rows.shape)
    vals = np.broadcast_to(phi[:, :, None], rows.shape)
    keep = np.abs(vals) > 1e-12
    count = vertices.max() + 1
    key, first = np.unique(rows[keep].astype(np.int64) * count + cols[keep], return_index=True)
    return sp.csr_matrix(
        (vals[keep][first], (key // count, key % count)), shape=(basis.N, int(count))
    )


SMOOTHER_DTYPE = np.float32
"""Precision of the Gauss-Seidel sweeps on the quadratic level (see the module docstring)."""


@dataclass(frozen=True, eq=False)
class TwoLevel:
    """The p-multigrid preconditioner of a clamped stiffness (see the module docstring)."""

    matrix: sp.csr_matrix
    """(n, n) N/mm, the free (clamped) stiffness, interleaved 3 x 3 node blocks, in
    SMOOTHER_DTYPE, sorted indices (the sweeps' copy)."""
    upper: sp.csr_matrix
    """Its strict upper triangle (the residual of the forward sweep from zero)."""
    prolongator: sp.csr_matrix
    """(n, m) vector interpolation from the free vertices."""
    restrictor: sp.csr_matrix
    """Its transpose (CSR)."""
    coarse: spl.LinearOperator
    """One AMG V-cycle on the vertex system."""
    levels: int
    """AMG levels of the vertex system (the quadratic level not counted)."""

    def apply(self, residual: np.ndarray) -> np.ndarray:
        """The correction (n,) float64 for a residual (n,)."""
        from pyamg.amg_core import gauss_seidel

        a = self.matrix
        rows = a.shape[0]
        r = residual.astype(a.dtype)
        x = np.zeros_like(r)
        gauss_seidel(a.indptr, a.indices, a.data, x, r, 0, rows, 1)  # forward
        coarse = self.coarse.matvec(self.restrictor @ -(self.upper @ x).astype(float))
        x += (self.prolongator @ coarse).astype(a.dtype)
        gauss_seidel(a.indptr, a.indices, a.data, x, r, rows - 1, -1, -1)  # backward
        return x.astype(float)

    def operator(self) -> spl.LinearOperator:
        """As a scipy LinearOperator (the `M` of `scipy.sparse.linalg.cg`)."""
        return spl.LinearOperator(self.matrix.shape, matvec=self.apply, dtype=float)


def two_level(
    matrix: sp.csr_matrix, basis: CellBasis, nodes: np.ndarray, modes_of: object
) -> TwoLevel:
    """The preconditioner of the stiffness `matrix` restricted to the free `nodes` (ascending
    node numbers, 3 dofs each, interleaved); `modes_of(points)` gives the (3 P, 6)
    rigid-body modes at points (3, P) (`elastic.rigid_modes`)."""
    import pyamg

    scalar = linear_prolongator(basis)
    free_vertices = nodes[nodes < scalar.shape[1]]
    scalar = scalar[nodes][:, free_vertices]
    prolongator = sp.kron(scalar, sp.eye(3), format="csr")
    restrictor = prolongator.T.tocsr()
    coarse = (restrictor @ matrix @ prolongator).tocsr()
    hierarchy = pyamg.smoothed_aggregation_solver(
        coarse.tobsr(blocksize=(3, 3)),
        B=modes_of(basis.doflocs[:, free_vertices]),  # type: ignore[operator]
        symmetry="symmetric",
        strength=("symmetric", {"theta": STRENGTH}),
        smooth=("energy", {"krylov": "cg", "maxiter": ENERGY_STEPS}),
        presmoother=("gauss_seidel", {"sweep": "forward"}),
        postsmoother=("gauss_seidel", {"sweep": "backward"}),
        max_coarse=MAX_COARSE,
        coarse_solver="splu",
    )
    for level in hierarchy.levels:  # the point sweeps are twice as fast on CSR as on BSR
        level.A = level.A.tocsr()
    sweeps = matrix.astype(SMOOTHER_DTYPE).tocsr()
    sweeps.sort_indices()
    return TwoLevel(
        sweeps, sp.triu(sweeps, 1, format="csr"), prolongator, restrictor,
        hierarchy.aspreconditioner(cycle="V"), len(hierarchy.levels),
    )  # fmt: skip
