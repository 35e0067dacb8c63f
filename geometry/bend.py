"""Maps the straight tube mesh onto a bent chain and checks that its tip lands on the chain's tip.

Vectorised numpy wiring around `solvers.chain`; must not build meshes, pick colours or write files.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.tube import TubeMesh
from notchtube.solvers.design import Design

TIP_TOLERANCE_MM = 0.01
"""mm: the bent distal face must be centred on, and square to, the chain's tip frame."""


class ChainLike(Protocol):
    """What the bend needs from `solvers.chain.Chain`."""

    def map_points(self, points: np.ndarray) -> np.ndarray:
        """(n, 3) straight coordinates (mm) -> (n, 3) bent coordinates (mm)."""
        ...

    def tip_frame(self) -> np.ndarray:
        """4x4 homogeneous transform of the segment tip (z axis = tip tangent), mm."""
        ...

    def map_local(self, piece: np.ndarray, x: np.ndarray, z_local: np.ndarray) -> np.ndarray:
        """(n, 2) bent (x, z) mm of points given by piece, straight x and z in the piece;
        past a rigid piece's end the piece extends rigidly (used for stop teeth)."""
        ...


@dataclass(frozen=True, eq=False)
class BentTube:
    """The tube mesh in the bent configuration (faces shared with the straight mesh)."""

    vertices: np.ndarray
    """(n, 3) float64 mm, bent positions of `TubeMesh.vertices`."""
    faces: np.ndarray
    """(m, 3) int64, the straight mesh's faces."""
    tip_frame: np.ndarray
    """4x4, the chain's tip frame (mm)."""
    tip_centroid: np.ndarray
    """(3,) mm, centroid of the bent distal-face vertices."""
    tip_error_mm: float
    """mm, |tip_centroid - tip frame origin|."""
    tip_plane_error_mm: float
    """mm, largest distance of a distal-face vertex from the tip frame's x-y plane."""


def chain_for(design: Design, angles_rad: np.ndarray) -> ChainLike:
    """`solvers.chain.Chain` of `design` at the notch angles (rad, base first)."""
    from notchtube.solvers.chain import Chain

    angles = np.asarray(angles_rad, dtype=float)
    if angles.shape != (design.notches.count,):
        raise GeometryError(
            f"bend: {angles.size} notch angles given, the design has {design.notches.count}"
        )
    return Chain.from_design(design, angles)


def bend_tube(mesh: TubeMesh, chain: ChainLike) -> BentTube:
    """Map every vertex through `chain` and check the distal face against its tip frame.

    Stop-tooth vertices (`TubeMesh.stop_vertices`) follow the ring they hang from rigidly,
    so a tooth meets the distal face at the notch's closure angle instead of bending.

    Raises `GeometryError` when the bent tip misses the chain's tip by more than
    `TIP_TOLERANCE_MM` (position or squareness): mesh and chain disagree on the design.
    """
    bent = np.asarray(chain.map_points(mesh.vertices), dtype=float)
    if bent.shape != mesh.vertices.shape or not np.isfinite(bent).all():
        raise GeometryError(f"bend: the chain returned {bent.shape} points, not finite (n, 3)")
    stop = mesh.stop_vertices
    if len(stop):  # stop teeth ride rigidly on the ring before their notch
        xz = chain.map_local(mesh.piece_index[stop], mesh.vertices[stop, 0], mesh.local_z[stop])
        bent[stop, 0], bent[stop, 2] = xz[:, 0], xz[:, 1]
    frame = np.asarray(chain.tip_frame(), dtype=float)
    tip = bent[mesh.distal_vertices]
    centroid = tip.mean(axis=0)
    error = float(np.linalg.norm(centroid - frame[:3, 3]))
    plane = float(np.max(np.abs((tip - frame[:3, 3]) @ frame[:3, 2])))
    if not (error <= TIP_TOLERANCE_MM and plane <= TIP_TOLERANCE_MM):
        raise GeometryError(
            f"bend: the bent tip is {error:.3g} mm from the chain's tip (face off square by "
            f"{plane:.3g} mm); the limit is {TIP_TOLERANCE_MM} mm"
        )
    return BentTube(
        vertices=bent,
        faces=mesh.faces,
        tip_frame=frame,
        tip_centroid=centroid,
        tip_error_mm=error,
        tip_plane_error_mm=plane,
    )
