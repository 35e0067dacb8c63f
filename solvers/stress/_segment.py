"""The segment as the stress sweep needs it: tension-independent per-notch arrays (torsion
models, stress coefficients at the check points, tension -> angle nodes), built once per
`Design.mechanics_key()` and cached.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from notchtube.solvers.bending import segment_model
from notchtube.solvers.cache import BuildCache
from notchtube.solvers.chain import ChainLayout
from notchtube.solvers.design import MAX_TENSION_N, Design
from notchtube.solvers.material import TwoDomainLaw, moment_curvature
from notchtube.solvers.sections import NotchSection
from notchtube.solvers.stress._torsion import (
    CORNERS,
    TorsionModel,
    check_points,
    stress_coefficients,
    torsion_model,
)

FACES = ("proximal", "distal")
"""The two faces of a notch, where the guided-beam (warping) moment peaks with opposite signs."""
FACE_SIGN = np.array([-1.0, 1.0])
"""`along` of each face: -1 proximal, +1 distal."""


@dataclass(frozen=True, eq=False)
class Segment:
    """Tension-independent arrays of a design for the sweep: (N,) per notch, (N, 2, Q) per
    notch face and check point."""

    design: Design
    layout: ChainLayout
    """The angle-independent chain (solvers/chain.py): poses are `layout.batch(angles)`."""
    widths: np.ndarray
    spacings: np.ndarray
    neutral_x: np.ndarray
    closure: np.ndarray
    rest: np.ndarray
    extreme_fibre: np.ndarray
    i_transverse: np.ndarray
    lever_offset: np.ndarray
    """(N,) mm, -x_sc: add to r_x (from the tube axis) for the lever about the shear centre."""
    torsion_stiffness: np.ndarray
    """(N,) N mm/rad: k_t / f_t (FEA-corrected twist, docs/model.md §13; k_t for the paper
    model)."""
    transverse_length: np.ndarray
    """(N,) mm, h_eff,x of transverse bending (h for the paper model)."""
    shear_compliance: np.ndarray
    """(N,) mm/N, lateral shear compliance s of each notch (0 for the paper model)."""
    twist_coupling: np.ndarray
    """(N, N) rad/(N·mm), symmetric, 0 on the diagonal: g_jk = γ_jk min(c_p,j, c_p,k) (c_p
    the interior cell's twist compliance at each notch, γ the whole FE chains',
    `corrections.twist_couplings`): notch j twists by g_jk (T_k - T_j) more when notch k
    carries T_k (`notch_twist`; 0 for the paper model)."""
    rings_elastic: bool
    """The uncut tube pieces' compliance is part of the tip deflection (FEA correction)."""
    coefficients: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    """warp (N, 2, Q) with the face signs, bend, shear_t, shear_v (N, 1, Q), collinear (N, 1, 1)."""
    corner_scales: np.ndarray
    """(N, 3) the analytic scales of the corner stress per unit load [F_y, M_x, T]: s_M and
    s_T the largest |bend| and |warp| over the notch's corners (MPa per N·mm), s_F = s_M h
    (MPa per N). The FE chains' corner stresses are tabulated over them (§13.4)."""
    corner_influence: tuple[np.ndarray, ...] | None
    """With the "chains" stress model, σ_z at the corner check points (0 elsewhere) per unit
    load, this module's signs (M_x = r_z F, T = r_x F about the shear centre): (force
    (N, 2, Q) MPa/N, own moment, own torque (N, 2, Q), others' moment, others' torque
    (N, N, 2, Q) MPa/(N·mm)): σ_jfq = F c_F + M_jf c_M + T_jf c_T + Σ_k≠j (c_Mk M_k + c_Tk T_k)
    with notch j's own wrench at face f (as `verify` loads the FE: the face's wrench through
    the notch) and the other notches' at their middles (`corner_normal`). None otherwise."""
    corner_points: np.ndarray
    """(Q,) bool: the check points on a corner edge."""
    primary: np.ndarray
    """Indices of the check points that are not exact mirror images of others (the -y beam
    of a bilateral notch mirrors the +y beam: A' = -A at each face)."""
    labels: tuple[str, ...]
    beams: tuple[str, ...]
    tension_nodes: np.ndarray
    """(N, 2K + 1) N: tension entering each notch that holds `angle_nodes`: loading nodes
    (closed up to offset / 2), then unloading nodes shifted by `unloading_offset`, so one
    interpolation serves both branches."""
    angle_nodes: np.ndarray
    """(N, 2K + 1) rad."""
    unloading_offset: float
    """N, shift of the unloading nodes; queries stay below offset / 2."""
    closing_tension: dict[str, float]
    """Branch -> N: bending tension that closes every notch (inf when the cable has no arm)."""
    torsion: tuple[TorsionModel, ...]
    sections: tuple[NotchSection, ...]

    @property
    def count(self) -> int:
        """Number of notches."""
        return len(self.widths)


_SEGMENTS: BuildCache[Segment] = BuildCache(256)


def notch_twist(seg: Segment, torque: np.ndarray) -> np.ndarray:
    """rad, twist of the first n notches under torques (..., n) N·mm carried through them:
    T_j / k_j (k_j = k_t / f_t) plus Σ_k g_jk (T_k - T_j) over the notches k whose torque
    reaches notch j through the rings between them (the rings warp and distort with the
    beams on both sides; the whole FE chains' coupling, docs/model.md §13.1). A uniform
    torque gives T / k_j, the chain's twist per notch; `n` < N leaves the coupling to the
    notches beyond out (a model truncated after notch n). The flexibility is symmetric
    (Maxwell-Betti)."""
    torque = np.asarray(torque, dtype=float)
    n = torque.shape[-1]
    g = seg.twist_coupling[:n, :n]
    return torque / seg.torsion_stiffness[:n] + torque @ g - torque * g.sum(axis=1)


def segment(design: Design) -> Segment:
    """The cached `Segment` of a design, shared by designs that differ only in their
    cable tensions (the segment never reads them): keyed on `Design.mechanics_key`."""
    return _SEGMENTS.get(design.mechanics_key(), lambda: _build_segment(design))


def _tension_nodes(
    table: Any,
    width: float,
    rest: float,
    closure: float,
    arm: float,
    friction: float,
    root: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Angle nodes (K,) and the tension entering the notch that holds them, loading and
    unloading (K,) each: the inverse of theta = clip(rest + h kappa(T_mean arm)) with the
    Capstan mean tension T_mean = T_in (1 + exp(-+mu |theta|)) / 2 (docs/model.md §5)."""
    k_close = max((closure - rest) / width, 0.0)
    # The table's nodes (where M(kappa) bends) plus an even grid: between nodes the inverse
    # is linear in theta while the Capstan factor is not (error ~ (mu dtheta)^2 / 8).
    kappa = np.union1d(table.kappa[table.kappa < k_close], np.linspace(0.0, k_close, 65))
    moment = np.asarray(table.moment_at(kappa), dtype=float)
    # `root` rad/(N mm): the corrected model's beam-root rotation (docs/model.md §13)
    raw = rest + width * kappa + root * moment
    if root > 0.0 and len(raw) > 1 and raw[-1] > closure:
        # the roots close the notch at a smaller curvature: end the nodes at the crossing
        last = int(np.argmax(raw >= closure))
        if last > 0:
            t = (closure - raw[last - 1]) / (raw[last] - raw[last - 1])
            kappa = np.append(kappa[:last], kappa[last - 1] + t * (kappa[last] - kappa[last - 1]))
            moment = np.asarray(table.moment_at(kappa), dtype=float)
            raw = rest + width * kappa + root * moment
    angle = np.clip(raw, -closure, closure)
    wrap = friction * np.abs(angle)
    with np.errstate(divide="ignore", over="ignore"):  # a vanishing arm: inf = cannot
        scale = 2.0 * moment / arm if arm > 0.0 else np.where(moment > 0.0, np.inf, 0.0)
    load = np.maximum.accumulate(scale / (1.0 + np.exp(-wrap)))
    unload = np.maximum.accumulate(scale / (1.0 + np.exp(wrap)))
    return angle, load, unload


def corner_scales(
    warp: np.ndarray, bend: np.ndarray, widths: np.ndarray, corner: np.ndarray
) -> np.ndarray:
    """(N, 3) [s_F MPa/N, s_M, s_T MPa/(N·mm)]: the analytic corner-stress scales of each notch
    from its coefficients warp and bend (N, F, Q) at the check points (`corner` (Q,) the
    corner edges): s_M, s_T the largest |bend|, |warp| over the corners, s_F = s_M h."""
    s_m = np.abs(bend[..., corner]).max(axis=(1, 2))
    s_t = np.abs(warp[..., corner]).max(axis=(1, 2))
    return np.column_stack([s_m * widths, s_m, s_t])


def notch_corner_scales(
    section: NotchSection, width: float, youngs: float, shear: float
) -> np.ndarray:
    """(3,) `corner_scales` of one notch (section, width h mm, E₁ and G MPa) without a
    segment: what the corner-stress tables are built over (scripts/build_corrections.py)."""
    tors = torsion_model(section, width, youngs, shear)
    points, labels, _ = check_points(section)
    coef = stress_coefficients(section, width, tors, points, 1.0)
    corner = np.array([label in CORNERS for label in labels])
    return corner_scales(coef.warp[None, None], coef.bend[None, None], np.array([width]), corner)[0]


EDGE_OF_CORNER = {"A": (0, 1.0), "B": (0, -1.0), "C": (1, 1.0), "D": (1, -1.0)}
"""Corner -> (edge of `corrections.CORNER_EDGES`: 0 outer A, 1 inner C; the sign of the
torque's share, the x -> -x mirror image)."""


def _corner_influence(
    unit: np.ndarray | None,
    scales: np.ndarray,
    widths: np.ndarray,
    labels: tuple[str, ...],
    beams: tuple[str, ...],
    corner: np.ndarray,
) -> tuple[np.ndarray, ...] | None:
    """`Segment.corner_influence` from the corrections' ê (N, N, 2, 2, 3) [j, k, face, edge,
    load F_y, M_x, M_z in FE signs about notch k's middle, over notch j's `scales`]: each
    corner check point takes its edge's values, the torque's with the x-mirror sign, all
    with the y-mirror sign of its beam; the FE's M_x is minus this module's (`verify`
    loads -M_x). Notch j's own wrench is taken at each face: its M_x about the middle is
    the face's plus F (z_face - z_middle), which joins the force's coefficient."""
    if unit is None:
        return None
    count, q = len(unit), len(labels)
    phys = np.zeros((count, count, 2, q, 3))
    physical = unit * scales[:, None, None, None, :]
    for i in np.flatnonzero(corner):
        edge, x_sign = EDGE_OF_CORNER[labels[i]]
        y_sign = 1.0 if beams[i] == "+y" else -1.0
        phys[:, :, :, i] = y_sign * physical[:, :, :, edge] * np.array([1.0, -1.0, x_sign])
    own = np.arange(count)
    moment_own = phys[own, own, :, :, 1]  # (N, 2, Q)
    torque_own = phys[own, own, :, :, 2]
    others = phys.copy()
    others[own, own] = 0.0
    shift = FACE_SIGN[None, :, None] * 0.5 * widths[:, None, None]  # z_face - z_middle
    force = phys[..., 0].sum(axis=1) + moment_own * shift
    return force, moment_own, torque_own, others[..., 1], others[..., 2]


def _build_segment(design: Design) -> Segment:
    model = segment_model(design)
    material = design.material
    law = TwoDomainLaw.from_material(material)
    mu = design.cables.friction
    keys = zip(
        model.sections, model.widths.tolist(), model.rest.tolist(), model.root.tolist(), strict=True
    )
    unique: dict[tuple[NotchSection, float, float, float], int] = {}
    group = np.array([unique.setdefault(k, len(unique)) for k in keys])
    _, labels, beams = check_points(model.sections[0])
    corr = model.correction
    tors, coefs, nodes = [], [], []
    for section, width, rest, root in unique:
        tors.append(torsion_model(section, width, material.youngs_modulus, material.shear_modulus))
        coefs.append(stress_coefficients(section, width, tors[-1], check_points(section)[0], 1.0))
        closure = section.closure_angle(width, design.notches.stop_gap)
        arm = design.cables.bending_cable_offset - section.neutral_x
        table = moment_curvature(section, law)
        nodes.append(_tension_nodes(table, width, rest, closure, arm, mu, root))
    size = max(len(g[0]) for g in nodes)

    def stacked(which: int) -> np.ndarray:
        rows = [np.pad(g[which], (0, size - len(g[which])), mode="edge") for g in nodes]
        return np.array(rows)[group]

    angle, load, unload = stacked(0), stacked(1), stacked(2)
    wrap = np.concatenate([[0.0], np.cumsum(np.abs(model.closure))[:-1]])
    closing = {
        "loading": float(np.max(load[:, -1] * np.exp(mu * wrap))),
        "unloading": float(np.max(unload[:, -1] * np.exp(-mu * wrap))),
    }
    finite = load[np.isfinite(load)]
    offset = max(4.0 * MAX_TENSION_N, 4.0 * float(finite.max(initial=0.0)))
    # Loading nodes hold the closure angle up to offset / 2, where unloading queries begin.
    load = np.concatenate([load, np.full((len(load), 1), 0.5 * offset)], axis=1)
    coef = [np.array([c[k] for c in coefs])[group] for k in range(4)]
    collinear = np.array([c.collinear for c in coefs])[group]
    torsion = tuple(tors[g] for g in group)
    # FEA correction (docs/model.md §13): corner stress scaled per face, no shear on the
    # traction-free corner edge; torsion and transverse compliance of the cells.
    corner = np.array([label in CORNERS for label in labels])
    warp = FACE_SIGN[None, :, None] * coef[0][:, None, :]
    bend = np.repeat(coef[1][:, None, :], 2, axis=1)
    shear_t = coef[2][:, None, :]
    shear_v = coef[3][:, None, :]
    scales = corner_scales(warp, bend, model.widths, corner)
    if corr.correction != "none":
        warp = warp * np.where(corner, corr.stress_torsion[:, :, None], 1.0)
        bend = bend * np.where(corner, corr.stress_bending[:, :, None], 1.0)
    if not corr.corner_shear:
        shear_t = np.where(corner, 0.0, shear_t)
        shear_v = np.where(corner, 0.0, shear_v)
    analytic = np.array([t.stiffness for t in torsion])
    stiffness = analytic / corr.torsion_factor
    cell = corr.periodic_torsion / analytic  # the interior cell's twist compliance
    bilateral = design.notches.pattern == "bilateral"
    return Segment(
        design=design,
        layout=model.layout,
        widths=model.widths,
        spacings=np.array(design.notches.spacings, dtype=float),
        neutral_x=model.neutral_x,
        closure=model.closure,
        rest=model.rest,
        extreme_fibre=model.extreme_fibre,
        i_transverse=np.array([s.i_transverse for s in model.sections]),
        lever_offset=-np.array([t.shear_centre_x for t in torsion]),
        torsion_stiffness=stiffness,
        transverse_length=corr.transverse_length,
        shear_compliance=corr.shear_compliance,
        twist_coupling=corr.twist_coupling * np.minimum.outer(cell, cell),
        rings_elastic=corr.rings_elastic,
        coefficients=(warp, bend, shear_t, shear_v, collinear[:, None, None].astype(float)),
        corner_scales=scales,
        corner_influence=_corner_influence(
            corr.corner_stress, scales, model.widths, labels, beams, corner
        ),
        corner_points=corner,
        primary=np.array([0, 1, 2, 3, 8, 9]) if bilateral else np.arange(len(labels)),
        labels=labels,
        beams=beams,
        tension_nodes=np.concatenate([load, unload + offset], axis=1),
        angle_nodes=np.concatenate([angle, angle[:, -1:], angle], axis=1),
        unloading_offset=offset,
        closing_tension=closing,
        torsion=torsion,
        sections=model.sections,
    )
