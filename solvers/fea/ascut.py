"""The as-cut FE set-up (gmsh tetrahedra with the laser's fillets): corner stress that converges,
the refinement study of `notchtube fea`, and the cross-check against the hexahedral set-up; no UI.

Same loads as `verify.verify` (the analytic wrenches of every notch, applied as body forces
on the rings, the model clamped at z = 0), but on `cutmesh.build_cut_mesh`: the windows
have their corner fillets, so the stress at the governing corner is finite and converges
under refinement (a sharp corner, fillet radius 0, is singular: its peak grows without
bound). The governing corner stress is the largest nodal-averaged von Mises stress on the
surface within `corner_radius` of the governing corner point (the fillet root lies there).
Rotations are area-weighted rigid fits of the displacement over cross-sections just
outside each notch face, like `elastic.face_fit` on the hexahedra.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from notchtube.solvers.design import Design
from notchtube.solvers.fea._tie import solve_segment
from notchtube.solvers.fea.cutmesh import CutMesh, build_cut_mesh
from notchtube.solvers.fea.elastic import (
    ElasticModel,
    RigidMotion,
    assemble_cut,
    clamped_dofs,
    gradients,
    rigid_fit,
    solve_elastic,
    stress,
    von_mises,
)
from notchtube.solvers.fea.verify import (
    PLAIN_TUBE_LENGTH,
    PlainTubeCheck,
    _Analytic,
    _analytic,
    _corner_beams,
    end_couples,
    segment_loads,
)
from notchtube.solvers.sections import section_for

CONVERGED = 0.05
"""The study is converged when its last two governing stresses differ by less than this."""
FACE_OFFSET = 1e-3
"""Cross-sections of the rotation fits sit this fraction of h outside the notch faces."""
FIT_POINTS = (4, 128)
"""Gauss points through the wall and equally spaced angles of a cross-section fit."""
NEWTON_STEPS = 4
"""Newton steps from the straight-sided guess to a point's reference coordinates."""


@dataclass(frozen=True)
class CutLevel:
    """One level of the as-cut model: size, solve and the per-notch read-outs."""

    refinement: int
    unknowns: int
    """Displacement unknowns (clamp included)."""
    elements: int
    """10-node tetrahedra."""
    governing_stress: float
    """MPa, peak von Mises at the governing corner (`verify`'s case (b_j) of its notch)."""
    governing_notch: int
    """1-based notch of the governing corner."""
    rotations: tuple[float, ...]
    """rad per notch, case (a): relative rotation of the faces about y."""
    twists: tuple[float, ...]
    """rad per notch, case (c) (the mid-notch wrenches, as `verify`'s twist): relative
    rotation of the faces about z."""
    corner_stresses: tuple[float, ...]
    """MPa per notch: peak von Mises at the notch's own governing corner, under the
    governing notch's case (b_j) (the governing notch's is `verify`'s)."""
    method: str
    """Linear solver: "direct" or "iterative"."""
    iterations: int
    """CG iterations of the slower load case (0: direct solve)."""
    seconds: float
    """s, wall time of this level (mesh, assembly, solve, read-out)."""

    def to_dict(self, singular: bool) -> dict[str, Any]:
        """One row of the JSON `refinement_study`."""
        return {
            "refinement": self.refinement,
            "unknowns": self.unknowns,
            "governing_stress_mpa": self.governing_stress,
            "singular": singular,
            "elements": self.elements,
            "solver": self.method,
            "iterations": self.iterations,
            "seconds": self.seconds,
        }


@dataclass(frozen=True)
class RefinementStudy:
    """Governing corner stress of the as-cut model at successive refinement levels."""

    levels: tuple[CutLevel, ...]
    fillet_radius: float
    """mm, the modelled corner radius (0: sharp windows, singular)."""
    kerf: float
    """mm, the design's kerf (a real cut corner is at least this round: radius kerf / 2)."""

    @property
    def singular(self) -> bool:
        """Sharp windows: the corner stress has no finite limit."""
        return self.fillet_radius <= 0.0

    @property
    def change(self) -> float | None:
        """Relative change of the governing stress between the last two levels."""
        if len(self.levels) < 2:
            return None
        a, b = self.levels[-2].governing_stress, self.levels[-1].governing_stress
        return abs(b - a) / abs(b) if b else None

    @property
    def converged(self) -> bool:
        """Last two levels within CONVERGED, and the corner filleted."""
        change = self.change
        return not self.singular and change is not None and change < CONVERGED

    def to_rows(self) -> list[dict[str, Any]]:
        """The JSON `refinement_study`."""
        return [level.to_dict(self.singular) for level in self.levels]

    def message(self) -> str:
        """Plain-language verdict."""
        values = ", ".join(
            f"{lv.governing_stress:.0f} (level {lv.refinement})" for lv in self.levels
        )
        if self.singular:
            return (
                f"corner stress NOT meaningful: manufacturing.fillet_radius = 0 models sharp "
                f"window corners, which are singular (the peak grows with refinement: {values} "
                f"MPa); set the laser's corner radius (at least kerf / 2 = "
                f"{0.5 * self.kerf:g} mm)"
            )
        change = self.change
        if change is None:
            return f"corner stress {values} MPa with fillets: one level, convergence not assessed"
        verdict = "converged" if self.converged else "NOT converged"
        return (
            f"corner stress with {self.fillet_radius:g} mm fillets: {values} MPa, last change "
            f"{100 * change:.1f} % ({verdict}, limit {100 * CONVERGED:g} %)"
        )


def corner_radius(tube: CutMesh, width: float) -> float:
    """mm, radius of the ball about a corner point searched for its peak: the fillet and a
    margin (sharp corners: 0.1 h)."""
    return max(2.0 * tube.fillet_radius, 0.1 * width) + tube.corner_size


def corner_peaks(
    model: ElasticModel, u: np.ndarray, centres: np.ndarray, radius: float
) -> np.ndarray:
    """(C,) MPa, the largest nodal-averaged von Mises stress on the surface within `radius`
    (mm) of each centre (3, C)."""
    basis = model.basis
    mesh = basis.mesh
    surface = np.unique(basis.get_dofs(mesh.boundary_facets()).all())
    x = basis.doflocs[:, surface]
    near = np.linalg.norm(x[:, :, None] - centres[:, None, :], axis=0) < radius  # (S, C)
    wanted = surface[near.any(axis=1)]
    if len(wanted) == 0:
        return np.zeros(centres.shape[1])
    mask = np.zeros(basis.N, dtype=bool)
    mask[wanted] = True
    cells = np.flatnonzero(mask[basis.element_dofs].any(axis=0))
    ref = basis.elem.doflocs.T  # (3, nodal) reference node positions
    nodal = ref.shape[1]
    grad = gradients(model, u, np.tile(cells, nodal), np.repeat(ref, len(cells), axis=1))
    sigma = stress(model, grad).reshape(nodal, len(cells), 3, 3)
    total = np.zeros((basis.N, 3, 3))
    count = np.zeros(basis.N)
    dofs = basis.element_dofs[:, cells]
    np.add.at(total, dofs, sigma)
    np.add.at(count, dofs, 1.0)
    vm = von_mises(total[wanted] / count[wanted, None, None])
    out = np.zeros(centres.shape[1])
    inside = near[near.any(axis=1)]
    for c in range(centres.shape[1]):
        if inside[:, c].any():
            out[c] = float(vm[inside[:, c]].max())
    return out


LOCATE_PAIRS = 1 << 21
"""Cell-point pairs per block when locating points (bounds the (cells, points) arrays: ~50 MB)."""


def locate(model: ElasticModel, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cells (P,) and reference coordinates (3, P) of points x (3, P) mm inside the mesh.

    The cell: among the cells whose vertex bounding box meets the points' bounding box,
    the one whose straight-sided (vertex) tetrahedron holds the point most deeply (largest
    smallest barycentric coordinate; a point just outside every straight cell near a curved
    face takes the nearest). The reference point: that cell's affine inverse, then Newton
    on the curved (quadratic) mapping. Cost ~ candidates x points: a cross-section at z
    meets only the cells that cross that plane (a few thousand, not the whole mesh)."""
    mesh = model.basis.mesh
    vertices = mesh.p[:, mesh.t]  # (3, 4, E)
    low, high = vertices.min(axis=1), vertices.max(axis=1)  # (3, E)
    pad = 1e-9 * float(np.ptp(mesh.p, axis=1).max())
    meets = np.all(
        (low <= x.max(axis=1, keepdims=True) + pad) & (high >= x.min(axis=1, keepdims=True) - pad),
        axis=0,
    )
    candidates = np.flatnonzero(meets)
    if len(candidates) == 0:
        raise ValueError("locate: the points lie outside the mesh")
    origin = vertices[:, 0, candidates]  # (3, C)
    edges = vertices[:, 1:, candidates] - origin[:, None, :]  # (3, 3, C): columns v_k - v_0
    inverse = np.linalg.inv(edges.transpose(2, 0, 1))  # (C, 3, 3)
    cells = np.empty(x.shape[1], dtype=np.int64)
    ref = np.empty(x.shape)
    chunk = max(1, LOCATE_PAIRS // len(candidates))
    for s in range(0, x.shape[1], chunk):
        part = x[:, s : s + chunk]
        local = np.einsum("cij,jcp->icp", inverse, part[:, None, :] - origin[:, :, None])
        depth = np.minimum(local.min(axis=0), 1.0 - local.sum(axis=0))  # (C, P)
        best = np.argmax(depth, axis=0)
        cells[s : s + part.shape[1]] = candidates[best]
        ref[:, s : s + part.shape[1]] = local[:, best, np.arange(part.shape[1])]
    mapping = model.basis.mapping
    guess = ref[:, :, None]
    for _ in range(NEWTON_STEPS):  # Newton on the curved (quadratic) mapping
        miss = mapping.F(guess, tind=cells)[:, :, 0] - x  # (3, P)
        jac = mapping.DF(guess, tind=cells)[:, :, :, 0]  # (3, 3, P)
        step = np.linalg.solve(jac.transpose(2, 0, 1), miss.T[:, :, None])[:, :, 0].T
        guess = guess - step[:, :, None]
    return cells, guess[:, :, 0]


@dataclass(frozen=True, eq=False)
class SectionProbe:
    """The fit points of one annular cross-section and the basis values there: built once
    per mesh and plane, read for any number of displacement fields."""

    points: np.ndarray
    """(3, P) mm."""
    area: np.ndarray
    """(P,) mm², the quadrature weight of each point."""
    cells: np.ndarray
    """(P,) the cell holding each point."""
    values: np.ndarray
    """(nodal, P) the cell's basis functions at the point."""

    def displacement(self, model: ElasticModel, u: np.ndarray) -> np.ndarray:
        """(3, P) mm at the points of the displacement u (3N,) mm."""
        nodal = model.cell_displacements(u, self.cells)  # (nodal, P, 3)
        return np.einsum("ap,apd->dp", self.values, nodal)

    def fit(self, model: ElasticModel, u: np.ndarray) -> RigidMotion:
        """Area-weighted least-squares rigid motion of the displacement u (3N,) mm here."""
        return rigid_fit(self.points, self.displacement(model, u), self.area)


def section_probe(model: ElasticModel, z: float) -> SectionProbe:
    """The full annular cross-section at z (mm; it must lie in an uncut piece): FIT_POINTS
    Gauss points through the wall at equal angles, located in their cells."""
    tube = model.tube
    r_i, r_o = tube.sections[0].inner_radius, tube.sections[0].outer_radius
    g, w = np.polynomial.legendre.leggauss(FIT_POINTS[0])
    radii = 0.5 * (r_o - r_i) * g + 0.5 * (r_o + r_i)
    angles = np.linspace(0.0, 2.0 * math.pi, FIT_POINTS[1], endpoint=False)
    rr, aa = np.meshgrid(radii, angles, indexing="ij")
    area = (np.outer(0.5 * (r_o - r_i) * w, np.full(len(angles), 2.0 * math.pi / len(angles)))
            * rr).ravel()  # fmt: skip
    x = np.vstack([(rr * np.cos(aa)).ravel(), (rr * np.sin(aa)).ravel(), np.full(rr.size, z)])
    cells, ref = locate(model, x)
    basis = model.basis
    values = np.array(
        [basis.elem.gbasis(basis.mapping, ref[:, :, None], k, tind=cells)[0].value[:, 0]
         for k in range(basis.Nbfun)]
    )  # fmt: skip  # (nodal, P)
    return SectionProbe(x, area, cells, values)


def section_fit(model: ElasticModel, u: np.ndarray, z: float) -> RigidMotion:
    """Area-weighted rigid fit of the displacement over the full annular cross-section at
    z (mm; it must lie in an uncut piece): Gauss points through the wall, equal angles."""
    return section_probe(model, z).fit(model, u)


def notch_probes(model: ElasticModel) -> tuple[tuple[SectionProbe, SectionProbe], ...]:
    """Per notch, the cross-sections just proximal and just distal of it (FACE_OFFSET h
    outside its faces)."""
    tube = model.tube
    out = []
    for j in range(len(tube.sections)):
        part = tube.parts[tube.notch_part(j)]
        gap = FACE_OFFSET * (part.z1 - part.z0)
        out.append((section_probe(model, part.z0 - gap), section_probe(model, part.z1 + gap)))
    return tuple(out)


def notch_rotations(
    model: ElasticModel,
    u: np.ndarray,
    probes: Sequence[tuple[SectionProbe, SectionProbe]] | None = None,
) -> np.ndarray:
    """(K, 3) rad: rotation of the section just distal of each notch minus the one just
    proximal of it; `probes` (`notch_probes`, built once for several load cases) or built
    here."""
    pairs = notch_probes(model) if probes is None else probes
    return np.array([above.fit(model, u).rotation - below.fit(model, u).rotation
                     for below, above in pairs])  # fmt: skip


def _corner_points(design: Design, notches: int, analytic: _Analytic) -> tuple[np.ndarray, int]:
    """(3, K) mm: each notch's governing corner point (largest analytic von Mises of case
    (b) over its corners and faces), and the 0-based notch of the overall governing one."""
    points, values = [], []
    n = design.notches
    for j in range(notches):
        section = section_for(design, n.depths[j])
        count = len(_corner_beams(section.pattern))
        vm = analytic.response.von_mises[j, :, :count]  # (faces, corners)
        face, corner = np.unravel_index(int(np.argmax(vm)), vm.shape)
        x, y = section.corners[corner]
        points.append((x, y, n.notch_starts[j] + face * n.widths[j]))
        values.append(float(vm[face, corner]))
    return np.array(points).T, int(np.argmax(values))


def solve_level(
    design: Design,
    notches: int,
    level: int,
    analytic: _Analytic,
    *,
    fillet_radius: float | None = None,
    method: str = "auto",
) -> CutLevel:
    """Mesh, assemble, solve the load cases of `verify` and read out one level."""
    start = time.perf_counter()
    points, governing = _corner_points(design, notches, analytic)
    tube = build_cut_mesh(
        design, notches, level, fillet_radius=fillet_radius, focus=tuple(points[:, governing])
    )
    material = design.material
    model = assemble_cut(tube, material.youngs_modulus, material.poisson_ratio)
    # the governing notch carries its governing face's wrench, the others their middles'
    # (`verify`'s case (b_j) of that notch)
    stressed = [
        w if k == governing else analytic.deflection[k] for k, w in enumerate(analytic.transverse)
    ]
    cases = [analytic.bending, stressed, analytic.deflection]
    loads, tie = segment_loads(design, model, notches, cases)
    solution = solve_segment(model, clamped_dofs(model), loads, method, tie)
    u_a, u_b, u_c = solution.displacement.T
    probes = notch_probes(model)
    rotations = notch_rotations(model, u_a, probes)[:, 1]
    twists = notch_rotations(model, u_c, probes)[:, 2]
    radius = corner_radius(tube, min(design.notches.widths[:notches]))
    peaks = corner_peaks(model, u_b, points, radius)
    return CutLevel(
        refinement=level,
        unknowns=model.dofs,
        elements=tube.elements,
        governing_stress=float(peaks[governing]),
        governing_notch=governing + 1,
        rotations=tuple(float(v) for v in rotations),
        twists=tuple(float(v) for v in twists),
        corner_stresses=tuple(float(v) for v in peaks),
        method=solution.method,
        iterations=solution.iterations,
        seconds=time.perf_counter() - start,
    )


def refinement_study(
    design: Design,
    notches: int = 3,
    levels: Sequence[int] = (1, 2),
    *,
    bending_tension: float | None = None,
    fillet_radius: float | None = None,
    method: str = "auto",
    analytic: _Analytic | None = None,
) -> RefinementStudy:
    """The as-cut model at each of `levels` (ascending): the governing corner stress per
    level and whether it converged (see `RefinementStudy`). Loads as `verify`."""
    if not levels or list(levels) != sorted(set(levels)):
        raise ValueError(f"levels: {levels!r} must be distinct and ascending")
    data = analytic if analytic is not None else _analytic(design, notches, bending_tension)
    rows = tuple(
        solve_level(design, notches, lv, data, fillet_radius=fillet_radius, method=method)
        for lv in levels
    )
    radius = build_radius(design, notches, fillet_radius)
    return RefinementStudy(rows, radius, design.manufacturing.kerf)


def build_radius(design: Design, notches: int, fillet_radius: float | None) -> float:
    """mm, the corner radius the as-cut model uses (`cutmesh.modelled_fillet` or the override)."""
    from notchtube.solvers.fea.cutmesh import modelled_fillet

    return modelled_fillet(design, notches) if fillet_radius is None else float(fillet_radius)


def cut_plain_tube_check(design: Design, level: int = 1) -> PlainTubeCheck:
    """The uncut tube on the as-cut mesher (tetrahedra), clamped at z = 0: relative rotation of
    two cross-sections under a pure moment and a pure torque against M L / (E I), T L / (G J)
    (the set-up of `verify.plain_tube_check`)."""
    length = PLAIN_TUBE_LENGTH * design.tube.outer_radius
    tube = build_cut_mesh(design, 1, level, plain_length=length)
    material = design.material
    model = assemble_cut(tube, material.youngs_modulus, material.poisson_ratio)
    centre = model.basis.mapping.F(model.basis.X)[2].mean(axis=1)  # (E,) z of the cells
    cells = np.flatnonzero(centre >= 0.75 * length)
    solution = solve_elastic(model, clamped_dofs(model), end_couples(model, cells))
    z1, z2 = 0.25 * length, 0.5 * length
    near, far = section_probe(model, z1), section_probe(model, z2)
    turns = []
    for case, axis in ((0, 1), (1, 2)):
        u = solution.displacement[:, case]
        turns.append(float((far.fit(model, u).rotation - near.fit(model, u).rotation)[axis]))
    return PlainTubeCheck.against_beam_theory(design, z2 - z1, turns[0], turns[1], tube.elements)


__all__ = [
    "CONVERGED",
    "CutLevel",
    "RefinementStudy",
    "SectionProbe",
    "corner_peaks",
    "cut_plain_tube_check",
    "locate",
    "notch_probes",
    "notch_rotations",
    "refinement_study",
    "section_fit",
    "section_probe",
    "solve_level",
]
