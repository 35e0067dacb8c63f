"""Results of `verify` (`notchtube fea`): the plain-tube check, per-corner and per-notch
comparisons, the display skin and `FeaResult`; their `to_dict()` are the JSON keys."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from notchtube.solvers.bending import segment_model
from notchtube.solvers.design import Design
from notchtube.solvers.fea.elastic import ElasticModel, cell_corner_von_mises, hex_tube
from notchtube.solvers.fea.mesh import Divisions
from notchtube.solvers.sections import tube_second_moment
from notchtube.solvers.stress import Governing

if TYPE_CHECKING:
    from notchtube.solvers.fea.ascut import RefinementStudy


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

    @classmethod
    def against_beam_theory(
        cls, design: Design, span: float, bending: float, torsion: float, elements: int
    ) -> PlainTubeCheck:
        """The check from FE rotations (rad per N·mm) of two cross-sections `span` mm apart
        under a unit moment and a unit torque: beam theory gives L / (E I) and L / (G J),
        J = 2 I of the uncut tube."""
        m, t = design.material, design.tube
        inertia = tube_second_moment(t.outer_radius, t.inner_radius)
        return cls(
            bending_error=bending / (span / (m.youngs_modulus * inertia)) - 1.0,
            torsion_error=torsion / (span / (m.shear_modulus * 2.0 * inertia)) - 1.0,
            bending_rotation=bending,
            torsion_rotation=torsion,
            measured_length=span,
            elements=elements,
        )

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
    """Von Mises at the corner on the face from the live model (`model.correction`: with
    "fea" the traction-free edge's σ_z, with "none" the paper's §7 von Mises), before the
    check's knock-down."""
    analytic_normal: float
    """σ_z at the corner on the face (signed)."""
    analytic_inset: float
    """Von Mises CORNER_INSET h inside the face."""
    fea: float
    """Structural corner stress at the face: the edge stress at HOT_SPOT h, extrapolated."""
    fea_inset: float
    """Edge stress CORNER_INSET h inside the face (mesh-dependent this close)."""
    paper: float
    """Von Mises at the corner from the paper's uncorrected model (docs/model.md §7, corner
    shear included), same pose and load."""
    bound: float
    """What the stress check compares with the limit: `analytic` x (1 + the corrections'
    stress band) with the FEA correction, `analytic` with the paper model."""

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
            "paper_mpa": self.paper,
            "check_bound_mpa": self.bound,
        }


@dataclass(frozen=True)
class NotchComparison:
    """Analytic model against FEA for one notch."""

    notch: int
    """1-based, base first."""
    moment: float
    """N·mm, bending moment of case (a)."""
    rotation_paper: float
    """rad, M h / (E₁ I): the paper's Euler-Bernoulli beams between rigid rings, linear
    material (uncorrected, whatever `model.correction` says)."""
    rotation_model: float
    """rad, the live model's notch angle at that tension (`model.correction`; two-domain
    law, closure): what `*_analytic_*` and the ratios report."""
    rotation_fea: float
    """rad, relative rotation of the ring faces either side of the notch (area-weighted
    rigid fit over each face)."""
    torsion: float
    """N·mm about the shear centre at the notch's middle, case (c): the twist's torque."""
    transverse_moment: float
    """N·mm, M_x of case (b) at the notch's governing face (the stress's wrench)."""
    twist_paper: float
    """rad, T / k_t: the paper's guided beams or open arc (solvers.stress), uncorrected."""
    twist_model: float
    """rad, the live model's twist: f_t T / k_t with the FEA correction's torsion factor
    f_t and the coupling through the rings to the modelled neighbours (`stress.notch_twist`;
    T / k_t with the paper model)."""
    twist_fea: float
    """rad, relative rotation of the ring faces about the tube axis, case (c)."""
    governing: CornerStress
    """The corner with the largest analytic stress of this notch (either face)."""
    corners: tuple[CornerStress, ...]
    """Every corner of both faces."""
    stress_fea_peak: float
    """MPa, largest FE von Mises at any vertex of the notch's cells (at the sharp re-entrant
    corners: grows with refinement, reported for completeness)."""

    def to_dict(self) -> dict[str, Any]:
        """The per-notch keys of `notchtube fea --json`: `*_analytic_*` and the
        `*_ratio` keys are the live model (the design's `model.correction`) against the
        FE; `*_paper_*` the paper's uncorrected model beside them."""
        g = self.governing
        return {
            "notch": self.notch,
            "moment_nmm": self.moment,
            "rotation_analytic_deg": math.degrees(self.rotation_model),
            "rotation_model_deg": math.degrees(self.rotation_model),
            "rotation_fea_deg": math.degrees(self.rotation_fea),
            "rotation_ratio": _ratio(self.rotation_fea, self.rotation_model),
            "rotation_paper_deg": math.degrees(self.rotation_paper),
            "rotation_ratio_paper": _ratio(self.rotation_fea, self.rotation_paper),
            "torsion_nmm": self.torsion,
            "transverse_moment_nmm": self.transverse_moment,
            "twist_analytic_deg": math.degrees(self.twist_model),
            "twist_fea_deg": math.degrees(self.twist_fea),
            "twist_ratio": _ratio(self.twist_fea, self.twist_model),
            "twist_paper_deg": math.degrees(self.twist_paper),
            "twist_ratio_paper": _ratio(self.twist_fea, self.twist_paper),
            "corner": g.corner,
            "beam": g.beam,
            "face": g.face,
            "stress_analytic_mpa": g.analytic,
            "stress_analytic_normal_mpa": g.analytic_normal,
            "stress_fea_mpa": g.fea,
            "stress_ratio": _ratio(g.fea, g.analytic),
            "stress_paper_mpa": g.paper,
            "stress_ratio_paper": _ratio(g.fea, g.paper),
            "stress_check_bound_mpa": g.bound,
            "stress_ratio_check_bound": _ratio(g.fea, g.bound),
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
    """(3N, L) mm: case (a), case (b) (every notch at its governing face's wrench: the
    display's), case (c) (the mid-notch wrenches: the twist's and the tip deflection's),
    then the cases (b_j) of each notch (its corner stresses)."""
    study: RefinementStudy | None = None
    """The as-cut (filleted tetrahedra) refinement study of the governing corner stress,
    when `verify` was asked for one (`study_levels`)."""
    solver: str = "direct"
    """Linear solver of the hexahedral model: "direct" or "iterative" (CG + AMG)."""
    tip_deflection_model: float | None = None
    """mm, the live model's tip deflection under the transverse load at the governing pose
    (§7.5; with the FEA correction the uncut tube pieces are elastic); None unless the FEA
    models every notch (a truncated model has no tip)."""
    tip_deflection_paper: float | None = None
    """mm, the same by the paper's model (notches only, rings rigid)."""
    tip_deflection_fea: float | None = None
    """mm, the FE tip deflection under the transverse load (`verify`'s case (c)): uᵀ K u / F,
    the load's work per newton, Castigliano's conjugate of F at the jaw like the model's
    §7.5 sum; None when `tip_deflection_model` is."""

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
            "model": segment_model(self.design).correction.to_dict(),
            "notches": [c.to_dict() for c in self.comparisons],
            "messages": list(self.messages),
            "solve_s": self.solve_s,
            "timings_s": dict(self.timings),
            "factor_nnz": self.factor_nnz,
            "solver": self.solver,
            "converged": self.converged,
            "refinement_study": self.study.to_rows() if self.study is not None else [],
            "fillet_radius_mm": self.study.fillet_radius if self.study is not None else None,
            **self._deflection_keys(),
        }

    def _deflection_keys(self) -> dict[str, Any]:
        """`tip_deflection_*`: FE, live model, the check's value (model x its deflection
        knock-down), the paper's, the limit and FE / model (None when not every notch is
        modelled)."""
        fea, model = self.tip_deflection_fea, self.tip_deflection_model
        knock = segment_model(self.design).correction.knock_downs[1]
        return {
            "tip_deflection_fea_mm": fea,
            "tip_deflection_analytic_mm": model,
            "tip_deflection_check_mm": None if model is None else model * knock,
            "tip_deflection_paper_mm": self.tip_deflection_paper,
            "tip_deflection_limit_mm": self.design.optimisation.max_tip_deflection,
            "tip_deflection_ratio": None if fea is None or model is None else _ratio(fea, model),
        }

    @property
    def converged(self) -> bool:
        """The as-cut study's last two governing corner stresses agree within 5 % with
        filleted corners (False without a study, with one level, or sharp corners)."""
        return self.study is not None and self.study.converged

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
