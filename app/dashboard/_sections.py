"""The tube mesh cut into scene parts: one submesh per notch (each gets its own colour)
and the rigid base, rings and tip merged into two alternating groups.

A live update then sends bent vertices for a handful of nodes instead of a pose per ring
(viser's per-node pose update costs ~0.1 ms in Python and a scene-tree update in the
browser). Pure numpy on `geometry.TubeMesh` and `solvers.chain.Chain`; no viser calls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from notchtube.geometry import TubeMesh
from notchtube.geometry.cache import BuildCache
from notchtube.solvers.chain import Chain

RING_GROUPS = 2
"""Rigid sections alternate between this many merged nodes (sections colour mode)."""


@dataclass(frozen=True, eq=False)
class Part:
    """One scene node's share of the straight tube mesh."""

    straight: np.ndarray
    """(n, 3) float64 mm straight vertex positions."""
    faces: np.ndarray
    """(m, 3) uint32 faces indexing `straight`."""


@dataclass(frozen=True, eq=False)
class SectionMeshes:
    """Scene parts of a straight tube mesh."""

    notches: tuple[Part, ...]
    """Notch j (0-based, base first) = section 2j + 1."""
    rings: tuple[Part, ...]
    """RING_GROUPS merged groups of base, rings and tip (section 2k in group k % 2)."""
    straight: np.ndarray
    """(n, 3) every part's vertices stacked (notches, then rings): one map per update."""
    bounds: np.ndarray
    """(parts + 1,) row offsets of each part in `straight`."""


def face_sections(piece_index: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(m,) section of every face: the notch if any vertex is in a notch (odd section) or
    the face spans two rings (then the notch between them), else its ring."""
    per_vertex = piece_index[faces]
    lo, hi = per_vertex.min(axis=1), per_vertex.max(axis=1)
    odd = per_vertex % 2 == 1
    notch = np.where(odd, per_vertex, -1).max(axis=1)
    return np.where(notch >= 0, notch, np.where(hi > lo, lo + 1, lo))


def _part(vertices: np.ndarray, faces: np.ndarray) -> Part:
    used, local = np.unique(faces, return_inverse=True)
    return Part(vertices[used], local.reshape(-1, 3).astype(np.uint32))


def split_sections(mesh: TubeMesh) -> SectionMeshes:
    """Cut `mesh` into notch parts and merged ring groups (boundary vertices duplicated)."""
    owner = face_sections(mesh.piece_index, mesh.faces)
    count = len(mesh.piece_starts)
    notches = tuple(_part(mesh.vertices, mesh.faces[owner == k]) for k in range(1, count, 2))
    even = owner % 2 == 0
    rings = tuple(
        _part(mesh.vertices, mesh.faces[even & ((owner // 2) % RING_GROUPS == g)])
        for g in range(RING_GROUPS)
    )
    parts = notches + rings
    bounds = np.cumsum([0] + [len(p.straight) for p in parts])
    return SectionMeshes(notches, rings, np.vstack([p.straight for p in parts]), bounds)


_SPLITS: BuildCache[SectionMeshes] = BuildCache(4)


def cached_split(mesh: TubeMesh) -> SectionMeshes:
    """`split_sections`, cached per mesh object (tube meshes are cached per geometry)."""
    return _SPLITS.get(mesh, lambda: split_sections(mesh))  # keyed by identity (eq=False)


@dataclass(frozen=True, eq=False)
class BentSections:
    """Bent vertices of every scene part for one chain (float32 mm)."""

    notches: tuple[np.ndarray, ...]
    rings: tuple[np.ndarray, ...]


def bend_sections(split: SectionMeshes, chain: Chain) -> BentSections:
    """Map every part through the chain (`Chain.map_points` semantics), in one call."""
    bent = chain.map_points(split.straight).astype(np.float32)
    parts = np.split(bent, split.bounds[1:-1])
    count = len(split.notches)
    return BentSections(tuple(parts[:count]), tuple(parts[count:]))
