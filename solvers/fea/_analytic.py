"""The analytic side of `verify`: tensions, poses and the per-notch wrenches of both load
cases from solvers.bending / solvers.stress, and the ring loads that carry them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from notchtube.solvers.bending import State, segment_model, solve
from notchtube.solvers.design import Design, DesignError
from notchtube.solvers.fea._probes import _corner_beams
from notchtube.solvers.fea._tie import Tie
from notchtube.solvers.fea.elastic import ElasticModel, Wrench, body_load
from notchtube.solvers.stress import (
    Governing,
    LoadResponse,
    check,
    load_response,
    notch_twist,
    segment,
)
from notchtube.solvers.stress import torsion_model as analytic_torsion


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


def _ring_loads(model: ElasticModel, wrenches: list[Wrench], tied: bool = False) -> np.ndarray:
    """(3N,) loads: the ring after notch j carries wrench_j - wrench_{j+1} (the last ring the
    whole last wrench, unless `tied`: then the gripper's tie carries it, `segment_loads`),
    so notch j transmits exactly wrench_j."""
    tube = model.tube
    load = np.zeros(model.dofs)
    for j, own in enumerate(wrenches):
        if j + 1 < len(wrenches):
            nxt = wrenches[j + 1]
            own = Wrench(own.force - nxt.force, own.moment - nxt.about(own.point), own.point)
        elif tied:
            break
        load += body_load(model, tube.part_cells(tube.notch_part(j, "ring")), own)
    return load


def reaches_tip(design: Design, notches: int) -> bool:
    """Whether a model of the `notches` most proximal notches ends in the design's tip piece
    (then the gripper is tied to its face and the tip deflection is computed)."""
    return notches == design.notches.count


def segment_loads(
    design: Design, model: ElasticModel, notches: int, cases: list[list[Wrench]]
) -> tuple[np.ndarray, Tie | None]:
    """(nodal loads (3N, L), tie) of the load cases `cases` (per case, the wrench of every
    modelled notch). When the model reaches the design's last notch, its tip piece ends in
    the gripper: every node of the tip face is tied rigidly to the axis point there
    (`_tie.Tie`), which carries the last notch's wrench (as the tip cell of the corrections
    and `cell.chain_check` hold it); the rings before it carry rigid-body-like body loads.
    Otherwise every ring, the last one too, is body-loaded (a truncated model)."""
    tied = reaches_tip(design, notches)
    nodal = np.column_stack([_ring_loads(model, case, tied) for case in cases])
    if not tied:
        return nodal, None
    top = float(model.tube.length)
    nodes = np.flatnonzero(np.abs(model.basis.doflocs[2] - top) < 1e-9)
    reference = np.array([0.0, 0.0, top])
    loads = np.column_stack(
        [np.concatenate([case[-1].force, case[-1].about(reference)]) for case in cases]
    )
    return nodal, Tie(nodes, reference, loads)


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
    deflection: list[Wrench]
    """Per notch: the transverse load's force, M_x and torsion at the notch's middle, the
    wrenches the model's tip deflection integrates (§7.5; case (c) of `verify`)."""
    twist_stiffness: list[float]
    """N·mm/rad, k_t of every notch."""
    twist_model: np.ndarray
    """(K,) rad, the live model's twist of each modelled notch under the torques at the
    notches' middles (case (c); `stress.notch_twist`: f_t T / k_t and the coupling through
    the rings between modelled notches; T / k_t with the paper model)."""
    paper: LoadResponse
    """Case (b) with the paper's uncorrected model (model.correction = "none"), same pose."""
    stress_knock_down: float
    """1 + the corrections' stress band: the factor the check applies (1 for the paper)."""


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
    corr = segment_model(design).correction
    force = np.array([0.0, design.load.transverse_tip_force, 0.0])
    bending, transverse, deflection, stiffness = [], [], [], []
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
        mid = np.array([-response.mid_transverse_moment[j], 0.0, response.mid_torsion[j]])
        centre = np.array([tors.shear_centre_x, 0.0, start + 0.5 * width])
        deflection.append(Wrench(force, mid, centre))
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
        deflection=deflection,
        twist_stiffness=stiffness,
        twist_model=notch_twist(segment(design), np.array([w.moment[2] for w in deflection])),
        paper=load_response(design.with_values({"model.correction": "none"}), pose.angles),
        stress_knock_down=1.0 + corr.band.get("stress", 0.0),
    )
