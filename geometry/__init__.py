"""notchtube geometry: the as-cut tube mesh, its bent review copy, gripper, cut pattern, files.

Uses manifold3d, trimesh and ezdxf on top of solvers/; never imports app/ or viser.
"""

from notchtube.geometry.bend import BentTube, bend_tube, chain_for
from notchtube.geometry.colours import (
    ColourScale,
    Legend,
    legend,
    notch_field,
    piece_colours,
    scalar_colours,
    strain_scale,
    utilisation_scale,
)
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.gripper_mesh import GripperMesh, gripper_mesh
from notchtube.geometry.tube import TubeMesh, expected_genus, tube_mesh

__all__ = [
    "BentTube",
    "ColourScale",
    "GeometryError",
    "GripperMesh",
    "Legend",
    "TubeMesh",
    "bend_tube",
    "chain_for",
    "expected_genus",
    "gripper_mesh",
    "legend",
    "notch_field",
    "piece_colours",
    "scalar_colours",
    "strain_scale",
    "tube_mesh",
    "utilisation_scale",
]
