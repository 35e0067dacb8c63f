"""The as-cut FE set-up (gmsh tetrahedra with corner fillets) against beam theory and against the
hexahedral set-up; convergence of a filleted corner, divergence of a sharp one; CG + AMG = LU."""

from __future__ import annotations

import dataclasses
import math
import os
import threading

import numpy as np
import pytest
import scipy.sparse as sp
from notchtube.solvers.design import Design
from notchtube.solvers.fea import verify
from notchtube.solvers.fea.ascut import (
    CONVERGED,
    _corner_points,
    cut_plain_tube_check,
    refinement_study,
)
from notchtube.solvers.fea.cutmesh import build_cut_mesh
from notchtube.solvers.fea.elastic import (
    SolverError,
    assemble,
    assemble_cut,
    clamped_dofs,
    solve_clamped,
    solve_elastic,
    solve_iterative,
)
from notchtube.solvers.fea.mesh import build_mesh
from notchtube.solvers.fea.verify import _analytic, _ring_loads

from tests.support.solves import assert_same_displacements, both_solves

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

SLOW = pytest.mark.skipif(
    os.environ.get("NOTCHTUBE_SLOW_FEA") != "1",
    reason="as-cut studies take minutes on a shared 2-core machine: NOTCHTUBE_SLOW_FEA=1",
)
TEST_FILLET = 0.1
"""mm: a large corner radius keeps the convergence test's meshes small."""


@pytest.fixture(scope="module")
def d1() -> Design:
    return Design.default()


def test_gmsh_meshes_in_a_worker_thread_with_the_exact_volume(d1: Design) -> None:
    out: dict[str, object] = {}

    def work() -> None:
        try:
            out["tube"] = build_cut_mesh(d1, 1, 1, plain_length=1.0)
        except BaseException as error:  # reported below
            out["error"] = error

    worker = threading.Thread(target=work)
    worker.start()
    worker.join(60.0)
    assert "error" not in out, out.get("error")
    tube = out["tube"]
    model = assemble_cut(tube, 50000.0, 0.33)  # type: ignore[arg-type]
    r_o, r_i = d1.tube.outer_radius, d1.tube.inner_radius
    assert model.basis.dx.sum() == pytest.approx(math.pi * (r_o**2 - r_i**2), rel=1e-5)


def test_filleted_windows_add_exactly_the_fillet_material(d1: Design) -> None:
    tube = build_cut_mesh(d1, 1, 1, fillet_radius=TEST_FILLET)
    volume = assemble_cut(tube, 50000.0, 0.33).basis.dx.sum()
    r_o, r_i, h = d1.tube.outer_radius, d1.tube.inner_radius, d1.notches.widths[0]
    section = tube.sections[0]
    cut = math.pi * (r_o**2 - r_i**2) * (tube.length - h) + 2 * section.beam_area * h
    fillets = 8 * (1.0 - math.pi / 4.0) * TEST_FILLET**2 * (r_o - r_i)  # 8 radial corners
    assert volume - cut == pytest.approx(fillets, rel=0.02)


def test_both_set_ups_reproduce_beam_theory_on_the_plain_tube(d1: Design) -> None:
    tets = cut_plain_tube_check(d1, 1)
    assert abs(tets.bending_error) < 1e-3 and abs(tets.torsion_error) < 1e-3
    from notchtube.solvers.fea import plain_tube_check

    hexes = plain_tube_check(d1, 1)
    assert tets.bending_rotation == pytest.approx(hexes.bending_rotation, rel=2e-3)
    assert tets.torsion_rotation == pytest.approx(hexes.torsion_rotation, rel=2e-3)


@pytest.fixture(scope="module")
def filleted_study(d1: Design):
    """Levels 2 and 3: a 0.1 mm fillet is too small for level 1 (767.7 -> 812.3 MPa from 1
    to 2, 5.5 %; 812.3 -> 813.9 from 2 to 3, 0.2 %; about a minute here)."""
    return refinement_study(d1, 1, (2, 3), fillet_radius=TEST_FILLET)


@SLOW
def test_filleted_corner_converges_and_the_set_ups_agree_on_rotation(
    d1: Design, filleted_study
) -> None:
    study = filleted_study
    first, second = (lv.governing_stress for lv in study.levels)
    assert abs(second - first) / second < CONVERGED
    assert study.converged and not study.singular
    row = verify(d1, 1, 2).comparisons[0]
    # a finite fillet concentrates stress above the beam model's corner value
    assert second > row.governing.analytic
    # with D1's own fillet (0.02 mm on a 0.25 mm notch) the two independent set-ups agree
    # on the notch's stiffness (measured 3.8 % and 2.6 %); a 0.1 mm fillet takes most of
    # the beam's length and stiffens the notch (0.0243 against 0.0343 rad): the sharp hex
    # notch is the most compliant, and the rotation falls as the fillet grows
    own = refinement_study(d1, 1, (2,)).levels[0]
    assert d1.manufacturing.fillet_radius == pytest.approx(0.02)
    assert own.rotations[0] == pytest.approx(row.rotation_fea, rel=0.05)
    assert own.twists[0] == pytest.approx(row.twist_fea, rel=0.10)
    assert study.levels[-1].rotations[0] < own.rotations[0] < row.rotation_fea


@SLOW
def test_sharp_corner_does_not_converge_and_is_flagged(d1: Design, filleted_study) -> None:
    study = refinement_study(d1, 1, (1, 2), fillet_radius=0.0)
    first, second = (lv.governing_stress for lv in study.levels)
    assert second > (1.0 + CONVERGED) * first  # the singular peak keeps growing
    assert study.singular and not study.converged
    assert all(row["singular"] for row in study.to_rows())
    assert "NOT meaningful" in study.message()
    assert second > filleted_study.levels[-1].governing_stress


def test_cg_amg_equals_the_direct_solve(d1: Design) -> None:
    tube = build_mesh(d1, 1, 1)
    model = assemble(tube, d1.material.youngs_modulus, d1.material.poisson_ratio)
    solves = both_solves(d1, model)
    fixed, loads = solves.fixed, solves.loads
    assert solves.iterative.method == "iterative" and solves.iterative.iterations > 0
    assert_same_displacements(solves)
    assert solve_elastic(model, fixed, loads).method == "direct"  # small: auto factorises
    with pytest.raises(ValueError, match="method"):
        solve_elastic(model, fixed, loads, "guess")


DIVERGED_DESIGN = {"notches.count": 8, "notches.width": 0.24, "notches.spacing": 1.335}
"""The `optimised` preset (4.0 x 3.5 mm, depth 1.88, 0.02 mm fillets) as it was when its
as-cut CG + AMG diverged (issue 12: relative residual 1.8e2 after 2000 iterations)."""


@pytest.fixture(scope="module")
def optimised_notch():
    """That design's first notch at level 1 (it diverged too): design, tube, model."""
    design = Design.preset("optimised").with_values(DIVERGED_DESIGN)
    points, governing = _corner_points(design, 1, _analytic(design, 1, None))
    tube = build_cut_mesh(design, 1, 1, focus=tuple(points[:, governing]))  # as solve_level
    model = assemble_cut(tube, design.material.youngs_modulus, design.material.poisson_ratio)
    return design, tube, model


def test_as_cut_cells_do_not_fold_and_the_stiffness_is_positive(optimised_notch) -> None:
    """0.02 mm fillets in 0.24 mm notches: gmsh bent boundary edges of thin cells over a
    whole quarter arc, folding them (Jacobian < 0 inside), and the 5-point rule's negative
    weight made such curved cells' stiffness indefinite: negative diagonal entries, CG
    diverged. Every cell must map one-to-one, every quadrature weight be positive (each
    cell's stiffness then is positive semi-definite), and so every diagonal entry > 0."""
    from skfem import ElementTetP2

    _, tube, model = optimised_notch
    mapping = model.basis.mapping
    for ref in (model.basis.X, ElementTetP2.doflocs.T, np.full((3, 1), 0.25)):
        assert (mapping.detDF(ref) > 0.0).all()  # one orientation, no fold
    assert (model.basis.dx > 0.0).all()
    assert (model.stiffness.diagonal() > 0.0).all()
    # the fillets are still modelled: only a handful of edges had to be made straight
    assert tube.straightened < 0.001 * tube.nodes


def test_an_indefinite_stiffness_is_one_line_not_2000_iterations(d1: Design) -> None:
    """A stiffness that is not positive definite is reported at once, both solvers."""
    model = assemble(build_mesh(d1, 1, 1), d1.material.youngs_modulus, d1.material.poisson_ratio)
    fixed = clamped_dofs(model)
    loads = np.zeros((model.dofs, 1))
    loads[-1, 0] = 1.0
    shift = 2.0 * model.stiffness.diagonal().max()
    broken = dataclasses.replace(
        model, stiffness=(model.stiffness - shift * sp.eye(model.dofs)).tocsr()
    )
    for solve in (solve_clamped, solve_iterative):
        with pytest.raises(SolverError, match="not positive definite") as info:
            solve(broken, fixed, loads)
        assert "\n" not in str(info.value)


@SLOW
def test_cg_amg_converges_on_the_optimised_as_cut_notch(optimised_notch) -> None:
    """The system that diverged: CG + AMG now reaches its tolerance in a few hundred
    iterations and equals the direct solve."""
    design, _, model = optimised_notch
    analytic = _analytic(design, 1, None)
    loads = np.column_stack(
        [_ring_loads(model, analytic.bending), _ring_loads(model, analytic.transverse)]
    )
    fixed = clamped_dofs(model)
    iterative = solve_iterative(model, fixed, loads)
    assert 0 < iterative.iterations < 600
    direct = solve_clamped(model, fixed, loads)
    for case in range(2):
        scale = np.abs(direct.displacement[:, case]).max()
        gap = np.abs(iterative.displacement[:, case] - direct.displacement[:, case]).max()
        assert gap < 1e-6 * scale


@pytest.mark.parametrize("kind", ["tet", "hex"])
def test_linear_prolongator_interpolates_the_vertex_values_exactly(kind: str) -> None:
    """P of the p-multigrid: a linear (tet) or trilinear (hex) field given at the vertices
    comes out exactly at every quadratic node; vertex rows are unit rows."""
    from notchtube.solvers.fea._multigrid import linear_prolongator
    from skfem import CellBasis, ElementHex2, ElementTetP2, MeshHex1, MeshTet1

    if kind == "tet":
        basis = CellBasis(MeshTet1().refined(2), ElementTetP2())
        field = lambda p: 1.0 + 2.0 * p[0] - 3.0 * p[1] + 0.5 * p[2]  # noqa: E731
    else:
        basis = CellBasis(MeshHex1().refined(2), ElementHex2())
        field = lambda p: 1.0 + p[0] * p[1] - 2.0 * p[1] * p[2] * p[0] + p[2]  # noqa: E731
    prolong = linear_prolongator(basis)
    vertices = basis.mesh.p
    assert prolong.shape == (basis.N, vertices.shape[1])
    assert np.allclose(prolong @ field(vertices), field(basis.doflocs), atol=1e-12)
    assert np.allclose(prolong[: vertices.shape[1]].toarray(), np.eye(vertices.shape[1]))
