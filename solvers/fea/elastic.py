"""Linear elasticity on a `HexMesh`: stiffness, wrench loads, clamped solve, stress and rigid fits.
scikit-fem bases with a vectorised isotropic kernel and scipy's sparse LU; no design or analytic model.

Vector degrees of freedom are interleaved, 3 node + component (as scikit-fem's
ElementVector numbers them); displacements in mm, forces in N, stresses in MPa.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from notchtube.solvers.fea.mesh import HexMesh
from skfem import CellBasis, ElementHex2, ElementTetP2

if TYPE_CHECKING:
    from notchtube.solvers.fea.cutmesh import CutMesh
from skfem.models.elasticity import lame_parameters

INTORDER = 4
"""Quadrature order of the stiffness: 3 x 3 x 3 Gauss points (full integration of Hex2)."""
CHUNK = 256
"""Cells per block of the vectorised element-matrix kernel (bounds its memory)."""
ELEMENT = ElementHex2
"""Displacement element (27-node triquadratic, the mesh's own geometry element)."""
TET_ELEMENT = ElementTetP2
"""Displacement element of the as-cut mesh (10-node tetrahedron, the mesh's geometry)."""
TET_INTORDER = 5
"""Quadrature order on the tetrahedra: scikit-fem's 14-point rule, whose weights are all
positive (its order-3 and order-4 rules have a negative weight, which makes the stiffness of
a curved cell indefinite: CG then diverges), exact for straight cells and for the volume of
the curved ones."""
_EYE = np.eye(3)
_VERTICES = ElementHex2.doflocs[:8].T.copy()
"""(3, 8) reference vertices of a cell, in the order of `mesh.t`."""


@dataclass(frozen=True, eq=False)
class ElasticModel:
    """Assembled linear-elastic model of a mesh (isotropic, E and ν)."""

    tube: HexMesh | CutMesh
    """The structured hexahedral mesh or the as-cut tetrahedral one."""
    basis: CellBasis
    """Scalar basis of ELEMENT with INTORDER quadrature (gradients reused for loads, fits)."""
    stiffness: sp.csr_matrix
    """(3N, 3N) N/mm."""
    youngs_modulus: float
    """E, MPa."""
    poisson_ratio: float
    """ν."""

    @property
    def dofs(self) -> int:
        """Number of displacement unknowns (before the clamp)."""
        return self.stiffness.shape[0]

    @property
    def nodal(self) -> int:
        """Nodes (scalar basis functions) per cell."""
        return int(self.basis.Nbfun)

    def cell_displacements(self, u: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """(nodal, C, 3) mm, nodal displacements of `cells`."""
        return u.reshape(-1, 3)[self.basis.element_dofs[:, cells]]


def element_dofs(basis: CellBasis) -> np.ndarray:
    """(3 n, E) interleaved vector dofs of every cell (node a, component c -> row 3 a + c)."""
    scalar = basis.element_dofs
    return (3 * scalar[:, None, :] + np.arange(3)[None, :, None]).reshape(-1, scalar.shape[1])


def assemble(
    tube: HexMesh, youngs: float, poisson: float, cell_scale: np.ndarray | None = None
) -> ElasticModel:
    """Stiffness of the isotropic linear-elastic body (E, ν in MPa, -) on the tube mesh;
    `cell_scale` (E,) optionally multiplies the modulus cell by cell (e.g. rigid rings).

    Equals ``asm(linear_elasticity(*lame_parameters(E, ν)), ElementVector(ElementHex2()))``
    (a test checks it) but contracts the scalar gradients in blocks with einsum: scikit-fem
    loops over all 81 x 81 local basis pairs, ~40x slower here.
    """
    basis = CellBasis(tube.mesh, ELEMENT(), intorder=INTORDER)
    matrix = stiffness_matrix(basis, youngs, poisson, cell_scale)
    return ElasticModel(tube, basis, matrix, float(youngs), float(poisson))


def assemble_cut(
    tube: CutMesh, youngs: float, poisson: float, cell_scale: np.ndarray | None = None
) -> ElasticModel:
    """Stiffness (E, ν in MPa, -) on the as-cut tetrahedral mesh (`cutmesh.build_cut_mesh`):
    10-node tetrahedra with quadratic (curved) geometry and displacement."""
    basis = CellBasis(tube.mesh, TET_ELEMENT(), intorder=TET_INTORDER)
    matrix = stiffness_matrix(basis, youngs, poisson, cell_scale)
    return ElasticModel(tube, basis, matrix, float(youngs), float(poisson))


def stiffness_matrix(
    basis: CellBasis, youngs: float, poisson: float, cell_scale: np.ndarray | None = None
) -> sp.csr_matrix:
    """(3N, 3N) N/mm isotropic stiffness on any scalar scikit-fem basis (E, ν in MPa, -),
    assembled in blocks of CHUNK cells (each block summed into the CSR matrix: the
    memory of the element matrices stays bounded)."""
    lam, mu = lame_parameters(youngs, poisson)
    count, nodal = basis.nelems, int(basis.Nbfun)
    size = 3 * nodal
    dofs = element_dofs(basis).astype(np.int32)
    total = 3 * basis.N
    scale = None if cell_scale is None else np.asarray(cell_scale, dtype=float)
    blocks = []
    chunk = max(1, (CHUNK * 6561) // (size * size))
    for s in range(0, count, chunk):
        cells = slice(s, min(s + chunk, count))
        grads = np.stack([b[0].grad[:, cells] for b in basis.basis]).transpose(2, 3, 0, 1)
        points = grads.shape[1]
        g = grads.reshape(-1, points, size)
        outer = np.einsum("eqa,eqb->eab", g * basis.dx[cells, :, None], g, optimize=True)
        t = outer.reshape(-1, nodal, 3, nodal, 3)
        trace = np.einsum("eakbk->eab", t)
        k = lam * t + mu * t.transpose(0, 1, 4, 3, 2)
        k += mu * trace[:, :, None, :, None] * _EYE[None, None, :, None, :]
        data = k.reshape(-1, size, size)
        if scale is not None:
            data *= scale[cells, None, None]
        local = dofs[:, cells].T
        rows = np.broadcast_to(local[:, :, None], data.shape)
        cols = np.broadcast_to(local[:, None, :], data.shape)
        blocks.append(
            sp.csr_matrix((data.ravel(), (rows.ravel(), cols.ravel())), shape=(total, total))
        )
        while len(blocks) > 1 and blocks[-1].nnz >= 0.5 * blocks[-2].nnz:
            last = blocks.pop()
            blocks[-1] = blocks[-1] + last
    while len(blocks) > 1:
        last = blocks.pop()
        blocks[-1] = blocks[-1] + last
    matrix = blocks[0].tocsr()
    matrix.sum_duplicates()
    return matrix


def clamped_dofs(model: ElasticModel, z: float = 0.0) -> np.ndarray:
    """Vector dofs of every node in the plane z (mm): the clamped base."""
    nodes = np.flatnonzero(np.abs(model.basis.doflocs[2] - z) < 1e-9)
    return (3 * nodes[:, None] + np.arange(3)).ravel()


@dataclass(frozen=True)
class Wrench:
    """A force and a moment (about `point`) in the mesh frame."""

    force: np.ndarray
    """(3,) N."""
    moment: np.ndarray
    """(3,) N·mm about `point`."""
    point: np.ndarray
    """(3,) mm."""

    def about(self, point: np.ndarray) -> np.ndarray:
        """(3,) moment about another point, N·mm."""
        return self.moment + np.cross(self.point - point, self.force)


def body_load(model: ElasticModel, cells: np.ndarray, wrench: Wrench) -> np.ndarray:
    """(3N,) load vector of a body force on `cells` whose resultant is `wrench`.

    The force density is rigid-body-like, f(x) = F / V + ω × (x - c) with c the centroid and
    ω = J⁻¹ M_c (J the polar/inertia tensor of the cells' volume): it loads the piece as
    inertia loads a rigid body, sums to the wrench exactly under the same quadrature, and
    puts no concentrated traction on any face.
    """
    basis = model.basis
    dx = basis.dx[cells]
    x = basis.mapping.F(basis.X, tind=cells)  # (3, C, Q)
    volume = dx.sum()
    centre = np.einsum("icq,cq->i", x, dx) / volume
    r = x - centre[:, None, None]
    inertia = np.einsum("cq,jcq,jcq->", dx, r, r) * _EYE - np.einsum("icq,jcq,cq->ij", r, r, dx)
    omega = np.linalg.solve(inertia, wrench.about(centre))
    density = wrench.force[:, None, None] / volume + np.cross(omega, r, axis=0)
    values = np.stack([np.asarray(b[0])[cells] for b in basis.basis])  # (n, C, Q)
    local = np.einsum("acq,icq,cq->aic", values, density, dx).reshape(3 * model.nodal, -1)
    load = np.zeros(3 * basis.N)
    np.add.at(load, element_dofs(basis)[:, cells], local)
    return load


@dataclass(frozen=True, eq=False)
class Solution:
    """Displacements of one or more load cases on a clamped model."""

    model: ElasticModel
    displacement: np.ndarray
    """(3N, L) mm, one column per load case."""
    factor_nnz: int
    """Non-zeros of the sparse LU factors (memory indicator; 0 for the iterative solve)."""
    method: str = "direct"
    """"direct" (SuperLU) or "iterative" (CG preconditioned by p-multigrid + AMG)."""
    iterations: int = 0
    """CG iterations of the slowest load case (0 for the direct solve)."""


DIRECT_MAX_UNKNOWNS = 150_000
"""`solve_elastic(method="auto")` factorises up to this many free unknowns and iterates
above (the LU fill of quadratic 3-D elements grows ~ n^1.5: ~1.9 GB and ~15 s at 100k
unknowns, the default hex mesh; ~7.4 GB at 265k, refinement 3). CG + p-multigrid/AMG needs
far less memory: ~40-50 iterations per load case on the as-cut tetrahedra (5 s for both
cases at 110k unknowns), but ~120 on the structured hexahedra (~1.5 min at 100k), so the
hexahedral default stays direct."""
DIRECT_FACTOR_BYTES = 1.9e9
"""Bytes of the LU factors of a 100k-unknown hexahedral model (the fill grows ~ n^1.4:
7.4 GB at 265k, refinement 3)."""
DIRECT_MEMORY_SHARE = 0.5
"""`auto` factorises a hexahedral model above DIRECT_MAX_UNKNOWNS while its estimated LU
factors take at most this share of the machine's memory: CG needs ~120 iterations there
(minutes where the factorisation takes ~40 s at 240k unknowns)."""


def direct_factor_bytes(unknowns: int) -> float:
    """Estimated bytes of the sparse LU factors of a hexahedral model of `unknowns`."""
    return DIRECT_FACTOR_BYTES * (unknowns / 1e5) ** 1.4


def physical_memory() -> float:
    """Bytes of memory of this machine (0 where the OS does not say: then `auto_method`
    never factorises above DIRECT_MAX_UNKNOWNS)."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):
        return 0.0


def auto_method(model: ElasticModel, unknowns: int) -> str:
    """ "direct" or "iterative" for `method="auto"` with `unknowns` free unknowns: direct up
    to DIRECT_MAX_UNKNOWNS; above, direct for hexahedra while the factors fit in
    DIRECT_MEMORY_SHARE of the memory (CG is slow on them), iterative otherwise."""
    if unknowns <= DIRECT_MAX_UNKNOWNS:
        return "direct"
    fits = direct_factor_bytes(unknowns) <= DIRECT_MEMORY_SHARE * physical_memory()
    return "direct" if isinstance(model.tube, HexMesh) and fits else "iterative"


CG_RTOL = 1e-10
"""Relative residual at which the preconditioned conjugate gradients stop."""
CG_ACCEPT = 1e-7
"""Largest true relative residual accepted after the iteration (rounding keeps it above
CG_RTOL: the stiffness of a notched tube has a condition number of ~1e8)."""
CG_MAXITER = 2000
"""Iteration limit of the conjugate gradients (raises `SolverError` when reached)."""
CG_CHECK_EVERY = 50
"""The true residual and energy are computed every this many iterations (one product)."""
CG_STALL = 500
"""Iterations without the true residual falling CG_STALL_FACTOR below its best so far
after which CG stops (a good AMG cycle gains ~10x per 20 iterations; CG on an indefinite
matrix wanders at a residual of ~1e2 for all its 2000 iterations)."""
CG_STALL_FACTOR = 10.0
CG_ENERGY_SLACK = 1e-8
"""Relative rise of the energy ½ xᵀKx - fᵀx that stops CG: for an SPD stiffness and an SPD
preconditioner it decreases at every iteration, so a rise means neither is SPD."""
METHODS = ("auto", "direct", "iterative")


def solve_clamped(model: ElasticModel, fixed: np.ndarray, loads: np.ndarray) -> Solution:
    """Displacements for loads (3N, L) with `fixed` dofs at zero: one sparse LU (SuperLU,
    minimum degree on AᵀA + A, symmetric mode: the stiffness is SPD), L back-substitutions."""
    free = np.setdiff1d(np.arange(model.dofs), fixed)
    reduced = model.stiffness[free][:, free].tocsc()
    _check_positive_diagonal(reduced)
    lu = spl.splu(
        reduced,
        permc_spec="MMD_AT_PLUS_A",
        diag_pivot_thresh=0.0,
        options={"SymmetricMode": True},
    )
    out = np.zeros((model.dofs, loads.shape[1]))
    out[free] = lu.solve(np.ascontiguousarray(loads[free]))
    return Solution(model, out, int(lu.L.nnz + lu.U.nnz))


def rigid_modes(points: np.ndarray) -> np.ndarray:
    """(3 N, 6) the rigid-body motions sampled at points (3, N) mm, interleaved like the
    dofs: three translations, then rotations about x, y and z (about the centroid)."""
    x = points - points.mean(axis=1, keepdims=True)
    count = x.shape[1]
    modes = np.zeros((count, 3, 6))
    modes[:, 0, 0] = modes[:, 1, 1] = modes[:, 2, 2] = 1.0
    modes[:, 1, 3], modes[:, 2, 3] = -x[2], x[1]  # e_x × r
    modes[:, 0, 4], modes[:, 2, 4] = x[2], -x[0]  # e_y × r
    modes[:, 0, 5], modes[:, 1, 5] = -x[1], x[0]  # e_z × r
    return modes.reshape(3 * count, 6)


class SolverError(RuntimeError):
    """The linear solver could not solve the FE system (str(): one line for the user, with
    what to try)."""


class _Diverged(Exception):
    """Raised from the CG callback when the iteration cannot converge (see `_Watch`)."""

    def __init__(self, relative: float, why: str) -> None:
        super().__init__(relative, why)
        self.relative, self.why = relative, why


class _Watch:
    """CG callback: counts iterations; every CG_CHECK_EVERY computes the true relative
    residual and the energy, and raises `_Diverged` when either is not finite, the energy
    rose (the system or the preconditioner is not SPD) or the residual stalled for
    CG_STALL iterations."""

    def __init__(self, matrix: sp.spmatrix, rhs: np.ndarray, scale: float) -> None:
        self.matrix, self.rhs, self.scale = matrix, rhs, scale
        self.count = 0
        self.energy = 0.0  # of x = 0
        self.best, self.best_at = 1.0, 0
        self.latest = np.zeros_like(rhs)
        """The last iterate (what a stop by `_Diverged` leaves; accepted when its true
        residual is within CG_ACCEPT)."""

    def __call__(self, x: np.ndarray) -> None:
        self.count += 1
        self.latest = x
        if self.count % CG_CHECK_EVERY:
            return
        product = self.matrix @ x
        relative = float(np.linalg.norm(self.rhs - product)) / self.scale
        energy = float(0.5 * (x @ product) - self.rhs @ x)
        if not (math.isfinite(relative) and math.isfinite(energy)):
            raise _Diverged(relative, "not finite")
        if energy > self.energy + CG_ENERGY_SLACK * abs(self.energy):
            raise _Diverged(relative, "the energy rose: the system is not positive definite")
        self.energy = energy
        if relative < self.best / CG_STALL_FACTOR:
            self.best, self.best_at = relative, self.count
        elif self.count - self.best_at >= CG_STALL:
            raise _Diverged(relative, f"stalled for {self.count - self.best_at} iterations")


def _check_positive_diagonal(matrix: sp.spmatrix) -> None:
    """SolverError unless every diagonal entry of the (clamped) stiffness is positive, as
    in any SPD matrix: a zero is an unconnected dof, a negative one an invalid element."""
    diagonal = matrix.diagonal()
    bad = np.flatnonzero(~(diagonal > 0.0))
    if len(bad):
        raise SolverError(
            f"stiffness is not positive definite: {len(bad)} of {len(diagonal)} diagonal "
            f"entries <= 0 (smallest {diagonal.min():.3g} N/mm); the mesh has invalid cells"
        )


def cg_cases(
    matrix: sp.spmatrix,
    loads: np.ndarray,
    preconditioner: spl.LinearOperator,
    rtol: float = CG_RTOL,
    what: str = "",
) -> tuple[np.ndarray, int]:
    """Preconditioned CG on an SPD `matrix` for each column of `loads` (n, L), watched by
    `_Watch`: (solutions (n, L), the slowest case's iterations). A case that cannot reach
    CG_ACCEPT is a one-line `SolverError` (`what` names the system in it)."""
    out = np.zeros((matrix.shape[0], loads.shape[1]))
    worst = 0
    for case in range(loads.shape[1]):
        rhs = np.ascontiguousarray(loads[:, case])
        scale = float(np.linalg.norm(rhs))
        if scale == 0.0:
            continue
        watch = _Watch(matrix, rhs, scale)
        try:
            x, _ = spl.cg(
                matrix, rhs, rtol=rtol, maxiter=CG_MAXITER, M=preconditioner, callback=watch
            )
            relative = float(np.linalg.norm(rhs - matrix @ x)) / scale
            why = ""
        except _Diverged as diverged:
            x = watch.latest
            relative, why = diverged.relative, f" ({diverged.why})"
        if not relative <= CG_ACCEPT:
            raise SolverError(
                f"CG + AMG did not converge{what}: relative residual {relative:.2e} after "
                f"{watch.count} iterations{why} (target {rtol:g}) on {len(rhs)} unknowns; a "
                "direct solve (--solver direct) needs more memory but does not iterate"
            )
        out[:, case] = x
        worst = max(worst, watch.count)
    return out, worst


def solve_iterative(
    model: ElasticModel, fixed: np.ndarray, loads: np.ndarray, rtol: float = CG_RTOL
) -> Solution:
    """Displacements for loads (3N, L) with `fixed` dofs at zero: conjugate gradients
    (scipy) preconditioned by a two-level p-multigrid cycle (`_multigrid.two_level`:
    Gauss-Seidel on the quadratic system, smoothed-aggregation AMG with the rigid-body
    near-null space on the linear vertex system), set up once for all load cases, each to
    the relative residual `rtol`. Memory ~ the matrix and a vertex hierarchy much smaller:
    no fill-in. `fixed` must hold whole nodes (all three components), as `clamped_dofs`.
    A stiffness that is not positive definite, or an iteration that cannot converge, is a
    `SolverError` (see `_Watch`)."""
    from notchtube.solvers.fea._multigrid import two_level

    fixed_nodes = np.unique(np.asarray(fixed) // 3)
    if len(fixed_nodes) * 3 != len(np.unique(fixed)):
        raise ValueError("fixed: the iterative solve needs whole nodes clamped (3 dofs each)")
    nodes = np.setdiff1d(np.arange(model.dofs // 3), fixed_nodes)
    free = (3 * nodes[:, None] + np.arange(3)).ravel()
    reduced = model.stiffness[free][:, free].tocsr()
    _check_positive_diagonal(reduced)
    preconditioner = two_level(reduced, model.basis, nodes, rigid_modes).operator()
    x, worst = cg_cases(reduced, loads[free], preconditioner, rtol)
    out = np.zeros((model.dofs, loads.shape[1]))
    out[free] = x
    return Solution(model, out, 0, "iterative", worst)


def solve_elastic(
    model: ElasticModel, fixed: np.ndarray, loads: np.ndarray, method: str = "auto"
) -> Solution:
    """`solve_clamped` (direct) or `solve_iterative` (CG + AMG): "auto" factorises up to
    DIRECT_MAX_UNKNOWNS free unknowns and iterates above (`auto_method`: hexahedra stay
    direct while the factors fit); "direct" / "iterative" force one."""
    if method not in METHODS:
        raise ValueError(f"method: {method!r} must be one of {METHODS}")
    if method == "auto":
        method = auto_method(model, model.dofs - len(fixed))
    if method == "direct":
        return solve_clamped(model, fixed, loads)
    return solve_iterative(model, fixed, loads)


def gradients(model: ElasticModel, u: np.ndarray, cells: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Displacement gradients (P, 3, 3) at reference points `ref` (3, P) of `cells` (P,);
    (L, P, 3, 3) for L displacement columns u (3N, L), the basis evaluated once."""
    mapping, element = model.basis.mapping, model.basis.elem
    x = ref[:, :, None]
    grads = np.stack(
        [element.gbasis(mapping, x, a, tind=cells)[0].grad[:, :, 0] for a in range(model.nodal)]
    )  # (n, 3, P)
    if u.ndim == 2:
        nodal = np.stack([model.cell_displacements(u[:, k], cells) for k in range(u.shape[1])])
        return np.einsum("lapc,adp->lpcd", nodal, grads)
    nodal = model.cell_displacements(u, cells)  # (n, P, 3)
    return np.einsum("apc,adp->pcd", nodal, grads)


def stress(model: ElasticModel, grad: np.ndarray) -> np.ndarray:
    """Cauchy stress (…, 3, 3) MPa from displacement gradients (…, 3, 3)."""
    lam, mu = lame_parameters(model.youngs_modulus, model.poisson_ratio)
    strain = 0.5 * (grad + np.swapaxes(grad, -1, -2))
    trace = np.trace(strain, axis1=-2, axis2=-1)[..., None, None]
    return 2.0 * mu * strain + lam * trace * _EYE


def von_mises(sigma: np.ndarray) -> np.ndarray:
    """Von Mises equivalent stress (…) MPa of stress tensors (…, 3, 3)."""
    dev = sigma - np.trace(sigma, axis1=-2, axis2=-1)[..., None, None] * _EYE / 3.0
    return np.sqrt(1.5 * np.einsum("...ij,...ij->...", dev, dev))


def cell_corner_von_mises(model: ElasticModel, u: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """(8, C) von Mises stress (MPa) at the 8 vertices of each cell (unaveraged)."""
    ref = np.repeat(_VERTICES, len(cells), axis=1)  # vertex-major, matching np.tile(cells, 8)
    grad = gradients(model, u, np.tile(cells, 8), ref)
    return von_mises(stress(model, grad)).reshape(8, len(cells))


@dataclass(frozen=True)
class RigidMotion:
    """Least-squares rigid motion u ≈ t + ω × (x - c) of a set of material points."""

    translation: np.ndarray
    """(3,) mm at the centroid c."""
    rotation: np.ndarray
    """(3,) rad, small-rotation vector ω."""
    centre: np.ndarray
    """(3,) mm, area-weighted centroid."""


def hex_tube(model: ElasticModel) -> HexMesh:
    """The model's structured hexahedral tube mesh (`build_mesh`); TypeError for an
    as-cut tetrahedral model, which has no grid planes or corner probes."""
    if not isinstance(model.tube, HexMesh):
        raise TypeError(
            "this needs the structured hexahedral mesh (build_mesh), not the as-cut one"
        )
    return model.tube


def rigid_transformation(points: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """(3 P, 6) map from the 6 dof q = [t, θ] (mm, rad) of `reference` (3,) to the
    interleaved displacements u = t + θ × (x - reference) of `points` (3, P) mm."""
    d = points - reference[:, None]
    count = points.shape[1]
    out = np.zeros((count, 3, 6))
    out[:, :, :3] = np.eye(3)
    out[:, 0, 4], out[:, 0, 5] = d[2], -d[1]
    out[:, 1, 3], out[:, 1, 5] = -d[2], d[0]
    out[:, 2, 3], out[:, 2, 4] = d[1], -d[0]
    return out.reshape(3 * count, 6)


def rigid_fit(points: np.ndarray, displacement: np.ndarray, weight: np.ndarray) -> RigidMotion:
    """Weighted least-squares rigid motion u ≈ t + ω × (x - c) of the displacements (3, P)
    mm at `points` (3, P) mm, weights (P,) (areas, mm²); c the weighted centroid."""
    centre = (points * weight).sum(axis=1) / weight.sum()
    sw = np.sqrt(weight)
    matrix = rigid_transformation(points, centre) * np.repeat(sw, 3)[:, None]
    rhs = (displacement.T * sw[:, None]).ravel()
    params = np.linalg.lstsq(matrix, rhs, rcond=None)[0]
    return RigidMotion(params[:3], params[3:], centre)


def face_fit(model: ElasticModel, u: np.ndarray, plane: int, side: int) -> RigidMotion:
    """Area-weighted rigid fit of the displacement over the grid plane `plane` (index into
    `tube.z`), on the cells just below (side -1) or above (side +1) it: a 3 x 3 Gauss rule on
    each cell face, exact area element from the quadratic geometry."""
    tube = hex_tube(model)
    layer = plane - 1 if side < 0 else plane
    cells = np.flatnonzero(tube.cells[2] == layer)
    g, w = np.polynomial.legendre.leggauss(3)
    a, b = np.meshgrid(0.5 * (g + 1.0), 0.5 * (g + 1.0), indexing="ij")
    ref = np.vstack([a.ravel(), b.ravel(), np.full(a.size, 1.0 if side < 0 else 0.0)])
    weight = np.outer(0.5 * w, 0.5 * w).ravel()
    mapping = model.basis.mapping
    x = mapping.F(ref, tind=cells)  # (3, C, Q)
    jac = mapping.DF(ref, tind=cells)  # (3, 3, C, Q)
    area = np.linalg.norm(np.cross(jac[:, 0], jac[:, 1], axis=0), axis=0) * weight
    values = np.array([model.basis.elem.lbasis(ref, k)[0] for k in range(model.nodal)])
    nodal = model.cell_displacements(u, cells)  # (n, C, 3)
    disp = np.einsum("aq,acd->dcq", values, nodal)
    return rigid_fit(x.reshape(3, -1), disp.reshape(3, -1), area.ravel())
