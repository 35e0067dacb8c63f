"""FE post-processing of `verify` (and `cell`): notch rotations from rigid face fits and
the corner-edge stress probes."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from notchtube.solvers.fea.elastic import ElasticModel, face_fit, gradients, stress
from notchtube.solvers.fea.mesh import HexMesh
from notchtube.solvers.stress import CORNERS

CORNER_INSET = 0.125
"""The "just inside" sample sits this fraction of the notch width h from the notch face
along the corner edge (the sharp re-entrant corner itself is singular in linear
elasticity, so values this close depend on the mesh)."""
HOT_SPOT = (0.25, 0.5)
"""Read-out points (fractions of h from the face) of the corner-edge stress, linearly
extrapolated to the face: the structural ("hot-spot") corner stress, free of the
singularity and converged at the default refinement."""
BEAM_LABELS = ("+y", "-y")


def _notch_rotations(model: ElasticModel, u: np.ndarray) -> np.ndarray:
    """(K, 3) rad: rotation of the distal ring face minus the proximal one, per notch."""
    tube = model.tube
    out = []
    for j in range(len(tube.sections)):
        part = tube.parts[tube.notch_part(j)]
        below = face_fit(model, u, part.k0, -1)
        above = face_fit(model, u, part.k1, +1)
        out.append(above.rotation - below.rotation)
    return np.array(out)


@dataclass(frozen=True)
class _Probes:
    """Stress sample points of one notch: (2 faces x 8 corners) flattened face-major."""

    cells: np.ndarray
    ref: np.ndarray
    """(3, 16) reference coordinates in `cells`."""
    xy: np.ndarray
    """(16, 2) mm, section coordinates."""
    along: np.ndarray
    """(16,) position along the notch in [-1, 1] (solvers.stress convention)."""


PLANE_TOLERANCE = 1e-9
"""A point within this fraction of the part's shortest cell of a grid plane lies on it."""


def plane_cell(tube: HexMesh, z: float, k0: int, k1: int, side: str = "right") -> tuple[int, float]:
    """(k, ζ): the layer of cells k in [k0, k1) holding z mm and the reference coordinate ζ
    in [0, 1] in it. A point on a grid plane (within `PLANE_TOLERANCE` of the shortest cell
    of the layers k0..k1: z ± an inset is rounded) is read in the layer above it (`side`
    "right", ζ = 0) or below ("left", ζ = 1), whichever way the rounding went, so reading
    both sides averages both cells."""
    planes = tube.z[k0 : k1 + 1]
    near = int(np.argmin(np.abs(planes - z)))
    spacing = float(np.diff(planes).min())
    if abs(planes[near] - z) <= PLANE_TOLERANCE * spacing:
        k = k0 + near - (1 if side == "left" else 0)
        k = min(max(k, k0), k1 - 1)
        return k, float(near + k0 - k)
    k = int(np.clip(np.searchsorted(tube.z, z, side="right") - 1, k0, k1 - 1))
    return k, float((z - tube.z[k]) / (tube.z[k + 1] - tube.z[k]))


def _probes(tube: HexMesh, notch: int, inset: float, side: str = "right") -> _Probes:
    """Points on each corner edge of the beams, `inset` (mm) inside from either face. A
    point on a cell face is read in the cell above it (side "right") or below ("left")."""
    part = tube.parts[tube.notch_part(notch)]
    section = tube.sections[notch]
    width = part.z1 - part.z0
    n_r = len(tube.radii) - 1
    lookup = -np.ones((n_r, tube.phi.shape[0] - 1, len(tube.z) - 1), dtype=int)
    lookup[tuple(tube.cells)] = np.arange(tube.elements)
    turn = 2.0 * math.pi
    cells, refs, xys, alongs = [], [], [], []
    for z, along in ((part.z0 + inset, -1.0 + 2.0 * inset / width),
                     (part.z1 - inset, 1.0 - 2.0 * inset / width)):  # fmt: skip
        k, zeta = plane_cell(tube, z, part.k0, part.k1, side)
        for x, y in section.corners[: len(_corner_beams(section.pattern))]:
            radius, angle = math.hypot(x, y), math.atan2(y, x) % turn
            outer = abs(radius - tube.radii[-1]) < abs(radius - tube.radii[0])
            i, xi = (n_r - 1, 1.0) if outer else (0, 0.0)
            s = 2 * i + int(xi * 2)
            lo = tube.phi[:-1, s]
            span = tube.phi[1:, s] - lo
            offset = (angle - lo + 1e-12) % turn - 1e-12
            candidates = np.flatnonzero(
                (offset <= span + 1e-12) & tube.material[notch] & (lookup[i, :, k] >= 0)
            )
            j = int(candidates[0])
            eta = float(np.clip(offset[j] / span[j], 0.0, 1.0))
            cells.append(lookup[i, j, k])
            refs.append((xi, eta, zeta))
            xys.append((x, y))
            alongs.append(along)
    return _Probes(np.array(cells), np.array(refs).T, np.array(xys), np.array(alongs))


def _edge_stress(model: ElasticModel, u: np.ndarray, probes: _Probes) -> np.ndarray:
    """(P,) MPa, FE σ_zz at the probes (the stress along a corner edge); (P, L) for L
    displacement columns u (3N, L)."""
    sigma = stress(model, gradients(model, u, probes.cells, probes.ref))[..., 2, 2]
    return sigma if u.ndim == 1 else sigma.T


def _edge_stress_sides(model: ElasticModel, u: np.ndarray, notch: int, inset: float) -> np.ndarray:
    """(P,) MPa, σ_zz on the corner edges `inset` (mm) inside the faces, the mean of the
    cells either side where the point lies on a cell face (the stress of a displacement FE
    jumps there; reading one side biases the hot-spot extrapolation by a few %)."""
    tube = model.tube
    assert isinstance(tube, HexMesh)
    above = _edge_stress(model, u, _probes(tube, notch, inset, "right"))
    below = _edge_stress(model, u, _probes(tube, notch, inset, "left"))
    return 0.5 * (above + below)


def hot_spot(
    model: ElasticModel, u: np.ndarray, notch: int, width: float, sides: bool = True
) -> np.ndarray:
    """(P, L) MPa: the signed structural σ_zz on every corner edge of notch `notch` (both
    faces, `_probes` order) for the L displacement columns of `u` (3N, L): read at the
    `HOT_SPOT` fractions of the width `width` (mm) from each face and linearly extrapolated
    to it. `sides`: on a cell face, the mean of the cells either side (`_edge_stress_sides`,
    what `verify` reads); otherwise the cell above (a cell's own single-notch mesh)."""
    tube = model.tube
    assert isinstance(tube, HexMesh)
    cols = np.asarray(u).reshape(len(u), -1)
    near_far = []
    for fraction in HOT_SPOT:
        # the probes once per read-out point, for every column
        probes = [
            _probes(tube, notch, fraction * width, side)
            for side in (("right", "left") if sides else ("right",))
        ]
        near_far.append(np.mean([_edge_stress(model, cols, p) for p in probes], axis=0))
    near, far = near_far
    lever = HOT_SPOT[0] / (HOT_SPOT[1] - HOT_SPOT[0])
    return near + lever * (near - far)


def _corner_beams(pattern: str) -> tuple[str, ...]:
    """Beam of each distinct section corner (solvers.stress check-point order): A-D of the
    +y and the -y beam (bilateral), A-D of the spine (unilateral)."""
    if pattern == "bilateral":
        return tuple(label for label in BEAM_LABELS for _ in CORNERS)
    return ("spine",) * len(CORNERS)
