"""Notch-cell characterisation (solvers.fea.cell): 6x6 compliance, beam theory on a plain tube,
stress influence against the guided-beam model, and the cell chain against the K-notch FEA.
Coarse meshes (refinement 1) throughout."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from notchtube.app.cli import main
from notchtube.solvers.design import Design
from notchtube.solvers.fea import chain_check, characterise_cell
from notchtube.solvers.fea.cell import (
    beam_compliance,
    chain,
    chain_cells,
    lateral_shear,
    ring_pieces_twist,
    solve_base,
    solve_coupled,
    solve_periodic,
    solve_tip,
    timoshenko_shear_factor,
    tube_compliance,
)
from notchtube.solvers.fea.elastic import assemble
from notchtube.solvers.fea.mesh import build_mesh


@pytest.fixture(scope="module")
def cells(d1: Design):
    """D1's first three cells, periodic ends, and the first with rigid ends."""
    periodic = [characterise_cell(d1, j, 1) for j in range(3)]
    return periodic, characterise_cell(d1, 0, 1, "rigid")


@pytest.fixture(scope="module")
def ends_cells(d1: Design):
    """D1's base cell (notch 0) and the tip cell of notch 2 (the K = 3 chain's end)."""
    return characterise_cell(d1, 0, 1, "base"), characterise_cell(d1, 2, 1, "tip")


@pytest.fixture(scope="module")
def periodic_check(d1: Design, cells):
    """K = 3 chain of periodic cells (+ beam-theory base) against the 3-notch FEA."""
    return chain_check(d1, 3, 1, "periodic", cells[0])


@pytest.fixture(scope="module")
def chains(d1: Design, cells, ends_cells):
    """K = 3 chains base + periodic + tip cell against the 3-notch FEA gripped at its end:
    D1, and D1 with rings of 0.4 mm (notches.spacing; stronger cell interaction)."""
    base, tip = ends_cells
    spaced = d1.with_values({"notches.spacing": 0.4})
    return {
        "D1": chain_check(d1, 3, 1, "chain", [base, cells[0][1], tip]),
        "D1 spacing 0.4": chain_check(spaced, 3, 1, "chain"),
    }


@pytest.fixture(scope="module")
def plain(d1: Design):
    """An uncut tube of 3 mm on the cell's polar grid, both end conditions."""
    length = 3.0
    tube = build_mesh(d1, 1, 1, plain_length=length, plain_cells=6)
    model = assemble(tube, d1.material.youngs_modulus, d1.material.poisson_ratio)
    periodic = solve_periodic(model, np.eye(6)).generalised
    rigid = solve_coupled(model, np.eye(6)).generalised
    mirror = [solve(model, np.eye(6)).generalised for solve in (solve_base, solve_tip)]
    return tube_compliance(d1, length), periodic, rigid, mirror


@pytest.mark.parametrize("which", ["periodic", "rigid"])
def test_compliance_is_symmetric_positive_definite(cells, which: str) -> None:
    cell = cells[0][0] if which == "periodic" else cells[1]
    c = cell.compliance
    assert c.shape == (6, 6)
    # Maxwell-Betti, before the result symmetrises it: the raw solve gives the same matrix
    assert np.allclose(c, c.T, rtol=0.0, atol=1e-9 * np.abs(c).max())
    assert np.linalg.eigvalsh(c).min() > 0.0
    # bilateral symmetry: bending about y couples only with shear along x, about x with y
    scale = np.sqrt(np.outer(np.diag(c), np.diag(c)))
    coupled = {(0, 4), (4, 0), (1, 3), (3, 1)}
    for i in range(6):
        for j in range(6):
            if i != j and (i, j) not in coupled:
                assert abs(c[i, j]) < 1e-8 * scale[i, j]
    # a shear force at the reference point rotates the face the way the moment does
    assert c[0, 4] > 0.0 and c[1, 3] < 0.0


def test_raw_periodic_solve_is_symmetric(d1: Design) -> None:
    from notchtube.solvers.fea.cell import cell_design

    tube = build_mesh(cell_design(d1, 0), 1, 1)
    model = assemble(tube, d1.material.youngs_modulus, d1.material.poisson_ratio)
    c = solve_periodic(model, np.eye(6)).generalised  # not symmetrised
    assert np.abs(c - c.T).max() < 1e-9 * np.abs(c).max()


def test_plain_tube_periodic_cell_is_beam_theory(plain) -> None:
    beam, periodic, _, _ = plain
    for i in (2, 3, 4, 5):  # L/EA, L/EI (both), L/GJ: exact fields of the periodic cell
        assert periodic[i, i] == pytest.approx(beam[i, i], rel=2e-3)
    assert periodic[0, 4] == pytest.approx(beam[0, 4], rel=2e-3)  # L²/2EI
    assert periodic[1, 3] == pytest.approx(beam[1, 3], rel=2e-3)
    # L³/3EI + L/(κGA): Timoshenko with Cowper's κ, the shear term is 60 % of it here
    assert periodic[0, 0] == pytest.approx(beam[0, 0], rel=0.05)
    assert periodic[1, 1] == pytest.approx(beam[1, 1], rel=0.05)


def test_lateral_shear_of_timoshenko_pieces_is_their_shear_and_the_notch_spread() -> None:
    """A cell of three Timoshenko beams (ring, "notch" of its own E I and G A, ring): the
    lateral compliance beyond the live model's chain (Euler rings, the notch's bending
    compliance as a hinge at mid-notch) is each piece's shear L / (κ G A) plus the notch's
    spread of bending over its length, h³ / (12 E I_n): exactly, whatever the rings."""
    e, g, kappa = 50_000.0, 19_000.0, 0.55
    area, inertia = 2.6, 1.2
    n_area, n_inertia = 0.4, 0.15
    for proximal, h, distal in ((0.3, 0.4, 0.3), (2.0, 0.1, 0.45), (0.5, 1.6, 1.0)):
        pieces = [
            (beam_compliance(proximal, e, g, area, inertia, inertia, 2 * inertia, kappa), proximal),
            (
                beam_compliance(h, e, g, n_area, n_inertia, n_inertia, 2 * n_inertia, kappa),
                proximal + h,
            ),
            (
                beam_compliance(distal, e, g, area, inertia, inertia, 2 * inertia, kappa),
                proximal + h + distal,
            ),
        ]
        c = chain(pieces, proximal + h + distal)
        got = lateral_shear(c, (proximal, distal), h, e * inertia)
        shear = (proximal + distal) / (kappa * g * area) + h / (kappa * g * n_area)
        assert got == pytest.approx(shear + h**3 / (12.0 * e * n_inertia), rel=1e-9)
        # Euler pieces (no shear) and no notch length: nothing is left out
        euler = [
            (beam_compliance(piece, e, g, area, inertia, inertia, 2 * inertia, math.inf), z)
            for piece, z in ((proximal, proximal), (distal, proximal + distal))
        ]
        left = lateral_shear(chain(euler, proximal + distal), (proximal, distal), 0.0, e * inertia)
        assert abs(left) < 1e-12 * c[1, 1]


def test_plain_tube_periodic_cell_lateral_shear_is_timoshenko(d1: Design, plain) -> None:
    """The FE periodic cell of an uncut tube: what the Euler chain leaves out is the
    Timoshenko shear L / (κ G A) (Cowper's κ), to the FE's 10 %."""
    beam, periodic, _, _ = plain
    length, m = 3.0, d1.material
    r_o, r_i = d1.tube.outer_radius, d1.tube.inner_radius
    rigidity = m.youngs_modulus * d1.tube.second_moment
    kappa = timoshenko_shear_factor(r_o, r_i, m.poisson_ratio)
    shear = length / (kappa * m.shear_modulus * math.pi * (r_o**2 - r_i**2))
    assert lateral_shear(beam, (length / 2, length / 2), 0.0, rigidity) == pytest.approx(
        shear, rel=1e-9
    )
    assert lateral_shear(periodic, (length / 2, length / 2), 0.0, rigidity) == pytest.approx(
        shear, rel=0.10
    )


def test_plain_tube_rigid_cell_torsion_exact_bending_restrained(plain) -> None:
    beam, _, rigid, _ = plain
    # a circular tube does not warp: rigid faces change nothing in torsion
    assert rigid[5, 5] == pytest.approx(beam[5, 5], rel=2e-3)
    # rigid faces restrain the Poisson contraction: stiffer than beam theory, by a few %
    for i in (2, 3, 4):
        assert 0.9 < rigid[i, i] / beam[i, i] < 0.995


def test_notch_cell_against_the_analytic_notch(cells) -> None:
    cell = cells[0][0]
    ratio = cell.to_dict()["ratio_to_analytic"]
    # docs/model.md §12: notch rotation 1.57x Euler-Bernoulli on D1 (ring roots), twist 13-19x
    assert 1.4 < ratio["theta_y_per_m_y"] < 1.7
    assert 12.0 < ratio["theta_z_per_m_z"] < 25.0


def test_stress_influence_against_beam_and_guided_beam(d1: Design, cells) -> None:
    from notchtube.solvers.bending import segment_model

    cell = cells[0][0]
    section = segment_model(d1).sections[0]
    x_a = section.corners[0, 0]
    # unit M_y: σ_z = -M x / I_y at corner A (x > 0), +... at B; FE hot spot within 10 %
    a = cell.corner_labels.index("A +y proximal")
    b = cell.corner_labels.index("B +y proximal")
    expected = -x_a / section.i_bend
    assert cell.corner_normal[a, 4] == pytest.approx(expected, rel=0.10)
    assert cell.corner_normal[b, 4] == pytest.approx(-cell.corner_normal[a, 4], rel=1e-6)
    # unit torque: guided beams, ±P = T / (2 ȳ_b), mid-plane shear 1.5 P / A_b (docs/model.md §7)
    p = 1.0 / (2.0 * section.beam_centroid)
    tau = np.abs(cell.midplane_stress[:, 5, 4])  # xz component under M_z
    assert tau == pytest.approx(np.full(2, 1.5 * p / section.beam_area), rel=0.10)
    # ... and corner σ_z = M_g x / I_y,b with M_g = P h / 2, within 20 % at the faces
    guided = p * cell.width / 2.0 * x_a / section.beam_i_soft
    assert np.abs(cell.corner_normal[[a, b], 5]) == pytest.approx(np.full(2, guided), rel=0.2)


def test_plain_tube_base_and_tip_cells(plain) -> None:
    beam, _, _, mirror = plain
    for c in mirror:
        # a circular tube does not warp: the mirror-plane conditions are exact in torsion
        assert c[5, 5] == pytest.approx(beam[5, 5], rel=2e-3)
        # one clamped / rigid face restrains the Poisson contraction there: a little stiffer
        for i in (2, 3, 4):
            assert 0.95 < c[i, i] / beam[i, i] < 0.995


@pytest.mark.parametrize("which", [0, 1], ids=["base", "tip"])
def test_base_and_tip_cells(d1: Design, cells, ends_cells, which: int) -> None:
    cell = ends_cells[which]
    c = cell.compliance
    assert cell.rings == ((2.0, 0.375) if which == 0 else (0.375, 0.75))
    assert np.linalg.eigvalsh(c).min() > 0.0
    scale = np.sqrt(np.outer(np.diag(c), np.diag(c)))
    coupled = {(0, 4), (4, 0), (1, 3), (3, 1)}
    for i in range(6):
        for j in range(6):
            if i != j and (i, j) not in coupled:
                assert abs(c[i, j]) < 1e-8 * scale[i, j]
    periodic = cells[0][0].compliance
    base = tube_compliance(d1, d1.notches.base_length - 0.375)
    extra = base if which == 0 else tube_compliance(d1, 0.375)
    # bending: the periodic cell plus the extra plain ring (rigid rings bend alike, ≤ 1 %)
    assert c[4, 4] == pytest.approx(periodic[4, 4] + extra[4, 4], rel=0.01)
    # torsion: the rigid neighbour restrains the ring's warping next to it (-25 ... -35 %)
    assert 0.6 < (c[5, 5] - extra[5, 5]) / periodic[5, 5] < 0.8
    with pytest.raises(ValueError, match="base cell"):
        characterise_cell(d1, 1, 1, "base")


def test_chain_cells_kinds(d1: Design) -> None:
    assert chain_cells(d1, 3) == ["base", "periodic", "tip"]
    assert chain_cells(d1, 3, "rigid") == ["rigid"] * 3
    with pytest.raises(ValueError, match="ends"):
        chain_cells(d1, 3, "free")


def test_periodic_chain_bending_reproduces_k_notch_fea(periodic_check) -> None:
    assert abs(periodic_check.ratio[0] - 1.0) < 0.03


def test_chain_torsion_interior_cells_reproduce_k_notch_fea(periodic_check, cells) -> None:
    check, rigid = periodic_check, cells[1]
    # cells with a notch neighbour (or the loaded free ring) twist as the periodic cell
    assert check.fea_cells[1:, 1] == pytest.approx(check.cell[1:, 1], rel=0.03)
    # the cell on the base twists less: the long base restrains its ring's warping
    assert check.fea_cells[0, 1] < 0.8 * check.cell[0, 1]
    # ... so the chain of periodic cells alone twists 10 % too much
    assert check.ratio[1] > 1.05
    # rigid ends restrain the mid-ring warping of every cell: far too stiff in torsion
    assert rigid.compliance[5, 5] < 0.5 * check.fea_cells[1:, 1].min()


@pytest.mark.parametrize("design", ["D1", "D1 spacing 0.4"])
def test_chain_of_k_cells_reproduces_k_notch_fea_rotations(chains, design: str) -> None:
    """Chain of K cells (base + periodic + tip) reproduces the K-notch FEA's rotations
    within 3 %, bending and torsion."""
    check = chains[design]
    assert check.ends == "chain" and check.planes[0] == 0.0
    assert abs(check.ratio[0] - 1.0) < 0.03
    assert abs(check.ratio[1] - 1.0) < 0.03


def test_chain_base_cell_against_the_fea_on_d1(chains) -> None:
    check = chains["D1"]
    # the base cell itself: the FEA's rotation from the clamp to the first ring mid-plane
    assert check.cell[0] == pytest.approx(check.fea_cells[0], rel=0.04)


def test_result_json_and_cli(cells, capsys) -> None:
    data = cells[0][0].to_dict()
    text = json.dumps(data, allow_nan=False)
    assert len(json.loads(text)["compliance"]) == 6
    assert len(data["corners"]) == 16 and len(data["corners"][0]["sigma_zz_per_load_mpa"]) == 6
    code = main(["fea", "--cell", "--notch", "2", "--refinement", "1", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["notch"] == 2
    c = np.array(out["compliance"])
    assert c.shape == (6, 6)
    assert c[4, 4] == pytest.approx(cells[0][1].compliance[4, 4], rel=1e-9)
    assert math.isfinite(out["solve_s"])


@pytest.fixture(scope="module")
def thin_chain():
    """A held-out thin-walled design (t/r_o 0.08, α 13.4°) as a whole 3-notch FE chain with
    its corner stresses per notch wrench, and `verify` of the same notches (refinement 1)."""
    from notchtube.solvers.fea.cell import whole_chain
    from notchtube.solvers.fea.validate import held_out_designs
    from notchtube.solvers.fea.verify import verify

    design = held_out_designs(20, 0)[1]
    return design, whole_chain(design, 1), verify(design, 3, 1)


def test_chain_corner_stresses_superpose_to_verify_and_mirror(thin_chain) -> None:
    """Linear elasticity: the whole chain's corner stresses per unit wrench of each notch
    (rings loaded one at a time, notch k's share the difference of rings k and k - 1),
    superposed with the wrenches `verify` gives its notches (notch j's case: its governing
    face's wrench, the others' middles'), are the FE hot-spot stresses of `verify`'s own
    solve at every corner of every notch (a different load path through the same mesh). A notch's own wrench alone is up to 40 % off on this thin wall: its
    neighbours' reach its corners through the rings. B, D and the -y beam are mirror images
    of A and C (the force and M_x alike under x -> -x, the torque opposite; every load
    opposite under y -> -y)."""
    from notchtube.solvers.fea._analytic import _analytic

    design, chain, fe = thin_chain
    analytic = _analytic(design, 3, None)
    n = design.notches

    def about_middle(k: int, w) -> list[float]:  # (F_y, M_x, M_z) about notch k's middle
        moment = w.about(np.array([0.0, 0.0, n.notch_starts[k] + 0.5 * n.widths[k]]))
        return [w.force[1], moment[0], moment[2]]

    own_error = 0.0
    for j, row in enumerate(fe.comparisons):
        # verify's case (b_j): notch j at its governing face's wrench, the others' middles'
        wrench = np.array(
            [
                about_middle(k, analytic.transverse[k] if k == j else analytic.deflection[k])
                for k in range(3)
            ]
        )
        got = np.abs(np.einsum("pkc,kc->p", chain.corner_stress[j], wrench))
        want = np.array([c.fea for c in row.corners])
        np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-6 * want.max())
        own = np.abs(chain.corner_stress[j][:, j] @ wrench[j])
        own_error = max(own_error, abs(want.max() / own.max() - 1.0))
    assert own_error > 0.2
    e = chain.corner_stress  # (j, p, k, load): p = A..D +y, A..D -y per face
    for face in (0, 8):
        a, b, c, d = (e[:, face + i] for i in range(4))
        np.testing.assert_allclose(b[..., :2], a[..., :2], atol=1e-8 * np.abs(a).max())
        np.testing.assert_allclose(b[..., 2], -a[..., 2], atol=1e-8 * np.abs(a).max())
        np.testing.assert_allclose(d[..., :2], c[..., :2], atol=1e-8 * np.abs(c).max())
        np.testing.assert_allclose(d[..., 2], -c[..., 2], atol=1e-8 * np.abs(c).max())
        np.testing.assert_allclose(
            e[:, face + 4 : face + 8], -e[:, face : face + 4], atol=1e-8 * np.abs(e).max()
        )


def test_chain_twist_coupling_superposes_to_verify_and_is_reciprocal(thin_chain) -> None:
    """The whole chain's twist per unit torque carried by one notch at a time (rings loaded
    one at a time, notch k's share the difference of rings k and k - 1): its rows sum to
    the cells' twist under one torque through the chain (the same solve, exactly), it is
    symmetric (Maxwell-Betti, to the body loads' spread over the rings), and superposed
    with the mid-notch torques of `verify`'s case (c), less the uncut ring pieces, it is
    `verify`'s own FE twist of every notch (between the notch faces, another load path
    through the same mesh) within 1 %. The torques fall from notch to notch (the tip
    load's lever shortens), so a notch's twist is not its own torque's alone: the
    neighbours' reach it through the rings."""
    from notchtube.solvers.fea._analytic import _analytic

    design, chain, fe = thin_chain
    coupling = chain.twist_coupling
    np.testing.assert_allclose(coupling.sum(axis=1), chain.twist, rtol=1e-9)
    np.testing.assert_allclose(coupling, coupling.T, atol=2e-3 * np.abs(coupling).max())
    torque = np.array([w.moment[2] for w in _analytic(design, 3, None).deflection])
    kinds = chain_cells(design, 3)
    pieces = ring_pieces_twist(design, kinds)
    got = coupling @ torque - pieces * torque
    want = np.array([row.twist_fea for row in fe.comparisons])
    np.testing.assert_allclose(got, want, rtol=0.01)
    own = np.diag(coupling) * torque - pieces * torque
    assert np.abs(own / want - 1.0).max() > 0.05
