"""Review-mesh fields: vertex utilisation agrees with the stress check, modes, errors."""

from __future__ import annotations

import numpy as np
import pytest
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.review import beam_roots, vertex_colours, vertex_strain, vertex_utilisation
from notchtube.geometry.tube import tube_mesh
from notchtube.solvers import Design
from notchtube.solvers.bending import solve
from notchtube.solvers.stress import check


def test_vertex_utilisation_peaks_match_the_check_per_notch() -> None:
    # Paper model: with the FEA correction the check drops the shear only on the exact corner
    # edge, and mesh vertices beside it keep it (2.5 % above the check: docs/model.md §13.7).
    design = Design.default().with_values({"model.correction": "none"})
    state = solve(design, 1.2)
    mesh = tube_mesh(design)
    util = vertex_utilisation(mesh, state)
    current = check(design, 1.2).current_utilisation
    roots = beam_roots(mesh)
    for j in range(design.notches.count):
        beam = (mesh.piece_index == 2 * j + 1) | (roots == 2 * j + 1)
        # the beam roots carry the check's corners (the guided-beam moment peaks there)
        assert util[beam].max() == pytest.approx(current[j], rel=0.01)
        inner = util[mesh.piece_index == 2 * j + 1].max()
        assert inner < util[beam].max()
    assert np.all(util[(mesh.piece_index % 2 == 0) & (roots < 0)] == 0.0)


@pytest.mark.parametrize(
    "values",
    [{}, {"notches.rest_angle": 2.0}, {"notches.pattern": "unilateral", "notches.depth": 2.4}],
)
def test_vertex_strain_is_the_solvers_notch_strain(values: dict[str, object]) -> None:
    """Every notch vertex carries the solver's peak strain of its notch (rest angle
    included), bilateral designs too; rings carry none."""
    design = Design.default().with_values(values)
    mesh = tube_mesh(design)
    state = solve(design, 1.0)
    strain = vertex_strain(mesh, state)
    assert state.strains.min() > 1e-3  # D1 at 1 N: about 1-3 % in every notch
    for j in range(design.notches.count):
        notch = mesh.piece_index == 2 * j + 1
        assert np.all(strain[notch] == state.strains[j])
    assert np.all(strain[mesh.piece_index % 2 == 0] == 0.0)
    straight = vertex_strain(mesh, solve(design, 0.0))
    assert straight.max() == pytest.approx(solve(design, 0.0).strains.max(), abs=0)


def test_colour_modes() -> None:
    design = Design.default()
    mesh = tube_mesh(design)
    state = solve(design, 1.0)
    for mode in ("utilisation", "strain", "sections"):
        rgba = vertex_colours(mesh, state, mode)
        assert rgba.shape == (len(mesh.vertices), 4) and rgba.dtype == np.uint8
    with pytest.raises(GeometryError, match="colour mode"):
        vertex_colours(mesh, state, "rainbow")
