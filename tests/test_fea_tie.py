"""The gripper's rigid tie on the tip face (solvers/fea/_tie.py, `_analytic.segment_loads`):
when the FE model reaches the design's last notch, the tip face is tied rigidly to its axis
point, which carries the last notch's wrench, as the tip cell of the corrections holds it."""

from __future__ import annotations

import numpy as np
import pytest
from notchtube.solvers.design import Design
from notchtube.solvers.fea._analytic import _analytic, segment_loads
from notchtube.solvers.fea._tie import solve_segment
from notchtube.solvers.fea.elastic import assemble, clamped_dofs
from notchtube.solvers.fea.mesh import build_mesh
from notchtube.solvers.fea.validate import held_out_designs
from notchtube.solvers.fea.verify import verify


@pytest.fixture(scope="module")
def thin() -> Design:
    """A held-out design with a thin wall (t/r_o 0.08): its rings warp the most."""
    design = held_out_designs(2, seed=0)[1]
    assert 1.0 - design.tube.inner_radius / design.tube.outer_radius < 0.1
    return design


@pytest.fixture(scope="module")
def tied_model(thin: Design):
    tube = build_mesh(thin, thin.notches.count, 1)
    model = assemble(tube, thin.material.youngs_modulus, thin.material.poisson_ratio)
    analytic = _analytic(thin, thin.notches.count, None)
    nodal, tie = segment_loads(
        thin, model, thin.notches.count, [analytic.bending, analytic.transverse]
    )
    return model, analytic, nodal, tie


def test_the_tip_is_tied_only_when_the_model_reaches_it(thin: Design, tied_model) -> None:
    model, _, _, tie = tied_model
    assert tie is not None
    assert np.allclose(model.basis.doflocs[2, tie.nodes], model.tube.length)
    assert np.allclose(tie.reference, [0.0, 0.0, model.tube.length])
    short = build_mesh(thin, 2, 1)
    m2 = assemble(short, thin.material.youngs_modulus, thin.material.poisson_ratio)
    analytic = _analytic(thin, 2, None)
    assert segment_loads(thin, m2, 2, [analytic.bending])[1] is None


def test_the_clamp_reacts_the_first_notch_wrench(tied_model) -> None:
    """Statics: whatever the rings and the tie carry, the clamped base reacts exactly the
    wrench the first notch transmits (force and moment about the origin; K u at the clamped
    dofs is the support's force on the tube, so it balances the wrench)."""
    model, analytic, nodal, tie = tied_model
    fixed = clamped_dofs(model)
    u = solve_segment(model, fixed, nodal, "direct", tie).displacement
    reaction = (model.stiffness @ u)[fixed].reshape(-1, 3, 2)
    points = model.basis.doflocs[:, fixed[::3] // 3].T
    origin = np.zeros(3)
    for case, wrenches in enumerate((analytic.bending, analytic.transverse)):
        r = reaction[:, :, case]
        force, moment = r.sum(axis=0), np.cross(points, r).sum(axis=0)
        first = wrenches[0]
        scale = np.abs(first.about(origin)).max() + np.abs(first.force).max()
        assert -force == pytest.approx(first.force, abs=1e-8 * scale)
        assert -moment == pytest.approx(first.about(origin), abs=1e-7 * scale)


def test_cg_on_the_tied_system_equals_its_direct_solve(thin: Design) -> None:
    short = thin.with_values({"notches.count": 2})
    tube = build_mesh(short, 2, 1)
    model = assemble(tube, short.material.youngs_modulus, short.material.poisson_ratio)
    analytic = _analytic(short, 2, None)
    nodal, tie = segment_loads(short, model, 2, [analytic.bending, analytic.transverse])
    assert tie is not None
    fixed = clamped_dofs(model)
    direct = solve_segment(model, fixed, nodal, "direct", tie)
    iterative = solve_segment(model, fixed, nodal, "iterative", tie)
    assert iterative.method == "iterative" and iterative.iterations > 0
    for case in range(2):
        scale = np.abs(direct.displacement[:, case]).max()
        gap = np.abs(iterative.displacement[:, case] - direct.displacement[:, case]).max()
        assert gap < 1e-6 * scale
    tied = (3 * tie.nodes[:, None] + np.arange(3)).ravel()
    # the tip face moves rigidly: its displacement is a rigid motion of the reference
    from notchtube.solvers.fea.elastic import rigid_transformation

    t = rigid_transformation(model.basis.doflocs[:, tie.nodes], tie.reference)
    q, *_ = np.linalg.lstsq(t, direct.displacement[tied, 1], rcond=None)
    assert np.abs(t @ q - direct.displacement[tied, 1]).max() < 1e-9 * scale


def test_the_last_notch_rotates_as_the_tip_cell_says(thin: Design) -> None:
    """With the gripper tied, the notch beside the tip bends as the corrections' tip cell
    predicts (FE / model within the 5 % target at refinement 1; measured 1.01-1.02). With
    the tip piece loaded as a free ring, as before, it was 1.26 at refinement 2."""
    result = verify(thin, thin.notches.count, 1)
    ratios = [c.rotation_fea / c.rotation_model for c in result.comparisons]
    assert all(abs(r - 1.0) < 0.05 for r in ratios), ratios


def test_the_tip_deflection_is_the_work_of_the_checks_load() -> None:
    """FE tip deflection = uᵀ K u / F under the wrenches at each notch's middle (the ones
    the model's §7.5 sum integrates): on a thick-walled held-out design (t/r_o 0.21) it is
    the live model's within 15 % at refinement 2, the tables' own (measured 0.905: the
    twist tables are 9-12 % above this design's FE, inside the deflection knock-down
    1.22; the governing-face wrenches of the stress comparison gave 1.36 at refinement
    1). A truncated model reports no tip deflection."""
    design = held_out_designs(1, seed=0)[0]
    result = verify(design, design.notches.count, 2)
    data = result.to_dict()
    assert data["tip_deflection_fea_mm"] == pytest.approx(result.tip_deflection_fea)
    assert data["tip_deflection_analytic_mm"] == pytest.approx(result.tip_deflection_model)
    assert 0.85 < data["tip_deflection_ratio"] < 1.1, data["tip_deflection_ratio"]
    assert data["tip_deflection_limit_mm"] == design.optimisation.max_tip_deflection
    assert data["tip_deflection_check_mm"] > data["tip_deflection_analytic_mm"]
    assert any(m.startswith("tip deflection under 1 N") for m in data["messages"])
    short = verify(design, 2, 1).to_dict()
    assert short["tip_deflection_fea_mm"] is None and short["tip_deflection_ratio"] is None


def test_auto_solver_keeps_hexahedra_direct_while_the_factors_fit(monkeypatch) -> None:
    """ "auto": direct up to DIRECT_MAX_UNKNOWNS for every mesh; above it, hexahedra stay
    direct while the estimated LU factors take at most half the memory (CG needs ~120
    iterations on them), and go iterative when they would not fit."""
    from notchtube.solvers.fea import elastic
    from notchtube.solvers.fea.mesh import HexMesh

    hexes = type("M", (), {"tube": object.__new__(HexMesh)})()
    tets = type("M", (), {"tube": object()})()
    limit = elastic.DIRECT_MAX_UNKNOWNS
    monkeypatch.setattr(elastic, "physical_memory", lambda: 24 * 2.0**30)
    assert elastic.auto_method(tets, limit) == elastic.auto_method(hexes, limit) == "direct"
    assert elastic.auto_method(tets, limit + 1) == "iterative"
    assert elastic.auto_method(hexes, 240_000) == "direct"  # the earlier 5-notch optimum
    assert elastic.direct_factor_bytes(100_000) == pytest.approx(1.9e9)
    monkeypatch.setattr(elastic, "physical_memory", lambda: 8 * 2.0**30)
    assert elastic.auto_method(hexes, 240_000) == "iterative"  # 6.5 GB of 8
