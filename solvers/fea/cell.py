"""Notch-cell characterisation: the 6 x 6 compliance and stress influence coefficients of one
notch between two half rings, with chain-consistent end conditions. Pure numpy/scipy/scikit-fem.

The cell of notch j (0-based) is the notch of width h_j with half a ring either side: the
proximal half u_{j-1}/2 and the distal half u_j/2 (u the design's spacing). The first and
the last notch take the same convention with the only ring they have: notch 0 uses u_0/2
on both sides (the real base is longer), the last notch u_{N-2}/2 on both. Reference
point p = (0, 0, L) on the axis in the distal face; generalised forces Q = [F, M] (N,
N·mm about p), generalised displacements q = [t, θ] (mm, rad) of p; C = dq/dQ.

End conditions (`ends`), all imposed exactly as multipoint constraints by elimination
(u = P v, stiffness Pᵀ K P, SuperLU; no penalty, no multipliers):
- "periodic" (default): every distal-face node follows its proximal partner (same r, φ)
  plus the rigid jump of p, u_B = u_A + T q. The faces warp and distort freely but alike:
  the cell of an infinite chain of equal cells, exact for axial force, bending and torsion
  (self-equilibrated on the cell). Shear's couple L e_z × F is reacted on the proximal face
  by the linear traction of the area-weighted rigid fit. q is gauge-free: the rigid fit of
  the distal face minus that of the proximal face, at p.
- "rigid": all proximal-face nodes fixed (rigid clamp), all distal-face nodes tied to p by
  a rigid-body constraint u = t + θ × (x - p). Restrains the rings' warping: correct in
  bending (the ring mid-plane of a chain is a mirror plane and stays plane) but 2.5-3x
  too stiff in torsion on D1, whose mid-ring planes warp (`chain_check`).
- "base" (notch 0 only): the cell next to the segment base. Proximal piece = the whole base
  (length base_length), its face z = 0 clamped (all nodes fixed, as `notchtube fea` clamps
  the segment); distal half ring u_0/2 ending in a ring mid-plane with its mirror-plane
  conditions (`MIRROR`, exact when the structure beyond is the cell's mirror image): the
  symmetric part of the load [F_z, M_x, M_y] sees u_z a rigid plane with the in-plane motion
  free, the antisymmetric part [F_x, F_y, M_z] a rigid in-plane motion with the warping u_z
  free. Two solves (one factorisation each), superposed. q = distal face's rigid fit at p.
- "tip": the cell next to a rigid part beyond its ring (the gripper). Proximal half ring
  u_{j-1}/2 from a ring mid-plane held with the mirror-plane conditions (u_z = 0, in-plane
  free for [F_z, M_x, M_y]; in-plane fixed, warping free for [F_x, F_y, M_z]); distal piece
  = the whole ring after the notch (the tip piece for the last notch) with its end face tied
  rigidly to p. q relative to the proximal face's rigid fit.
The mixed (per load part) conditions of "base" and "tip" are exact for bending and
torsion; the shear / bending couplings C[0, 4], C[1, 3] come from two differently
constrained solves, are not reciprocal (Maxwell-Betti) and are reported symmetrised.
A chain (`chain_check`, "chain") is base cell + periodic cells + tip cell.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from notchtube.solvers.design import Design, DesignError
from notchtube.solvers.fea._probes import hot_spot, plane_cell
from notchtube.solvers.fea._tie import EVERY, tied_solve
from notchtube.solvers.fea.elastic import (
    ElasticModel,
    assemble,
    face_fit,
    gradients,
    hex_tube,
    rigid_transformation,
    stress,
)
from notchtube.solvers.fea.mesh import DEFAULT_REFINEMENT, Divisions, HexMesh, build_mesh
from notchtube.solvers.fea.verify import (
    CORNER_INSET,
    HOT_SPOT,
    _corner_beams,
    _edge_stress,
    _probes,
)
from notchtube.solvers.sections import tube_second_moment
from notchtube.solvers.stress import CORNERS, FACES, torsion_model

CELL_REFINEMENT = DEFAULT_REFINEMENT
"""Default mesh level of a cell (D1: ~1000 cells, ~34 000 unknowns, a few seconds)."""
LOADS = ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")
"""Generalised forces (N, N·mm) at the reference point, in the order of C's columns."""
MOTIONS = ("u_x", "u_y", "u_z", "theta_x", "theta_y", "theta_z")
"""Generalised displacements (mm, rad) of the reference point, in the order of C's rows."""
VOIGT = ("xx", "yy", "zz", "yz", "xz", "xy")
"""Stress components of the mid-plane influence coefficients."""
ENDS = ("periodic", "rigid", "base", "tip")
"""End conditions of a cell (module docstring)."""
END_TEXT = {
    "periodic": "distal face = proximal face + rigid jump q of the reference point (0, 0, L) "
    "(periodic tie, faces warp freely and alike); q measured between the faces' rigid fits",
    "rigid": "proximal face clamped (all nodes fixed); distal face tied rigidly (multipoint "
    "constraint u = T q) to the reference point (0, 0, L)",
    "base": "whole base piece, its proximal face z = 0 clamped (all nodes fixed, the segment "
    "base); distal face = ring mid-plane with mirror-plane conditions (F_z, M_x, M_y: u_z a "
    "rigid plane, in-plane free; F_x, F_y, M_z: in-plane rigid, warping free); q the distal "
    "face's rigid fit at (0, 0, L)",
    "tip": "proximal face = ring mid-plane held with mirror-plane conditions (F_z, M_x, M_y: "
    "u_z = 0, in-plane free; F_x, F_y, M_z: in-plane fixed, warping free); whole tip piece, "
    "its distal face tied rigidly to the reference point (0, 0, L) (the gripper); q relative "
    "to the proximal face's rigid fit",
}


# ----------------------------------------------------------------------------------------
# Rigid couplings on a tube mesh
# ----------------------------------------------------------------------------------------


def _refinement_json(refinement: int | Divisions) -> int | dict[str, Any]:
    """A refinement level, or the divisions of an explicit mesh, for JSON."""
    return refinement if isinstance(refinement, int) else vars(refinement)


@dataclass(frozen=True, eq=False)
class CoupledSolution:
    """Displacements of load cases applied through a rigid coupling."""

    generalised: np.ndarray
    """(6, L) mm, rad: q of the reference point per load case."""
    displacement: np.ndarray
    """(3N, L) mm, full nodal displacement field per load case."""
    reference: np.ndarray
    """(3,) mm, the reference point."""
    factor_nnz: int
    """Non-zeros of the sparse LU factors."""


def solve_coupled(
    model: ElasticModel,
    loads: np.ndarray,
    clamp_z: float = 0.0,
    free_z: float | None = None,
    nodal: np.ndarray | None = None,
) -> CoupledSolution:
    """Clamp every node of the plane z = `clamp_z`, tie every node of the plane z = `free_z`
    (default the model's distal end) rigidly to the reference point (0, 0, free_z) and apply
    the generalised forces `loads` (6, L) [F (N), M (N·mm) about that point] to it.

    The tie is the exact multipoint constraint u_face = T q (`rigid_transformation`): the
    reduced stiffness is Pᵀ K P with P the sparse map from the kept dofs and q to all dofs,
    factorised once by SuperLU (symmetric mode, as `elastic.solve_clamped`). `nodal`
    (3N, L): loads on the other nodes as well (N).
    """
    z = model.basis.doflocs[2]
    top = model.tube.length if free_z is None else float(free_z)
    clamped = np.flatnonzero(np.abs(z - clamp_z) < 1e-9)
    tied = np.flatnonzero(np.abs(z - top) < 1e-9)
    if len(clamped) == 0 or len(tied) == 0:
        raise ValueError(f"no nodes in the planes z = {clamp_z:g} / {top:g} mm")
    reference = np.array([0.0, 0.0, top])
    fixed = (3 * clamped[:, None] + np.arange(3)).ravel()
    u, rigid, nnz = tied_solve(model, fixed, tied, (0, 1, 2), EVERY, reference, loads, nodal)
    return CoupledSolution(generalised=rigid, displacement=u, reference=reference, factor_nnz=nnz)


def _face_quadrature(model: ElasticModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Face z = 0 seen from the cells above it, with `elastic.face_fit`'s 3 x 3 Gauss rule:
    element node indices (n, C), basis values x area weights (n, C, Q) and points (3, C, Q)."""
    tube = hex_tube(model)
    cells = np.flatnonzero(tube.cells[2] == 0)
    g, w = np.polynomial.legendre.leggauss(3)
    a, b = np.meshgrid(0.5 * (g + 1.0), 0.5 * (g + 1.0), indexing="ij")
    ref = np.vstack([a.ravel(), b.ravel(), np.zeros(a.size)])
    weight = np.outer(0.5 * w, 0.5 * w).ravel()
    mapping = model.basis.mapping
    x = mapping.F(ref, tind=cells)
    jac = mapping.DF(ref, tind=cells)
    area = np.linalg.norm(np.cross(jac[:, 0], jac[:, 1], axis=0), axis=0) * weight  # (C, Q)
    values = np.array([model.basis.elem.lbasis(ref, k)[0] for k in range(model.nodal)])
    return model.basis.element_dofs[:, cells], values[:, None, :] * area[None], x


def face_couple(model: ElasticModel, moment: np.ndarray) -> np.ndarray:
    """(3N,) consistent nodal loads on the face z = 0 of the traction m × (x - c) (c the
    face centroid, m = J⁻¹ moment, J the face's polar inertia tensor): no net force, the
    given moment (N·mm), and the transpose of `elastic.face_fit`'s rotation rows."""
    nodes, weighted, x = _face_quadrature(model)
    area = weighted.sum(axis=0)  # (C, Q): the basis is a partition of unity
    centre = np.einsum("icq,cq->i", x, area) / area.sum()
    r = x - centre[:, None, None]
    inertia = np.einsum("cq,jcq,jcq->", area, r, r) * np.eye(3) - np.einsum(
        "icq,jcq,cq->ij", r, r, area
    )
    density = np.cross(np.linalg.solve(inertia, moment), r, axis=0)  # (3, C, Q)
    local = np.einsum("acq,icq->aci", weighted, density)
    load = np.zeros((model.basis.N, 3))
    np.add.at(load, nodes, local)
    return load.ravel()


@dataclass(frozen=True, eq=False)
class PeriodicSolution:
    """Load cases on a cell with periodic end faces (`solve_periodic`)."""

    generalised: np.ndarray
    """(6, L) mm, rad: rigid motion of the distal face's fit relative to the proximal
    face's fit, at the reference point (0, 0, L)."""
    displacement: np.ndarray
    """(3N, L) mm, one gauge of the field (defined up to a rigid motion)."""
    jump: np.ndarray
    """(6, L): q, the rigid jump u(x, y, L) - u(x, y, 0) about the reference point."""


def solve_periodic(model: ElasticModel, loads: np.ndarray) -> PeriodicSolution:
    """Cell with periodic ends: every node of the distal face z = L follows its partner
    (same r, φ) of the proximal face z = 0 plus a rigid jump, u_B = u_A + T q (exact
    multipoint constraint, q the 6 dof of the reference point (0, 0, L)); the generalised
    forces `loads` (6, L) [F, M about that point] act on q. The faces warp and distort
    freely but identically: the response of a cell inside an infinite chain of equal cells.

    Axial force, bending and torsion are self-equilibrated on a periodic cell (the tie
    carries equal and opposite tractions). A shear force F is not: its couple L e_z × F is
    reacted on the proximal face by the linear traction of `face_couple` (the transpose of
    the area-weighted rigid fit), so the result equals the cell with that face's rigid fit
    held at zero. The rigid-body modes are removed by a statically determinate gauge (no
    reactions for a self-equilibrated load) and the reported motion is gauge-free: the
    distal face's rigid fit minus the proximal face's, q - [ω_A × L e_z, 0].
    """
    tube = hex_tube(model)
    z = model.basis.doflocs[2]
    length = tube.length
    face_a = np.flatnonzero(np.abs(z) < 1e-9)
    face_b = np.flatnonzero(np.abs(z - length) < 1e-9)
    key_a = {(int(tube.grid[0, n]), int(tube.grid[1, n])): int(n) for n in face_a}
    partner = np.array([key_a[(int(tube.grid[0, n]), int(tube.grid[1, n]))] for n in face_b])
    reference = np.array([0.0, 0.0, length])
    nodes = model.basis.N
    column = -np.ones(nodes, dtype=int)
    kept = np.setdiff1d(np.arange(nodes), face_b)
    column[kept] = np.arange(len(kept))
    n_kept = 3 * len(kept)
    comp = np.arange(3)
    kept_dofs = (3 * kept[:, None] + comp).ravel()
    b_dofs = (3 * face_b[:, None] + comp).ravel()
    b_cols = (3 * column[partner][:, None] + comp).ravel()
    transform = rigid_transformation(model.basis.doflocs[:, face_b], reference)
    rows = np.concatenate([kept_dofs, b_dofs, np.repeat(b_dofs, 6)])
    cols = np.concatenate([np.arange(n_kept), b_cols, n_kept + np.tile(np.arange(6), len(b_dofs))])
    vals = np.concatenate([np.ones(n_kept + len(b_dofs)), transform.ravel()])
    keep = vals != 0.0
    p = sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(model.dofs, n_kept + 6))
    reduced = p.T @ model.stiffness @ p
    rhs = np.zeros((n_kept + 6, loads.shape[1]))
    rhs[n_kept:] = loads
    for k in range(loads.shape[1]):
        couple = -length * np.cross([0.0, 0.0, 1.0], loads[:3, k])
        if np.any(couple):
            rhs[:n_kept, k] = face_couple(model, couple)[kept_dofs]
    # gauge: q_x = q_y = 0 (rotations about x, y), one node fixed, one more u_x (about z)
    xy = model.basis.doflocs[:2, face_a]
    a = int(face_a[np.argmax(xy[0])])
    b = int(face_a[np.argmax(xy[1])])
    fixed = np.array([n_kept, n_kept + 1, *(3 * column[a] + comp), 3 * column[b]])
    free = np.setdiff1d(np.arange(n_kept + 6), fixed)
    lu = spl.splu(
        reduced[free][:, free].tocsc(),
        permc_spec="MMD_AT_PLUS_A",
        diag_pivot_thresh=0.0,
        options={"SymmetricMode": True},
    )
    v = np.zeros_like(rhs)
    v[free] = lu.solve(rhs[free])
    u = p @ v
    q = v[n_kept:]
    out = q.copy()
    for k in range(loads.shape[1]):
        omega = face_fit(model, u[:, k], 0, +1).rotation
        out[:3, k] -= length * np.cross(omega, [0.0, 0.0, 1.0])
    return PeriodicSolution(generalised=out, displacement=u, jump=q)


MIRROR = (((2, 3, 4), (2,)), ((0, 1, 5), (0, 1)))
"""Mirror-plane conditions of a ring mid-plane, per part of the generalised force: (the
rigid-motion columns of q, the displacement components tied to them). Symmetric part
[F_z, M_x, M_y]: u_z a rigid plane (u_z, θ_x, θ_y), in-plane free; antisymmetric part
[F_x, F_y, M_z]: in-plane motion rigid (u_x, u_y, θ_z), warping u_z free."""


def _fit_at(
    model: ElasticModel, u: np.ndarray, plane: int, side: int, point: np.ndarray
) -> np.ndarray:
    """(6,) [t (mm) at `point`, θ (rad)] of the area-weighted rigid fit of `u` on a plane."""
    fit = face_fit(model, u, plane, side)
    return np.concatenate(
        [fit.translation + np.cross(fit.rotation, point - fit.centre), fit.rotation]
    )


@dataclass(frozen=True, eq=False)
class MirrorSolution:
    """Load cases on a base or tip cell (`solve_base`, `solve_tip`)."""

    generalised: np.ndarray
    """(6, L) mm, rad: rigid fit of the distal face at the reference point (0, 0, L),
    relative to the proximal face's rigid fit (zero for the clamped base)."""
    displacement: np.ndarray
    """(3N, L) mm, the superposed symmetric and antisymmetric solutions."""


def solve_base(model: ElasticModel, loads: np.ndarray) -> MirrorSolution:
    """Base cell: every node of the proximal face z = 0 fixed (the segment's clamped base, as
    `notchtube fea` holds it); the distal face z = L is a ring mid-plane with its mirror-
    plane conditions (`MIRROR`): the symmetric part of the generalised force `loads` (6, L)
    [F_z, M_x, M_y] acts on a rigid-plane u_z with the in-plane motion free, the
    antisymmetric part [F_x, F_y, M_z] on a rigid in-plane motion with the warping u_z free
    (two exact multipoint-constraint solves, superposed). Exact when the structure beyond
    the plane is the mirror image of the cell; the next notch is, to the ring's decay."""
    z = model.basis.doflocs[2]
    length = model.tube.length
    fixed = np.flatnonzero(np.abs(z) < 1e-9)
    face = np.flatnonzero(np.abs(z - length) < 1e-9)
    reference = np.array([0.0, 0.0, length])
    fixed_dofs = (3 * fixed[:, None] + np.arange(3)).ravel()
    u = np.zeros((model.dofs, loads.shape[1]))
    for columns, components in MIRROR:
        u += tied_solve(
            model, fixed_dofs, face, components, columns, reference, loads[list(columns)]
        )[0]
    plane = len(hex_tube(model).z) - 1
    q = np.column_stack([_fit_at(model, u[:, k], plane, -1, reference) for k in range(u.shape[1])])
    return MirrorSolution(generalised=q, displacement=u)


def solve_tip(model: ElasticModel, loads: np.ndarray) -> MirrorSolution:
    """Tip cell: the proximal face z = 0 is a ring mid-plane held with its mirror-plane
    conditions (`MIRROR`: u_z = 0 with the in-plane motion free for the symmetric part of
    the load, in-plane motion zero with the warping free for the antisymmetric part); every
    node of the distal face z = L is tied rigidly to the reference point (0, 0, L) (the
    gripper), where the generalised forces `loads` (6, L) act. The shear force's couple
    L e_z × F, which the antisymmetric condition cannot react, is reacted on the proximal
    face by `face_couple`'s linear traction, as in `solve_periodic`; the rigid modes left
    free by each condition are gauged at the reference point (the load does no work on
    them). q is relative to the proximal face's rigid fit."""
    z = model.basis.doflocs[2]
    length = model.tube.length
    face_a = np.flatnonzero(np.abs(z) < 1e-9)
    face_b = np.flatnonzero(np.abs(z - length) < 1e-9)
    reference = np.array([0.0, 0.0, length])
    u = np.zeros((model.dofs, loads.shape[1]))
    for columns, components in MIRROR:
        other = tuple(c for c in EVERY if c not in columns)
        part = np.zeros_like(loads)
        part[list(columns)] = loads[list(columns)]
        nodal = np.zeros((model.dofs, loads.shape[1]))
        for k in range(loads.shape[1]):
            couple = -length * np.cross([0.0, 0.0, 1.0], part[:3, k])
            if np.any(couple):
                nodal[:, k] = face_couple(model, couple)
        fixed = (3 * face_a[:, None] + np.asarray(components)).ravel()
        u += tied_solve(
            model, fixed, face_b, (0, 1, 2), EVERY, reference, part, nodal, gauge=other
        )[0]
    plane = len(hex_tube(model).z) - 1
    q = np.column_stack(
        [
            _fit_at(model, u[:, k], plane, -1, reference)
            - _fit_at(model, u[:, k], 0, +1, reference)
            for k in range(u.shape[1])
        ]
    )
    return MirrorSolution(generalised=q, displacement=u)


# ----------------------------------------------------------------------------------------
# Closed forms: beam theory and the analytic notch
# ----------------------------------------------------------------------------------------


def timoshenko_shear_factor(outer_radius: float, inner_radius: float, poisson: float) -> float:
    """Cowper's shear coefficient κ of a hollow circular section (m = r_i / r_o)."""
    m2 = (inner_radius / outer_radius) ** 2
    nu = poisson
    return (
        6.0
        * (1.0 + nu)
        * (1.0 + m2) ** 2
        / ((7.0 + 6.0 * nu) * (1.0 + m2) ** 2 + (20.0 + 12.0 * nu) * m2)
    )


def beam_compliance(
    length: float,
    youngs: float,
    shear: float,
    area: float,
    i_x: float,
    i_y: float,
    torsion: float,
    shear_factor: float,
) -> np.ndarray:
    """(6, 6) Timoshenko cantilever compliance of a straight prismatic beam along z (mm,
    MPa, mm², mm⁴, -) clamped at z = 0, at the reference point on the axis at z = length,
    in the order [F_x, F_y, F_z, M_x, M_y, M_z] -> [u_x, u_y, u_z, θ_x, θ_y, θ_z]."""
    c = np.zeros((6, 6))
    shear_term = length / (shear_factor * shear * area)
    c[0, 0] = length**3 / (3.0 * youngs * i_y) + shear_term
    c[1, 1] = length**3 / (3.0 * youngs * i_x) + shear_term
    c[2, 2] = length / (youngs * area)
    c[3, 3] = length / (youngs * i_x)
    c[4, 4] = length / (youngs * i_y)
    c[5, 5] = length / (shear * torsion)
    c[0, 4] = c[4, 0] = length**2 / (2.0 * youngs * i_y)  # F_x -> θ_y, M_y -> u_x
    c[1, 3] = c[3, 1] = -(length**2) / (2.0 * youngs * i_x)  # F_y -> -θ_x
    return c


def tube_compliance(design: Design, length: float) -> np.ndarray:
    """(6, 6) beam compliance of a length (mm) of the design's uncut tube."""
    r_o, r_i = design.tube.outer_radius, design.tube.inner_radius
    m = design.material
    inertia = tube_second_moment(r_o, r_i)
    return beam_compliance(
        length,
        m.youngs_modulus,
        m.shear_modulus,
        math.pi * (r_o**2 - r_i**2),
        inertia,
        inertia,
        2.0 * inertia,
        timoshenko_shear_factor(r_o, r_i, m.poisson_ratio),
    )


def transport(compliance: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """Compliance (6, 6) at a point moved to a point `offset` (3,) mm further on, by rigid
    links: Bᵀ C B with B = [[I, 0], [[d]×, I]] (M_there = M_here + d × F, and the far
    point moves by t + θ × d)."""
    d = np.asarray(offset, dtype=float)
    cross = np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])
    b = np.eye(6)
    b[3:, :3] = cross
    return b.T @ compliance @ b


def chain(pieces: list[tuple[np.ndarray, float]], tip: float) -> np.ndarray:
    """Serial composition of (compliance, z of its reference point mm) pieces, each clamped
    to the one before, transported to the axis point at z = `tip`: Σ Bᵢᵀ Cᵢ Bᵢ."""
    return sum(
        (transport(c, np.array([0.0, 0.0, tip - z])) for c, z in pieces), start=np.zeros((6, 6))
    )


def lateral_shear(
    compliance: np.ndarray, rings: tuple[float, float], width: float, rigidity: float
) -> float:
    """mm/N, the lateral compliance under F_y of a cell that the live model's transverse
    bending and twist leave out. The Schur complement C_yy - C_yθ C_θθ⁻¹ C_θy (θ = [θ_x,
    θ_z]) of the cell's (6, 6) `compliance` is its lateral motion under F_y with θ_x and θ_z
    held: it does not depend on the reference point where F_y acts (off the shear centre
    of a unilateral spine F_y also twists the cell, which the model's torque about the
    shear centre holds), only on how the bending compliance is spread along the cell. The
    same of the live model's cell is subtracted: Euler-Bernoulli ring pieces `rings` (proximal, distal
    mm; 1 / `rigidity` rad/(N·mm) per mm, E I of the tube) either side of a notch of
    `width` mm whose bending compliance C_θθ - rings is a hinge at mid-notch (what
    `solvers.stress` integrates). What is left: the notch beams' bending about their own
    weak axis between elastic rings, the rings' ovalisation under the beams' radial
    forces, the shear of every piece and the notch's own h³ / (12 E I_x)."""
    proximal, distal = rings
    length = proximal + width + distal
    hinge = compliance[3, 3] - (proximal + distal) / rigidity

    def moment(p: int) -> float:  # ∫ w (L - z)^p dz, w the bending compliance per mm
        def ring(z0: float, z1: float) -> float:
            return ((length - z0) ** (p + 1) - (length - z1) ** (p + 1)) / ((p + 1) * rigidity)

        return (
            ring(0.0, proximal)
            + ring(proximal + width, length)
            + hinge * (distal + 0.5 * width) ** p
        )

    model = moment(2) - moment(1) ** 2 / moment(0)
    held = [3, 5]
    coupling = compliance[1, held]
    cell = compliance[1, 1] - coupling @ np.linalg.solve(compliance[np.ix_(held, held)], coupling)
    return float(cell - model)


def analytic_notch(design: Design, notch: int) -> dict[str, float]:
    """The analytic model's compliances of notch `notch` alone (Euler-Bernoulli beams between
    rigid rings, docs/model.md §2/§5/§7): rad/(N·mm) and mm/N."""
    from notchtube.solvers.bending import segment_model

    section = segment_model(design).sections[notch]
    h = design.notches.widths[notch]
    m = design.material
    tors = torsion_model(section, h, m.youngs_modulus, m.shear_modulus)
    return {
        "theta_y_per_m_y": h / (m.youngs_modulus * section.i_bend),
        "theta_x_per_m_x": h / (m.youngs_modulus * section.i_transverse),
        "theta_z_per_m_z": 1.0 / tors.stiffness,
        "u_z_per_f_z": h / (m.youngs_modulus * section.area),
    }


# ----------------------------------------------------------------------------------------
# The cell
# ----------------------------------------------------------------------------------------


def ring_halves(design: Design, notch: int, ends: str = "periodic") -> tuple[float, float]:
    """mm, (proximal, distal) ring lengths of the cell of notch `notch`: half the spacing
    either side; the first / last notch use the half of their only ring on both sides. A
    "base" cell (notch 0) takes the whole base proximally, a "tip" cell (the last notch) the
    whole tip piece distally."""
    n = design.notches
    if ends == "base" and notch != 0:
        raise ValueError(f"notch: a base cell is the cell of notch 0 (got {notch!r})")
    if isinstance(notch, bool) or not isinstance(notch, int) or not 0 <= notch < n.count:
        raise ValueError(f"notch: {notch!r} must be a whole number in [0, {n.count - 1}]")
    if n.count == 1:
        raise ValueError("a cell needs a ring between notches: the design has one notch")
    spacing = n.spacings
    before = spacing[notch - 1] if notch > 0 else spacing[0]
    after = spacing[notch] if notch < n.count - 1 else spacing[-1]
    if ends == "base":
        return n.base_length, 0.5 * after
    if ends == "tip":
        return 0.5 * before, spacing[notch] if notch < n.count - 1 else n.tip_length
    return 0.5 * before, 0.5 * after


def ring_pieces_twist(design: Design, kinds: list[str]) -> np.ndarray:
    """(K,) rad per N·mm: the twist compliance of the uncut ring pieces inside the cells
    `kinds` of the K most proximal notches (their `ring_halves` as a plain tube, G 2I), what
    a cell's or a chain's FE twist holds besides the notch's."""
    tube = design.material.shear_modulus * 2.0 * design.tube.second_moment
    return np.array([sum(ring_halves(design, j, kind)) for j, kind in enumerate(kinds)]) / tube


def cell_design(design: Design, notch: int, ends: str = "periodic") -> Design:
    """A one-notch design whose base and tip are the cell's ring pieces (mesh input)."""
    n = design.notches
    before, after = ring_halves(design, notch, ends)
    return design.with_values(
        {
            "notches.count": 1,
            "notches.depth": n.depths[notch],
            "notches.width": n.widths[notch],
            "notches.spacing": 2.0 * after,
            "notches.rest_angle": 0.0,
            "notches.base_length": before,
            "notches.tip_length": after,
        }
    )


@dataclass(frozen=True, eq=False)
class CellResult:
    """Compliance and stress influence coefficients of one notch cell (`characterise_cell`).

    Frame: the design's (z tube axis, the cell's proximal face at z = 0, bending towards +x,
    bilateral beams on ±y). Loads are the generalised forces [F_x, F_y, F_z, M_x, M_y, M_z]
    (N, N·mm) at the reference point (0, 0, L) of the distal face, which is held by the
    end conditions `ends` (module docstring, `END_TEXT`).
    """

    design: str
    notch: int
    """0-based notch index in the design."""
    refinement: int | Divisions
    ends: str
    """"periodic" or "rigid" (see the module docstring)."""
    rings: tuple[float, float]
    """mm, (proximal, distal) ring pieces: half rings, the whole base ("base") or the whole
    following ring / tip piece ("tip")."""
    width: float
    """h, mm."""
    length: float
    """mm, cell length (reference point at (0, 0, length))."""
    compliance: np.ndarray
    """(6, 6) [u (mm), θ (rad)] per [F (N), M (N·mm)]: mm/N, 1/N, rad/N, rad/(N·mm)."""
    analytic: dict[str, float]
    """`analytic_notch`: the analytic model's notch compliances (notch only, rigid rings)."""
    corner_labels: tuple[str, ...]
    """"A +y proximal", ...: the stress check's corners of both faces (verify's order)."""
    corner_points: np.ndarray
    """(P, 3) mm, corner edges at the faces (cell frame)."""
    corner_normal: np.ndarray
    """(P, 6) MPa per unit load: structural σ_zz on each corner edge (sampled at HOT_SPOT h
    from the face and extrapolated to it, as `notchtube fea`), signed; on the edge both cut
    surfaces are free, so σ_zz is the whole stress there and von Mises = |σ_zz|."""
    corner_inset: np.ndarray
    """(P, 6) MPa per unit load: σ_zz on the edge CORNER_INSET h inside the face."""
    midplane_labels: tuple[str, ...]
    """"+y middle", ...: the beam mid-planes (x = 0 of a bilateral beam, y = 0 of a spine)."""
    midplane_points: np.ndarray
    """(M, 3) mm, at the mid-wall radius and the notch middle."""
    midplane_stress: np.ndarray
    """(M, 6, 6) MPa per unit load: [point, load, VOIGT component] of the full stress."""
    elements: int
    dofs: int
    solve_s: float
    """s, wall time (mesh, assembly, factorisation, post-processing)."""
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def stiffness(self) -> np.ndarray:
        """(6, 6) inverse of the compliance."""
        return np.linalg.inv(self.compliance)

    def governing(self) -> list[tuple[str, int, float]]:
        """Per load: (load, corner index, σ_zz per unit load MPa) of the largest |σ_zz|."""
        out = []
        for k, name in enumerate(LOADS):
            i = int(np.argmax(np.abs(self.corner_normal[:, k])))
            out.append((name, i, float(self.corner_normal[i, k])))
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe keys (finite floats only)."""
        c = self.compliance
        return {
            "design": self.design,
            "notch": self.notch + 1,
            "refinement": _refinement_json(self.refinement),
            "ends": self.ends,
            "end_conditions": END_TEXT[self.ends],
            "ring_halves_mm": list(self.rings),
            "width_mm": self.width,
            "length_mm": self.length,
            "reference_point_mm": [0.0, 0.0, self.length],
            "loads": list(LOADS),
            "motions": list(MOTIONS),
            "units": "compliance: [mm, rad] per [N, N·mm]; stress: MPa per unit load",
            "compliance": c.tolist(),
            "analytic_notch": dict(self.analytic),
            "ratio_to_analytic": {
                "theta_y_per_m_y": float(c[4, 4] / self.analytic["theta_y_per_m_y"]),
                "theta_x_per_m_x": float(c[3, 3] / self.analytic["theta_x_per_m_x"]),
                "theta_z_per_m_z": float(c[5, 5] / self.analytic["theta_z_per_m_z"]),
                "u_z_per_f_z": float(c[2, 2] / self.analytic["u_z_per_f_z"]),
            },
            "corners": [
                {
                    "label": label,
                    "point_mm": self.corner_points[i].tolist(),
                    "sigma_zz_per_load_mpa": self.corner_normal[i].tolist(),
                    "sigma_zz_inset_per_load_mpa": self.corner_inset[i].tolist(),
                }
                for i, label in enumerate(self.corner_labels)
            ],
            "hot_spot_fractions_of_h": list(HOT_SPOT),
            "corner_inset_fraction_of_h": CORNER_INSET,
            "midplanes": [
                {
                    "label": label,
                    "point_mm": self.midplane_points[i].tolist(),
                    "components": list(VOIGT),
                    "stress_per_load_mpa": self.midplane_stress[i].tolist(),
                }
                for i, label in enumerate(self.midplane_labels)
            ],
            "elements": self.elements,
            "dofs": self.dofs,
            "solve_s": self.solve_s,
            "timings_s": dict(self.timings),
        }


def _midplane_probes(tube: HexMesh, notch: int) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Cells, reference coordinates (3, M) and labels of the beam mid-plane points at the
    mid-wall radius and the notch middle."""
    part = tube.parts[tube.notch_part(notch)]
    section = tube.sections[notch]
    if section.pattern == "bilateral":
        spots = [("+y middle", 0.5 * math.pi), ("-y middle", 1.5 * math.pi)]
    else:
        spots = [("spine middle", math.pi)]
    n_r = len(tube.radii) - 1
    r_mid = 0.5 * (tube.radii[0] + tube.radii[-1])
    i = min(int(np.searchsorted(tube.radii, r_mid, side="right") - 1), n_r - 1)
    xi = (r_mid - tube.radii[i]) / (tube.radii[i + 1] - tube.radii[i])
    s = 2 * i + round(2.0 * xi)
    z = 0.5 * (part.z0 + part.z1)
    k, zeta = plane_cell(tube, z, part.k0, part.k1)
    lookup = -np.ones((n_r, tube.phi.shape[0] - 1, len(tube.z) - 1), dtype=int)
    lookup[tuple(tube.cells)] = np.arange(tube.elements)
    labels, cells, refs = [], [], []
    for label, angle in spots:
        lo, hi = tube.phi[:-1, s], tube.phi[1:, s]
        offset = (angle - lo + 1e-12) % (2.0 * math.pi) - 1e-12
        j = int(np.flatnonzero((offset <= hi - lo + 1e-12) & (lookup[i, :, k] >= 0))[0])
        labels.append(label)
        cells.append(lookup[i, j, k])
        refs.append((xi, float(np.clip(offset[j] / (hi[j] - lo[j]), 0.0, 1.0)), zeta))
    return labels, np.array(cells), np.array(refs).T


def characterise_cell(
    design: Design,
    notch: int = 0,
    refinement: int | Divisions | None = None,
    ends: str = "periodic",
) -> CellResult:
    """Linear-elastic (E₁, ν) FEA of the cell of notch `notch` (0-based; see the module
    docstring for the cell and its end conditions) at mesh level `refinement` (default
    CELL_REFINEMENT): the 6 x 6 compliance at the distal reference point and the stress per
    unit load at the notch's corner edges and beam mid-planes. `ends`: "periodic" (interior
    cell), "rigid", "base" (notch 0 with the whole clamped base) or "tip" (the whole ring
    after the notch, tied rigidly at its end). Six load cases on one factorisation (two for
    "base" / "tip"). Pure function of its arguments (safe in threads / worker processes).
    """
    if ends not in ENDS:
        raise ValueError(f"ends: {ends!r} must be one of {', '.join(ENDS)}")
    start = time.perf_counter()
    level = CELL_REFINEMENT if refinement is None else refinement
    timings: dict[str, float] = {}

    def stage(name: str) -> None:
        timings[name] = time.perf_counter() - start - sum(timings.values())

    rings = ring_halves(design, notch, ends)
    tube = build_mesh(cell_design(design, notch, ends), 1, level)
    material = design.material
    model = assemble(tube, material.youngs_modulus, material.poisson_ratio)
    stage("mesh_assemble")
    solution: PeriodicSolution | CoupledSolution | MirrorSolution
    if ends == "periodic":
        solution = solve_periodic(model, np.eye(6))
    elif ends == "rigid":
        solution = solve_coupled(model, np.eye(6))
    elif ends == "base":
        solution = solve_base(model, np.eye(6))
    else:
        solution = solve_tip(model, np.eye(6))
    stage("solve")
    c = solution.generalised
    compliance = 0.5 * (c + c.T)
    width = design.notches.widths[notch]
    u = solution.displacement
    probe = _probes(tube, 0, CORNER_INSET * width)
    inset = _edge_stress(model, u, probe)
    corner = hot_spot(model, u, 0, width, sides=False)
    beams = _corner_beams(tube.sections[0].pattern)
    count = len(beams)
    labels = tuple(
        f"{CORNERS[i % len(CORNERS)]} {beams[i % count]} {FACES[i // count]}"
        for i in range(2 * count)
    )
    part = tube.parts[tube.notch_part(0)]
    z_face = np.where(np.arange(2 * count) < count, part.z0, part.z1)
    points = np.column_stack([probe.xy, z_face])
    mid_labels, mid_cells, mid_ref = _midplane_probes(tube, 0)
    mid_stress = np.moveaxis(stress(model, gradients(model, u, mid_cells, mid_ref)), 0, 1)
    # (M, 6, 3, 3)
    voigt = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
    mid_voigt = np.stack([mid_stress[:, :, a, b] for a, b in voigt], axis=-1)
    mid_points = model.basis.mapping.F(mid_ref[:, :, None], tind=mid_cells)[:, :, 0].T
    stage("post")
    return CellResult(
        design=design.name,
        notch=notch,
        refinement=level,
        ends=ends,
        rings=rings,
        width=width,
        length=tube.length,
        compliance=compliance,
        analytic=analytic_notch(design, notch),
        corner_labels=labels,
        corner_points=points,
        corner_normal=corner,
        corner_inset=inset,
        midplane_labels=tuple(mid_labels),
        midplane_points=mid_points,
        midplane_stress=mid_voigt,
        elements=tube.elements,
        dofs=model.dofs,
        solve_s=time.perf_counter() - start,
        timings=timings,
    )


# ----------------------------------------------------------------------------------------
# Chain check: cells against the K-notch model
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ChainCheck:
    """Rotations of a chain of cells against the K-notch FEA under a pure moment M_y and a
    pure torque M_z (1 N·mm each) at the distal ring (`chain_check`)."""

    notches: int
    refinement: int | Divisions
    ends: str
    """`CHAIN_ENDS`: "chain" (base + periodic + tip cells), "periodic" or "rigid"."""
    planes: tuple[float, ...]
    """mm, grid planes nearest to the cell boundaries (ring mid-planes) of the K-notch mesh."""
    fea_cells: np.ndarray
    """(K, 2) rad, K-notch FEA: relative rigid-fit rotation between consecutive planes,
    [bending θ_y under M_y, twist θ_z under M_z]."""
    cell: np.ndarray
    """(K, 2) rad: C[4, 4] and C[5, 5] of each cell (the chain's per-cell prediction)."""
    fea_total: np.ndarray
    """(2,) rad, K-notch FEA rotation of the last plane (clamp at z = 0)."""
    chain_total: np.ndarray
    """(2,) rad, base tube (beam theory) + cells."""

    @property
    def ratio(self) -> np.ndarray:
        """(2,) chain / FEA of the total rotation [bending, torsion]."""
        return self.chain_total / self.fea_total

    def to_dict(self) -> dict[str, Any]:
        """JSON keys with units."""
        return {
            "notches": self.notches,
            "refinement": _refinement_json(self.refinement),
            "ends": self.ends,
            "planes_mm": list(self.planes),
            "fea_cells_rad": self.fea_cells.tolist(),
            "cell_rad": self.cell.tolist(),
            "fea_total_rad": self.fea_total.tolist(),
            "chain_total_rad": self.chain_total.tolist(),
            "ratio_bending": float(self.ratio[0]),
            "ratio_torsion": float(self.ratio[1]),
        }


CHAIN_ENDS = ("chain", "periodic", "rigid")
"""Chains of `chain_check`: "chain" = base cell + periodic cells (+ the tip cell when the
chain reaches the design's last notch); "periodic" / "rigid" = every cell with those ends
plus the base tube up to the first cell by beam theory."""


def chain_cells(design: Design, notches: int, ends: str = "chain") -> list[str]:
    """The end conditions of the K = `notches` cells of a chain (`CHAIN_ENDS`)."""
    if ends not in CHAIN_ENDS:
        raise ValueError(f"ends: {ends!r} must be one of {', '.join(CHAIN_ENDS)}")
    if ends != "chain":
        return [ends] * notches
    kinds = ["periodic"] * notches
    kinds[-1] = "tip"
    kinds[0] = "base"
    return kinds


CHAIN_STRESS_LOADS = ("F_y", "M_x", "M_z")
"""Load components of the whole chains' corner stresses: the transverse load's force, its
transverse moment and torque (the stress check's load case, `verify` case (b))."""


def chain_turns(
    design: Design,
    notches: int,
    refinement: int | Divisions,
    kinds: list[str],
    stress: bool = False,
) -> tuple[tuple[float, ...], np.ndarray, np.ndarray | None, np.ndarray | None]:
    """(planes mm, turns (K + 1, 2) rad, corner stress or None, twist coupling or None): the
    K most proximal notches
    as `notchtube fea` models them (`build_mesh`, clamped at the segment base) under a unit
    moment M_y and a unit torque M_z (1 N·mm each), and the rigid-fit rotations [θ_y, θ_z]
    of the grid planes nearest to the boundaries of the cells `kinds` (ring mid-planes; the
    clamp and the tip face for a base / tip cell). With a tip cell last the tip face is tied
    rigidly to its axis point, where the moments act (the gripper); otherwise a
    rigid-body-like body load on the distal half of the last ring. See `chain_check`.

    `stress` (tip cell last only): also the corner stresses E (K, P, K, 3), MPa per N or
    N·mm: the signed structural σ_zz (`hot_spot`, as `verify` reads it) on corner edge p of
    notch j per unit wrench `CHAIN_STRESS_LOADS` carried by notch k, that wrench taken about
    notch k's middle on the axis. Measured as `verify` loads a segment: the ring after notch
    k < K - 1 carries a unit wrench as a rigid-body-like body load and the tip tie the last
    (each a load case on the one factorisation); a wrench at ring k passes through notches
    0..k, so notch k's own share is the difference of the rings k and k - 1. For any wrenches
    W_k carried by the notches, σ_j = Σ_k E[j, :, k] W_k (linear elasticity). With them
    the twist coupling C (K, K) rad per N·mm: the twist of cell j (between its boundary
    planes) per unit torque M_z carried by notch k, the same differences of the ring cases;
    for torques T_k carried by the notches, cell j twists Σ_k C[j, k] T_k, and Σ_k C[j, k]
    is its twist under one torque through the chain (`turns`)."""
    from notchtube.solvers.fea.elastic import Wrench, body_load, clamped_dofs, solve_clamped

    n, material = design.notches, design.material
    tube = build_mesh(design, notches, refinement)
    model = assemble(tube, material.youngs_modulus, material.poisson_ratio)
    bounds = [n.notch_starts[0] - ring_halves(design, 0, kinds[0])[0]]
    for j in range(notches):
        bounds.append(n.notch_starts[j] + n.widths[j] + ring_halves(design, j, kinds[j])[1])
    planes = [int(np.argmin(np.abs(tube.z - b))) for b in bounds]
    tied = kinds[-1] == "tip"
    if stress and not tied:
        raise ValueError("chain_turns: corner stresses need the tip cell last (the tie)")
    zero = np.zeros(3)
    if tied:
        top = np.array([0.0, 0.0, tube.length])
        # columns: M_y, M_z at the tie, then (stress) unit F_y, M_x, M_z about the tip point
        # on each ring k (the tie for the last)
        cases = 2 + (3 * notches if stress else 0)
        moments = np.zeros((6, cases))
        nodal = np.zeros((model.dofs, cases))
        moments[4, 0] = moments[5, 1] = 1.0
        unit = np.zeros((3, 6))
        unit[0, 1] = unit[1, 3] = unit[2, 5] = 1.0  # F_y, M_x, M_z
        for k in range(notches if stress else 0):
            for c, w in enumerate(unit):
                col = 2 + 3 * k + c
                if k == notches - 1:
                    moments[:, col] = w
                else:
                    ring = tube.part_cells(tube.notch_part(k, "ring"))
                    nodal[:, col] = body_load(model, ring, Wrench(w[:3], w[3:], top))
        u = solve_coupled(model, moments, nodal=nodal).displacement
    else:
        ring = tube.part_cells(tube.notch_part(notches - 1, "ring"))
        loaded = ring[tube.z[tube.cells[2][ring]] >= tube.z[planes[-1]] - 1e-9]
        point = np.array([0.0, 0.0, tube.z[planes[-1]]])
        loads = np.column_stack(
            [body_load(model, loaded, Wrench(zero, axis, point)) for axis in np.eye(3)[1:]]
        )
        u = solve_clamped(model, clamped_dofs(model), loads).displacement

    def plane_turns(column: int, axis: int) -> list[float]:
        """Rigid-fit rotation about `axis` of every boundary plane under load `column`."""
        return [
            face_fit(model, u[:, column], p, +1 if i == 0 else -1).rotation[axis]
            for i, p in enumerate(planes)
        ]

    turns = np.column_stack([plane_turns(0, 1), plane_turns(1, 2)])
    corner = coupling = None
    if stress:
        # cell twist of each notch j per unit M_z at ring k, then notch k's own share
        ring_twist = np.column_stack([plane_turns(2 + 3 * k + 2, 2) for k in range(notches)])
        coupling = np.diff(np.diff(ring_twist, axis=0), axis=1, prepend=0.0)
        # S[j, p, k, c]: notch j's corner p under unit load c at ring k (about the tip)
        ring_cases = np.stack(
            [hot_spot(model, u[:, 2:], j, n.widths[j]) for j in range(notches)]
        ).reshape(notches, -1, notches, 3)
        corner = np.diff(ring_cases, axis=2, prepend=0.0)  # notch k's own share
        middle = np.array(n.notch_starts[:notches]) + 0.5 * np.array(n.widths[:notches])
        # about notch k's middle: M_x,tip = M_x,k + (z_tip - z_k) F_y
        corner[..., 0] += corner[..., 1] * (tube.length - middle)[None, None, :]
    return tuple(float(tube.z[k]) for k in planes), turns, corner, coupling


@dataclass(frozen=True)
class ChainTurns:
    """The whole chain of a design (base, interior and tip cells) under unit moments:
    per-cell FE rotations between the cells' boundary planes, and every notch's corner
    stresses per unit wrench of each notch (`chain_turns`): the campaign of the twist's
    chain factors and of the corner-stress tables (scripts/build_corrections.py, task
    `fea-chain`)."""

    notches: int
    refinement: int | Divisions
    planes: tuple[float, ...]
    """mm, grid planes nearest to the cell boundaries."""
    bend: np.ndarray
    """(K,) rad per N·mm, θ_y of each cell under M_y."""
    twist: np.ndarray
    """(K,) rad per N·mm, θ_z of each cell under M_z."""
    corner_stress: np.ndarray
    """(K, P, K, 3) MPa per N or N·mm: E[j, p, k] the signed structural σ_zz on corner edge
    p of notch j (`verify`'s corner order, the proximal face's then the distal face's) per
    unit wrench `CHAIN_STRESS_LOADS` carried by notch k about its middle (`chain_turns`)."""
    twist_coupling: np.ndarray
    """(K, K) rad per N·mm: C[j, k] the twist of cell j per unit torque carried by notch k
    alone (`chain_turns`); its rows sum to `twist`."""

    def to_dict(self) -> dict[str, Any]:
        """JSON keys with units."""
        return {
            "notches": self.notches,
            "refinement": _refinement_json(self.refinement),
            "planes_mm": list(self.planes),
            "bend_rad_per_nmm": self.bend.tolist(),
            "twist_rad_per_nmm": self.twist.tolist(),
            "stress_loads": list(CHAIN_STRESS_LOADS),
            "corner_stress_mpa_per_load": self.corner_stress.tolist(),
            "twist_coupling_rad_per_nmm": self.twist_coupling.tolist(),
        }


def whole_chain(design: Design, refinement: int | Divisions = CELL_REFINEMENT) -> ChainTurns:
    """`chain_turns` of every notch of `design` with base, interior and tip cells, with the
    corner stresses under the transverse tip loads."""
    count = design.notches.count
    if count < 2:
        raise DesignError("notches.count", f"{count} is out of range: a chain needs >= 2")
    planes, turns, corner, coupling = chain_turns(
        design, count, refinement, chain_cells(design, count), stress=True
    )
    assert corner is not None and coupling is not None
    cells = np.diff(turns, axis=0)
    return ChainTurns(count, refinement, planes, cells[:, 0], cells[:, 1], corner, coupling)


def chain_check(
    design: Design,
    notches: int = 3,
    refinement: int | Divisions = 1,
    ends: str = "chain",
    cells: list[CellResult] | None = None,
) -> ChainCheck:
    """The K most proximal notches as `notchtube fea` models them (`build_mesh`, clamped at
    the segment base) under a unit moment M_y and a unit torque M_z, against the chain of
    the K cells (`characterise_cell`, same refinement, end conditions `chain_cells`).

    Load: when the chain ends with a tip cell (K = all notches, `ends` "chain") the tip
    piece's distal face is tied rigidly to its axis point, where the moments act (the
    gripper, as the tip cell); otherwise a rigid-body-like body load (`elastic.body_load`,
    as verify loads its rings) on the distal half of the last ring. Rotations are
    area-weighted rigid fits (`elastic.face_fit`) on the grid planes nearest to the cell
    boundaries (ring mid-planes; the clamp and the tip face for a base / tip cell). Pure
    moments pass unchanged along the chain, so the chain's rotation is the sum of the
    cells' C[4, 4], C[5, 5] (plus the base tube's, beam theory, without a base cell).
    """
    kinds = chain_cells(design, notches, ends)
    planes, turns, _, _ = chain_turns(design, notches, refinement, kinds)
    if cells is None:
        cells = [characterise_cell(design, j, refinement, kinds[j]) for j in range(notches)]
    if [c.ends for c in cells] != kinds or [c.notch for c in cells] != list(range(notches)):
        raise ValueError(f"cells: need notches 0..{notches - 1} with ends {kinds}")
    cell = np.array([[c.compliance[4, 4], c.compliance[5, 5]] for c in cells])
    chain_total = cell.sum(axis=0)
    if kinds[0] != "base":
        base = tube_compliance(design, planes[0])
        chain_total = chain_total + np.array([base[4, 4], base[5, 5]])
    return ChainCheck(
        notches=notches,
        refinement=refinement,
        ends=ends,
        planes=planes,
        fea_cells=np.diff(turns, axis=0),
        cell=cell,
        fea_total=turns[-1],
        chain_total=chain_total,
    )
