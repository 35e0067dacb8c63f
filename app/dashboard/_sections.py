"""The tube mesh cut into scene parts, in one of two layouts:

- "bands" (the scalar colour modes): one part per notch band, the notch with the halves
  of its neighbouring rings (cut at the ring's middle plane, `geometry.colours.band_edges`),
  plus one part for the rigid base and tip, so every band carries its notch's colour;
- "pieces" (the sections mode): one part per notch and the rigid base, rings and tip
  merged into two alternating groups.

A live update then sends bent vertices for a handful of nodes instead of a pose per ring
(viser's per-node pose update costs ~0.1 ms in Python and a scene-tree update in the
browser). Pure numpy on `geometry.TubeMesh` and `solvers.chain.Chain`; no viser calls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from notchtube.geometry import TubeMesh
from notchtube.geometry.cache import BuildCache
from notchtube.geometry.colours import band_of, mesh_band_edges
from notchtube.solvers.chain import Chain

RING_GROUPS = 2
"""Rigid sections alternate between this many merged nodes (sections colour mode)."""
Z_TOL = 1e-9
"""mm: a vertex this close to a cutting plane is on it (the tube mesh's slice tolerance)."""
LAYOUTS = ("bands", "pieces")
"""Part layouts: notch bands + rigid ends (scalar modes), or pieces (sections mode)."""


@dataclass(frozen=True, eq=False)
class Part:
    """One scene node's share of the straight tube mesh."""

    straight: np.ndarray
    """(n, 3) float64 mm straight vertex positions."""
    faces: np.ndarray
    """(m, 3) uint32 faces indexing `straight`."""


@dataclass(frozen=True, eq=False)
class SectionMeshes:
    """Scene parts of a straight tube mesh in one layout."""

    layout: str
    """One of LAYOUTS."""
    parts: tuple[Part, ...]
    """bands: band j (0-based, base first) then the rigid base and tip; pieces: notch j
    (section 2j + 1) then RING_GROUPS merged groups of base, rings and tip (section 2k in
    group k % 2)."""
    names: tuple[str, ...]
    """Scene node name of each part (below the tube's node)."""
    notch_count: int
    """N."""
    straight: np.ndarray
    """(n, 3) every part's vertices stacked in part order: one chain map per update."""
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
    """The vertices `faces` use (in index order) and the faces renumbered to them."""
    mask = np.zeros(len(vertices), dtype=bool)
    mask[faces] = True
    used = np.flatnonzero(mask)
    local = np.zeros(len(vertices), dtype=np.uint32)
    local[used] = np.arange(len(used), dtype=np.uint32)
    return Part(vertices[used], local[faces])


def _meshes(layout: str, parts: tuple[Part, ...], names: tuple[str, ...], n: int) -> SectionMeshes:
    bounds = np.cumsum([0] + [len(p.straight) for p in parts])
    straight = np.vstack([p.straight for p in parts])
    return SectionMeshes(layout, parts, names, n, straight, bounds)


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
    names = tuple(f"notch_{j + 1:03d}" for j in range(len(notches))) + tuple(
        f"ring_{g}" for g in range(RING_GROUPS)
    )
    return _meshes("pieces", notches + rings, names, mesh.notch_count)


def slice_faces(
    vertices: np.ndarray, faces: np.ndarray, levels: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, faces) with every triangle that crosses one of the planes z = `levels`
    (mm, strictly between its lowest and highest vertex) cut along it into three
    (orientation kept; one new vertex per cut edge and plane, shared by both faces of the
    edge). Only the crossing triangles are touched; a vertex within Z_TOL of a plane is
    on it, and counts as above."""
    z = vertices[:, 2]
    fz = z[faces]
    low, high = fz.min(axis=1), fz.max(axis=1)
    slot = np.searchsorted(levels, low + Z_TOL, side="right")  # lowest plane above the face's min
    crossing = (slot < len(levels)) & (levels[np.minimum(slot, len(levels) - 1)] < high - Z_TOL)
    work, kept = faces[crossing], faces[~crossing]
    wlow, whigh = low[crossing], high[crossing]
    blocks, zs = [np.asarray(vertices, dtype=float)], [z]
    count = len(vertices)
    for level in levels:
        cross = (wlow < level - Z_TOL) & (whigh > level + Z_TOL)
        if not cross.any():
            continue
        tri = work[cross]
        allz = np.concatenate(zs) if len(zs) > 1 else z
        up = allz[tri] >= level - Z_TOL
        # rotate each triangle cyclically (orientation kept) so the vertex alone on its
        # side of the plane comes first
        lone = np.where(up.sum(axis=1) == 1, np.argmax(up, axis=1), np.argmin(up, axis=1))
        tri = np.take_along_axis(tri, (lone[:, None] + np.arange(3)[None]) % 3, axis=1)
        lo = np.minimum(tri[:, [0, 0]], tri[:, [1, 2]]).ravel()
        hi = np.maximum(tri[:, [0, 0]], tri[:, [1, 2]]).ravel()
        keys, inverse = np.unique(lo * np.int64(1 << 31) + hi, return_inverse=True)
        table = np.vstack(blocks) if len(blocks) > 1 else blocks[0]
        a, b = table[keys >> 31], table[keys & ((1 << 31) - 1)]
        t = (level - a[:, 2]) / (b[:, 2] - a[:, 2])
        points = a + t[:, None] * (b - a)
        points[:, 2] = level
        new = count + inverse.reshape(-1, 2)
        count += len(points)
        blocks.append(points)
        zs.append(points[:, 2])
        x, y = new[:, 0], new[:, 1]  # on the edges lone-second and lone-third
        one, two, three = tri[:, 0], tri[:, 1], tri[:, 2]
        cut = np.concatenate(
            [
                np.stack([one, x, y], axis=1),
                np.stack([x, two, three], axis=1),
                np.stack([x, three, y], axis=1),
            ]
        )
        cz = np.concatenate(zs)[cut]
        work = np.concatenate([work[~cross], cut])
        wlow = np.concatenate([wlow[~cross], cz.min(axis=1)])
        whigh = np.concatenate([whigh[~cross], cz.max(axis=1)])
    return np.vstack(blocks), np.concatenate([kept, work])


def split_bands(mesh: TubeMesh) -> SectionMeshes:
    """Cut `mesh` into notch bands (each notch with the halves of its neighbouring rings,
    the rings cut at their middle planes) and one rigid part (base and tip)."""
    edges = mesh_band_edges(mesh)
    vertices, faces = slice_faces(
        np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64), edges
    )
    band = band_of(vertices[faces, 2].mean(axis=1), edges)
    count = mesh.notch_count
    order = np.argsort(band, kind="stable")
    splits = np.searchsorted(band[order], np.arange(-1, count + 1))
    groups = [faces[order[splits[k] : splits[k + 1]]] for k in range(count + 1)]
    parts = (*(_part(vertices, f) for f in groups[1:]), _part(vertices, groups[0]))
    names = (*(f"band_{j + 1:03d}" for j in range(count)), "rigid")
    return _meshes("bands", parts, names, count)


_SPLITS: BuildCache[SectionMeshes] = BuildCache(4)


def cached_split(mesh: TubeMesh, layout: str = "bands") -> SectionMeshes:
    """The mesh's parts in `layout` (one of LAYOUTS), cached per mesh object (tube meshes
    are cached per geometry)."""
    build = split_bands if layout == "bands" else split_sections
    return _SPLITS.get((mesh, layout), lambda: build(mesh))  # mesh by identity (eq=False)


@dataclass(frozen=True, eq=False)
class BentSections:
    """Bent vertices of every scene part for one chain (float32 mm), in part order."""

    parts: tuple[np.ndarray, ...]


def bend_sections(split: SectionMeshes, chain: Chain) -> BentSections:
    """Map every part through the chain (`Chain.map_points` semantics), in one call."""
    bent = chain.map_points(split.straight).astype(np.float32)
    return BentSections(tuple(np.split(bent, split.bounds[1:-1])))
