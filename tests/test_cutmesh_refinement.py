"""The as-cut mesh under refinement: the fold check of curved 10-node cells against its closed
form, and a focused refinement that refines the governing corner's notch only."""

from __future__ import annotations

import numpy as np
import pytest
from notchtube.solvers.design import Design
from notchtube.solvers.fea.cutmesh import build_cut_mesh, folded_cells
from skfem import MeshTet1, MeshTet2

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def _one_cell(middle: float) -> MeshTet2:
    """The reference tetrahedron as a quadratic cell whose edge node on the edge from
    (0, 0, 0) to (1, 0, 0) sits at (middle, 0, 0)."""
    linear = MeshTet1(np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]),
                      np.array([[0], [1], [2], [3]]))  # fmt: skip
    doflocs = MeshTet2.from_mesh(linear).doflocs.copy()
    edge = int(np.flatnonzero(np.all(np.isclose(doflocs.T, [0.5, 0.0, 0.0]), axis=1))[0])
    doflocs[:, edge] = (middle, 0.0, 0.0)
    return MeshTet2(doflocs, linear.t)


@pytest.mark.parametrize(
    ("middle", "folds"),
    [(0.2, True), (0.25, True), (0.26, False), (0.5, False), (0.74, False), (0.8, True)],
)
def test_a_cell_folds_exactly_when_its_edge_node_leaves_the_middle_half(
    middle: float, folds: bool
) -> None:
    """The cell's Jacobian determinant is 1 + (4 m - 2)(λ0 - λ1) (λ the barycentric
    coordinates; the other edges are straight): 4 m - 1 at the first vertex, 3 - 4 m at
    the second, as x'(ξ) of the 1-D quadratic x = (2 - 4 m) ξ² + (4 m - 1) ξ. The cell
    folds (det <= 0 somewhere) exactly for m <= 1/4 or m >= 3/4."""
    assert (len(folded_cells(_one_cell(middle))) == 1) is folds


@pytest.fixture(scope="module")
def two_notches(d1: Design):
    """D1's first two notches at levels 1 and 2, focused on a corner of notch 1."""
    corner = (d1.tube.outer_radius, 0.0, d1.notches.notch_starts[0])  # nearest: notch 1's
    return build_cut_mesh(d1, 2, 1, focus=corner), build_cut_mesh(d1, 2, 2, focus=corner)


def test_only_the_fillets_are_refined_not_the_ends(d1: Design, two_notches) -> None:
    """Two notches put the centre of the outer cylinder's bounding box on the axis in the
    plane of notch 1's proximal face, on its radial wall lines: that cylinder was taken
    for a fillet and meshed at the corner size (1.9 M cells, 5 min). The clamped base and
    the free end far from the notches have cells of about the ring (wall) size."""
    coarse, _ = two_notches
    wall = d1.tube.outer_radius - d1.tube.inner_radius
    mesh = coarse.mesh
    vertices = mesh.p[:, mesh.t]
    edge = np.linalg.norm(vertices[:, 1] - vertices[:, 0], axis=0)
    z = vertices[2].mean(axis=0)
    for far in (z < 1.0, z > coarse.length - 0.1):
        assert np.median(edge[far]) > 0.5 * wall
    assert coarse.elements < 100_000


def test_focus_refines_only_the_governing_notch(two_notches) -> None:
    """The focus on a corner of notch 1: at level 2 its cells shrink (3 instead of 2
    across the beams, half the fillet size), notch 2 keeps its level-1 size (its cell
    count within 15 %)."""
    coarse, fine = two_notches
    assert fine.notch_size == pytest.approx(coarse.notch_size * 2.0 / 3.0)
    assert fine.corner_size == pytest.approx(0.5 * coarse.corner_size)

    def cells(tube, notch: int) -> int:
        return int(np.count_nonzero(tube.cell_part == tube.notch_part(notch)))

    assert cells(fine, 0) > 1.5 * cells(coarse, 0)
    assert cells(fine, 1) == pytest.approx(cells(coarse, 1), rel=0.15)
