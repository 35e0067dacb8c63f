"""FEA verification (solvers.fea): beam theory on a plain tube, convergence, and what the FE says
about the analytic notch model of design D1. Coarse meshes except one default-level run (~20 s)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from notchtube.app.present import fea_text
from notchtube.solvers.design import Design, DesignError
from notchtube.solvers.fea import (
    DEFAULT_REFINEMENT,
    Divisions,
    build_mesh,
    plain_tube_check,
    verify,
)
from notchtube.solvers.fea.elastic import assemble, face_fit
from notchtube.solvers.fea.verify import _governing_state
from notchtube.solvers.stress import check, load_response
from skfem import Basis, ElementHex2, ElementVector, asm
from skfem.models.elasticity import lame_parameters, linear_elasticity


@pytest.fixture(scope="module")
def d1_default(d1: Design):
    """Three notches at the default refinement: the run `notchtube fea` makes."""
    calls: list[tuple[float, str]] = []
    result = verify(d1, 3, DEFAULT_REFINEMENT, progress=lambda f, m: calls.append((f, m)))
    return result, calls


def test_kernel_matches_scikit_fem_linear_elasticity(d1: Design) -> None:
    tube = build_mesh(d1, 1, 1, plain_length=0.5, plain_cells=1)
    ours = assemble(tube, 50000.0, 0.33).stiffness
    basis = Basis(tube.mesh, ElementVector(ElementHex2()), intorder=4)
    reference = asm(linear_elasticity(*lame_parameters(50000.0, 0.33)), basis)
    assert abs(ours - reference).max() < 1e-10 * abs(reference).max()


def test_mesh_puts_grid_lines_on_walls_and_faces(d1: Design) -> None:
    tube = build_mesh(d1, 3, 1)
    alpha = tube.sections[0].half_angle
    for wall in (0.5 * math.pi - alpha, 0.5 * math.pi + alpha, 1.5 * math.pi + alpha):
        assert np.min(np.abs(tube.phi[:, 0] - wall)) < 1e-12
    n = d1.notches
    for j in range(3):
        for z in (n.notch_starts[j], n.notch_starts[j] + n.widths[j]):
            assert np.min(np.abs(tube.z - z)) < 1e-12
    # every node lies between the tube radii (quadratic geometry on the cylinders)
    radius = np.hypot(*tube.mesh.doflocs[:2])
    assert radius.min() > d1.tube.inner_radius - 1e-12
    assert radius.max() < d1.tube.outer_radius + 1e-12
    # a notch keeps only its beams: 2 beams x 2 polar cells x 1 layer x 2 axial cells
    assert len(tube.part_cells(tube.notch_part(0))) == 2 * 2 * 1 * 2
    # the quadratic geometry gets the volume of the as-cut tube (sectors and annuli)
    r_o, r_i = d1.tube.outer_radius, d1.tube.inner_radius
    cut = sum(n.widths[:3])
    exact = math.pi * (r_o**2 - r_i**2) * (tube.length - cut) + 2 * sum(
        s.beam_area * h for s, h in zip(tube.sections, n.widths[:3], strict=True)
    )
    volume = assemble(tube, 50000.0, 0.33).basis.dx.sum()
    assert volume == pytest.approx(exact, rel=1e-4)


def test_plain_tube_reproduces_beam_bending_and_torsion(d1: Design) -> None:
    check = plain_tube_check(d1, 1)
    assert abs(check.bending_error) < 0.02
    assert abs(check.torsion_error) < 0.02
    # in fact far better: pure bending and torsion fields are quadratic in the coordinates
    assert abs(check.bending_error) < 1e-3 and abs(check.torsion_error) < 1e-3


def test_face_fit_recovers_a_rigid_rotation(d1: Design) -> None:
    tube = build_mesh(d1, 1, 1)
    model = assemble(tube, 50000.0, 0.33)
    omega = np.array([1e-3, -2e-3, 3e-3])
    x = model.basis.doflocs
    u = (np.cross(omega, x.T) + np.array([0.1, 0.0, -0.2])).ravel()
    fit = face_fit(model, u, tube.parts[1].k0, -1)
    assert np.allclose(fit.rotation, omega, rtol=1e-10, atol=1e-14)


def test_refinement_converges(d1: Design) -> None:
    """Notch rotation and twist grow monotonically with refinement (a conforming displacement
    FE is too stiff and converges from below) and the increments shrink."""
    ratios = []
    for cells in (2, 3, 4):
        row = verify(d1, 1, Divisions(1, cells, cells)).comparisons[0]
        ratios.append((row.rotation_fea / row.rotation_paper, row.twist_fea / row.twist_paper))
    rotation, twist = np.array(ratios).T
    for series in (rotation, twist):
        steps = np.diff(series)
        assert np.all(steps > 0.0)
        assert steps[1] < 0.5 * steps[0]


def test_rigid_rings_recover_the_beam_model(d1: Design) -> None:
    """With rings 1000x stiffer (the analytic model's rigid rings) the FE notch rotation is
    within 10 % of M h / (E I): the FE is right about the beams, and the large difference
    with real rings (next test) is the rings' flexibility. Short stubby beams (h = 0.25 mm,
    0.2 mm wide, 0.25 mm thick) clamped in rigid rings come out ~6 % stiffer than Euler-
    Bernoulli (the clamps restrain the anticlastic Poisson deformation). Their twist is
    ~2.7x the guided-beam value: shear deformation (Timoshenko: 1 + 12 E I / (k G A h^2)
    = 2.9 for this beam), which the analytic torsion stiffness leaves out."""
    row = verify(d1, 1, 1, ring_scale=1e3).comparisons[0]
    assert 0.9 < row.rotation_fea / row.rotation_paper < 1.0
    assert 2.3 < row.twist_fea / row.twist_paper < 3.1


def test_d1_notch_rotation(d1_default) -> None:
    """The issue asked for agreement within 10 %. It is not there, and the FE side is the
    right one: rigid rings recover the beam model (test above) and the plain tube beam
    theory, so the difference is physics the analytic model leaves out. Its notch is an
    Euler-Bernoulli beam between rigid rings; the real beams are as long as they are wide
    (h / b ~ 1.2) and their roots rotate into the elastic rings (O'Donnell-type root
    compliance), so each notch turns ~1.6x as far as M h / (E I) predicts (1.56-1.59 at the
    default refinement, 1.58-1.61 at Divisions(2, 6, 6), notch 1 1.59 at level 3). A calibrated E1 or an effective
    notch length h_eff ~ 1.6 h absorbs it."""
    result, _ = d1_default
    for row in result.comparisons:
        ratio = row.rotation_fea / row.rotation_paper
        assert 1.45 < ratio < 1.75, (row.notch, ratio)
    # the analytic torsion stiffness k_t is an order of magnitude too stiff (shear, roots)
    for row in result.comparisons:
        assert row.twist_fea / row.twist_paper > 8.0


def test_d1_governing_corner_stress(d1_default) -> None:
    """The stress check governs at notch 1, corner B of the +y beam, proximal face. The FE
    structural stress there (the corner-edge stress at h/4 and h/2, extrapolated to the face)
    is 25 % above the paper's analytic σ_z: the guided-beam model splits the torque's end
    moments equally between the two faces, but the stiff base tube attracts more of them
    than the elastic ring on the other side. The corrected model's σ_z (from whole FE chains,
    which see the base) is 6 % above the FE there, and the faces next to elastic rings,
    which carry less than the analytic value, within 16 %."""
    result, _ = d1_default
    g = result.governing
    first = result.comparisons[g.notch - 1]
    corner = first.governing
    assert (g.notch, corner.corner, corner.beam, corner.face) == (1, "B", "+y", "proximal")
    assert (corner.corner, corner.beam, corner.face) == (g.corner, g.beam, g.face)
    assert corner.analytic == pytest.approx(g.von_mises, rel=0.01)
    assert 0.9 < corner.fea / corner.analytic < 1.0
    # the paper's σ_z at the same corner and pose (test_corrections: FE / σ_z 1.25)
    pose = _governing_state(result.design, check(result.design).governing)
    paper = load_response(result.design.with_values({"model.correction": "none"}), pose.angles)
    i = first.corners.index(corner)
    count = len(first.corners) // 2
    assert corner.fea / abs(paper.normal_stress[0, i // count, i % count]) > 1.15
    # the sharp re-entrant corner itself is singular: the peak is far above both
    assert first.stress_fea_peak > 1.5 * corner.analytic
    for row in result.comparisons[1:]:
        assert abs(row.governing.fea / row.governing.analytic - 1.0) < 0.16


def test_d1_live_model_agrees_with_the_fea_and_the_paper_is_reported_beside_it(d1_default) -> None:
    """The FEA is the referee of the live (FE-corrected) model: in `fea --json` the
    `*_analytic_*` values and the `*_ratio` keys are the live model against the FE, and on
    D1 its notch rotation and twist agree with the FE within 8 % and 15 %; the stress the
    check compares with the limit (the corner σ_z times the stress knock-down) is above the
    FE corner stress at every notch, and the model's own σ_z (from the FE chains) within
    16 % of it. The paper's uncorrected values are beside them under *_paper_* keys:
    rotation 1.5x and twist 13-18x off, and its von Mises carries a corner shear the
    traction-free edge cannot have.

    Measured at the default refinement: rotation FE / model 1.007-1.024, twist 1.06-1.12,
    stress 0.95 / 1.04 / 0.89 (notch 3 is the last of a truncated FE model, the model's
    the third of twelve)."""
    result, _ = d1_default
    data = result.to_dict()
    assert data["model"]["correction"] == "fea" and data["model"]["valid"] is True
    knock_down = 1.0 + data["model"]["band"]["stress"]
    for row, c in zip(data["notches"], result.comparisons, strict=True):
        assert row["rotation_ratio"] == pytest.approx(1.0, abs=0.08), row["notch"]
        assert row["twist_ratio"] == pytest.approx(1.0, abs=0.15), row["notch"]
        assert row["rotation_analytic_deg"] == pytest.approx(math.degrees(c.rotation_model))
        assert row["rotation_ratio_paper"] > 1.4 and row["twist_ratio_paper"] > 8.0
        assert row["stress_check_bound_mpa"] == pytest.approx(
            row["stress_analytic_mpa"] * knock_down, rel=1e-12
        )
        assert row["stress_fea_mpa"] < row["stress_check_bound_mpa"], row["notch"]
        # the corrected corner is uniaxial (traction-free edge); the paper's adds a shear
        assert row["stress_analytic_mpa"] == pytest.approx(abs(row["stress_analytic_normal_mpa"]))
        assert row["stress_ratio"] == pytest.approx(1.0, abs=0.16), row["notch"]
    paper = verify(result.design.with_values({"model.correction": "none"}), 1, 1).to_dict()
    row = paper["notches"][0]
    assert paper["model"]["correction"] == "none"
    assert row["twist_analytic_deg"] == pytest.approx(row["twist_paper_deg"], rel=1e-12)
    assert row["stress_check_bound_mpa"] == pytest.approx(row["stress_paper_mpa"], rel=1e-12)
    assert row["twist_ratio"] == pytest.approx(row["twist_ratio_paper"], rel=1e-12)


def test_d1_result_keys_progress_and_surface(d1_default) -> None:
    result, calls = d1_default
    data = result.to_dict()
    assert set(data["plain_tube"]) >= {"bending_error", "torsion_error"}
    assert [row["notch"] for row in data["notches"]] == [1, 2, 3]
    keys = {
        "rotation_analytic_deg",
        "rotation_fea_deg",
        "stress_analytic_mpa",
        "stress_fea_mpa",
        "stress_fea_peak_mpa",
        "rotation_ratio",
        "stress_ratio",
    }
    for row in data["notches"]:
        assert keys <= set(row)
        assert len(row["corners"]) == 16
    assert data["elements"] == result.elements > 0
    # wall time of every stage (speed itself is `notchtube bench`'s, not a test's)
    assert data["solve_s"] == pytest.approx(sum(result.timings.values()), abs=0.05)
    fractions = [f for f, _ in calls]
    assert fractions == sorted(fractions) and fractions[0] == 0.0 and fractions[-1] == 1.0
    assert all(isinstance(m, str) and m for _, m in calls)
    skin = result.surface()
    assert skin.vertices.shape[1] == 3 and skin.triangles.shape[1] == 3
    assert skin.triangles.max() < len(skin.vertices)
    assert np.all(np.isfinite(skin.von_mises)) and skin.von_mises.max() > 0.0
    corners = skin.vertices[skin.triangles]  # outward triangles enclose a positive volume
    triple = np.einsum("ti,ti->t", corners[:, 0], np.cross(corners[:, 1], corners[:, 2]))
    assert triple.sum() / 6.0 > 0.9 * result.model.basis.dx.sum()
    assert "FEA of the 3 proximal notches" in fea_text(result)


def test_other_patterns_run(d1: Design) -> None:
    wrist = Design.preset("unilateral-wrist")
    for design in (wrist, wrist.with_values({"notches.walls": "radial"}),
                   d1.with_values({"notches.walls": "parallel"})):  # fmt: skip
        row = verify(design, 1, 1).comparisons[0]
        assert math.isfinite(row.rotation_fea) and row.rotation_fea > 0.0
        assert math.isfinite(row.governing.fea)


def test_bad_input_is_rejected_with_the_key(d1: Design) -> None:
    with pytest.raises(ValueError, match="notches"):
        verify(d1, 13, 1)
    with pytest.raises(ValueError, match="refinement"):
        verify(d1, 1, 0)
    shallow = d1.with_values({"notches.walls": "parallel", "notches.depth": 0.2})
    with pytest.raises(DesignError) as info:
        verify(shallow, 1, 1)
    assert info.value.key == "notches.walls"


def test_a_solver_that_gives_up_is_one_line_not_an_internal_error(monkeypatch, capsys) -> None:
    """CG + AMG that does not reach its tolerance (forced here by a one-iteration cap; seen
    for real on the 4.0 x 3.5 mm optimum's as-cut level 2) is reported as what it is, with
    what to try, and exit status 1: not a traceback, not "internal"."""
    from notchtube.app.cli import main
    from notchtube.solvers.fea import elastic

    monkeypatch.setattr(elastic, "CG_MAXITER", 1)
    code = main(["fea", "--notches", "1", "--refinement", "1", "--solver", "iterative"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1
    assert (
        err[0].startswith("error: fea: CG + AMG did not converge") and "--solver direct" in err[0]
    )


def test_corner_read_out_on_a_grid_plane_reads_both_cells_however_z_rounds() -> None:
    """The hot spot's far read-out (h/2 from either face) lies on the notch's middle grid
    plane; it must be the mean of the cells either side from both faces, whichever way
    z0 + h/2 and z1 - h/2 round. Under a unit torque the two faces of a notch then mirror
    each other and a 0.1 mm longer base (the same cells at the notch, shifted) leaves the
    last notch's corners as they were. Reading the plane from one side, as rounding
    happened to fall, put one face of held-out 11's last notch 47 % above the other at this
    refinement (20 % at refinement 2) and swapped the faces with the base length."""
    from notchtube.solvers.fea._probes import hot_spot, plane_cell
    from notchtube.solvers.fea.cell import solve_coupled
    from notchtube.solvers.fea.validate import held_out_designs

    design = held_out_designs(20, 0)[10]
    torque = np.zeros((6, 1))
    torque[5, 0] = 1.0
    last = []
    for base in (2.0, 2.1):
        d = design.with_values({"notches.base_length": base})
        tube = build_mesh(d, 3, 1)
        model = assemble(tube, d.material.youngs_modulus, d.material.poisson_ratio)
        u = solve_coupled(model, torque).displacement
        for j in range(3):
            corner = hot_spot(model, u, j, d.notches.widths[j])[:, 0]
            np.testing.assert_allclose(-corner[8:], corner[:8], rtol=1e-2)  # faces mirror
        last.append(corner)
        part = tube.parts[tube.notch_part(2)]
        middle = tube.z[(part.k0 + part.k1) // 2]
        spacing = tube.z[part.k0 + 1] - tube.z[part.k0]
        for z in (middle * (1 + 1e-15), middle * (1 - 1e-15)):
            assert plane_cell(tube, z, part.k0, part.k1, "right") == ((part.k0 + part.k1) // 2, 0.0)
            assert plane_cell(tube, z, part.k0, part.k1, "left") == (
                (part.k0 + part.k1) // 2 - 1,
                1.0,
            )
        k, zeta = plane_cell(tube, middle + 0.25 * spacing, part.k0, part.k1, "left")
        assert (k, zeta) == ((part.k0 + part.k1) // 2, pytest.approx(0.25))
        # the notch's end planes stay inside it on either side: the first layer from below,
        # the last from above
        first, end = tube.z[part.k0], tube.z[part.k1]
        assert plane_cell(tube, first, part.k0, part.k1, "left") == (part.k0, 0.0)
        assert plane_cell(tube, end, part.k0, part.k1, "right") == (part.k1 - 1, 1.0)
    np.testing.assert_allclose(last[1], last[0], rtol=1e-3)
