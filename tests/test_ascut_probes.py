"""Read-outs and solver of the as-cut FE set-up: points located in curved 10-node cells, the
cross-section rigid fits (exact for a rigid motion), and the float32-smoothed p-multigrid
preconditioner (symmetric, positive, CG to the direct solve's answer)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from notchtube.solvers.design import Design
from notchtube.solvers.fea._multigrid import two_level
from notchtube.solvers.fea.ascut import locate, notch_probes, notch_rotations, section_fit
from notchtube.solvers.fea.cutmesh import build_cut_mesh
from notchtube.solvers.fea.elastic import (
    ElasticModel,
    assemble_cut,
    clamped_dofs,
    rigid_modes,
)

from tests.support.solves import assert_same_displacements, both_solves

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

FILLET = 0.1
"""mm: a large corner radius keeps the one-notch mesh small (~10k cells)."""
OMEGA = np.array([2e-3, -1e-3, 3e-3])
"""rad, a small rotation vector."""
SHIFT = np.array([1e-3, 2e-3, -5e-4])
"""mm, a translation."""


@pytest.fixture(scope="module")
def notch_model(d1: Design) -> ElasticModel:
    """D1's first notch at level 1 with 0.1 mm fillets: curved cells at the fillets and on
    both cylinders."""
    tube = build_cut_mesh(d1, 1, 1, fillet_radius=FILLET)
    return assemble_cut(tube, d1.material.youngs_modulus, d1.material.poisson_ratio)


def _rigid(model: ElasticModel, origin: np.ndarray) -> np.ndarray:
    """(3N,) mm, the small rigid motion SHIFT + OMEGA x (x - origin) at every node."""
    x = model.basis.doflocs - origin[:, None]
    return (SHIFT[:, None] + np.cross(OMEGA, x, axis=0)).T.ravel()


def test_points_near_the_curved_faces_are_mapped_back_exactly(notch_model) -> None:
    """Points just inside the outer and inner cylinders and at mid-wall: the curved
    mapping of the reference point returned is the point itself, and it lies in its cell's
    reference tetrahedron (up to the curved faces' bulge)."""
    tube = notch_model.tube
    r_i, r_o = tube.sections[0].inner_radius, tube.sections[0].outer_radius
    z = 0.5 * tube.parts[0].z1  # in the uncut base
    angles = np.linspace(0.0, 2.0 * math.pi, 97, endpoint=False)
    radii = np.array([r_i + 1e-4, 0.5 * (r_i + r_o), r_o - 1e-4])
    rr, aa = np.meshgrid(radii, angles, indexing="ij")
    x = np.vstack([(rr * np.cos(aa)).ravel(), (rr * np.sin(aa)).ravel(), np.full(rr.size, z)])
    cells, ref = locate(notch_model, x)
    mapped = notch_model.basis.mapping.F(ref[:, :, None], tind=cells)[:, :, 0]
    assert np.abs(mapped - x).max() < 1e-12
    bary = np.vstack([1.0 - ref.sum(axis=0), ref])
    assert bary.min() > -0.05


def test_section_fit_recovers_a_rigid_motion_exactly(notch_model) -> None:
    """A rigid motion is in the quadratic (isoparametric) space: every cross-section fit
    returns its rotation, and its translation at the section's centroid."""
    origin = np.array([0.1, -0.2, 0.3])
    u = _rigid(notch_model, origin)
    part = notch_model.tube.parts[0]
    fit = section_fit(notch_model, u, 0.5 * (part.z0 + part.z1))
    assert np.allclose(fit.rotation, OMEGA, rtol=0.0, atol=1e-12)
    expected = SHIFT + np.cross(OMEGA, fit.centre - origin)
    assert np.allclose(fit.translation, expected, rtol=0.0, atol=1e-12)
    assert abs(fit.centre[0]) < 1e-12 and abs(fit.centre[1]) < 1e-12  # a full annulus
    # across a notch the rigid motion has no relative rotation, probes built once or not
    probes = notch_probes(notch_model)
    assert np.abs(notch_rotations(notch_model, u, probes)).max() < 1e-12
    assert np.array_equal(notch_rotations(notch_model, u, probes), notch_rotations(notch_model, u))


def test_preconditioner_is_symmetric_positive_definite(notch_model) -> None:
    """Forward float32 sweep, vertex AMG, backward sweep: yᵀ M x = xᵀ M y to float32
    rounding and xᵀ M x > 0, as CG needs."""
    fixed_nodes = np.unique(clamped_dofs(notch_model) // 3)
    nodes = np.setdiff1d(np.arange(notch_model.dofs // 3), fixed_nodes)
    free = (3 * nodes[:, None] + np.arange(3)).ravel()
    reduced = notch_model.stiffness[free][:, free].tocsr()
    pre = two_level(reduced, notch_model.basis, nodes, rigid_modes)
    rng = np.random.default_rng(7)
    for _ in range(3):
        x, y = rng.standard_normal((2, len(free)))
        mx, my = pre.apply(x), pre.apply(y)
        assert abs(y @ mx - x @ my) < 1e-5 * abs(x @ mx)
        assert x @ mx > 0.0 and y @ my > 0.0
    # the quadratic level is smoothed in float32; the correction returned is float64
    assert pre.matrix.dtype == np.float32 and pre.apply(x).dtype == np.float64
    # a convergent two-level cycle: the error of one application shrinks in the energy norm
    z = rng.standard_normal(len(free))
    error = z - pre.apply(reduced @ z)
    assert error @ (reduced @ error) < 0.5 * (z @ (reduced @ z))


def test_cg_amg_on_the_as_cut_notch_equals_the_direct_solve(d1: Design, notch_model) -> None:
    """Both load cases of `verify` on the filleted as-cut notch: CG preconditioned by the
    p-multigrid cycle reaches the direct (SuperLU) displacements to 1e-6 in a few dozen
    iterations."""
    solves = both_solves(d1, notch_model)
    assert 0 < solves.iterative.iterations < 80
    assert_same_displacements(solves)
