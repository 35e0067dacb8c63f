"""Transverse-load stress check over the reachable poses, and tip deflection (model.md §7).
Pure numpy on solvers/bending.py's segment model; never imports geometry/, app/ or a UI.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from notchtube.solvers.bending import State, segment_model, solve
from notchtube.solvers.cache import BuildCache
from notchtube.solvers.design import MAX_TENSION_N, Design
from notchtube.solvers.material import TwoDomainLaw, moment_curvature
from notchtube.solvers.sections import NotchSection

POSES_PER_BRANCH = 48
"""Poses sampled on each friction branch, evenly spaced in the total angle Theta."""
FIRST_PASS_POSES = 24
"""Poses of the first pass (even in tension) that locate where Theta moves."""
LIMIT_TOLERANCE = 1e-9
"""Relative slack of the pass/fail comparisons (floating-point round-off only)."""
CORNERS = ("A", "B", "C", "D")
BRANCHES = ("loading", "unloading")

TORSION_MODELS = {
    "bilateral": "guided beams (model.md §7): the two beams carry the torque as opposite "
    "forces T/(2 ȳ_b), each fixed at one ring and guided at the other (end moments P h/2), "
    "i.e. restrained warping with Γ = 2 I_y,b ȳ_b²",
    "unilateral": "thin-walled open arc (Vlasov): restrained warping (bimoment T_w h/2, "
    "σ = B ω/Γ) in parallel with Saint-Venant torsion (τ = T_sv t/J), torque taken about "
    "the spine's shear centre, mid-wall radius and arc half-angle",
}


# ----------------------------------------------------------------------------------------
# Per-notch constants: torsion model and stress coefficients at section points
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TorsionModel:
    """How one notch carries torsion (bilateral: guided beams; unilateral: open arc)."""

    shear_centre_x: float
    """mm, x of the shear centre in tube-axis coordinates (0 bilateral, < 0 for a spine)."""
    warping_constant: float
    """Γ, mm^6 (bilateral 2 I_y,b ȳ_b²)."""
    torsion_constant: float
    """J, mm^4 of Saint-Venant torsion (0 for bilateral: < 1 % of the stiffness, omitted)."""
    warping_stiffness: float
    """12 E Γ / h^3, N·mm/rad (bilateral: k_t = 24 E I_y,b ȳ_b² / h^3)."""
    saint_venant_stiffness: float
    """G J / h, N·mm/rad."""
    mean_radius: float
    """r_m, mm: mid-wall radius (thin-walled arc)."""
    arc_half_angle: float
    """β, rad: half-angle of the spine arc at r_m (bilateral: the beam half-angle α)."""

    @property
    def stiffness(self) -> float:
        """k_t = warping + Saint-Venant stiffness, N·mm/rad."""
        return self.warping_stiffness + self.saint_venant_stiffness

    @property
    def warping_share(self) -> float:
        """Fraction of the torque carried by restrained warping (1 for bilateral)."""
        return self.warping_stiffness / self.stiffness


def torsion_model(section: NotchSection, width: float, youngs: float, shear: float) -> TorsionModel:
    """Torsion model of a notch section of width h (mm) for moduli E, G (MPa)."""
    r_o, r_i = section.outer_radius, section.inner_radius
    r_m = 0.5 * (r_o + r_i)
    if section.pattern == "bilateral":
        gamma = 2.0 * section.beam_i_soft * section.beam_centroid**2
        return TorsionModel(
            0.0, gamma, 0.0, 12.0 * youngs * gamma / width**3, 0.0, r_m, section.half_angle
        )
    t = r_o - r_i
    if section.walls == "radial":
        beta = section.half_angle
    else:  # chord cut at x = -(g - r_o): the arc's half-angle at the mid-wall radius
        beta = math.acos(min(1.0, max(-1.0, (section.depth - r_o) / r_m)))
    s, c = math.sin(beta), math.cos(beta)
    e = 2.0 * r_m * (s - beta * c) / (beta - s * c)
    gamma = 2.0 * t * r_m**5 / 3.0 * (beta**3 - 6.0 * (s - beta * c) ** 2 / (beta - s * c))
    j_sv = 2.0 * beta * r_m * t**3 / 3.0
    return TorsionModel(
        -e, gamma, j_sv, 12.0 * youngs * gamma / width**3, shear * j_sv / width, r_m, beta
    )


class _Coefficients(NamedTuple):
    """Stress per unit load at section points: σ_z = warp T + bend M_x, τ from shear_t T
    and shear_v V (added as magnitudes when `collinear`, in quadrature otherwise)."""

    warp: np.ndarray
    """MPa per N·mm of torque about the shear centre."""
    bend: np.ndarray
    """MPa per N·mm of transverse bending moment M_x."""
    shear_t: np.ndarray
    """MPa per N·mm of torque (magnitude)."""
    shear_v: np.ndarray
    """MPa per N of transverse shear force (magnitude)."""
    collinear: bool


def _coefficients(
    section: NotchSection, width: float, torsion: TorsionModel, points: np.ndarray, along: Any
) -> _Coefficients:
    """Stress coefficients at (K, 2) points (x, y) mm of a section; `along` in [-1, 1] is the
    position along the notch (+1 distal face, -1 proximal face: the warping moment is linear
    along the beams and peaks at both faces with opposite signs). Signs are those of a load
    along +y with the jaw on the +x side (T > 0); von Mises does not depend on them."""
    x, y = points[:, 0], points[:, 1]
    along = np.asarray(along, dtype=float)
    bend = -y / section.i_transverse  # F_t along +y compresses the +y side
    if section.pattern == "bilateral":
        a_b, y_b = section.beam_area, section.beam_centroid
        side = np.where(y < 0.0, -1.0, 1.0)
        # +y beam, T > 0: its distal end moves towards -x, so its +x fibre is in tension at
        # the proximal face and in compression at the distal face (fixed-guided beam).
        warp = -along * width * side * x / (4.0 * section.beam_i_soft * y_b)
        if section.walls == "radial":
            xi = np.arctan2(x, np.abs(y)) / section.half_angle
        else:
            xi = x / (section.outer_radius - section.depth)
        profile = 1.5 - 0.5 * np.clip(xi, -1.0, 1.0) ** 2  # 1 at the corners, 1.5 mid-plane
        shear_t = profile / (2.0 * y_b * a_b)
        shear_v = np.full_like(x, 1.0 / (2.0 * a_b))
        return _Coefficients(warp, bend, shear_t, shear_v, False)
    r_m, beta, gamma = torsion.mean_radius, torsion.arc_half_angle, torsion.warping_constant
    e = -torsion.shear_centre_x
    psi = np.clip(np.arctan2(y, -x), -beta, beta)
    omega = r_m * (r_m * psi - e * np.sin(psi))
    share = torsion.warping_share
    warp = -along * share * width * omega / (2.0 * gamma)
    # warping shear flow / t = T_w S_w / Gamma with S_w / t = int omega ds = r_m int omega dpsi
    tau_w = r_m**2 * (0.5 * r_m * (beta**2 - psi**2) - e * (np.cos(psi) - math.cos(beta))) / gamma
    tau_sv = 2.0 * np.abs(np.hypot(x, y) - r_m) / torsion.torsion_constant
    shear_t = share * np.abs(tau_w) + (1.0 - share) * tau_sv
    shear_v = r_m**2 * (np.cos(psi) - math.cos(beta)) / section.i_transverse
    return _Coefficients(warp, bend, shear_t, shear_v, True)


def _check_points(section: NotchSection) -> tuple[np.ndarray, tuple[str, ...], tuple[str, ...]]:
    """Check points (Q, 2) mm with their labels and beams: the corners A-D of each beam and
    the mid-plane of each beam at the outer and inner radius."""
    r_o, r_i = section.outer_radius, section.inner_radius
    if section.pattern == "bilateral":
        mids = np.array([(0.0, r_o), (0.0, r_i), (0.0, -r_o), (0.0, -r_i)])
        points = np.vstack([section.corners, mids])
        labels = (*CORNERS, *CORNERS, *(("mid-plane",) * 4))
        beams = ("+y",) * 4 + ("-y",) * 4 + ("+y", "+y", "-y", "-y")
        return points, labels, beams
    points = np.vstack([section.corners[:4], [(-r_o, 0.0), (-r_i, 0.0)]])
    return points, (*CORNERS, "mid-plane", "mid-plane"), ("spine",) * 6


# ----------------------------------------------------------------------------------------
# The segment as the sweep needs it (built once per design, cached)
# ----------------------------------------------------------------------------------------


FACES = ("proximal", "distal")
"""The two faces of a notch, where the guided-beam (warping) moment peaks with opposite signs."""
FACE_SIGN = np.array([-1.0, 1.0])
"""`along` of each face: -1 proximal, +1 distal."""


@dataclass(frozen=True, eq=False)
class _Segment:
    """Tension-independent arrays of a design for the sweep: (N,) per notch, (N, 2, Q) per
    notch face and check point."""

    design: Design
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
    coefficients: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    """warp (N, 2, Q) with the face signs, bend, shear_t, shear_v (N, 1, Q), collinear (N, 1, 1)."""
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


_SEGMENTS: BuildCache[_Segment] = BuildCache(256)


def _segment(design: Design) -> _Segment:
    """The cached `_Segment` of a design, shared by designs that differ only in their
    cable tensions (the segment never reads them)."""
    cables = dataclasses.replace(design.cables, bending_tension=0.0, gripper_tension=0.0)
    key = (
        design.tube,
        design.material,
        design.notches,
        cables,
        design.gripper,
        design.load,
        design.manufacturing,
        design.optimisation,
        design.model,
    )
    return _SEGMENTS.get(key, lambda: _build_segment(design))


def _tension_nodes(
    table: Any, width: float, rest: float, closure: float, arm: float, friction: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Angle nodes (K,) and the tension entering the notch that holds them, loading and
    unloading (K,) each: the inverse of theta = clip(rest + h kappa(T_mean arm)) with the
    Capstan mean tension T_mean = T_in (1 + exp(-+mu |theta|)) / 2 (model.md §5)."""
    k_close = max((closure - rest) / width, 0.0)
    # The table's nodes (where M(kappa) bends) plus an even grid: between nodes the inverse
    # is linear in theta while the Capstan factor is not (error ~ (mu dtheta)^2 / 8).
    kappa = np.union1d(table.kappa[table.kappa < k_close], np.linspace(0.0, k_close, 65))
    moment = np.asarray(table.moment_at(kappa), dtype=float)
    angle = np.clip(rest + width * kappa, -closure, closure)
    wrap = friction * np.abs(angle)
    with np.errstate(divide="ignore", over="ignore"):  # a vanishing arm: inf = cannot
        scale = 2.0 * moment / arm if arm > 0.0 else np.where(moment > 0.0, np.inf, 0.0)
    load = np.maximum.accumulate(scale / (1.0 + np.exp(-wrap)))
    unload = np.maximum.accumulate(scale / (1.0 + np.exp(wrap)))
    return angle, load, unload


def _build_segment(design: Design) -> _Segment:
    model = segment_model(design)
    material = design.material
    law = TwoDomainLaw.from_material(material)
    mu = design.cables.friction
    keys = zip(model.sections, model.widths.tolist(), model.rest.tolist(), strict=True)
    unique: dict[tuple[NotchSection, float, float], int] = {}
    group = np.array([unique.setdefault(k, len(unique)) for k in keys])
    _, labels, beams = _check_points(model.sections[0])
    tors, coefs, nodes = [], [], []
    for section, width, rest in unique:
        tors.append(torsion_model(section, width, material.youngs_modulus, material.shear_modulus))
        coefs.append(_coefficients(section, width, tors[-1], _check_points(section)[0], 1.0))
        closure = section.closure_angle(width, design.notches.stop_gap)
        arm = design.cables.bending_cable_offset - section.neutral_x
        table = moment_curvature(section, law)
        nodes.append(_tension_nodes(table, width, rest, closure, arm, mu))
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
    bilateral = design.notches.pattern == "bilateral"
    return _Segment(
        design=design,
        widths=model.widths,
        spacings=np.array(design.notches.spacings, dtype=float),
        neutral_x=model.neutral_x,
        closure=model.closure,
        rest=model.rest,
        extreme_fibre=model.extreme_fibre,
        i_transverse=np.array([s.i_transverse for s in model.sections]),
        lever_offset=-np.array([t.shear_centre_x for t in torsion]),
        torsion_stiffness=np.array([t.stiffness for t in torsion]),
        coefficients=(
            FACE_SIGN[None, :, None] * coef[0][:, None, :],
            coef[1][:, None, :],
            coef[2][:, None, :],
            coef[3][:, None, :],
            collinear[:, None, None].astype(float),
        ),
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


# ----------------------------------------------------------------------------------------
# Poses, levers, stresses, deflection: vectorised over poses x notches x points
# ----------------------------------------------------------------------------------------


def branch_angles(design: Design, tensions: np.ndarray, branch: str = "loading") -> np.ndarray:
    """(P, N) rad: notch angles on a friction branch for bending tensions (P,) in N, with
    no gripper tension and no in-plane tip load.

    Exact for that case: the cable moment does not depend on the shape, so notch j only
    sees T_in,j = F_b exp(-+mu sum_{k<j} |theta_k|) and the fixed point of model.md §5 is
    solved notch by notch from the base (a tabulated inverse, vectorised over the poses).
    """
    if branch not in BRANCHES:
        raise ValueError(f"branch: {branch!r} must be one of {BRANCHES}")
    seg = _segment(design)
    tensions = np.atleast_1d(np.asarray(tensions, dtype=float))
    tensions = np.clip(tensions, 0.0, 0.25 * seg.unloading_offset)
    unloading = np.full(tensions.shape, branch == "unloading")
    return _poses(seg, tensions, unloading)


def _poses(seg: _Segment, tensions: np.ndarray, unloading: np.ndarray) -> np.ndarray:
    """(P, N) notch angles for tensions (P,) N, each row on its own branch."""
    mu = seg.design.cables.friction
    sign = np.where(unloading, mu, -mu)
    shift = np.where(unloading, seg.unloading_offset, 0.0)
    out = np.empty((len(tensions), seg.count))
    t_in = tensions.copy()
    for j in range(seg.count):
        theta = np.interp(t_in + shift, seg.tension_nodes[j], seg.angle_nodes[j])
        out[:, j] = theta
        t_in *= np.exp(sign * np.abs(theta))
    return out


def _sample_poses(
    seg: _Segment, names: tuple[str, ...], samples: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Branch index (P,), tensions (P,) N and angles (P, N) rad: `samples` poses per branch
    from F_b = 0 to the tension closing every notch, evenly spaced in Theta (a first pass
    even in tension locates where Theta moves; the second inverts Theta(F_b))."""
    first = FIRST_PASS_POSES
    top = np.array([min(seg.closing_tension[name], MAX_TENSION_N) for name in names])
    if not np.all(np.isfinite(top)):
        top = np.zeros(len(names))
    unloading = np.array([name == "unloading" for name in names])
    coarse = (top[:, None] * np.linspace(0.0, 1.0, first)).ravel()
    total = _poses(seg, coarse, np.repeat(unloading, first)).sum(axis=1).reshape(len(names), -1)
    tensions = np.empty((len(names), samples))
    for b in range(len(names)):
        run = np.maximum.accumulate(total[b])
        keep = np.concatenate([[True], np.diff(run) > 0.0])
        grid = coarse.reshape(len(names), -1)[b]
        tensions[b] = np.interp(np.linspace(run[0], run[-1], samples), run[keep], grid[keep])
        tensions[b, 0], tensions[b, -1] = 0.0, top[b]
    flat_unloading = np.repeat(unloading, samples)
    branch = np.repeat(np.arange(len(names)), samples)
    return branch, tensions.ravel(), _poses(seg, tensions.ravel(), flat_unloading)


class _Levers(NamedTuple):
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


def _levers(seg: _Segment, angles: np.ndarray, tube: bool = True) -> _Levers:
    """Jaw-point levers for poses (P, N) rad. Positions are complex z + i x in the bending
    plane; a frame of heading phi is exp(i phi) (bending towards +x), as in solvers/chain.py.
    `tube=False` skips the uncut-tube compliance (then zeros)."""
    notches = seg.design.notches
    head = np.zeros_like(angles)
    np.cumsum(angles[:, :-1], axis=1, out=head[:, 1:])
    rot = np.exp(1j * head)
    half = np.exp(0.5j * angles)
    after = rot * half * half
    h, xn = seg.widths, seg.neutral_x
    # Tube-axis chord of a notch bending by theta about its neutral axis at x = xn.
    disp = rot * (h * half * np.sinc(angles / (2.0 * np.pi)) + 1j * xn * (1.0 - half * half))
    steps = disp.copy()
    steps[:, :-1] += after[:, :-1] * seg.spacings
    reach = notches.base_length + np.cumsum(steps, axis=1)
    start = np.concatenate([np.full((len(angles), 1), notches.base_length), reach[:, :-1]], axis=1)
    end = reach[:, -1]
    jaw = (end + after[:, -1] * (notches.tip_length + seg.design.gripper.length))[:, None]
    quarter = np.exp(0.25j * angles)
    mid_chord = 0.5 * h * quarter * np.sinc(angles / (4.0 * np.pi)) + 1j * xn * (1.0 - half)
    mid = _local(jaw, start + rot * mid_chord, rot * half)
    faces = np.stack([_local(jaw, start, rot), _local(jaw, start + disp, after)], axis=-1)
    compliance = _tube_compliance(seg, jaw, start, end, after) if tube else np.zeros(len(jaw))
    return _Levers(faces.imag, faces.real, mid.imag, mid.real, compliance)


def _tube_compliance(
    seg: _Segment, jaw: np.ndarray, start: np.ndarray, end: np.ndarray, after: np.ndarray
) -> np.ndarray:
    """(P,) mm/N at the jaw point from the uncut tube pieces (base, rings, tip) as straight
    elastic beams: Castigliano with M_x = (r_z - s) F and T = r_x F along each piece."""
    notches = seg.design.notches
    ring_start = start[:, 1:] - after[:, :-1] * seg.spacings
    origin = np.concatenate([np.zeros((len(jaw), 1)), ring_start, end[:, None]], axis=1)
    unit = np.concatenate([np.ones((len(jaw), 1)), after], axis=1)
    length = np.concatenate([[notches.base_length], seg.spacings, [notches.tip_length]])
    rel = _local(jaw, origin, unit)
    material = seg.design.material
    r_o, r_i = seg.design.tube.outer_radius, seg.design.tube.inner_radius
    inertia = 0.25 * math.pi * (r_o**4 - r_i**4)
    bending = rel.real**2 * length - rel.real * length**2 + length**3 / 3.0
    twisting = rel.imag**2 * length * (1.0 + material.poisson_ratio)  # E/G = 2 (1 + nu), J = 2 I
    return np.sum(bending + twisting, axis=1) / (material.youngs_modulus * inertia)


class _Stress(NamedTuple):
    """Stress at points for given loads (arrays broadcast together), MPa."""

    normal: np.ndarray
    shear: np.ndarray
    von_mises: np.ndarray


def _stress(torque: np.ndarray, moment: np.ndarray, force: float, coef: tuple[Any, ...]) -> _Stress:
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
    return _Stress(normal, shear, np.sqrt(normal**2 + 3.0 * shear**2))


class _Field(NamedTuple):
    """Load effects of the transverse tip force for poses (P, N)."""

    torque: np.ndarray
    """(P, N, 2) N·mm at the two faces, about the shear centre (bilateral: the tube axis)."""
    moment: np.ndarray
    """(P, N, 2) N·mm, transverse bending M_x = r_z F_t at the two faces."""
    stress: _Stress
    """(P, N, 2, Q) MPa at the check points of both faces."""
    deflection: np.ndarray
    """(P,) mm, Castigliano tip deflection from the notches (rings, gripper rigid)."""
    tube_deflection: np.ndarray
    """(P,) mm, what the uncut tube pieces (base, rings, tip) would add."""


def _field(
    seg: _Segment, angles: np.ndarray, points: np.ndarray | None = None, tube: bool = True
) -> _Field:
    """Load effects for poses (P, N) rad at all check points (or the `points` subset)."""
    lev = _levers(seg, angles, tube)
    force = seg.design.load.transverse_tip_force
    torque = force * (lev.lateral + seg.lever_offset[:, None])
    moment = force * lev.axial
    coef = seg.coefficients
    if points is not None:
        coef = (*(c[..., points] for c in coef[:4]), coef[4])
    stress = _stress(torque[..., None], moment[..., None], force, coef)
    youngs = seg.design.material.youngs_modulus
    arm = lev.mid_lateral + seg.lever_offset
    compliance = lev.mid_axial**2 * seg.widths / (youngs * seg.i_transverse)
    compliance = compliance + arm**2 / seg.torsion_stiffness
    return _Field(torque, moment, stress, force * compliance.sum(axis=1), force * lev.tube)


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
    seg = _segment(design)
    j = int(notch_index)
    if not 0 <= j < seg.count:
        raise IndexError(f"notch_index {notch_index} is not in [0, {seg.count})")
    points = np.asarray(points_xy, dtype=float).reshape(-1, 2)
    lev = _levers(seg, np.asarray(state.angles, dtype=float)[None, :])
    force = design.load.transverse_tip_force
    along = np.clip(np.asarray(along, dtype=float), -1.0, 1.0)
    weight = 0.5 * (1.0 + along)  # 0 at the proximal face, 1 at the distal face
    lateral, axial = lev.lateral[0, j], lev.axial[0, j]
    torque = force * (lateral[0] + weight * (lateral[1] - lateral[0]) + seg.lever_offset[j])
    moment = force * (axial[0] + weight * (axial[1] - axial[0]))
    coef = _coefficients(seg.sections[j], float(seg.widths[j]), seg.torsion[j], points, along)
    stress = _stress(torque, moment, force, coef)
    allowable = design.material.first_yield_stress / design.load.safety_factor
    return PointStress(stress.von_mises, stress.von_mises / allowable)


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
    """mm, notches only (rings and gripper rigid)."""
    tube_deflection: float
    """mm, the uncut tube pieces' share if they were elastic."""
    points: tuple[str, ...]
    """Labels of the check points: corners A-D of each beam, then the mid-plane points."""


def load_response(design: Design, angles: np.ndarray) -> LoadResponse:
    """Transverse-load effects for notch angles (N,) rad (any pose, e.g. `solve(...).angles`)."""
    seg = _segment(design)
    theta = np.asarray(angles, dtype=float).reshape(1, seg.count)
    fld = _field(seg, theta)
    allowable = design.material.first_yield_stress / design.load.safety_factor
    vm = fld.stress.von_mises[0]
    return LoadResponse(
        bending_angle=float(theta.sum()),
        torsion=fld.torque[0],
        transverse_moment=fld.moment[0],
        normal_stress=fld.stress.normal[0],
        von_mises=vm,
        utilisation=vm.max(axis=(1, 2)) / allowable,
        tip_deflection=float(fld.deflection[0]),
        tube_deflection=float(fld.tube_deflection[0]),
        points=seg.labels,
    )


# ----------------------------------------------------------------------------------------
# The sweep over the reachable poses and the check
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BranchCurve:
    """Transverse-load results along one friction branch, evenly spaced in Theta."""

    branch: str
    """"loading" (cable pulled in) or "unloading" (cable let out)."""
    bending_tension: np.ndarray
    """(P,) N at the actuator."""
    bending_angle: np.ndarray
    """(P,) rad, Theta."""
    utilisation: np.ndarray
    """(P,) max over notches and check points."""
    tip_deflection: np.ndarray
    """(P,) mm under the transverse load (notches; rings and gripper rigid)."""
    governing_notch: np.ndarray
    """(P,) 0-based notch of the max utilisation."""

    def to_dict(self) -> dict[str, Any]:
        """Plot data with units in the keys."""
        return {
            "bending_tension_n": self.bending_tension.tolist(),
            "bending_angle_deg": np.degrees(self.bending_angle).tolist(),
            "utilisation": self.utilisation.tolist(),
            "tip_deflection_mm": self.tip_deflection.tolist(),
            "governing_notch": (self.governing_notch + 1).tolist(),
        }


class _Sweep(NamedTuple):
    branch: np.ndarray
    """(P,) index into `names`."""
    names: tuple[str, ...]
    tensions: np.ndarray
    angles: np.ndarray
    field: _Field
    utilisation: np.ndarray
    """(P, N, 2, Q)."""


def _sweep(
    seg: _Segment,
    samples: int,
    extra: np.ndarray | None = None,
    points: np.ndarray | None = None,
    tube: bool = True,
) -> _Sweep:
    """Both friction branches (one when mu = 0), plus `extra` poses (M, N) labelled
    "current"; `points` and `tube` as in `_field`."""
    names = BRANCHES if seg.design.cables.friction > 0.0 else BRANCHES[:1]
    branch, tensions, angles = _sample_poses(seg, names, samples)
    if extra is not None:
        extra = np.atleast_2d(extra)
        names = (*names, "current")
        branch = np.concatenate([branch, np.full(len(extra), len(names) - 1)])
        tensions = np.concatenate([tensions, np.full(len(extra), np.nan)])
        angles = np.vstack([angles, extra])
    fld = _field(seg, angles, points, tube)
    allowable = seg.design.material.first_yield_stress / seg.design.load.safety_factor
    return _Sweep(branch, names, tensions, angles, fld, fld.stress.von_mises / allowable)


def _closure_strain(seg: _Segment) -> np.ndarray:
    """(N,) extreme-fibre strain when each notch closes (c_max / r_t for a plain notch)."""
    return np.abs(seg.closure - seg.rest) / seg.widths * seg.extreme_fibre


@dataclass(frozen=True)
class Evaluation:
    """The numbers the optimiser constrains (a check without messages or current pose)."""

    utilisation: float
    """Max σ_vm / allowable over both branches, every notch, face and check point."""
    tip_deflection: float
    """mm, max over the sweep."""
    closure_strain: float
    """Max over notches of the strain at closure."""
    closing_tension: float
    """N, bending tension that closes every notch on the loading branch (inf: cannot)."""
    bending_angle_max: float
    """rad, Theta with every notch closed."""


def evaluate(design: Design, samples: int = POSES_PER_BRANCH) -> Evaluation:
    """Constraint values of a design over its reachable poses (no gripper tension)."""
    seg = _segment(design)
    sweep = _sweep(seg, samples, points=seg.primary, tube=False)
    return Evaluation(
        utilisation=float(sweep.utilisation.max()),
        tip_deflection=float(sweep.field.deflection.max()),
        closure_strain=float(_closure_strain(seg).max()),
        closing_tension=seg.closing_tension["loading"],
        bending_angle_max=float(np.sum(seg.closure)),
    )


@dataclass(frozen=True)
class Governing:
    """Where and when the utilisation peaks."""

    notch: int
    """1-based, base first."""
    corner: str
    """"A"-"D": the worst corner of that notch face (even when the mid-plane governs)."""
    location: str
    """"corner A" ... "corner D" or "mid-plane": the check point with the peak."""
    beam: str
    """"+y", "-y" (bilateral beams) or "spine"."""
    face: str
    """"proximal" or "distal" face of the notch."""
    branch: str
    """"loading", "unloading" or "current"."""
    bending_angle: float
    """rad, Theta of the governing pose."""
    bending_tension: float | None
    """N, actuator tension of that pose (None for the current pose with a gripper)."""
    von_mises: float
    """MPa."""
    utilisation: float
    normal_stress: float
    """MPa, σ_z at the governing point."""
    torsion_normal_stress: float
    """MPa, the torsion (guided-beam / warping) part of σ_z."""
    bending_normal_stress: float
    """MPa, the transverse-bending part of σ_z."""
    shear_stress: float
    """MPa."""
    torsion: float
    """N·mm at that face."""
    transverse_moment: float
    """N·mm at that face."""

    def to_dict(self) -> dict[str, Any]:
        """JSON keys with units."""
        return {
            "notch": self.notch,
            "corner": self.corner,
            "location": self.location,
            "beam": self.beam,
            "face": self.face,
            "branch": self.branch,
            "bending_angle_deg": math.degrees(self.bending_angle),
            "bending_tension_n": self.bending_tension,
            "von_mises_mpa": self.von_mises,
            "utilisation": self.utilisation,
            "normal_stress_mpa": self.normal_stress,
            "torsion_normal_stress_mpa": self.torsion_normal_stress,
            "bending_normal_stress_mpa": self.bending_normal_stress,
            "shear_stress_mpa": self.shear_stress,
            "torsion_nmm": self.torsion,
            "transverse_moment_nmm": self.transverse_moment,
        }


@dataclass(frozen=True)
class Criterion:
    """One pass/fail criterion of the check."""

    name: str
    value: float
    limit: float
    unit: str
    ok: bool

    def to_dict(self) -> dict[str, Any]:
        """JSON form (a value that cannot be reached is null)."""
        value = self.value if math.isfinite(self.value) else None
        return {"name": self.name, "value": value, "limit": self.limit, "unit": self.unit,
                "ok": self.ok}  # fmt: skip


@dataclass(frozen=True)
class CheckResult:
    """Stress check of a design under its transverse tip load over the reachable poses."""

    design: Design
    passes: bool
    """Every criterion met."""
    utilisation: float
    """Max σ_vm / (σ_y / SF) over the sweep and the current pose."""
    max_von_mises: float
    """MPa."""
    allowable_stress: float
    """MPa, σ_y / SF."""
    governing: Governing
    bending_angle_max: float
    """rad, Theta with every notch closed (geometric range)."""
    bending_angle_reached: float
    """rad, largest Theta of the sweep (less when closing needs more than 1000 N)."""
    closure_strain: float
    """Max strain at notch closure."""
    actuation_strain: float
    """Max bending strain at the current pose."""
    closing_tension: float
    """N, bending tension that closes every notch on the loading branch (inf: cannot)."""
    tip_deflection: float
    """mm, max over the sweep (notches; rings and gripper rigid)."""
    tip_deflection_current: float
    """mm, at the current pose."""
    tube_deflection: float
    """mm, what elastic uncut tube pieces would add at the pose of max tip deflection."""
    notch_utilisation: np.ndarray
    """(N,) at the governing pose."""
    notch_utilisation_max: np.ndarray
    """(N,) max over every pose."""
    current_utilisation: np.ndarray
    """(N,) at the current pose."""
    current_bending_angle: float
    """rad."""
    curves: tuple[BranchCurve, ...]
    criteria: tuple[Criterion, ...]
    messages: tuple[str, ...]
    sweep_resolution: float
    """rad, largest Theta step between neighbouring sampled poses."""
    elapsed_ms: float

    def to_dict(self) -> dict[str, Any]:
        """The keys of `notchtube check --json` (interfaces.md) and plot data."""
        closing = self.closing_tension if math.isfinite(self.closing_tension) else None
        material = self.design.material
        return {
            "passes": self.passes,
            "utilisation": self.utilisation,
            "max_von_mises_mpa": self.max_von_mises,
            "allowable_stress_mpa": self.allowable_stress,
            "governing": self.governing.to_dict(),
            "bending_angle_max_deg": math.degrees(self.bending_angle_max),
            "bending_angle_reached_deg": math.degrees(self.bending_angle_reached),
            "closure_strain": self.closure_strain,
            "actuation_strain": self.actuation_strain,
            "yield_strain": material.yield_strain,
            "recoverable_strain": material.recoverable_strain,
            "closing_tension_n": closing,
            "tip_deflection_mm": self.tip_deflection,
            "tip_deflection_current_mm": self.tip_deflection_current,
            "tube_deflection_mm": self.tube_deflection,
            "notch_utilisation": self.notch_utilisation.tolist(),
            "notch_utilisation_max": self.notch_utilisation_max.tolist(),
            "current": {
                "bending_angle_deg": math.degrees(self.current_bending_angle),
                "utilisation": float(self.current_utilisation.max()),
                "notch_utilisation": self.current_utilisation.tolist(),
                "tip_deflection_mm": self.tip_deflection_current,
            },
            "curves": {c.branch: c.to_dict() for c in self.curves},
            "criteria": [c.to_dict() for c in self.criteria],
            "messages": list(self.messages),
            "sweep_resolution_deg": math.degrees(self.sweep_resolution),
            "torsion_model": TORSION_MODELS[self.design.notches.pattern],
            "elapsed_ms": self.elapsed_ms,
        }


def check(
    design: Design,
    bending_tension: float | None = None,
    gripper_tension: float | None = None,
    *,
    samples: int = POSES_PER_BRANCH,
) -> CheckResult:
    """Stress check under the design's transverse tip load (model.md §7).

    Sweeps Theta from the unloaded pose to every notch closed on the loading and the
    unloading branch (friction makes them differ: the poses between them are what the
    robot can reach), `samples` poses each, plus the current pose for the given tensions
    (N; default the design's `cables` values, gripper cable included). Criteria: stress
    utilisation <= 1, closure strain <= recoverable strain, tip deflection <= the
    optimisation limit, closing tension <= the optimisation limit.
    """
    start = time.perf_counter()
    seg = _segment(design)
    state = solve(design, bending_tension, gripper_tension, with_influence=False)
    sweep = _sweep(seg, samples, extra=state.angles)
    util = sweep.utilisation
    flat = int(np.argmax(util))
    p, j, f, q = np.unravel_index(flat, util.shape)
    governing = _governing(seg, sweep, int(p), int(j), int(f), int(q))
    current = util[-1].max(axis=(1, 2))
    sampled = sweep.branch < len(sweep.names) - 1
    curves = _curves(seg, sweep, sampled)
    defl = sweep.field.deflection[sampled]
    worst = int(np.argmax(defl))
    totals = sweep.angles[sampled].sum(axis=1)
    steps = [np.diff(c.bending_angle) for c in curves]
    material = design.material
    result = dict(
        design=design,
        utilisation=float(util.max()),
        max_von_mises=float(sweep.field.stress.von_mises.max()),
        allowable_stress=material.first_yield_stress / design.load.safety_factor,
        governing=governing,
        bending_angle_max=float(np.sum(seg.closure)),
        bending_angle_reached=float(totals.max()),
        closure_strain=float(_closure_strain(seg).max()),
        actuation_strain=state.max_strain,
        closing_tension=seg.closing_tension["loading"],
        tip_deflection=float(defl[worst]),
        tip_deflection_current=float(sweep.field.deflection[-1]),
        tube_deflection=float(sweep.field.tube_deflection[sampled][worst]),
        notch_utilisation=util[p].max(axis=(1, 2)),
        notch_utilisation_max=util.max(axis=(0, 2, 3)),
        current_utilisation=current,
        current_bending_angle=state.bending_angle,
        curves=curves,
        sweep_resolution=float(max(s.max() if len(s) else 0.0 for s in steps)),
    )
    criteria = _criteria(design, result)
    messages = _messages(design, seg, state, result, criteria)
    if not state.converged:
        messages.append(
            f"the current pose did not converge ({state.iterations} iterations); its "
            "stresses are approximate"
        )
    return CheckResult(
        passes=all(c.ok for c in criteria),
        criteria=criteria,
        messages=tuple(messages),
        elapsed_ms=(time.perf_counter() - start) * 1e3,
        **result,
    )


def _governing(seg: _Segment, sweep: _Sweep, p: int, j: int, f: int, q: int) -> Governing:
    stress = sweep.field.stress
    corners = [i for i, label in enumerate(seg.labels) if label in CORNERS]
    corner = corners[int(np.argmax(sweep.utilisation[p, j, f, corners]))]
    torque = float(sweep.field.torque[p, j, f])
    moment = float(sweep.field.moment[p, j, f])
    label = seg.labels[q]
    tension = float(sweep.tensions[p])
    return Governing(
        notch=j + 1,
        corner=seg.labels[corner],
        location=f"corner {label}" if label in CORNERS else label,
        beam=seg.beams[q],
        face=FACES[f],
        branch=sweep.names[int(sweep.branch[p])],
        bending_angle=float(sweep.angles[p].sum()),
        bending_tension=tension if math.isfinite(tension) else None,
        von_mises=float(stress.von_mises[p, j, f, q]),
        utilisation=float(sweep.utilisation[p, j, f, q]),
        normal_stress=float(stress.normal[p, j, f, q]),
        torsion_normal_stress=float(torque * seg.coefficients[0][j, f, q]),
        bending_normal_stress=float(moment * seg.coefficients[1][j, 0, q]),
        shear_stress=float(stress.shear[p, j, f, q]),
        torsion=torque,
        transverse_moment=moment,
    )


def _curves(seg: _Segment, sweep: _Sweep, sampled: np.ndarray) -> tuple[BranchCurve, ...]:
    per_pose = sweep.utilisation.max(axis=(2, 3))
    out = []
    for index, name in enumerate(sweep.names):
        rows = np.flatnonzero((sweep.branch == index) & sampled)
        if len(rows):
            out.append(
                BranchCurve(
                    branch=name,
                    bending_tension=sweep.tensions[rows],
                    bending_angle=sweep.angles[rows].sum(axis=1),
                    utilisation=per_pose[rows].max(axis=1),
                    tip_deflection=sweep.field.deflection[rows],
                    governing_notch=np.argmax(per_pose[rows], axis=1),
                )
            )
    return tuple(out)


def _criteria(design: Design, r: dict[str, Any]) -> tuple[Criterion, ...]:
    opt = design.optimisation
    rows = (
        ("stress utilisation", r["utilisation"], 1.0, ""),
        ("closure strain", r["closure_strain"], design.material.recoverable_strain, ""),
        ("tip deflection", r["tip_deflection"], opt.max_tip_deflection, "mm"),
        ("closing tension", r["closing_tension"], opt.max_bending_tension, "N"),
    )
    # A value on its limit up to rounding (e.g. a depth cut exactly to the strain limit) passes.
    return tuple(
        Criterion(name, value, limit, unit, value <= limit * (1.0 + LIMIT_TOLERANCE))
        for name, value, limit, unit in rows
    )


def _pct(value: float) -> str:
    return f"{100.0 * value:.2f} %"


def _messages(
    design: Design,
    seg: _Segment,
    state: State,
    r: dict[str, Any],
    criteria: tuple[Criterion, ...],
) -> list[str]:
    """Plain-language findings, each with what to change when a criterion fails."""
    g: Governing = r["governing"]
    ok = {c.name: c.ok for c in criteria}
    force = design.load.transverse_tip_force
    sf = design.load.safety_factor
    of = "of first yield" if sf == 1.0 else f"of first yield / safety factor {sf:g}"
    beam = "spine" if g.beam == "spine" else f"{g.beam} beam"
    where = f"notch {g.notch}, {g.location} ({beam}, {g.face} face)"
    at = f"at Θ = {math.degrees(g.bending_angle):.0f}° ({g.branch})"
    parts = (
        f"torsion gives {abs(g.torsion_normal_stress):.0f} MPa of the normal stress and "
        f"transverse bending {abs(g.bending_normal_stress):.0f} MPa, shear {g.shear_stress:.0f} MPa"
    )
    out = []
    if ok["stress utilisation"]:
        out.append(
            f"stress: peak {g.von_mises:.0f} MPa at {where} {at}, {100 * g.utilisation:.0f} % "
            f"{of}: passes under {force:g} N"
        )
    else:
        out.append(
            f"{where}: {g.von_mises:.0f} MPa {at}, {100 * g.utilisation:.0f} % {of}; {parts}; "
            "reduce the notch width or the gripper length, or cut shallower notches (wider beams)"
        )
    out.append(_strain_message(design, seg, r["closure_strain"]))
    eps = state.max_strain
    if eps > design.material.yield_strain:
        zone = (
            "within the recoverable strain (superelastic plateau)"
            if eps <= design.material.recoverable_strain
            else "BEYOND the recoverable strain (permanent set)"
        )
        out.append(
            f"actuation: at the current pose (Θ = {math.degrees(state.bending_angle):.0f}°) the "
            f"largest bending strain is {_pct(eps)}, past first yield "
            f"({_pct(design.material.yield_strain)}), {zone}"
        )
    limit = design.optimisation.max_tip_deflection
    tube = f"; elastic rings would add about {r['tube_deflection']:.3f} mm"
    if ok["tip deflection"]:
        out.append(
            f"tip deflection under {force:g} N: up to {r['tip_deflection']:.3f} mm over the "
            f"bending range (limit {limit:g} mm; notches only, rings and gripper rigid{tube})"
        )
    else:
        out.append(
            f"tip deflection under {force:g} N reaches {r['tip_deflection']:.3f} mm, above the "
            f"{limit:g} mm limit: use narrower notches or shallower cuts (stiffer beams){tube}"
        )
    closing = r["closing_tension"]
    cap = design.optimisation.max_bending_tension
    if not math.isfinite(closing):
        out.append("the bending cable has no moment arm: the cable cannot bend the segment")
    elif not ok["closing tension"]:
        out.append(
            f"closing every notch takes {closing:.1f} N of bending tension, above the "
            f"{cap:g} N limit: cut deeper notches (more flexible beams) or lower the friction"
        )
    if math.isfinite(closing) and r["bending_angle_reached"] < r["bending_angle_max"] - 1e-9:
        out.append(
            f"the sweep stops at {MAX_TENSION_N:g} N, Θ = "
            f"{math.degrees(r['bending_angle_reached']):.0f}° of the "
            f"{math.degrees(r['bending_angle_max']):.0f}° the notches allow"
        )
    return out


def _strain_message(design: Design, seg: _Segment, closure: float) -> str:
    """Closure strain against first yield and the recoverable strain (model.md §4)."""
    material = design.material
    eps_y, eps_r = material.yield_strain, material.recoverable_strain
    text = f"closure strain {_pct(closure)}"
    # Stop gap s that keeps the worst notch at a strain limit: strain = c_max s / (r_t h).
    per_gap = closure / np.where(design.notches.stop_gap > 0, design.notches.stop_gap, seg.widths)
    gap_y, gap_r = eps_y / float(per_gap.max()), eps_r / float(per_gap.max())
    kerf = design.manufacturing.kerf

    def gap(value: float, goal: str) -> str:
        if value < kerf:
            return (
                f"a stop gap to {goal} would have to be {value:.3f} mm, narrower than the "
                f"{kerf:g} mm kerf"
            )
        return f"a stop gap of {value:.3f} mm or less would {goal}"

    slack = 1.0 + LIMIT_TOLERANCE
    if closure <= eps_y * slack:
        return f"{text} stays below first yield ({_pct(eps_y)}): the notches close elastically"
    if closure <= eps_r * slack:
        return (
            f"{text} is past first yield ({_pct(eps_y)}) but within the recoverable strain "
            f"({_pct(eps_r)}): fully closed notches work in the superelastic plateau, as plain "
            f"notches usually do (model.md §4) — recoverable, with hysteresis; "
            f"{gap(gap_y, 'close them before first yield')}"
        )
    return (
        f"{text} exceeds the recoverable strain ({_pct(eps_r)}): closing the notches fully would "
        f"leave permanent set; cut deeper notches (the closure strain of a plain notch, "
        f"c_max / r_t, is set by the depth alone); {gap(gap_r, 'keep them recoverable')}"
    )


def benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """`notchtube bench` entry: the full check of a 20-notch design (D1 stretched, friction
    on), sweep of both branches, every notch, face and check point (target 20 ms median)."""
    from notchtube.solvers.timing import timeit

    design = Design.default().with_values({"notches.count": 20, "cables.friction": 0.15})
    check(design)  # builds the section tables once, as the dashboard does on a geometry edit
    row = timeit(lambda: check(design), 20 if quick else 100)
    return {"check_20_notches": {**row, "target_ms": 20.0}}
