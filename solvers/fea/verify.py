"""Finite-element verification of the analytic notch model (`notchtube fea`, "Verify with FEA").
Loads the proximal notches with the wrenches of solvers.bending / solvers.stress and compares; no UI.

Load cases on one factorisation, the model clamped at the segment base:
(a) the bending-cable moment of every notch (current tension), compared with the notch
rotation of Euler-Bernoulli beams between rigid rings, M h / (E₁ I); (b) the transverse
tip load's force, torsion and transverse moment at the stress check's governing pose,
compared with the corner stresses of docs/model.md §7: one case (b_j) per notch, notch j
carrying its governing face's wrench (the face whose corners are compared) and the others
their middles' (a bent notch's wrench changes from face to face; for its neighbours the
middle is the representative one, where a single case gave every notch its own governing
face's). Each ring (the piece after a notch)
carries the difference of the wrenches of the notches either side of it as a rigid-body-
like body force, so every modelled notch carries the analytic model's wrench. (c) the
transverse load's wrenches at each notch's middle (the ones the model's tip deflection
integrates, §7.5) give the notch twists compared with the model's under the same torques
(a bent notch's torque changes from face to face; the middle's is the notch's, whichever
face governs the stress) and, when the model reaches the last notch and the tip face is
tied to the gripper (`_tie`), which carries the last wrench, the FE tip deflection
uᵀ K u / F.

The pieces live in private modules: `_results.py` (the result dataclasses), `_analytic.py`
(tensions, poses, wrenches, ring loads) and `_probes.py` (rotations, corner-edge stress
probes); their names are re-exported here.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import numpy as np
from notchtube.solvers.bending import segment_model
from notchtube.solvers.design import Design
from notchtube.solvers.fea._analytic import (
    _Analytic,
    _analytic,
    _governing_state,
    _ring_loads,
    reference_tension,
    segment_loads,
)
from notchtube.solvers.fea._probes import (
    BEAM_LABELS,
    CORNER_INSET,
    HOT_SPOT,
    _corner_beams,
    _edge_stress,
    _edge_stress_sides,
    _notch_rotations,
    _Probes,
    _probes,
    hot_spot,
)
from notchtube.solvers.fea._results import (
    CornerStress,
    FeaResult,
    FeaSurface,
    NotchComparison,
    PlainTubeCheck,
    _ratio,
    skin,
)
from notchtube.solvers.fea._tie import solve_segment
from notchtube.solvers.fea.elastic import (
    ElasticModel,
    Wrench,
    assemble,
    body_load,
    cell_corner_von_mises,
    clamped_dofs,
    face_fit,
    hex_tube,
    solve_elastic,
)
from notchtube.solvers.fea.mesh import DEFAULT_REFINEMENT, Divisions, build_mesh
from notchtube.solvers.stress import CORNERS, FACES, section_stress

__all__ = [
    "BEAM_LABELS",
    "CORNER_INSET",
    "HOT_SPOT",
    "PLAIN_TUBE_CELLS",
    "PLAIN_TUBE_LENGTH",
    "CornerStress",
    "FeaResult",
    "FeaSurface",
    "NotchComparison",
    "PlainTubeCheck",
    "Progress",
    "_Analytic",
    "_Probes",
    "_analytic",
    "_corner_beams",
    "_edge_stress",
    "_edge_stress_sides",
    "_governing_state",
    "_notch_rotations",
    "_probes",
    "_ratio",
    "_ring_loads",
    "plain_tube_check",
    "reference_tension",
    "skin",
    "verify",
]


Progress = Callable[[float, str], None]
"""progress(fraction in [0, 1], message): called between stages; raise from it to cancel."""

PLAIN_TUBE_LENGTH = 8.0
"""Plain-tube check: model length in outer radii; rotations measured between L/4 and L/2,
the wrench applied on [3L/4, L] (clear of the clamp and the loaded piece)."""
PLAIN_TUBE_CELLS = 8
"""Axial cells of the plain-tube model (beam-theory fields are quadratic in z: exact)."""


def _quiet(fraction: float, message: str) -> None:
    """Default progress callback: does nothing."""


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
    length = PLAIN_TUBE_LENGTH * design.tube.outer_radius
    count = min(notches, design.notches.count)
    tube = build_mesh(design, count, refinement, plain_length=length, plain_cells=PLAIN_TUBE_CELLS)
    material = design.material
    model = assemble(tube, material.youngs_modulus, material.poisson_ratio)
    cells = np.flatnonzero(tube.z[tube.cells[2]] >= 0.75 * length - 1e-9)
    solution = solve_elastic(model, clamped_dofs(model), end_couples(model, cells), method)
    k1 = int(np.argmin(np.abs(tube.z - 0.25 * length)))
    k2 = int(np.argmin(np.abs(tube.z - 0.5 * length)))
    rotations = []
    for case, axis in ((0, 1), (1, 2)):
        u = solution.displacement[:, case]
        turn = face_fit(model, u, k2, -1).rotation - face_fit(model, u, k1, +1).rotation
        rotations.append(float(turn[axis]))
    span = float(tube.z[k2] - tube.z[k1])
    return PlainTubeCheck.against_beam_theory(
        design, span, rotations[0], rotations[1], tube.elements
    )


def end_couples(model: ElasticModel, cells: np.ndarray) -> np.ndarray:
    """(3N, 2) loads of the plain-tube checks: a unit moment about y and a unit torque about
    z spread as body loads over `cells` (the free end)."""
    origin = np.zeros(3)
    return np.column_stack(
        [body_load(model, cells, Wrench(origin, axis, origin)) for axis in np.eye(3)[1:]]
    )


def _corner_stresses(
    design: Design, model: ElasticModel, u: np.ndarray, analytic: _Analytic, j: int
) -> tuple[CornerStress, ...]:
    """Analytic and FE stress at every corner of both faces of notch j (its case (b_j))."""
    tube = hex_tube(model)
    width = design.notches.widths[j]
    inset = _probes(tube, j, CORNER_INSET * width)
    edge_inset = _edge_stress_sides(model, u, j, CORNER_INSET * width)
    hot = np.abs(hot_spot(model, u, j, width)[:, 0])
    inset_vm = section_stress(design, analytic.pose, j, inset.xy, inset.along).von_mises
    response = analytic.response
    beams = _corner_beams(tube.sections[j].pattern)
    count = len(beams)
    face_vm = response.von_mises[j, :, :count].ravel()
    face_normal = response.normal_stress[j, :, :count].ravel()
    face_paper = analytic.paper.von_mises[j, :, :count].ravel()
    return tuple(
        CornerStress(
            corner=CORNERS[i % len(CORNERS)],
            beam=beams[i % count],
            face=FACES[i // count],
            analytic=float(face_vm[i]),
            analytic_normal=float(face_normal[i]),
            analytic_inset=float(inset_vm[i]),
            fea=float(hot[i]),
            fea_inset=float(abs(edge_inset[i])),
            paper=float(face_paper[i]),
            bound=float(face_vm[i]) * analytic.stress_knock_down,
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
    picks the linear solver ("auto": `elastic.auto_method`, direct up to
    `elastic.DIRECT_MAX_UNKNOWNS` unknowns and for hexahedra whose factors fit in memory,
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
    # (c): the wrenches at each notch's middle: the twist's and the tip deflection's (§12.1)
    cases = [analytic.bending, analytic.transverse, analytic.deflection]
    # (b_j): notch j carries its governing face's wrench, the others their middles'
    own = [
        [w if k == j else analytic.deflection[k] for k, w in enumerate(analytic.transverse)]
        for j in range(notches)
    ]
    loads, tie = segment_loads(design, model, notches, cases + own)
    stage("assemble", 0.3, f"solving ({model.dofs} unknowns)")
    solution = solve_segment(model, clamped_dofs(model), loads, method, tie)
    done = 0.9 if study_levels is None else 0.5
    stage("solve", done, "post-processing: rotations and corner stresses")
    u_a, u_c = solution.displacement[:, 0], solution.displacement[:, 2]
    rotations, twists = _notch_rotations(model, u_a)[:, 1], _notch_rotations(model, u_c)[:, 2]
    rest = segment_model(design).rest
    rows = []
    for j, section in enumerate(tube.sections):
        u_j = solution.displacement[:, 3 + j]
        corners = _corner_stresses(design, model, u_j, analytic, j)
        moment = float(analytic.bent.moments[j])
        wrench = analytic.transverse[j]
        torque = float(analytic.deflection[j].moment[2])
        cells = tube.part_cells(tube.notch_part(j))
        rows.append(
            NotchComparison(
                notch=j + 1,
                moment=moment,
                rotation_paper=moment
                * design.notches.widths[j]
                / (material.youngs_modulus * section.i_bend),
                rotation_model=float(analytic.bent.angles[j] - rest[j]),
                rotation_fea=float(rotations[j]),
                torsion=torque,
                transverse_moment=float(-wrench.moment[0]),
                twist_paper=torque / analytic.twist_stiffness[j],
                twist_model=float(analytic.twist_model[j]),
                twist_fea=float(twists[j]),
                governing=max(corners, key=lambda c: c.analytic),
                corners=corners,
                stress_fea_peak=float(cell_corner_von_mises(model, u_j, cells).max()),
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
    force = design.load.transverse_tip_force
    tip_fea = None
    if tie is not None and force != 0.0:
        u_c = solution.displacement[:, 2]
        tip_fea = float(u_c @ (model.stiffness @ u_c)) / force
    deflection = [] if tie is None else [_deflection_message(design, tip_fea, analytic)]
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
            _messages(plain, comparisons)
            + deflection
            + ([study.message()] if study is not None else [])
        ),
        solve_s=time.perf_counter() - start,
        timings=timings,
        factor_nnz=solution.factor_nnz,
        model=model,
        displacement=solution.displacement,
        study=study,
        solver=solution.method,
        tip_deflection_model=analytic.response.tip_deflection if tie is not None else None,
        tip_deflection_paper=analytic.paper.tip_deflection if tie is not None else None,
        tip_deflection_fea=tip_fea,
    )


def _deflection_message(design: Design, fea: float | None, analytic: _Analytic) -> str:
    """The tip deflection line of a model that reaches the tip (`FeaResult.tip_deflection_fea`
    against the live model's §7.5 value, the one the check judges with its knock-down)."""
    force = design.load.transverse_tip_force
    if fea is None:
        return "tip deflection: no transverse tip load (load.transverse_tip_force = 0)"
    live = analytic.response.tip_deflection
    knock = segment_model(design).correction.knock_downs[1]
    limit = design.optimisation.max_tip_deflection
    judged = f", judged {live * knock:.3f} mm with its knock-down {knock:.3g}" if knock != 1 else ""
    return (
        f"tip deflection under {force:g} N at the governing pose: FEA {fea:.3f} mm vs live "
        f"model {live:.3f} mm (FE / model {fea / live:.2f}{judged}; limit {limit:g} mm; the "
        f"paper model {analytic.paper.tip_deflection:.3f} mm)"
    )


def _messages(plain: PlainTubeCheck, rows: tuple[NotchComparison, ...]) -> list[str]:
    """Findings a person can act on."""
    out = [
        f"plain tube: FEA vs beam theory {100 * plain.bending_error:+.2f} % in bending, "
        f"{100 * plain.torsion_error:+.2f} % in torsion"
    ]

    def span(values: list[float], fmt: str) -> str:
        return f"{min(values):{fmt}}-{max(values):{fmt}}"

    rot = [c.rotation_fea / c.rotation_model for c in rows if c.rotation_model]
    rot_paper = [c.rotation_fea / c.rotation_paper for c in rows if c.rotation_paper]
    if rot and rot_paper:
        out.append(
            f"notch rotation: FEA / live model = {span(rot, '.2f')} (the paper model: "
            f"{span(rot_paper, '.2f')}; its Euler-Bernoulli beams between rigid rings leave "
            "out the rotation of the beam roots in the rings)"
        )
    twist = [c.twist_fea / c.twist_model for c in rows if c.twist_model]
    twist_paper = [c.twist_fea / c.twist_paper for c in rows if c.twist_paper]
    if twist and twist_paper:
        out.append(
            f"notch twist under the transverse load: FEA / live model = {span(twist, '.2f')} "
            f"(the paper model: {span(twist_paper, '.1f')}; shear of the short beams and the "
            "rings' warping, which the paper's guided beams leave out)"
        )
    g = max(rows, key=lambda c: c.governing.analytic).governing
    bound = (
        f", the check's bound {g.bound:.0f} MPa (knock-down applied)"
        if g.bound != g.analytic
        else ""
    )
    out.append(
        f"governing corner {g.corner} ({g.beam} beam, {g.face} face): FEA structural stress "
        f"{g.fea:.0f} MPa vs live model {g.analytic:.0f} MPa (σ_z "
        f"{abs(g.analytic_normal):.0f} MPa{bound}; the paper model {g.paper:.0f} MPa); "
        f"{CORNER_INSET:g} h inside the face FEA {g.fea_inset:.0f} MPa vs live model "
        f"{g.analytic_inset:.0f} MPa"
    )
    return out
