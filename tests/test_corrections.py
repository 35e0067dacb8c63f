"""FEA corrections of the notch model (docs/model.md §13) against FE cells of held-out
designs (off the campaign grid: D1's α = 4°, t/r_o = 0.167, h/r_o = 0.167, u/r_o = 0.5, and
a stock 2.0 x 1.7 tube), at the refinement the tables were built with."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from notchtube.solvers.bending import segment_model, solve
from notchtube.solvers.corrections import Table, load_corrections
from notchtube.solvers.design import Design
from notchtube.solvers.fea.cell import (
    characterise_cell,
    lateral_shear,
    ring_halves,
    ring_pieces_twist,
)
from notchtube.solvers.stress import branch_angles, check, load_response, section_stress
from notchtube.solvers.stress._segment import segment

HELD_OUT = {
    "d1": {},
    "stock-2.0": {
        "tube.outer_diameter": 2.0,
        "tube.inner_diameter": 1.7,
        "notches.depth": round(1.0 * (1.0 - math.sin(math.radians(8.0))), 4),
        "notches.width": 0.3,
        "notches.spacing": 0.5,
        "cables.bending_cable_offset": 0.7,
    },
}
CASES = [("d1", 5, "periodic"), ("d1", 0, "base"), ("stock-2.0", 5, "periodic")]


def _design(name: str) -> Design:
    return Design.preset("default").with_values(HELD_OUT[name])


@pytest.fixture(scope="module")
def cells() -> dict[tuple[str, int, str], object]:
    level = load_corrections().raw["fea"]["refinement"]  # the tables' own refinement
    return {c: characterise_cell(_design(c[0]), c[1], level, c[2]) for c in CASES}


def _notch_only(design: Design, cell: object, j: int, ends: str) -> tuple[float, float]:
    """FE bending and twist compliance of the notch (the cell's tube pieces removed)."""
    ring = sum(ring_halves(design, j, ends))
    m, inertia = design.material, design.tube.second_moment
    c = cell.compliance  # type: ignore[attr-defined]
    return (
        c[4, 4] - ring / (m.youngs_modulus * inertia),
        c[5, 5] - ring / (m.shear_modulus * 2.0 * inertia),
    )


@pytest.mark.parametrize("case", CASES)
def test_corrected_rotation_and_twist_match_the_fe_cell(cells, case) -> None:
    name, j, ends = case
    design = _design(name)
    bend_fe, twist_fe = _notch_only(design, cells[case], j, ends)
    model = segment_model(design)
    section, h = model.sections[j], model.widths[j]
    e = design.material.youngs_modulus
    paper_bend = h / (e * section.i_bend)
    bend = paper_bend + model.root[j]
    seg = segment(design)
    twist = 1.0 / seg.torsion_stiffness[j]
    paper = segment(design.with_values({"model.correction": "none"}))
    paper_twist = 1.0 / paper.torsion_stiffness[j]
    assert bend / bend_fe == pytest.approx(1.0, abs=0.05)
    assert twist / twist_fe == pytest.approx(1.0, abs=0.10)
    # the lateral shear the Euler chain leaves out (beams' weak-axis bending, ring
    # ovalisation) to 20 %, the table's interpolation of a steep quantity (D1 1.12, stock
    # 1.16; leave-one-out p90 22 % over twice the spacing), which is 10-25 % of the tip
    # deflection; the paper model has none
    # (a base or tip notch takes the interior table's: its mirror-plane cell's C_yy, C_yθ
    # are not reciprocal, docs/model.md §13.2)
    c = cells[case].compliance  # type: ignore[attr-defined]
    rigidity = e * design.tube.second_moment
    if ends == "periodic":
        shear_fe = lateral_shear(c, ring_halves(design, j, ends), h, rigidity)
        assert seg.shear_compliance[j] / shear_fe == pytest.approx(1.0, abs=0.20)
    else:
        corr = model.correction
        inner = load_corrections().table("bilateral-radial", "periodic")
        assert inner is not None
        log_shear = inner.lookup(corr.groups[j : j + 1])["log_shear"][0]
        expected = math.exp(log_shear) / (e * design.tube.outer_radius)
        assert seg.shear_compliance[j] == pytest.approx(expected, rel=1e-9)
    assert paper.shear_compliance[j] == 0.0
    # the paper model is outside both bands: a regression to it fails here
    assert abs(paper_bend / bend_fe - 1.0) > 0.05
    assert abs(paper_twist / twist_fe - 1.0) > 0.10


def test_paper_model_is_selectable_and_every_result_says_which() -> None:
    d1 = Design.preset("default")
    paper = check(d1.with_values({"model.correction": "none"}))
    assert paper.utilisation == pytest.approx(1.423, abs=0.002)
    fea = check(d1)
    out = fea.to_dict()
    assert out["model"]["correction"] == "fea" and out["model"]["valid"]
    assert paper.to_dict()["model"]["correction"] == "none"
    # FEA-corrected: the twist of short beams into warping rings dominates the deflection
    assert fea.tip_deflection > 10.0 * paper.tip_deflection
    assert not fea.passes


def test_outside_the_validated_range_is_not_passed_on_the_model() -> None:
    tight = Design.preset("default").with_values({"notches.spacing": 0.1})  # u / r_o = 0.067
    corr = segment_model(tight).correction
    assert not corr.valid
    assert any("rings too short" in m for m in corr.messages)
    result = check(tight)
    assert not result.passes
    assert any("verify with FEA" in m for m in result.messages)
    assert np.all(corr.torsion_factor >= 1.0)


def test_corrected_frictionless_linear_bending_is_the_root_rotation_closed_form() -> None:
    """θ_j = M (h + k_j b) / (E₁ I_y) exactly for a linear material without friction: the
    notch and its beam roots in series (docs/model.md §13.1)."""
    design = Design.preset("default").with_values(
        {
            "cables.friction": 0.0,
            "cables.bending_cable_offset": 1.15,
            "material.plateau_modulus": 60000.0,
            "material.youngs_modulus": 60000.0,
            "model.tolerance": 1e-12,
        }
    )
    model = segment_model(design)
    section = model.sections[0]
    arm = design.cables.bending_cable_offset - section.neutral_x
    for f_b in (0.5, 2.0):
        state = solve(design, f_b)
        moment = f_b * arm
        expected = moment * (model.widths / (60000.0 * section.i_bend) + model.root)
        np.testing.assert_allclose(state.angles, expected, rtol=1e-9)
    corr = model.correction
    assert np.all(corr.bend_k > 0.3)  # the roots add at least 0.3 b: a regression fails


@pytest.mark.parametrize("branch", ["loading", "unloading"])
def test_corrected_branch_poses_equal_the_bending_solver(branch: str) -> None:
    """The stress sweep's tension -> angle nodes include the root rotation exactly."""
    design = Design.preset("default").with_values(
        {
            "cables.friction": 0.4,
            "notches.count": 5,
            "notches.depth": [1.30, 1.35, 1.40, 1.42, 1.44],
            "model.tolerance": 1e-11,
        }
    )
    tensions = np.linspace(0.0, 6.0, 13)
    poses = branch_angles(design, tensions, branch)
    for f_b, pose in zip(tensions, poses, strict=True):
        state = solve(design, f_b, unloading=branch == "unloading")
        # the base notch of this 5-notch design is off by a constant 1.3e-6 rad (open,
        # docs/model.md §13.7); every other notch agrees to 1e-6 rad as in the paper model
        np.testing.assert_allclose(pose[1:], state.angles[1:], atol=1e-6)
        np.testing.assert_allclose(pose[0], state.angles[0], atol=2e-6)


def test_corner_stress_is_the_fe_chains_sigma_z_and_the_knock_down_its_held_out_error() -> None:
    """Stress model "chains" (§13.4): at the corners σ_vm = |σ_z| (no corner shear: the
    corner edge is traction-free), σ_z from the whole FE chains' corner stresses of every
    notch's wrench; the check's knock-down is the largest FE / model - 1 of the held-out
    multi-notch FEA inside the stress domain: notches 1-2 of the campaign's designs and
    every notch of the 20 random ones of `notchtube validate` (§13.8)."""
    data = load_corrections().raw
    assert data["stress_model"] == "chains"
    validation = data["validation"]["stress"]
    assert validation["stress_model"] == "chains"
    held = validation["held_out"]
    assert {"d1", "stock-2.0"} <= {k for k, v in held.items() if v["inside_stress_domain"]}
    inside = [
        r["error"]
        for v in held.values()
        if v["inside_stress_domain"]
        for r in v["notches"]
        if r["notch"] <= 2
    ]
    assert validation["worst_inside"] <= validation["tolerance"]
    random = validation["held_out_random"]["designs"]
    assert len(random) >= 20
    ratios = [r for row in random for r in row["stress_ratio"]]
    band = max(0.0, *inside, *(r - 1.0 for r in ratios))
    assert data["band"]["stress"] == pytest.approx(band, abs=1e-3)
    assert 0.0 < data["band"]["stress"] < 0.3  # against 0.93 with the analytic σ_z
    assert re.search(rf"\+v{len(random)}-\d{{4}}-\d\d-\d\d-[0-9a-f]{{4}}$", data["version"])
    # the analytic σ_z was 25 % low at D1's governing corner; the chains' is within 10 %
    d1_first = held["d1"]["notches"][0]
    assert d1_first["fea_mpa"] / d1_first["paper_sigma_z_mpa"] > 1.2
    assert abs(d1_first["error"]) < 0.1
    d1 = Design.preset("default")
    state = solve(d1, 2.0)
    fea = load_response(d1, state.angles)
    paper = load_response(d1.with_values({"model.correction": "none"}), state.angles)
    corners = slice(0, 8)
    np.testing.assert_allclose(
        fea.von_mises[:, :, corners], np.abs(fea.normal_stress[:, :, corners]), rtol=1e-12
    )
    assert np.all(paper.von_mises[:, :, corners] > np.abs(paper.normal_stress[:, :, corners]))
    # the chains' corners differ from the analytic σ_z, and from notch to notch differently
    ratio = fea.normal_stress[:, :, corners].max(axis=(1, 2)) / paper.normal_stress[
        :, :, corners
    ].max(axis=(1, 2))
    assert np.ptp(ratio) > 0.1, ratio
    result = check(d1)
    stress = next(c for c in result.criteria if c.name == "stress utilisation")
    assert stress.value == pytest.approx(result.utilisation * (1.0 + data["band"]["stress"]))
    assert any("corner σ_z from FE whole chains" in m for m in result.messages)
    # a design without FE chains of its kind (one notch) falls back to the analytic σ_z
    # and its FE-measured bound, and says so
    single = segment_model(d1.with_values({"notches.count": 1})).correction
    assert single.corner_stress is None and single.stress_model == "bound"
    assert single.knock_downs[0] == pytest.approx(1.0 + validation["paper_bound"])
    assert "FE-measured bound" in single.label() and not single.valid


def test_short_notches_on_short_rings_are_outside_the_stress_domain() -> None:
    """The paper's optimum (h/b 0.56, u/r_o 0.13): its FEA corner stress is several times
    the analytic σ_z, outside the domain where the corner stresses were validated, so the
    model does not grant it a pass."""
    held = load_corrections().raw["validation"]["stress"]["held_out"]["optimised"]
    assert not held["inside_stress_domain"]
    first = held["notches"][0]
    assert first["fea_mpa"] / first["paper_sigma_z_mpa"] > 2.0
    opt = Design.preset("paper-optimised")
    corr = segment_model(opt).correction
    assert not corr.valid
    assert any("outside the range of the FE chains' corner stresses" in m for m in corr.messages)
    assert not check(opt).passes
    assert check(opt.with_values({"model.correction": "none"})).passes  # the paper's verdict


def test_tip_deflection_message_says_the_rings_are_in_it() -> None:
    d1 = Design.preset("default")
    fea = " ".join(check(d1).messages)
    assert "elastic base, rings and tip" in fea and "would add" not in fea
    paper = " ".join(check(d1.with_values({"model.correction": "none"})).messages)
    assert "rings and gripper rigid; elastic rings would add about" in paper


def test_domain_margin_has_the_sign_of_the_validity_messages() -> None:
    """One pass gives the check's messages and the optimiser's constraint: a notch inside
    every range has a margin >= 0, one outside (rings too short, h/b below the stress
    bound's range) a margin < 0, and the paper model claims no range of its own."""
    inside = Design.preset("default")
    short_rings = inside.with_values({"notches.spacing": 0.1})
    short_notch = inside.with_values({"notches.width": 0.1})  # h/b ~ 0.5 < 1
    corr = segment_model(inside).correction
    assert corr.valid and corr.domain_margin.min() >= 0.0 and corr.validity_margin >= 0.0
    for design in (short_rings, short_notch):
        bad = segment_model(design).correction
        assert not bad.valid and bad.validity_margin < 0.0
        flagged = {int(m.split()[1].rstrip(":")) for m in bad.messages if m.startswith("notch ")}
        assert flagged == {j + 1 for j in np.flatnonzero(bad.domain_margin < 0.0)}
    paper = segment_model(short_notch.with_values({"model.correction": "none"})).correction
    assert paper.validity_margin == 1.0 and paper.knock_downs == (1.0, 1.0)
    assert corr.knock_downs == (1.0 + corr.band["stress"], 1.0 + corr.band["deflection"])


def test_notch_twist_coupling_is_reciprocal_bounded_and_in_the_deflection() -> None:
    """The rings' twist coupling from the whole FE chains (docs/model.md §13.1): a uniform
    torque twists every notch as the chain factors say; the flexibility matrix (twists
    under a unit torque through one notch) is symmetric (Maxwell-Betti), positive definite
    and couples pairs up to two notches apart; the Castigliano tip deflection is
    F armᵀ A arm, i.e. the coupling changes it by -F Σ_{j<k} g_jk (arm_j - arm_k)²; the
    paper model has none."""
    from notchtube.solvers.stress import notch_twist
    from notchtube.solvers.stress._field import levers, load_field

    d1 = Design.preset("default")
    seg = segment(d1)
    n = len(seg.torsion_stiffness)
    c = 1.0 / seg.torsion_stiffness
    np.testing.assert_allclose(notch_twist(seg, np.full(n, 2.0)), 2.0 * c, rtol=1e-12)
    flex = notch_twist(seg, np.eye(n))
    np.testing.assert_allclose(flex, flex.T, rtol=1e-12)
    g = seg.twist_coupling
    apart = np.abs(np.subtract.outer(np.arange(n), np.arange(n)))
    assert np.all(g[(apart == 1) | (apart == 2)] != 0.0)
    assert not g[(apart == 0) | (apart > 2)].any()
    assert np.linalg.eigvalsh(flex).min() > 0.0
    angles = np.linspace(0.1, 0.3, n)[None, :]
    arm = levers(seg, angles).mid_lateral + seg.lever_offset
    force = d1.load.transverse_tip_force
    uncoupled = dataclasses.replace(seg, twist_coupling=np.zeros((n, n)))
    change = load_field(seg, angles).deflection - load_field(uncoupled, angles).deflection
    expected = -force * 0.5 * np.sum(g * np.subtract.outer(arm[0], arm[0]) ** 2)
    np.testing.assert_allclose(change, expected, rtol=1e-9)
    paper = segment(d1.with_values({"model.correction": "none"}))
    assert not paper.twist_coupling.any()
    # short notches between long ones: each pair's coupling scales with the smaller
    # interior-cell compliance, so no notch twists backwards under its own torque
    mixed = segment(
        Design.preset("optimised").with_values(
            {
                "notches.count": 5,
                "notches.spacing": 2.505,
                "notches.width": [0.125, 2.5, 0.125, 2.5, 0.125],
            }
        )
    )
    flex = notch_twist(mixed, np.eye(5))
    assert np.all(np.diag(flex) > 0.0) and np.linalg.eigvalsh(flex).min() > 0.0


def test_twist_couplings_map_the_3_chain_pairs_onto_other_lengths() -> None:
    """With only a 3-notch chain table (constant γ_12, γ_23, γ_13 here), an N-notch chain
    takes γ_12 for the pair at the base, γ_23 at the tip, their mean for interior pairs
    and for the one pair of two notches, γ_13 for every pair two apart, nothing further
    apart; a family without tables has none."""
    from notchtube.solvers.corrections import CHAIN_NODES, Table, twist_couplings

    corr = load_corrections()
    fam = "bilateral-radial"
    axes = {a: np.array([0.05, 2.0]) for a in ("wall", "cut", "width", "ring")}
    gamma = {"coupling_1_2": 0.10, "coupling_2_3": 0.06, "coupling_1_3": 0.01}
    values = {q: np.full((2, 2, 2, 2), v) for q, v in gamma.items()}
    only3 = dataclasses.replace(corr, couplings={fam: {3: Table(axes, values, dict(CHAIN_NODES))}})
    groups = lambda n: np.tile([0.16, 6.0, 0.3, 0.5], (n, 1))  # noqa: E731
    mean = 0.08
    np.testing.assert_allclose(twist_couplings(only3, fam, groups(2)), [[0, mean], [mean, 0]])
    got = twist_couplings(only3, fam, groups(5))
    np.testing.assert_allclose(np.diag(got, 1), [0.10, mean, mean, 0.06])
    np.testing.assert_allclose(np.diag(got, 2), 0.01)
    np.testing.assert_allclose(got, got.T)
    assert not np.diag(got).any() and not np.diag(got, 3).any() and not np.diag(got, 4).any()
    three = twist_couplings(only3, fam, groups(3))
    np.testing.assert_allclose([three[0, 1], three[1, 2], three[0, 2]], [0.10, 0.06, 0.01])
    assert not twist_couplings(only3, "unilateral-parallel", groups(4)).any()


def test_each_notchs_twist_under_falling_torques_matches_the_whole_chain_fea() -> None:
    """The tip load's torque falls from notch to notch (its lever shortens towards the tip),
    so a last notch's twist is largely its neighbours' torques reaching it through the
    rings. Held-out 8 (OD 2.21, t/r_o 0.12, α 4.1°, torques about 10, 6 and 2 N·mm at the
    notches' middles): the corrected model's twist of every notch under those torques is
    the whole FE chain's (its coupling superposed, ring pieces removed) within 7 %, and the
    falling torques add no error of their own: every notch is off by the same 5 % as
    under one torque through the chain (the chain factors' interpolation), within 2 %. The
    rigid-cell estimate of the coupling that it replaced put the last notch 18 % above the
    FE and the first two 3-4 %."""
    from notchtube.solvers.fea._analytic import _analytic
    from notchtube.solvers.fea.cell import chain_cells, whole_chain
    from notchtube.solvers.fea.validate import held_out_designs
    from notchtube.solvers.stress import notch_twist

    design = held_out_designs(20, 0)[7]
    chain = whole_chain(design, load_corrections().raw["fea"]["refinement"])
    torque = np.array([w.moment[2] for w in _analytic(design, 3, None).deflection])
    assert torque[0] > 4.0 * torque[2] > 0.0
    kinds = chain_cells(design, 3)
    pieces = ring_pieces_twist(design, kinds)
    fe = chain.twist_coupling @ torque - pieces * torque
    ratio = notch_twist(segment(design), torque) / fe
    assert np.all(np.abs(ratio - 1.0) < 0.07) and ratio.max() / ratio.min() < 1.02, ratio


@pytest.mark.parametrize("nodes", [2, 3, 4])
def test_table_stencil_is_exact_for_its_polynomial_degree_and_continuous(nodes: int) -> None:
    """`stencil` reproduces every polynomial of degree nodes - 1 on a non-uniform axis (the
    table's ln h/r_o nodes), including at the clamped ends and at the nodes themselves, and
    is continuous across nodes (both neighbouring stencils hold the node)."""
    from notchtube.solvers.corrections import stencil

    axis = np.log(np.array(load_corrections().table("bilateral-radial", "periodic").axes["width"]))
    x = np.concatenate([np.linspace(axis[0], axis[-1], 101), axis])
    rng = np.random.default_rng(3)
    coeffs = rng.normal(size=nodes)
    index, weight = stencil(axis, x, nodes)
    assert index.shape == weight.shape == (len(x), nodes)
    np.testing.assert_allclose(weight.sum(axis=1), 1.0, atol=1e-12)
    got = (weight * np.polyval(coeffs, axis[index])).sum(axis=1)
    np.testing.assert_allclose(got, np.polyval(coeffs, x), atol=1e-9)
    # continuity: just either side of each interior node, any smooth function
    values = np.sin(3.0 * axis)
    for node in axis[1:-1]:
        side = np.array([node - 1e-9, node + 1e-9])
        i, w = stencil(axis, side, nodes)
        left, right = (w * values[i]).sum(axis=1)
        assert abs(left - right) < 1e-7
    # clamped outside the axis
    i, w = stencil(axis, np.array([axis[0] - 1.0, axis[-1] + 1.0]), nodes)
    np.testing.assert_allclose((w * values[i]).sum(axis=1), values[[0, -1]], atol=1e-12)


def test_table_lookup_returns_the_cells_at_the_grid_nodes() -> None:
    """At a node of every axis the interpolated table is the FE cell's value."""
    table = load_corrections().table("bilateral-radial", "periodic")
    axes = [table.axes[a] for a in ("wall", "cut", "width", "ring")]
    for pick in [(0, 0, 0, 0), (1, 2, 3, 1), (2, 3, 6, 3), (0, 3, 5, 2)]:
        groups = np.array([[axes[a][i] for a, i in enumerate(pick)]])
        got = table.lookup(groups)
        for q, values in table.values.items():
            assert got[q][0] == pytest.approx(values[pick], abs=1e-9)


def test_a_corrections_file_of_another_interpolation_or_missing_a_table_is_refused(
    tmp_path,
) -> None:
    """The bands hold for the interpolation they were measured with: a file written for
    another one, or missing a quantity, gives one line naming what and how to rebuild."""
    import json

    from notchtube.solvers.corrections import CORRECTIONS_FILE

    data = json.loads(CORRECTIONS_FILE.read_text())
    older = dict(data, interpolation={"wall": 2, "cut": 2, "width": 2, "ring": 2})
    path = tmp_path / "older.json"
    path.write_text(json.dumps(older))
    with pytest.raises(ValueError, match=r"interpolation .*'width': 2.*rebuild"):
        load_corrections(str(path))
    del data["tables"]["bilateral-radial"]["tip"]["log_shear"]
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"bilateral-radial/tip has no log_shear; rebuild"):
        load_corrections(str(path))
    data = json.loads(CORRECTIONS_FILE.read_text())
    del data["corner_stress"]["bilateral-radial"]["3"]["e2_3_dC_T"]
    path.write_text(json.dumps(data))
    with pytest.raises(
        ValueError, match=r"corner_stress table bilateral-radial/3 has no e2_3_dC_T"
    ):
        load_corrections(str(path))
    del data["corner_stress"]
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"stress_model 'chains' without corner-stress tables"):
        load_corrections(str(path))


@pytest.mark.parametrize("count", [2, 3, 5])
def test_each_notchs_twist_matches_the_whole_chain_fea(count: int) -> None:
    """A held-out thin, wide-angle design off every grid point (OD 3.36, t/r_o 0.13,
    α 13.5°, h/r_o 0.50, u/r_o 0.55) as a whole chain under a unit torque: the FE twist of
    each notch (its cell's rotation between the ring mid-planes, the uncut ring pieces
    removed) against the corrected model's, within 10 %. With 3 and 5 notches the cells
    alone, without the chain factors, put the end notches' twist 15-30 % low and their
    neighbours' high; with 2 (both end cells) they are within 7 % already."""
    from notchtube.solvers.fea.cell import chain_cells, whole_chain
    from notchtube.solvers.fea.validate import held_out_designs
    from notchtube.solvers.stress import notch_twist

    design = held_out_designs(20, 0)[6].with_values({"notches.count": count})
    level = load_corrections().raw["fea"]["refinement"]
    chain = whole_chain(design, level)
    kinds = chain_cells(design, count)
    pieces = ring_pieces_twist(design, kinds)
    fe = chain.twist - pieces
    model = notch_twist(segment(design), np.ones(count))
    assert np.all(np.abs(fe / model - 1.0) < 0.10), fe / model
    cells_only = model / segment_model(design).correction.chain_factor
    if count >= 3:
        assert np.abs(fe / cells_only - 1.0).max() > 0.15, fe / cells_only


def test_chain_factors_take_each_ends_effect_two_notches_in_and_multiply_where_they_meet() -> None:
    """With only a 5-notch chain table (constant m_1..m_5 here), an N-notch chain takes
    m_1, m_2 at its first two notches, m_5, m_4 at its last two, √m_3 at the third from
    either end; effects that reach the same notch multiply; 2 notches keep their cells."""
    import dataclasses

    from notchtube.solvers.corrections import CHAIN_NODES, Table, chain_factors

    corr = load_corrections()
    fam = "bilateral-radial"
    axes = {a: np.array([0.05, 2.0]) for a in ("wall", "cut", "width", "ring")}
    m = np.array([1.3, 0.8, 0.9, 0.85, 1.4])
    values = {f"notch_{j + 1}": np.full((2, 2, 2, 2), math.log(m[j])) for j in range(5)}
    only5 = dataclasses.replace(corr, chains={fam: {5: Table(axes, values, dict(CHAIN_NODES))}})
    groups = lambda n: np.tile([0.16, 6.0, 0.3, 0.5], (n, 1))  # noqa: E731
    r3 = math.sqrt(m[2])
    expected = {
        2: [1.0, 1.0],
        3: [m[0] * r3, m[1] * m[3], r3 * m[4]],
        4: [m[0], m[1] * r3, r3 * m[3], m[4]],
        5: list(m),
        8: [m[0], m[1], r3, 1.0, 1.0, r3, m[3], m[4]],
    }
    for count, want in expected.items():
        np.testing.assert_allclose(chain_factors(only5, fam, groups(count)), want, rtol=1e-12)
    # a table of the chain's own length wins; a family without chain tables gets 1
    own = {f"notch_{j + 1}": np.full((2, 2, 2, 2), math.log(0.5 + j)) for j in range(3)}
    both = dataclasses.replace(only5, chains={fam: {**only5.chains[fam], 3: Table(axes, own)}})
    np.testing.assert_allclose(chain_factors(both, fam, groups(3)), [0.5, 1.5, 2.5])
    np.testing.assert_allclose(chain_factors(only5, "unilateral-parallel", groups(4)), 1.0)


def _corner_table(count: int, value) -> Table:
    """A constant corner-stress table of a `count`-notch chain: quantity ê[j, k, f, e, q] =
    value(j, k, f, e, q) at every node."""
    from notchtube.solvers.corrections import CHAIN_NODES, corner_name

    axes = {a: np.array([0.05, 2.0]) for a in ("wall", "cut", "width", "ring")}
    values = {
        corner_name(j, k, f, e, q): np.full((2, 2, 2, 2), float(value(j, k, f, e, q)))
        for j in range(count)
        for k in range(count)
        for f in range(2)
        for e in range(2)
        for q in range(3)
    }
    return Table(axes, values, dict(CHAIN_NODES))


def test_corner_influence_takes_its_own_chain_or_the_five_chains_rows_within_two_notches() -> None:
    """A chain with a table of its own length takes it; a longer one the 5-notch chain's
    rows (its first two notches rows 1, 2, its last two rows 4, 5, the others the middle
    row 3), each row's columns shifted with it and cut at two notches away; two notches
    without a table the 3-notch chain's end rows; a family without tables, none."""
    import dataclasses

    from notchtube.solvers.corrections import corner_influence

    corr = load_corrections()
    fam = "bilateral-radial"
    code = lambda j, k, f, e, q: 100 * (j + 1) + 10 * (k + 1) + 1 + f + 0.1 * e + 0.01 * q  # noqa: E731
    tables = {3: _corner_table(3, code), 5: _corner_table(5, code)}
    both = dataclasses.replace(corr, corners={fam: tables})
    groups = lambda n: np.tile([0.16, 6.0, 0.3, 0.5], (n, 1))  # noqa: E731

    def rows(count: int) -> np.ndarray:  # (j, k) -> the source's 10 (row + 1) + (column + 1)
        got = corner_influence(both, fam, groups(count))
        assert got is not None and got.shape == (count, count, 2, 2, 3)
        read = got[..., 0, 0, 0] != 0.0
        order = got[..., 1, 1, 2] - got[..., 0, 0, 0]  # face 1, edge C, torque
        np.testing.assert_allclose(order[read], 1.12, atol=1e-9)
        return np.round(got[..., 0, 0, 0]).astype(int)

    np.testing.assert_array_equal(rows(3), [[111, 121, 131], [211, 221, 231], [311, 321, 331]])
    np.testing.assert_array_equal(rows(2), [[111, 121], [321, 331]])
    eight = rows(8)
    np.testing.assert_array_equal(eight[0, :3], [111, 121, 131])
    np.testing.assert_array_equal(eight[4, 2:7], [311, 321, 331, 341, 351])
    np.testing.assert_array_equal(eight[6, 4:8], [421, 431, 441, 451])
    np.testing.assert_array_equal(eight[7, 5:8], [531, 541, 551])
    assert np.all(eight[0, 3:] == 0) and np.all(eight[4, :2] == 0) and eight[4, 7] == 0
    np.testing.assert_array_equal(rows(4)[2], [421, 431, 441, 451])
    # only one table: the nearer end's rows (2 notches of a 5-chain: rows 1 and 5; 4
    # notches of a 3-chain: rows 1, 2, 2, 3)
    only5 = dataclasses.replace(corr, corners={fam: {5: tables[5]}})
    two = corner_influence(only5, fam, groups(2))
    assert two is not None
    np.testing.assert_array_equal(np.round(two[..., 0, 0, 0]), [[111, 121], [541, 551]])
    only3 = dataclasses.replace(corr, corners={fam: {3: tables[3]}})
    four = corner_influence(only3, fam, groups(4))
    assert four is not None
    np.testing.assert_array_equal(
        np.round(four[..., 0, 0, 0]),
        [[111, 121, 131, 0], [211, 221, 231, 0], [0, 211, 221, 231], [0, 311, 321, 331]],
    )
    assert corner_influence(both, "unilateral-parallel", groups(4)) is None
    assert corner_influence(both, fam, groups(1)) is None


@pytest.mark.parametrize("index", [1, 7])
def test_model_corners_from_an_exact_chain_table_match_verify(monkeypatch, index: int) -> None:
    """The live model's corner σ_z under the "chains" stress model, given a table holding
    this design's own whole-chain corner stresses (refinement 1), against `verify` at the
    same refinement: the governing corner of every notch to 1e-6 (each notch's case (b_j)
    loads it with its governing face's wrench and the others with their middles', as the
    model takes them; the thin wall's analytic σ_z is 0.3-1.9x the FE). Checks the
    mirror signs, the FE's -M_x and the own-face wrench of `stress.corner_normal` end to
    end: what is left against the held-out FEA is the tables' interpolation."""
    import dataclasses

    import notchtube.solvers.bending as bending
    import notchtube.solvers.corrections as corrections
    import notchtube.solvers.stress._segment as segments
    from notchtube.solvers.fea.cell import whole_chain
    from notchtube.solvers.fea.validate import held_out_designs
    from notchtube.solvers.fea.verify import verify

    design = held_out_designs(20, 0)[index]
    chain = whole_chain(design, 1)
    scale = segment(design.with_values({"model.correction": "none"})).corner_scales[0]
    e = chain.corner_stress  # (j, p, k, load)
    unit = np.stack([e[:, f * 8 + np.array([0, 2])] for f in range(2)], axis=1)
    unit = np.moveaxis(unit, 3, 1) / scale  # (j, k, face, edge, load)
    corr = dataclasses.replace(
        load_corrections(),
        corners={"bilateral-radial": {3: _corner_table(3, lambda *i: unit[i])}},
        stress_model="chains",
    )
    caches = (corrections._CACHE, bending._MODELS, segments._SEGMENTS)
    for cache in caches:
        cache.clear()
    monkeypatch.setattr(corrections, "load_corrections", lambda path=None: corr)
    try:
        assert segment_model(design).correction.corner_stress is not None
        result = verify(design, 3, 1)
        ratio = np.array([c.governing.fea / c.governing.analytic for c in result.comparisons])
    finally:
        for cache in caches:
            cache.clear()
    np.testing.assert_allclose(ratio, 1.0, rtol=1e-6)


def test_section_stress_corners_are_the_checks_under_the_fe_chains() -> None:
    """The review colouring (`section_stress`) scales the analytic field at each face to the
    FE chains' corners: at the check points of both faces of every notch its largest
    corner stress is the load response's (the check's), in another pose too."""
    from notchtube.solvers.stress._torsion import check_points

    design = Design.default()
    sections = segment_model(design).sections
    assert segment(design).corner_influence is not None
    for tension in (0.5, 2.0):
        state = solve(design, tension)
        response = load_response(design, state.angles)
        for j in range(design.notches.count):
            points = check_points(sections[j])[0][:8]
            for face, along in ((0, -1.0), (1, 1.0)):
                vm = section_stress(design, state, j, points, along).von_mises
                assert vm.max() == pytest.approx(response.von_mises[j, face, :8].max(), rel=1e-9)
