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
    design = Design.default()
    state = solve(design, 1.2)
    mesh = tube_mesh(design)
    util = vertex_utilisation(mesh, state)
    current = check(design, 1.2).current_utilisation
    roots = beam_roots(mesh)
    for j in range(design.notches.count):
        beam = (mesh.section_index == 2 * j + 1) | (roots == 2 * j + 1)
        # the beam roots carry the check's corners (the guided-beam moment peaks there)
        assert util[beam].max() == pytest.approx(current[j], rel=0.01)
        inner = util[mesh.section_index == 2 * j + 1].max()
        assert inner < util[beam].max()
    assert np.all(util[(mesh.section_index % 2 == 0) & (roots < 0)] == 0.0)


def test_strain_is_zero_straight_and_grows_with_tension() -> None:
    design = Design.default()
    mesh = tube_mesh(design)
    assert np.all(vertex_strain(mesh, solve(design, 0.0)) == 0.0)
    low = np.abs(vertex_strain(mesh, solve(design, 0.5))).max()
    high = np.abs(vertex_strain(mesh, solve(design, 1.0))).max()
    assert 0.0 < low < high


def test_colour_modes() -> None:
    design = Design.default()
    mesh = tube_mesh(design)
    state = solve(design, 1.0)
    for mode in ("utilisation", "strain", "sections"):
        rgba = vertex_colours(mesh, state, mode)
        assert rgba.shape == (len(mesh.vertices), 4) and rgba.dtype == np.uint8
    with pytest.raises(GeometryError, match="colour mode"):
        vertex_colours(mesh, state, "rainbow")
