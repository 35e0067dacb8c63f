"""Load effects of the transverse tip load, vectorised over poses x notches x points:
jaw-point levers from the batched chain, torque and moment at the notch faces, stresses,
Castigliano tip deflection; `section_stress` at arbitrary points and `load_response` of
one pose (docs/model.md §7).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from notchtube.solvers.bending import State, segment_model
from notchtube.solvers.chain import ChainBatch
from notchtube.solvers.design import Design
from notchtube.solvers.stress._segment import Segment, notch_twist, segment
from notchtube.solvers.stress._torsion import stress_coefficients


class Levers(NamedTuple):
    """Jaw-point position relative to the notches, in each notch's local frame (mm)."""

    lateral: np.ndarray
    """(P, N, 2) r_x at the proximal and distal face, from the tube axis (torsion arm)."""
    axial: np.ndarray
    """(P, N, 2) r_z at the two faces (transverse-bending arm)."""
    mid_lateral: np.ndarray
    """(P, N) r_x at mid-notch, from the tube axis (Castigliano midpoint rule)."""
    mid_axial: np.ndarray
    """(P, N) r_z at mid-notch."""
    tube: np.ndarray
    """(P,) mm/N: compliance of the uncut tube pieces (base, rings, tip) at the jaw point."""


def _local(target: np.ndarray, origin: np.ndarray, unit: np.ndarray) -> np.ndarray:
    """Complex (z + i x) position of `target` relative to `origin` in the frame `unit`."""
    return (target - origin) * np.conj(unit)


def levers(seg: Segment, angles: np.ndarray, tube: bool = True) -> Levers:
    """Jaw-point levers for poses (P, N) rad, from the batched chain of solvers/chain.py
    (positions complex z + i x in the bending plane, a frame of heading phi is exp(i phi)).
    `tube=False` skips the uncut-tube compliance (then zeros)."""
    chains = seg.layout.batch(angles)
    start, rot = chains.points[:, 1::2], chains.rotations[:, 1::2]  # proximal notch faces
    distal, after = chains.points[:, 2::2], chains.rotations[:, 2::2]  # distal notch faces
    jaw = chains.tip_points(seg.design.gripper.length)[:, None]
    mid_point, mid_frame = chains.notch_axis_points(0.5)
    mid = _local(jaw, mid_point, mid_frame)
    faces = np.stack([_local(jaw, start, rot), _local(jaw, distal, after)], axis=-1)
    compliance = _tube_compliance(seg, chains, jaw) if tube else np.zeros(len(jaw))
    return Levers(faces.imag, faces.real, mid.imag, mid.real, compliance)


def _tube_compliance(seg: Segment, chains: ChainBatch, jaw: np.ndarray) -> np.ndarray:
    """(P,) mm/N at the jaw point from the uncut tube pieces (base, rings, tip) as straight
    elastic beams: Castigliano with M_x = (r_z - s) F and T = r_x F along each piece."""
    rel = _local(jaw, chains.points[:, 0::2], chains.rotations[:, 0::2])
    length = seg.layout.lengths[0::2]
    material = seg.design.material
    bending = rel.real**2 * length - rel.real * length**2 + length**3 / 3.0
    twisting = rel.imag**2 * length * (1.0 + material.poisson_ratio)  # E/G = 2 (1 + nu), J = 2 I
    return np.sum(bending + twisting, axis=1) / (
        material.youngs_modulus * seg.design.tube.second_moment
    )


class Stress(NamedTuple):
    """Stress at points for given loads (arrays broadcast together), MPa."""

    normal: np.ndarray
    shear: np.ndarray
    von_mises: np.ndarray


def stress_at(
    torque: np.ndarray, moment: np.ndarray, force: float, coef: tuple[Any, ...]
) -> Stress:
    """σ_z = warp T + bend M_x; τ from the torque and the shear force V = F_t (magnitudes
    added when collinear, in quadrature otherwise); σ_vm = sqrt(σ_z² + 3 τ²)."""
    warp, bend, shear_t, shear_v, collinear = coef
    normal = torque * warp + moment * bend
    tau_t = np.abs(torque) * shear_t
    tau_v = abs(force) * shear_v
    squared = tau_t**2 + tau_v**2
    if np.any(collinear):
        squared = squared + 2.0 * np.asarray(collinear) * tau_t * tau_v
    shear = np.sqrt(squared)
    return Stress(normal, shear, np.sqrt(normal**2 + 3.0 * shear**2))


def notch_loads(
    seg: Segment, lev: Levers, force: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(torque, M_x) at the notch faces (P, N, 2) and at the notch middles (P, N), N·mm: the
    transverse force F (N) on the levers `lev` (T = r_x F about the shear centre, M_x =
    r_z F), what the corner stresses take."""
    torque = force * (lev.lateral + seg.lever_offset[:, None])
    mid = force * (lev.mid_lateral + seg.lever_offset)
    return torque, force * lev.axial, mid, force * lev.mid_axial


def corner_normal(
    seg: Segment,
    torque: np.ndarray,
    moment: np.ndarray,
    mid_torque: np.ndarray,
    mid_moment: np.ndarray,
    force: float,
    points: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(σ_z, its torsion part), each (P, N, 2, Q) MPa, at the check points (0 off the corner
    edges) from the whole FE chains' corner stresses (`Segment.corner_influence`, "chains"
    stress model): each notch's torque and M_x at its faces (P, N, 2) and at its middle
    (P, N) N·mm, and the force F N. Linear elasticity superposes the wrenches of all
    notches: a notch's corners carry its neighbours' through the rings between them."""
    assert seg.corner_influence is not None
    c_f, c_m, c_t, o_m, o_t = seg.corner_influence
    if points is not None:
        c_f, c_m, c_t = c_f[..., points], c_m[..., points], c_t[..., points]
        o_m, o_t = o_m[..., points], o_t[..., points]
    twist = torque[..., None] * c_t + np.einsum("pk,jkfq->pjfq", mid_torque, o_t)
    bend = force * c_f + moment[..., None] * c_m + np.einsum("pk,jkfq->pjfq", mid_moment, o_m)
    return bend + twist, twist


def _chain_corners(
    seg: Segment,
    stress: Stress,
    loads: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    force: float,
    points: np.ndarray | None,
) -> Stress:
    """`stress` with σ_z at the corner edges from `corner_normal` (uniaxial there: the edge is
    traction-free, σ_vm = |σ_z|); `loads` its torque, moment, mid torque, mid moment."""
    normal, _ = corner_normal(seg, *loads, force, points)
    on = seg.corner_points if points is None else seg.corner_points[points]
    return Stress(
        np.where(on, normal, stress.normal),
        np.where(on, 0.0, stress.shear),
        np.where(on, np.abs(normal), stress.von_mises),
    )


class Field(NamedTuple):
    """Load effects of the transverse tip force for poses (P, N)."""

    torque: np.ndarray
    """(P, N, 2) N·mm at the two faces, about the shear centre (bilateral: the tube axis)."""
    moment: np.ndarray
    """(P, N, 2) N·mm, transverse bending M_x = r_z F_t at the two faces."""
    stress: Stress
    """(P, N, 2, Q) MPa at the check points of both faces."""
    deflection: np.ndarray
    """(P,) mm, Castigliano tip deflection: notches (transverse bending, twist and, FEA
    correction, lateral shear F Σ s) and, rings elastic, the uncut tube pieces; gripper
    rigid."""
    tube_deflection: np.ndarray
    """(P,) mm, the uncut tube pieces' (base, rings, tip) share: in `deflection` when the
    rings are elastic (FEA correction), what they would add otherwise."""
    mid_torque: np.ndarray
    """(P, N) N·mm, the torque at each notch's middle, which `deflection` integrates."""
    mid_moment: np.ndarray
    """(P, N) N·mm, M_x at each notch's middle, which `deflection` integrates."""


def load_field(
    seg: Segment, angles: np.ndarray, points: np.ndarray | None = None, tube: bool = True
) -> Field:
    """Load effects for poses (P, N) rad at all check points (or the `points` subset)."""
    lev = levers(seg, angles, tube)
    force = seg.design.load.transverse_tip_force
    loads = notch_loads(seg, lev, force)
    torque, moment = loads[0], loads[1]
    coef: tuple[np.ndarray, ...] = seg.coefficients
    if points is not None:
        coef = (*(c[..., points] for c in coef[:4]), coef[4])
    stress = stress_at(torque[..., None], moment[..., None], force, coef)
    youngs = seg.design.material.youngs_modulus
    arm = lev.mid_lateral + seg.lever_offset
    if seg.corner_influence is not None:
        stress = _chain_corners(seg, stress, loads, force, points)
    compliance = lev.mid_axial**2 * seg.transverse_length / (youngs * seg.i_transverse)
    compliance = compliance + arm * notch_twist(seg, arm)  # T = arm F; Castigliano
    deflection = force * (compliance.sum(axis=1) + seg.shear_compliance.sum())
    if seg.rings_elastic:  # FEA correction: rings, base and tip are elastic (§13)
        deflection = deflection + force * lev.tube
    return Field(torque, moment, stress, deflection, force * lev.tube, loads[2], loads[3])


# ----------------------------------------------------------------------------------------
# Public API
# ----------------------------------------------------------------------------------------


class PointStress(NamedTuple):
    """Stress at section points for the current pose and load (unpacks as a pair)."""

    von_mises: np.ndarray
    """(K,) MPa."""
    utilisation: np.ndarray
    """(K,) σ_vm / (σ_y / safety factor)."""


def section_stress(
    design: Design,
    state: State,
    notch_index: int,
    points_xy: np.ndarray,
    along: float | np.ndarray = 1.0,
) -> PointStress:
    """Von Mises stress and utilisation under the transverse tip load at section points of
    notch `notch_index` (0-based, base first) for the pose of `state`.

    `points_xy` (K, 2) mm in the notch's tube-axis coordinates (x towards the bending
    cable, y along the load). `along` (scalar or (K,)) is the position along the notch:
    +1 its distal face, -1 its proximal face, 0 mid-length (the torsion's guided-beam /
    warping moment is linear along the notch and flips sign). Vectorised, no loop over
    points: meant for colouring every mesh vertex.
    """
    seg = segment(design)
    j = int(notch_index)
    if not 0 <= j < seg.count:
        raise IndexError(f"notch_index {notch_index} is not in [0, {seg.count})")
    points = np.asarray(points_xy, dtype=float).reshape(-1, 2)
    lev = levers(seg, np.asarray(state.angles, dtype=float)[None, :])
    force = design.load.transverse_tip_force
    along = np.clip(np.asarray(along, dtype=float), -1.0, 1.0)
    weight = 0.5 * (1.0 + along)  # 0 at the proximal face, 1 at the distal face
    lateral, axial = lev.lateral[0, j], lev.axial[0, j]
    torque = force * (lateral[0] + weight * (lateral[1] - lateral[0]) + seg.lever_offset[j])
    moment = force * (axial[0] + weight * (axial[1] - axial[0]))
    coef = stress_coefficients(seg.sections[j], float(seg.widths[j]), seg.torsion[j], points, along)
    corr = segment_model(design).correction
    if not corr.corner_shear:  # the corner edges are traction-free: σ_z only, like the check
        section = seg.sections[j]
        gap = np.linalg.norm(points[:, None, :] - section.corners[None, :, :], axis=-1)
        edge = gap.min(axis=1) <= 1e-9 * section.outer_radius
        coef = coef._replace(
            shear_t=np.where(edge, 0.0, coef.shear_t), shear_v=np.where(edge, 0.0, coef.shear_v)
        )
    if corr.correction != "none":  # FEA ratios, linear between the faces (§13)
        r_t, r_m = corr.stress_torsion[j], corr.stress_bending[j]
        if seg.corner_influence is not None:  # scaled to the FE chains' corners per face
            r_t = r_m = _chain_face_ratio(seg, lev, j, force)
        coef = coef._replace(
            warp=coef.warp * (r_t[0] + weight * (r_t[1] - r_t[0])),
            bend=coef.bend * (r_m[0] + weight * (r_m[1] - r_m[0])),
        )
    stress = stress_at(torque, moment, force, coef)
    return PointStress(stress.von_mises, stress.von_mises / design.allowable_stress)


def _chain_face_ratio(seg: Segment, lev: Levers, j: int, force: float) -> np.ndarray:
    """(2,) the largest |σ_z| over notch j's corners from the FE chains over the analytic
    one's, per face, in the pose of `lev` (one pose): what scales `section_stress`'s field
    so that its corners are the check's."""
    torque = force * (lev.lateral[0, j] + seg.lever_offset[j])
    moment = force * lev.axial[0, j]
    warp, bend = seg.coefficients[0][j], seg.coefficients[1][j]
    analytic = np.abs(torque[:, None] * warp + moment[:, None] * bend)[:, seg.corner_points]
    chain, _ = corner_normal(seg, *notch_loads(seg, lev, force), force)
    fe = np.abs(chain[0, j][:, seg.corner_points])
    top = analytic.max(axis=1)
    return np.where(top > 0.0, fe.max(axis=1) / np.where(top > 0.0, top, 1.0), 1.0)


@dataclass(frozen=True)
class LoadResponse:
    """Effects of the transverse tip load in one pose (per notch arrays, base first)."""

    bending_angle: float
    """Theta, rad."""
    torsion: np.ndarray
    """(N, 2) N·mm at the proximal and distal face, about the shear centre (T = r_x F_t)."""
    transverse_moment: np.ndarray
    """(N, 2) N·mm, M_x = r_z F_t at the two faces."""
    normal_stress: np.ndarray
    """(N, 2, Q) MPa, σ_z at the check points (`points`) of both faces."""
    von_mises: np.ndarray
    """(N, 2, Q) MPa."""
    utilisation: np.ndarray
    """(N,) max σ_vm / allowable over the notch's check points."""
    tip_deflection: float
    """mm, notches (plus the elastic tube pieces with the FEA correction); gripper rigid."""
    tube_deflection: float
    """mm, the uncut tube pieces' share if they were elastic."""
    mid_torsion: np.ndarray
    """(N,) N·mm, the torque at each notch's middle (what `tip_deflection` integrates)."""
    mid_transverse_moment: np.ndarray
    """(N,) N·mm, M_x at each notch's middle (what `tip_deflection` integrates)."""
    points: tuple[str, ...]
    """Labels of the check points: corners A-D of each beam, then the mid-plane points."""


def load_response(design: Design, angles: np.ndarray) -> LoadResponse:
    """Transverse-load effects for notch angles (N,) rad (any pose, e.g. `solve(...).angles`)."""
    seg = segment(design)
    theta = np.asarray(angles, dtype=float).reshape(1, seg.count)
    fld = load_field(seg, theta)
    vm = fld.stress.von_mises[0]
    return LoadResponse(
        bending_angle=float(theta.sum()),
        torsion=fld.torque[0],
        transverse_moment=fld.moment[0],
        normal_stress=fld.stress.normal[0],
        von_mises=vm,
        utilisation=vm.max(axis=(1, 2)) / design.allowable_stress,
        tip_deflection=float(fld.deflection[0]),
        tube_deflection=float(fld.tube_deflection[0]),
        mid_torsion=fld.mid_torque[0],
        mid_transverse_moment=fld.mid_moment[0],
        points=seg.labels,
    )
