"""Rigid ties: nodes whose displacement follows the rigid motion of a reference point (the
gripper on the tip face, the rigid couplings of the notch cells), imposed exactly as a
multipoint constraint by elimination: u = P v, the reduced stiffness Pᵀ K P (no penalty, no
multipliers). Solved directly (SuperLU) or by conjugate gradients (`solve_segment`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from notchtube.solvers.fea.elastic import (
    CG_RTOL,
    METHODS,
    ElasticModel,
    Solution,
    _check_positive_diagonal,
    auto_method,
    cg_cases,
    rigid_modes,
    rigid_transformation,
    solve_elastic,
)

EVERY = (0, 1, 2, 3, 4, 5)
"""All six rigid-motion columns [t_x, t_y, t_z, θ_x, θ_y, θ_z]."""


@dataclass(frozen=True)
class Tie:
    """Nodes tied rigidly to a reference point, and the generalised forces acting on it."""

    nodes: np.ndarray
    """(T,) node indices whose three displacement components follow the reference."""
    reference: np.ndarray
    """(3,) mm, the reference point."""
    loads: np.ndarray
    """(6, L) [F (N), M (N·mm) about the reference] per load case."""


def tie_map(
    model: ElasticModel,
    fixed: np.ndarray,
    tied: np.ndarray,
    components: tuple[int, ...],
    columns: tuple[int, ...],
    reference: np.ndarray,
) -> tuple[sp.csr_matrix, np.ndarray]:
    """(P, kept): P (3N, K + len(columns)) maps the kept dofs `kept` (every dof neither in
    `fixed` nor tied) and the rigid-motion `columns` of `reference` to all dofs; the
    displacement `components` of the nodes `tied` follow those columns."""
    role = np.zeros(model.dofs, dtype=int)
    role[fixed] = 1
    comp = np.asarray(components)
    tied_dofs = (3 * tied[:, None] + comp).ravel()
    role[tied_dofs] = 2
    kept = np.flatnonzero(role == 0)
    n_kept = len(kept)
    full = rigid_transformation(model.basis.doflocs[:, tied], reference).reshape(-1, 3, 6)
    transform = full[:, comp][:, :, list(columns)].reshape(len(tied_dofs), len(columns))
    rows = np.concatenate([kept, np.repeat(tied_dofs, len(columns))])
    cols = np.concatenate(
        [np.arange(n_kept), n_kept + np.tile(np.arange(len(columns)), len(tied_dofs))]
    )
    vals = np.concatenate([np.ones(n_kept), transform.ravel()])
    keep = vals != 0.0
    size = n_kept + len(columns)
    p = sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(model.dofs, size))
    return p, kept


def tied_solve(
    model: ElasticModel,
    fixed: np.ndarray,
    tied: np.ndarray,
    components: tuple[int, ...],
    columns: tuple[int, ...],
    reference: np.ndarray,
    loads: np.ndarray,
    nodal: np.ndarray | None = None,
    gauge: tuple[int, ...] = (),
) -> tuple[np.ndarray, np.ndarray, int]:
    """Direct solve u = P v (`tie_map`): the dofs `fixed` are zero, the `components` of the
    nodes `tied` follow the rigid-motion `columns` (of [t, θ], mm, rad) of `reference` (3,)
    mm. `loads` (len(columns), L) are the generalised forces (N, N·mm) on those rigid dofs,
    `nodal` (3N, L) optional nodal loads (N), `gauge` indices into `columns` held at zero (a
    rigid mode the load does not work on). One SuperLU factorisation of Pᵀ K P. Returns
    (u (3N, L) mm, the rigid dofs (6, L), the factors' non-zeros)."""
    p, kept = tie_map(model, fixed, tied, components, columns, reference)
    n_kept, size = len(kept), p.shape[1]
    rhs = np.zeros((size, loads.shape[1]))
    rhs[n_kept:] = loads
    if nodal is not None:
        rhs[:n_kept] = nodal[kept]
    free = np.setdiff1d(np.arange(size), n_kept + np.asarray(gauge, dtype=int))
    reduced = (p.T @ model.stiffness @ p).tocsc()[free][:, free]
    _check_positive_diagonal(reduced)
    lu = spl.splu(
        (0.5 * (reduced + reduced.T)).tocsc(),
        permc_spec="MMD_AT_PLUS_A",
        diag_pivot_thresh=0.0,
        options={"SymmetricMode": True},
    )
    v = np.zeros_like(rhs)
    v[free] = lu.solve(rhs[free])
    rigid = np.zeros((6, loads.shape[1]))
    rigid[list(columns)] = v[n_kept:]
    return p @ v, rigid, int(lu.L.nnz + lu.U.nnz)


def _tied_iterative(
    model: ElasticModel, fixed: np.ndarray, nodal: np.ndarray, tie: Tie
) -> Solution:
    """CG on Pᵀ K P with a block-diagonal preconditioner: the two-level p-multigrid/AMG cycle
    of `elastic.solve_iterative` on the kept dofs (the tied nodes held as if clamped) and the
    exact inverse of the 6 x 6 block of the reference point. Both blocks are SPD, so is the
    preconditioner; the iteration is `elastic.cg_cases`, as `solve_iterative`'s."""
    from notchtube.solvers.fea._multigrid import two_level

    p, kept = tie_map(model, fixed, tie.nodes, (0, 1, 2), EVERY, tie.reference)
    n_kept = len(kept)
    if len(kept) % 3 or np.any(kept[::3] % 3):
        raise ValueError("fixed: the iterative solve needs whole nodes clamped (3 dofs each)")
    reduced = (p.T @ model.stiffness @ p).tocsr()
    reduced = (0.5 * (reduced + reduced.T)).tocsr()
    _check_positive_diagonal(reduced)
    inner = two_level(
        reduced[:n_kept][:, :n_kept].tocsr(), model.basis, kept[::3] // 3, rigid_modes
    )
    inner_op = inner.operator()
    block = np.linalg.inv(reduced[n_kept:][:, n_kept:].toarray())

    def apply(r: np.ndarray) -> np.ndarray:
        return np.concatenate([inner_op @ r[:n_kept], block @ r[n_kept:]])

    size = p.shape[1]
    preconditioner = spl.LinearOperator((size, size), matvec=apply, dtype=float)
    rhs = np.vstack([nodal[kept], tie.loads])
    x, worst = cg_cases(reduced, rhs, preconditioner, CG_RTOL, " with the tied tip")
    out = p @ x
    return Solution(model, out, 0, "iterative", worst)


def solve_segment(
    model: ElasticModel,
    fixed: np.ndarray,
    nodal: np.ndarray,
    method: str = "auto",
    tie: Tie | None = None,
) -> Solution:
    """`elastic.solve_elastic` of the nodal loads (3N, L) with the dofs `fixed` at zero, and
    with `tie` the nodes `tie.nodes` tied rigidly to `tie.reference`, where `tie.loads` act
    (the gripper on the tip face). "auto" chooses as `solve_elastic` (`auto_method`)."""
    if tie is None:
        return solve_elastic(model, fixed, nodal, method)
    if method not in METHODS:
        raise ValueError(f"method: {method!r} must be one of {METHODS}")
    if method == "auto":
        method = auto_method(model, model.dofs - len(fixed) - 3 * len(tie.nodes) + 6)
    if method == "iterative":
        return _tied_iterative(model, fixed, nodal, tie)
    u, _, nnz = tied_solve(
        model, fixed, tie.nodes, (0, 1, 2), EVERY, tie.reference, tie.loads, nodal
    )
    return Solution(model, u, nnz)
