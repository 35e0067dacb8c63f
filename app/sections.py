"""The tube mesh cut into one submesh per chain piece, so a live update sends poses for the
rigid rings, vertices only for the thin notches, and one colour per section.

Pure numpy on `geometry.TubeMesh` and `solvers.chain.Chain`; no viser calls, no meshing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geometry import TubeMesh
from geometry.cache import BuildCache
from solvers.chain import Chain


@dataclass(frozen=True, eq=False)
class SectionMeshes:
    """Submeshes of a straight tube mesh, one per section (base, notch 1, ring 1, …, tip)."""

    straight: tuple[np.ndarray, ...]
    """Per section: (n_k, 3) float64 mm straight vertex positions."""
    faces: tuple[np.ndarray, ...]
    """Per section: (m_k, 3) uint32 faces indexing that section's vertices."""
    starts: np.ndarray
    """(2N+1,) mm, straight z of each section's proximal face."""

    @property
    def count(self) -> int:
        """Number of sections, 2N + 1."""
        return len(self.faces)

    def is_rigid(self, k: int) -> bool:
        """Base, rings and tip (even k) move rigidly; notches (odd k) bend."""
        return k % 2 == 0

    def local(self, k: int) -> np.ndarray:
        """(n_k, 3) float32 vertices of rigid section k relative to its proximal face."""
        return (self.straight[k] - np.array([0.0, 0.0, self.starts[k]])).astype(np.float32)


def face_sections(section_index: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(m,) section of every face: the notch if any vertex is in a notch (odd section) or
    the face spans two rings (then the notch between them), else its ring."""
    per_vertex = section_index[faces]
    lo, hi = per_vertex.min(axis=1), per_vertex.max(axis=1)
    odd = per_vertex % 2 == 1
    notch = np.where(odd, per_vertex, -1).max(axis=1)
    return np.where(notch >= 0, notch, np.where(hi > lo, lo + 1, lo))


def split_sections(mesh: TubeMesh) -> SectionMeshes:
    """Cut `mesh` into per-section submeshes (boundary vertices are duplicated)."""
    owner = face_sections(mesh.section_index, mesh.faces)
    count = len(mesh.section_starts)
    straight, faces = [], []
    for k in range(count):
        own = mesh.faces[owner == k]
        used, local = np.unique(own, return_inverse=True)
        straight.append(mesh.vertices[used])
        faces.append(local.reshape(-1, 3).astype(np.uint32))
    return SectionMeshes(tuple(straight), tuple(faces), np.asarray(mesh.section_starts))


_SPLITS: BuildCache[SectionMeshes] = BuildCache(4)


def cached_split(mesh: TubeMesh) -> SectionMeshes:
    """`split_sections`, cached per mesh object (tube meshes are cached per geometry)."""
    return _SPLITS.get(id(mesh), lambda: split_sections(mesh))


@dataclass(frozen=True, eq=False)
class BentSections:
    """Where every section goes for one chain."""

    wxyz: np.ndarray
    """(2N+1, 4) node orientation (identity for notches, whose vertices are bent)."""
    position: np.ndarray
    """(2N+1, 3) mm node position (zero for notches)."""
    notch_vertices: dict[int, np.ndarray]
    """Notch section k -> (n_k, 3) float32 bent vertices, mm."""


def bend_sections(split: SectionMeshes, chain: Chain) -> BentSections:
    """Rigid poses for rings and bent vertices for notches (`Chain.map_points` semantics)."""
    count = split.count
    heading = chain.headings
    half = 0.5 * heading
    wxyz = np.zeros((count, 4))
    wxyz[:, 0] = np.cos(half)
    wxyz[:, 2] = np.sin(half)  # rotation about +y by the piece heading
    position = np.zeros((count, 3))
    position[:, 0] = chain.origins[:, 0]
    position[:, 2] = chain.origins[:, 1]
    notch = {}
    for k in range(1, count, 2):
        wxyz[k] = (1.0, 0.0, 0.0, 0.0)
        position[k] = 0.0
        notch[k] = chain.map_points(split.straight[k]).astype(np.float32)
    return BentSections(wxyz, position, notch)
