"""Finite-element verification of the analytic notch model (`notchtube fea`, "Verify with FEA").
Loads the proximal notches with the wrenches of solvers.bending / solvers.stress and compares; no UI.

Two load cases on one factorisation, the model clamped at the segment base:
(a) the bending-cable moment of every notch (current tension), compared with the notch
rotation of Euler-Bernoulli beams between rigid rings, M h / (E₁ I); (b) the transverse
tip load's force, torsion and transverse moment at the stress check's governing pose,
compared with the corner stresses of docs/model.md §7. Each ring (the piece after a notch)
carries the difference of the wrenches of the notches either side of it as a rigid-body-
like body force, so every modelled notch carries the analytic model's wrench.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from notchtube.solvers.bending import State, segment_model, solve
from notchtube.solvers.design import Design, DesignError
from notchtube.solvers.fea.elastic import (
    ElasticModel,
    Wrench,
    assemble,
    body_load,
    cell_corner_von_mises,
    clamped_dofs,
    face_fit,
    gradients,
    hex_tube,
    solve_elastic,
    stress,
)
from notchtube.solvers.fea.mesh import DEFAULT_REFINEMENT, Divisions, TubeMesh, build_mesh
from notchtube.solvers.stress import (
    CORNERS,
    FACES,
    Governing,
    LoadResponse,
    check,
    load_response,
    section_stress,
)
from notchtube.solvers.stress import torsion_model as analytic_torsion

if TYPE_CHECKING:
    from notchtube.solvers.fea.ascut import RefinementStudy

Progress = Callable[[float, str], None]
"""progress(fraction in [0, 1], message): called between stages; raise from it to cancel."""

CORNER_INSET = 0.125
"""The "just inside" sample sits this fraction of the notch width h from the notch face
along the corner edge (the sharp re-entrant corner itself is singular in linear
elasticity, so values this close depend on the mesh)."""
HOT_SPOT = (0.25, 0.5)
"""Read-out points (fractions of h from the face) of the corner-edge stress, linearly
extrapolated to the face: the structural ("hot-spot") corner stress, free of the
singularity and converged at the default refinement."""
PLAIN_TUBE_LENGTH = 8.0
"""Plain-tube check: model length in outer radii; rotations measured between L/4 and L/2,
the wrench applied on [3L/4, L] (clear of the clamp and the loaded piece)."""
PLAIN_TUBE_CELLS = 8
"""Axial cells of the plain-tube model (beam-theory fields are quadratic in z: exact)."""
BEAM_LABELS = ("+y", "-y")


def _quiet(fraction: float, message: str) -> None:
    """Default progress callback: does nothing."""


# ----------------------------------------------------------------------------------------
# Results
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PlainTubeCheck:
    """Uncut tube on the same polar grid: FE rotations against beam theory."""

    bending_error: float
    """(FEA - beam theory) / beam theory, relative rotation under a pure moment."""
    torsion_error: float
    """(FEA - beam theory) / beam theory, relative twist under a pure torque."""
    bending_rotation: float
    """rad per N·mm over the measured length (FEA)."""
    torsion_rotation: float
    """rad per N·mm over the measured length (FEA)."""
    measured_length: float
    """mm between the two measured cross-sections."""
    elements: int

    def to_dict(self) -> dict[str, Any]:
        """JSON keys with units."""
        return {
            "bending_error": self.bending_error,
            "torsion_error": self.torsion_error,
            "bending_rotation_rad_per_nmm": self.bending_rotation,
            "torsion_rotation_rad_per_nmm": self.torsion_rotation,
            "measured_length_mm": self.measured_length,
            "elements": self.elements,
        }


@dataclass(frozen=True)
class CornerStress:
    """Stress at one corner of one notch face under the transverse load (MPa).

    On the corner edge both cut surfaces are traction-free, so the exact stress there is
    uniaxial along the edge (z): von Mises = |σ_zz|. The FE values are |σ_zz| read on the
    edge (the surface shear of a displacement FE is its least accurate part).
    """

    corner: str
    """"A"-"D"."""
    beam: str
    """"+y", "-y" (bilateral) or "spine"."""
    face: str
    """"proximal" or "distal"."""
    analytic: float
    """Von Mises at the corner on the face (docs/model.md §7, what the stress check uses)."""
    analytic_normal: float
    """σ_z at the corner on the face (signed)."""
    analytic_inset: float
    """Von Mises CORNER_INSET h inside the face."""
    fea: float
    """Structural corner stress at the face: the edge stress at HOT_SPOT h, extrapolated."""
    fea_inset: float
    """Edge stress CORNER_INSET h inside the face (mesh-dependent this close)."""

    def to_dict(self) -> dict[str, Any]:
        """JSON keys with units."""
        return {
            "corner": self.corner,
            "beam": self.beam,
            "face": self.face,
            "analytic_mpa": self.analytic,
            "analytic_normal_mpa": self.analytic_normal,
            "analytic_inset_mpa": self.analytic_inset,
            "fea_mpa": self.fea,
            "fea_inset_mpa": self.fea_inset,
        }


@dataclass(frozen=True)
class NotchComparison:
    """Analytic model against FEA for one notch."""

    notch: int
    """1-based, base first."""
    moment: float
    """N·mm, bending moment of case (a)."""
    rotation_analytic: float
    """rad, M h / (E₁ I): Euler-Bernoulli beams between rigid rings, linear material."""
    rotation_model: float
    """rad, the bending model's notch angle at that tension (two-domain law, closure)."""
    rotation_fea: float
    """rad, relative rotation of the ring faces either side of the notch (area-weighted
    rigid fit over each face)."""
    torsion: float
    """N·mm about the shear centre, case (b), at the notch's governing face."""
    transverse_moment: float
    """N·mm, M_x of case (b) at that face."""
    twist_analytic: float
    """rad, T / k_t (guided beams or open arc, solvers.stress)."""
    twist_fea: float
    """rad, relative rotation of the ring faces about the tube axis."""
    governing: CornerStress
    """The corner with the largest analytic stress of this notch (either face)."""
    corners: tuple[CornerStress, ...]
    """Every corner of both faces."""
    stress_fea_peak: float
    """MPa, largest FE von Mises at any vertex of the notch's cells (at the sharp re-entrant
    corners: grows with refinement, reported for completeness)."""

    def to_dict(self) -> dict[str, Any]:
        """The per-notch keys of `notchtube fea --json`."""
        g = self.governing
        return {
            "notch": self.notch,
            "moment_nmm": self.moment,
            "rotation_analytic_deg": math.degrees(self.rotation_analytic),
            "rotation_model_deg": math.degrees(self.rotation_model),
            "rotation_fea_deg": math.degrees(self.rotation_fea),
            "rotation_ratio": _ratio(self.rotation_fea, self.rotation_analytic),
            "torsion_nmm": self.torsion,
            "transverse_moment_nmm": self.transverse_moment,
            "twist_analytic_deg": math.degrees(self.twist_analytic),
            "twist_fea_deg": math.degrees(self.twist_fea),
            "twist_ratio": _ratio(self.twist_fea, self.twist_analytic),
            "corner": g.corner,
            "beam": g.beam,
            "face": g.face,
            "stress_analytic_mpa": g.analytic,
            "stress_analytic_normal_mpa": g.analytic_normal,
            "stress_fea_mpa": g.fea,
            "stress_ratio": _ratio(g.fea, g.analytic),
            "stress_analytic_inset_mpa": g.analytic_inset,
            "stress_fea_inset_mpa": g.fea_inset,
            "stress_ratio_inset": _ratio(g.fea_inset, g.analytic_inset),
            "stress_fea_peak_mpa": self.stress_fea_peak,
            "corners": [c.to_dict() for c in self.corners],
        }


def _ratio(value: float, reference: float) -> float | None:
    return value / reference if reference != 0.0 else None


@dataclass(frozen=True, eq=False)
class FeaSurface:
    """Outer skin of the FE mesh for display: triangles coloured by von Mises stress."""

    vertices: np.ndarray
    """(V, 3) mm, undeformed positions (tube frame: z axis, bending towards +x)."""
    triangles: np.ndarray
    """(T, 3) vertex indices, counter-clockwise seen from outside."""
    von_mises: np.ndarray
    """(V,) MPa, nodal average of the adjacent cells."""
    displacement: np.ndarray
    """(V, 3) mm."""


@dataclass(frozen=True, eq=False)
class FeaResult:
    """Outcome of `verify`: per-notch comparisons, plain-tube check, mesh and timing."""

    design: Design
    notches: int
    """Number of modelled notches K (the most proximal)."""
    refinement: int | Divisions
    ring_scale: float
    """Modulus factor of the base and rings (1: the real tube)."""
    elements: int
    dofs: int
    """Displacement unknowns, clamp included."""
    bending_tension: float
    """N, case (a) tension at the actuator."""
    tension_source: str
    """"design", "argument" or "first-yield reference" (the tension asked for was 0)."""
    governing: Governing
    """The stress check's governing point and pose (case (b))."""
    corner_inset: float
    """mm, distance of the stress sample points from the notch faces."""
    plain_tube: PlainTubeCheck
    comparisons: tuple[NotchComparison, ...]
    messages: tuple[str, ...]
    """Plain-language findings."""
    solve_s: float
    """s, wall time of the whole verification."""
    timings: dict[str, float]
    """s per stage."""
    factor_nnz: int
    """Non-zeros of the LU factors."""
    model: ElasticModel = field(repr=False)
    displacement: np.ndarray = field(repr=False)
    """(3N, 2) mm: case (a), case (b)."""
    study: RefinementStudy | None = None
    """The as-cut (filleted tetrahedra) refinement study of the governing corner stress,
    when `verify` was asked for one (`study_levels`)."""
    solver: str = "direct"
    """Linear solver of the hexahedral model: "direct" or "iterative" (CG + AMG)."""

    def to_dict(self) -> dict[str, Any]:
        """The keys of `notchtube fea --json`."""
        return {
            "design": self.design.name,
            "notches_modelled": self.notches,
            "refinement": self.refinement
            if isinstance(self.refinement, int)
            else vars(self.refinement),
            "divisions": vars(hex_tube(self.model).divisions),
            "ring_scale": self.ring_scale,
            "elements": self.elements,
            "dofs": self.dofs,
            "element_type": "27-node hexahedron (quadratic geometry and displacement)",
            "bending_tension_n": self.bending_tension,
            "bending_tension_source": self.tension_source,
            "governing": self.governing.to_dict(),
            "corner_inset_mm": self.corner_inset,
            "plain_tube": self.plain_tube.to_dict(),
            "notches": [c.to_dict() for c in self.comparisons],
            "messages": list(self.messages),
            "solve_s": self.solve_s,
            "timings_s": dict(self.timings),
            "factor_nnz": self.factor_nnz,
            "solver": self.solver,
            "converged": self.converged,
            "refinement_study": self.study.to_rows() if self.study is not None else [],
            "fillet_radius_mm": self.study.fillet_radius if self.study is not None else None,
        }

    @property
    def converged(self) -> bool:
        """The as-cut study's last two governing corner stresses agree within 5 % with
        filleted corners (False without a study, with one level, or sharp corners)."""
        return self.study is not None and self.study.converged

    def table(self) -> str:
        """Plain-text report (the text output of `notchtube fea`)."""
        g = self.governing
        lines = [
            f"FEA of the {self.notches} proximal notches of {self.design.name!r}: "
            f"{self.elements} hexahedra (27-node), {self.dofs} unknowns, {self.solve_s:.1f} s",
            f"plain tube vs beam theory: bending {100 * self.plain_tube.bending_error:+.3f} %, "
            f"torsion {100 * self.plain_tube.torsion_error:+.3f} %",
            f"(a) bending cable, F_b = {self.bending_tension:.3g} N ({self.tension_source})",
            "  notch  moment N·mm  analytic deg   FEA deg   FEA/analytic",
        ]
        for c in self.comparisons:
            lines.append(
                f"  {c.notch:5d}  {c.moment:11.4g}  {math.degrees(c.rotation_analytic):12.4g}  "
                f"{math.degrees(c.rotation_fea):8.4g}   {c.rotation_fea / c.rotation_analytic:12.3f}"
            )
        lines += [
            f"(b) transverse tip load at Θ = {math.degrees(g.bending_angle):.1f}° ({g.branch}), "
            f"governing: notch {g.notch} corner {g.corner}",
            "  notch  corner          analytic MPa  FEA MPa  ratio   inset: analytic  FEA"
            "   peak MPa",
        ]
        for c in self.comparisons:
            k = c.governing
            lines.append(
                f"  {c.notch:5d}  {k.corner} {k.beam:>5s} {k.face:8s} {k.analytic:8.0f}  "
                f"{k.fea:8.0f}  {k.fea / k.analytic:5.2f}   {k.analytic_inset:13.0f}  "
                f"{k.fea_inset:4.0f}   {c.stress_fea_peak:8.0f}"
            )
        if self.study is not None:
            lines.append(
                "as-cut model (10-node tetrahedra, fillet "
                f"{self.study.fillet_radius:g} mm): governing corner von Mises per refinement"
            )
            lines.append("  level  unknowns  stress MPa  solver       s")
            for lv in self.study.levels:
                flag = "  (singular)" if self.study.singular else ""
                lines.append(
                    f"  {lv.refinement:5d}  {lv.unknowns:8d}  {lv.governing_stress:10.0f}  "
                    f"{lv.method:9s} {lv.seconds:5.1f}{flag}"
                )
            lines.append("  converged" if self.converged else "  NOT converged")
        else:
            lines.append(
                "as-cut refinement study not run (notchtube fea --as-cut): the hex model's "
                "corners are sharp, so its corner stresses are mesh-dependent, not converged"
            )
        lines += [f"- {m}" for m in self.messages]
        return "\n".join(lines)

    def surface(self, case: str = "transverse") -> FeaSurface:
        """Outer skin with nodal von Mises stress of case "transverse" (b) or "bending" (a)."""
        if case not in ("bending", "transverse"):
            raise ValueError(f"case: {case!r} must be 'bending' or 'transverse'")
        return skin(self.model, self.displacement[:, 0 if case == "bending" else 1])


def skin(model: ElasticModel, u: np.ndarray) -> FeaSurface:
    """Boundary quads of the mesh as outward triangles with nodal-average von Mises (MPa)."""
    mesh = model.tube.mesh
    cells = np.arange(mesh.t.shape[1])
    corner_vm = cell_corner_von_mises(model, u, cells)  # (8, E)
    vertices = mesh.t.max() + 1
    total = np.zeros(vertices)
    count = np.zeros(vertices)
    np.add.at(total, mesh.t, corner_vm)
    np.add.at(count, mesh.t, 1.0)
    facets = mesh.boundary_facets()
    quads = mesh.facets[:, facets]  # (4, F), cyclic
    owner = mesh.f2t[0, facets]
    points = mesh.doflocs[:, :vertices]
    centre = points[:, quads].mean(axis=1)
    normal = np.cross(
        points[:, quads[1]] - points[:, quads[0]], points[:, quads[2]] - points[:, quads[0]], axis=0
    )
    outward = np.einsum("if,if->f", normal, centre - points[:, mesh.t[:, owner]].mean(axis=1)) > 0
    quads = np.where(outward, quads, quads[::-1])
    triangles = np.hstack([quads[[0, 1, 2]], quads[[0, 2, 3]]]).T
    used, triangles = np.unique(triangles, return_inverse=True)
    return FeaSurface(
        vertices=points[:, used].T.copy(),
        triangles=triangles.reshape(-1, 3),
        von_mises=(total / np.maximum(count, 1.0))[used],
        displacement=u.reshape(-1, 3)[used],
    )


# ----------------------------------------------------------------------------------------
# Analytic side: tensions, poses, wrenches
# ----------------------------------------------------------------------------------------


def reference_tension(design: Design) -> float:
    """N: bending tension that brings the first notch's extreme fibre to first yield
    (frictionless estimate M_y / arm): the top of the range where a linear FEA and the
    two-domain model describe the same material."""
    model = segment_model(design)
    section = model.sections[0]
    moment = design.material.first_yield_stress * section.i_bend / section.extreme_fibre
    arm = float(model.arm[0])
    if arm <= 0.0:
        raise DesignError("cables.bending_cable_offset", "the bending cable has no moment arm")
    return moment / arm


def _governing_state(design: Design, governing: Governing) -> State:
    """The pose of the stress check's governing point (no gripper tension on the sampled
    branches, the design's tensions for the "current" pose)."""
    if governing.branch == "current" or governing.bending_tension is None:
        return solve(design, with_influence=False)
    return solve(
        design,
        governing.bending_tension,
        0.0,
        unloading=governing.branch == "unloading",
        with_influence=False,
    )


def _ring_loads(model: ElasticModel, wrenches: list[Wrench]) -> np.ndarray:
    """(3N,) loads: the ring after notch j carries wrench_j - wrench_{j+1} (the last ring the
    whole last wrench), so notch j transmits exactly wrench_j."""
    tube = model.tube
    load = np.zeros(model.dofs)
    for j, own in enumerate(wrenches):
        if j + 1 < len(wrenches):
            nxt = wrenches[j + 1]
            own = Wrench(own.force - nxt.force, own.moment - nxt.about(own.point), own.point)
        load += body_load(model, tube.part_cells(tube.notch_part(j, "ring")), own)
    return load


# ----------------------------------------------------------------------------------------
# FE post-processing
# ----------------------------------------------------------------------------------------


def _notch_rotations(model: ElasticModel, u: np.ndarray) -> np.ndarray:
    """(K, 3) rad: rotation of the distal ring face minus the proximal one, per notch."""
    tube = model.tube
    out = []
    for j in range(len(tube.sections)):
        part = tube.parts[tube.notch_part(j)]
        below = face_fit(model, u, part.k0, -1)
        above = face_fit(model, u, part.k1, +1)
        out.append(above.rotation - below.rotation)
    return np.array(out)


@dataclass(frozen=True)
class _Probes:
    """Stress sample points of one notch: (2 faces x 8 corners) flattened face-major."""

    cells: np.ndarray
    ref: np.ndarray
    """(3, 16) reference coordinates in `cells`."""
    xy: np.ndarray
    """(16, 2) mm, section coordinates."""
    along: np.ndarray
    """(16,) position along the notch in [-1, 1] (solvers.stress convention)."""


def _probes(tube: TubeMesh, notch: int, inset: float, side: str = "right") -> _Probes:
    """Points on each corner edge of the beams, `inset` (mm) inside from either face. A
    point on a cell face is read in the cell above it (side "right") or below ("left")."""
    part = tube.parts[tube.notch_part(notch)]
    section = tube.sections[notch]
    width = part.z1 - part.z0
    n_r = len(tube.radii) - 1
    lookup = -np.ones((n_r, tube.phi.shape[0] - 1, len(tube.z) - 1), dtype=int)
    lookup[tuple(tube.cells)] = np.arange(tube.elements)
    turn = 2.0 * math.pi
    cells, refs, xys, alongs = [], [], [], []
    for z, along in ((part.z0 + inset, -1.0 + 2.0 * inset / width),
                     (part.z1 - inset, 1.0 - 2.0 * inset / width)):  # fmt: skip
        k = int(np.clip(np.searchsorted(tube.z, z, side=side) - 1, part.k0, part.k1 - 1))  # type: ignore[call-overload]
        zeta = (z - tube.z[k]) / (tube.z[k + 1] - tube.z[k])
        for x, y in section.corners[: len(_corner_beams(section.pattern))]:
            radius, angle = math.hypot(x, y), math.atan2(y, x) % turn
            outer = abs(radius - tube.radii[-1]) < abs(radius - tube.radii[0])
            i, xi = (n_r - 1, 1.0) if outer else (0, 0.0)
            s = 2 * i + int(xi * 2)
            lo = tube.phi[:-1, s]
            span = tube.phi[1:, s] - lo
            offset = (angle - lo + 1e-12) % turn - 1e-12
            candidates = np.flatnonzero(
                (offset <= span + 1e-12) & tube.material[notch] & (lookup[i, :, k] >= 0)
            )
            j = int(candidates[0])
            eta = float(np.clip(offset[j] / span[j], 0.0, 1.0))
            cells.append(lookup[i, j, k])
            refs.append((xi, eta, zeta))
            xys.append((x, y))
            alongs.append(along)
    return _Probes(np.array(cells), np.array(refs).T, np.array(xys), np.array(alongs))


def _edge_stress(model: ElasticModel, u: np.ndarray, probes: _Probes) -> np.ndarray:
    """(P,) MPa, FE σ_zz at the probes (the stress along a corner edge)."""
    return stress(model, gradients(model, u, probes.cells, probes.ref))[:, 2, 2]


def _edge_stress_sides(model: ElasticModel, u: np.ndarray, notch: int, inset: float) -> np.ndarray:
    """(P,) MPa, σ_zz on the corner edges `inset` (mm) inside the faces, the mean of the
    cells either side where the point lies on a cell face (the stress of a displacement FE
    jumps there; reading one side biases the hot-spot extrapolation by a few %)."""
    tube = model.tube
    assert isinstance(tube, TubeMesh)
    above = _edge_stress(model, u, _probes(tube, notch, inset, "right"))
    below = _edge_stress(model, u, _probes(tube, notch, inset, "left"))
    return 0.5 * (above + below)


def _corner_beams(pattern: str) -> tuple[str, ...]:
    """Beam of each distinct section corner (solvers.stress check-point order): A-D of the
    +y and the -y beam (bilateral), A-D of the spine (unilateral)."""
    if pattern == "bilateral":
        return tuple(label for label in BEAM_LABELS for _ in CORNERS)
    return ("spine",) * len(CORNERS)


# ----------------------------------------------------------------------------------------
# The verification
# ----------------------------------------------------------------------------------------


def plain_tube_check(
    design: Design,
    refinement: int | Divisions = DEFAULT_REFINEMENT,
    notches: int = 3,
    method: str = "auto",
) -> PlainTubeCheck:
    """An uncut tube on the polar grid and wall layers of the notched model, clamped at
    z = 0: relative rotation of two cross-sections under a pure moment and a pure torque
    against beam theory, M L / (E I) and T L / (G J). `method`: linear solver
    (`elastic.solve_elastic`)."""
    r_o, r_i = design.tube.outer_radius, design.tube.inner_radius
    length = PLAIN_TUBE_LENGTH * r_o
    count = min(notches, design.notches.count)
    tube = build_mesh(design, count, refinement, plain_length=length, plain_cells=PLAIN_TUBE_CELLS)
    material = design.material
    model = assemble(tube, material.youngs_modulus, material.poisson_ratio)
    cells = np.flatnonzero(tube.z[tube.cells[2]] >= 0.75 * length - 1e-9)
    origin = np.zeros(3)
    loads = np.column_stack(
        [body_load(model, cells, Wrench(origin, axis, origin)) for axis in np.eye(3)[1:]]
    )
    solution = solve_elastic(model, clamped_dofs(model), loads, method)
    k1 = int(np.argmin(np.abs(tube.z - 0.25 * length)))
    k2 = int(np.argmin(np.abs(tube.z - 0.5 * length)))
    span = float(tube.z[k2] - tube.z[k1])
    inertia = 0.25 * math.pi * (r_o**4 - r_i**4)
    rotations = []
    for case, axis in ((0, 1), (1, 2)):
        u = solution.displacement[:, case]
        turn = face_fit(model, u, k2, -1).rotation - face_fit(model, u, k1, +1).rotation
        rotations.append(float(turn[axis]))
    bending = span / (material.youngs_modulus * inertia)
    torsion = span / (material.shear_modulus * 2.0 * inertia)
    return PlainTubeCheck(
        bending_error=rotations[0] / bending - 1.0,
        torsion_error=rotations[1] / torsion - 1.0,
        bending_rotation=rotations[0],
        torsion_rotation=rotations[1],
        measured_length=span,
        elements=tube.elements,
    )


@dataclass(frozen=True)
class _Analytic:
    """The analytic model's side of both load cases for the modelled notches."""

    tension: float
    """N, case (a) bending tension."""
    source: str
    bent: State
    """Case (a) equilibrium."""
    governing: Governing
    pose: State
    """Case (b): the governing pose."""
    response: LoadResponse
    """Case (b): the transverse load's effects in that pose."""
    bending: list[Wrench]
    """Per notch: the cable moment about the notch middle."""
    transverse: list[Wrench]
    """Per notch: force, M_x and torsion about the shear centre at the notch's governing face
    (the bent pose turns the lever within a notch, which a straight model cannot follow:
    matching the face that governs keeps the compared stresses on the same wrench)."""
    twist_stiffness: list[float]
    """N·mm/rad, k_t of every notch."""


def _analytic(design: Design, notches: int, bending_tension: float | None) -> _Analytic:
    """Tension, poses and per-notch wrenches of both load cases from solvers.bending/stress."""
    tension = design.cables.bending_tension if bending_tension is None else bending_tension
    source = "design" if bending_tension is None else "argument"
    if tension <= 0.0:
        tension, source = reference_tension(design), "first-yield reference"
    bent = solve(design, tension, with_influence=False)
    governing = check(design).governing
    pose = _governing_state(design, governing)
    response = load_response(design, pose.angles)
    n, material = design.notches, design.material
    force = np.array([0.0, design.load.transverse_tip_force, 0.0])
    bending, transverse, stiffness = [], [], []
    for j in range(notches):
        section = segment_model(design).sections[j]
        width, start = n.widths[j], n.notch_starts[j]
        middle = np.array([section.neutral_x, 0.0, start + 0.5 * width])
        bending.append(Wrench(np.zeros(3), np.array([0.0, bent.moments[j], 0.0]), middle))
        tors = analytic_torsion(section, width, material.youngs_modulus, material.shear_modulus)
        count = len(_corner_beams(section.pattern))
        face = int(np.argmax(response.von_mises[j, :, :count].max(axis=1)))
        point = np.array([tors.shear_centre_x, 0.0, start + face * width])
        moment = np.array([-response.transverse_moment[j, face], 0.0, response.torsion[j, face]])
        transverse.append(Wrench(force, moment, point))
        stiffness.append(tors.stiffness)
    return _Analytic(
        tension=float(tension),
        source=source,
        bent=bent,
        governing=governing,
        pose=pose,
        response=response,
        bending=bending,
        transverse=transverse,
        twist_stiffness=stiffness,
    )


def _corner_stresses(
    design: Design, model: ElasticModel, u: np.ndarray, analytic: _Analytic, j: int
) -> tuple[CornerStress, ...]:
    """Analytic and FE stress at every corner of both faces of notch j (case (b))."""
    tube = hex_tube(model)
    width = design.notches.widths[j]
    inset = _probes(tube, j, CORNER_INSET * width)
    edge_inset, edge_near, edge_far = (
        _edge_stress_sides(model, u, j, f * width) for f in (CORNER_INSET, *HOT_SPOT)
    )
    lever = HOT_SPOT[0] / (HOT_SPOT[1] - HOT_SPOT[0])
    hot_spot = np.abs(edge_near + lever * (edge_near - edge_far))
    inset_vm = section_stress(design, analytic.pose, j, inset.xy, inset.along).von_mises
    response = analytic.response
    beams = _corner_beams(tube.sections[j].pattern)
    count = len(beams)
    face_vm = response.von_mises[j, :, :count].ravel()
    face_normal = response.normal_stress[j, :, :count].ravel()
    return tuple(
        CornerStress(
            corner=CORNERS[i % len(CORNERS)],
            beam=beams[i % count],
            face=FACES[i // count],
            analytic=float(face_vm[i]),
            analytic_normal=float(face_normal[i]),
            analytic_inset=float(inset_vm[i]),
            fea=float(hot_spot[i]),
            fea_inset=float(abs(edge_inset[i])),
        )
        for i in range(2 * count)
    )


def verify(
    design: Design,
    notches: int = 3,
    refinement: int | Divisions = DEFAULT_REFINEMENT,
    *,
    bending_tension: float | None = None,
    ring_scale: float = 1.0,
    progress: Progress | None = None,
    study_levels: Sequence[int] | None = None,
    method: str = "auto",
) -> FeaResult:
    """Linear-elastic FEA (E₁, ν) of the `notches` most proximal notches, compared with the
    analytic model.

    `bending_tension` (N) for case (a): default the design's; when that is 0, the first-
    yield reference tension (`reference_tension`). Case (b) uses the stress check's
    governing pose. `ring_scale` multiplies the modulus of the base and the rings (a
    diagnostic: 1e3 makes them practically rigid, the analytic model's assumption).
    `progress(fraction, message)` is called between stages (raise from it to cancel). Pure
    function of its arguments: safe to run in a background thread.

    `study_levels` (ascending refinement levels, e.g. (1, 2, 3)) adds the as-cut refinement
    study (`ascut.refinement_study`: gmsh tetrahedra with the design's corner fillets, the
    same loads): the governing corner stress per level and `FeaResult.converged`. `method`
    picks the linear solver ("auto": direct up to `elastic.DIRECT_MAX_UNKNOWNS` unknowns,
    CG + AMG above; or "direct" / "iterative").
    """
    if not (math.isfinite(ring_scale) and ring_scale > 0.0):
        raise ValueError(f"ring_scale: {ring_scale!r} must be a positive number")
    report = progress or _quiet
    start = time.perf_counter()
    timings: dict[str, float] = {}

    def stage(name: str, fraction: float, message: str) -> None:
        timings[name] = time.perf_counter() - sum(timings.values()) - start
        report(fraction, message)

    report(0.0, "analytic model: bending state and stress check")
    tube = build_mesh(design, notches, refinement)  # validates notches and refinement first
    analytic = _analytic(design, notches, bending_tension)
    stage("analytic", 0.05, "plain tube: beam-theory check")
    plain = plain_tube_check(design, refinement, notches, method)
    material = design.material
    stage("plain_tube", 0.15, f"assembling the stiffness ({tube.elements} cells)")
    kinds = np.array([part.kind for part in tube.parts])[tube.cell_part]
    scale = np.where(kinds == "notch", 1.0, ring_scale) if ring_scale != 1.0 else None
    model = assemble(tube, material.youngs_modulus, material.poisson_ratio, scale)
    loads = np.column_stack(
        [_ring_loads(model, analytic.bending), _ring_loads(model, analytic.transverse)]
    )
    stage("assemble", 0.3, f"solving ({model.dofs} unknowns)")
    solution = solve_elastic(model, clamped_dofs(model), loads, method)
    done = 0.9 if study_levels is None else 0.5
    stage("solve", done, "post-processing: rotations and corner stresses")
    u_a, u_b = solution.displacement.T
    rotations, twists = _notch_rotations(model, u_a)[:, 1], _notch_rotations(model, u_b)[:, 2]
    rest = segment_model(design).rest
    rows = []
    for j, section in enumerate(tube.sections):
        corners = _corner_stresses(design, model, u_b, analytic, j)
        moment = float(analytic.bent.moments[j])
        wrench = analytic.transverse[j]
        cells = tube.part_cells(tube.notch_part(j))
        rows.append(
            NotchComparison(
                notch=j + 1,
                moment=moment,
                rotation_analytic=moment
                * design.notches.widths[j]
                / (material.youngs_modulus * section.i_bend),
                rotation_model=float(analytic.bent.angles[j] - rest[j]),
                rotation_fea=float(rotations[j]),
                torsion=float(wrench.moment[2]),
                transverse_moment=float(-wrench.moment[0]),
                twist_analytic=float(wrench.moment[2]) / analytic.twist_stiffness[j],
                twist_fea=float(twists[j]),
                governing=max(corners, key=lambda c: c.analytic),
                corners=corners,
                stress_fea_peak=float(cell_corner_von_mises(model, u_b, cells).max()),
            )
        )
    study = None
    if study_levels is not None:
        from notchtube.solvers.fea.ascut import refinement_study

        stage("post", 0.55, f"as-cut model with fillets: levels {list(study_levels)}")
        study = refinement_study(
            design, notches, tuple(study_levels), analytic=analytic, method=method
        )
        stage("study", 1.0, "done")
    else:
        stage("post", 1.0, "done")
    comparisons = tuple(rows)
    return FeaResult(
        design=design,
        notches=notches,
        refinement=refinement,
        ring_scale=float(ring_scale),
        elements=tube.elements,
        dofs=model.dofs,
        bending_tension=analytic.tension,
        tension_source=analytic.source,
        governing=analytic.governing,
        corner_inset=CORNER_INSET * min(design.notches.widths[:notches]),
        plain_tube=plain,
        comparisons=comparisons,
        messages=tuple(
            _messages(plain, comparisons) + ([study.message()] if study is not None else [])
        ),
        solve_s=time.perf_counter() - start,
        timings=timings,
        factor_nnz=solution.factor_nnz,
        model=model,
        displacement=solution.displacement,
        study=study,
        solver=solution.method,
    )


def _messages(plain: PlainTubeCheck, rows: tuple[NotchComparison, ...]) -> list[str]:
    """Findings a person can act on."""
    out = [
        f"plain tube: FEA vs beam theory {100 * plain.bending_error:+.2f} % in bending, "
        f"{100 * plain.torsion_error:+.2f} % in torsion"
    ]
    rot = [c.rotation_fea / c.rotation_analytic for c in rows if c.rotation_analytic]
    if rot:
        out.append(
            f"notch rotation: FEA / analytic = {min(rot):.2f}-{max(rot):.2f} (Euler-Bernoulli "
            "beams between rigid rings leave out the rotation of the beam roots in the rings)"
        )
    twist = [c.twist_fea / c.twist_analytic for c in rows if c.twist_analytic]
    if twist:
        out.append(
            f"notch twist under the transverse load: FEA / analytic = {min(twist):.1f}-"
            f"{max(twist):.1f} (shear deformation of the short beams and the rings' "
            "flexibility): the analytic tip deflection is optimistic by about as much"
        )
    g = max(rows, key=lambda c: c.governing.analytic).governing
    out.append(
        f"governing corner {g.corner} ({g.beam} beam, {g.face} face): FEA structural stress "
        f"{g.fea:.0f} MPa vs analytic {g.analytic:.0f} MPa (von Mises; σ_z "
        f"{abs(g.analytic_normal):.0f} MPa); {CORNER_INSET:g} h inside the face FEA "
        f"{g.fea_inset:.0f} MPa vs analytic {g.analytic_inset:.0f} MPa"
    )
    return out
