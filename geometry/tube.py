"""The straight as-cut tube as a checked triangle mesh with per-vertex piece ids (manifold3d).

Builds, verifies and caches the mesh of a design's geometry; must not bend, colour or write files.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import manifold3d as m3d
import numpy as np
from notchtube.geometry.cache import BuildCache
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.notchcut import NotchCut, notch_cuts
from notchtube.solvers.design import Design
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

DEFAULT_SEGMENTS = 64
"""Circular resolution: polygon vertices per ring."""
DEFAULT_SUBDIVISIONS = 5
"""Axial slices per notch (the beams get this many bands)."""
CACHE_SIZE = 4
"""Tube meshes kept (LRU) per geometry key and resolution."""
MODULE_CACHE_SIZE = 256
"""Cut notch modules kept (LRU): editing one notch of a per-notch list re-cuts one module."""
MARGIN_FRACTION = 0.4
"""A notch module reaches this fraction of the shortest ring, base or tip past the notch."""

_Z_TOL = 1e-9
"""mm: vertices this close to a slice level sit on it."""


@dataclass(frozen=True, eq=False)
class TubeMesh:
    """The straight as-cut tube, z along the axis (0 at the base), mm. Arrays are read-only.

    Axial pieces (base first, as in solvers/chain.py `Chain`): 0 = base, 2j-1 = notch j,
    2j = ring after notch j (1-based j; piece 2N is the tip). A vertex exactly on a notch end
    belongs to the ring side. The vertices of a stop tooth (`solvers.stop`), which stands in
    the notch from its proximal face, belong to the ring before the notch (rigid with it):
    their `local_z` runs past that ring's length (`stop_vertices`).
    """

    vertices: np.ndarray
    """(n, 3) float64, mm."""
    faces: np.ndarray
    """(m, 3) int64, counter-clockwise seen from outside."""
    piece_index: np.ndarray
    """(n,) int32, axial piece of every vertex."""
    local_z: np.ndarray
    """(n,) float64 mm, vertex z measured from the proximal face of its piece."""
    piece_starts: np.ndarray
    """(2N+1,) mm, z of each piece's proximal face."""
    piece_lengths: np.ndarray
    """(2N+1,) mm, axial length of each piece."""
    distal_vertices: np.ndarray
    """Indices of the vertices on the distal (tip) face."""
    stop_vertices: np.ndarray
    """Indices of the stop teeth's vertices inside their notches (empty without a stop): in
    the piece of the ring before the notch, with `local_z` beyond that ring's length."""
    segments: int
    """Polygon vertices per ring."""
    subdivisions: int
    """Axial bands per notch."""
    genus: int
    """Handles of the surface (checked against `expected_genus`)."""
    volume_mm3: float
    """Enclosed volume of the mesh, mm^3."""
    analytic_volume_mm3: float
    """Exact volume of the true (circular) tube minus the notches, mm^3."""
    volume_tolerance_mm3: float
    """Bound on |mesh - polygon-corrected analytic volume| from the polygon error, mm^3."""

    @property
    def notch_count(self) -> int:
        """N."""
        return (len(self.piece_starts) - 1) // 2

    @property
    def length_mm(self) -> float:
        """Straight segment length L, mm."""
        return float(self.piece_starts[-1] + self.piece_lengths[-1])


def expected_genus(design: Design) -> tuple[int, ...]:
    """Allowed genus of the as-cut tube: 1 + the number of windows through the wall.

    The uncut tube is a torus (genus 1); every window through the wall adds one handle.
    Bilateral notches open 2 windows each, unilateral notches 1; a bilateral parallel cut
    shallower than the wall (r_o - d > r_i) only flattens the outside and adds none. For a
    cut exactly tangent to the bore both counts are allowed. Returns the sorted candidates.
    """
    low = high = 1
    for cut in notch_cuts(design):
        windows = len(cut.window_centres)
        if cut.tangent_to_bore:
            high += windows
        else:
            low += cut.through_windows
            high += cut.through_windows
    return tuple(sorted({low, high}))


def tube_mesh(
    design: Design, segments: int = DEFAULT_SEGMENTS, subdivisions: int = DEFAULT_SUBDIVISIONS
) -> TubeMesh:
    """The checked tube mesh of `design`, cached on its geometry key and the resolution.

    A design that differs only in tensions, material or gripper returns the same object.
    """
    key = (design.geometry_key(), int(segments), int(subdivisions))
    return _CACHE.get(key, lambda: build_tube_mesh(design, segments, subdivisions))


def clear_cache() -> None:
    """Drop every cached tube mesh, notch module and uncut module blank."""
    _CACHE.clear()
    _MODULES.clear()
    _BLANKS.clear()


def build_tube_mesh(
    design: Design, segments: int = DEFAULT_SEGMENTS, subdivisions: int = DEFAULT_SUBDIVISIONS
) -> TubeMesh:
    """Build and verify the tube mesh (uncached). Raises `GeometryError` if a check fails.

    Every distinct notch (cut, width) is one small manifold3d boolean: a short sliced
    annulus minus the notch's cutter prism (`NotchCut.cutter_polygons`), with full vertex
    rings at both notch ends and `subdivisions` slices inside the notch so the beams bend
    smoothly. The module reaches `MARGIN_FRACTION` of the shortest ring into its neighbours,
    where its end loops are plain polygon rings; modules are placed along the tube and
    stitched to uncut annulus bands at those loops. One batch boolean of the whole tube
    minus all cutters gives the same solid (the tests check it) but costs 70-130 ms for 20
    notches on the 2-core target machine; identical notches share one ~10 ms module here,
    and modules are cached, so editing one entry of a per-notch list re-cuts one module.
    The stitched mesh is verified as a whole: closed oriented manifold, one part, genus
    (`expected_genus`), volume within the polygon error (`_volume_budget`).

    A notch with a stop gap keeps its stop tooth (`NotchCut.stop`): the cutter prism minus
    the tooth's prism over [0, h - s] from the proximal face, in the same boolean, so the
    tooth's top is the gap s below the distal face. Its vertices go to the ring before the
    notch (`TubeMesh.stop_vertices`); the genus is unchanged (the tooth hangs from one face)
    and its volume is part of the analytic budget.
    """
    if segments < 12 or subdivisions < 1:
        raise GeometryError(
            f"tube resolution: segments {segments} must be >= 12 and subdivisions "
            f"{subdivisions} >= 1"
        )
    n = design.notches
    r_o, r_i = design.tube.outer_radius, design.tube.inner_radius
    starts = np.array(n.notch_starts)
    widths = np.array(n.widths)
    ends = starts + widths
    length = n.segment_length
    margin = MARGIN_FRACTION * min(n.base_length, n.tip_length, *n.spacings)
    ring = _Polygon(r_o, r_i, segments)
    cuts = notch_cuts(design)

    # Interface levels: 0, then a_j = s_j - margin and b_j = e_j + margin per notch, then L.
    levels = np.empty(2 * n.count + 2)
    levels[0], levels[-1] = 0.0, length
    levels[1:-1:2] = starts - margin
    levels[2:-1:2] = ends + margin
    verts = [ring.loops(levels)]
    lower = np.arange(0, 2 * n.count + 1, 2)
    faces = [
        ring.band_faces(lower, lower + 1),
        ring.cap_faces(0, top=False),
        ring.cap_faces(len(levels) - 1, top=True),
    ]
    offset = len(verts[0])
    stop_ids = []
    for j, (cut, width) in enumerate(zip(cuts, widths, strict=True)):
        module = _MODULES.get(
            (cut, float(width), margin, subdivisions, segments),
            functools.partial(_Module.build, cut, float(width), margin, subdivisions, ring),
        )
        slice_z = starts[j] + width * np.arange(subdivisions + 1) / subdivisions
        slice_z[-1] = ends[j]
        global_levels = np.concatenate([[levels[2 * j + 1]], slice_z, [levels[2 * j + 2]]])
        verts.append(module.place(global_levels))
        faces.append(module.global_faces(2 * j + 1, 2 * j + 2, offset, ring.n))
        stop_ids.append(offset + np.flatnonzero(module.stop_mask))
        offset += len(module.interior)
    vertices = np.concatenate(verts)
    tri = np.concatenate(faces).astype(np.int64)

    piece_starts = np.empty(2 * n.count + 1)
    piece_starts[0] = 0.0
    piece_starts[1::2] = starts
    piece_starts[2::2] = ends
    piece_lengths = np.diff(np.append(piece_starts, length))
    piece, local_z = _pieces(vertices[:, 2], starts, ends, piece_starts, piece_lengths)
    stop = np.concatenate(stop_ids).astype(np.int64)
    if len(stop):  # tooth vertices ride on the ring before their notch (piece 2j, 0-based j)
        piece[stop] -= 1
        local_z[stop] = vertices[stop, 2] - piece_starts[piece[stop]]

    genus, volume = _verify_manifold(vertices, tri)
    allowed = expected_genus(design)
    if genus not in allowed:
        raise GeometryError(
            f"tube mesh: genus {genus}, expected {' or '.join(map(str, allowed))} "
            "(1 + windows through the wall)"
        )
    analytic, expected, tolerance = _volume_budget(cuts, widths, length, ring)
    if not abs(volume - expected) <= tolerance:
        raise GeometryError(
            f"tube mesh: volume {volume:.6g} mm^3 differs from the analytic "
            f"{expected:.6g} mm^3 by more than the polygon error {tolerance:.3g} mm^3"
        )
    distal = np.arange((2 * len(levels) - 2) * ring.n, 2 * len(levels) * ring.n)
    return TubeMesh(
        vertices=_frozen(vertices),
        faces=_frozen(tri),
        piece_index=_frozen(piece),
        local_z=_frozen(local_z),
        piece_starts=_frozen(piece_starts),
        piece_lengths=_frozen(piece_lengths),
        distal_vertices=_frozen(distal),
        stop_vertices=_frozen(stop),
        segments=segments,
        subdivisions=subdivisions,
        genus=genus,
        volume_mm3=volume,
        analytic_volume_mm3=analytic,
        volume_tolerance_mm3=tolerance,
    )


# ----------------------------------------------------------------------------------------
# Sliced annulus
# ----------------------------------------------------------------------------------------


class _Polygon:
    """The polygonal annulus: `n` vertices per ring at polar angles 2 pi k / n.

    Vertex layout of `loops(levels)`: level l, surface s (0 outer, 1 inner), index k at
    ``(2 l + s) n + k``.
    """

    def __init__(self, outer_radius: float, inner_radius: float, n: int) -> None:
        self.outer_radius = outer_radius
        self.inner_radius = inner_radius
        self.n = n
        angle = 2.0 * np.pi * np.arange(n) / n
        self.cos, self.sin = np.cos(angle), np.sin(angle)

    def loops(self, levels: np.ndarray) -> np.ndarray:
        """(2 n len(levels), 3) vertices of the outer and inner ring at every level."""
        radii = np.array([self.outer_radius, self.inner_radius])
        out = np.empty((len(levels), 2, self.n, 3))
        out[..., 0] = radii[None, :, None] * self.cos
        out[..., 1] = radii[None, :, None] * self.sin
        out[..., 2] = np.asarray(levels)[:, None, None]
        return out.reshape(-1, 3)

    def band_faces(self, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """Outer and inner walls between the rings of level pairs (lower[i], upper[i])."""
        n = self.n
        k = np.arange(n)
        k1 = (k + 1) % n
        tris = []
        for surface, flip in ((0, False), (1, True)):
            a = ((2 * lower + surface) * n)[:, None]
            b = ((2 * upper + surface) * n)[:, None]
            t1 = np.stack(np.broadcast_arrays(a + k, a + k1, b + k1), axis=-1)
            t2 = np.stack(np.broadcast_arrays(a + k, b + k1, b + k), axis=-1)
            quad = np.concatenate([t1, t2], axis=1).reshape(-1, 3)
            tris.append(quad[:, ::-1] if flip else quad)
        return np.concatenate(tris)

    def cap_faces(self, level: int, top: bool) -> np.ndarray:
        """The annulus face at `level`, facing +z when `top` else -z."""
        n = self.n
        k = np.arange(n)
        k1 = (k + 1) % n
        o, i = 2 * level * n, (2 * level + 1) * n
        tris = np.concatenate(
            [np.stack([o + k, o + k1, i + k], 1), np.stack([o + k1, i + k1, i + k], 1)]
        )
        return tris if top else tris[:, ::-1]

    def slot(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(surface * n + k) of points on a ring, and their distance to that ring vertex."""
        radius = np.hypot(points[:, 0], points[:, 1])
        surface = (radius < 0.5 * (self.outer_radius + self.inner_radius)).astype(np.int64)
        step = 2.0 * np.pi / self.n
        k = np.rint(np.arctan2(points[:, 1], points[:, 0]) / step).astype(np.int64) % self.n
        r = np.where(surface == 0, self.outer_radius, self.inner_radius)
        error = np.hypot(points[:, 0] - r * self.cos[k], points[:, 1] - r * self.sin[k])
        return surface * self.n + k, error


@dataclass(frozen=True)
class _Module:
    """One notch cut into a short sliced annulus, as a template to place along the tube.

    Local z runs from 0 to `height` = width + 2 margin; the notch spans [margin, margin +
    width]. Template vertex ids below 4n are the end loops (end e, slot s at 2 n e + s),
    the rest index `interior`. The end caps are dropped (the neighbours continue the wall).
    """

    interior: np.ndarray
    """(p, 3) mm, vertices strictly between the end loops, local z."""
    faces: np.ndarray
    """(f, 3) template ids."""
    local_levels: np.ndarray
    """mm: 0, the slices through the notch, height."""
    stop_mask: np.ndarray
    """(p,) bool: interior vertices of the stop tooth above the notch's proximal face."""

    @classmethod
    def build(
        cls, cut: NotchCut, width: float, margin: float, subdivisions: int, ring: _Polygon
    ) -> _Module:
        """Cut the module with one manifold3d boolean and index it against the end loops."""
        n = ring.n
        key = (width, margin, subdivisions, n, ring.outer_radius, ring.inner_radius)
        blank, levels = _BLANKS.get(key, lambda: _blank(width, margin, subdivisions, ring))
        height = levels[-1]
        section = m3d.CrossSection(cut.cutter_polygons())
        cutter = m3d.Manifold.extrude(section, width).translate((0.0, 0.0, margin))
        if cut.stop is not None:  # leave the tooth: [margin, margin + t], from below margin
            tooth = m3d.CrossSection([cut.stop_polygon()])
            rise = cut.stop.length + 0.5 * margin
            cutter = cutter - m3d.Manifold.extrude(tooth, rise).translate((0, 0, 0.5 * margin))
        result = m3d.Manifold.batch_boolean([blank, cutter], m3d.OpType.Subtract)
        what = f"notch module (depth {cut.depth:g} mm, width {width:g} mm)"
        if result.status() != m3d.Error.NoError:
            raise GeometryError(f"{what}: manifold3d boolean failed ({result.status().name})")
        mesh = result.to_mesh64()
        points = np.asarray(mesh.vert_properties)[:, :3]
        tris = np.asarray(mesh.tri_verts).astype(np.int64)

        end = np.full(len(points), -1)
        end[np.abs(points[:, 2]) <= _Z_TOL] = 0
        end[np.abs(points[:, 2] - height) <= _Z_TOL] = 1
        on_end = end >= 0
        slot, error = ring.slot(points[on_end])
        ids = np.empty(len(points), dtype=np.int64)
        ids[on_end] = 2 * n * end[on_end] + slot
        inner = ~on_end
        ids[inner] = 4 * n + np.arange(int(inner.sum()))
        if (
            on_end.sum() != 4 * n
            or len(np.unique(ids[on_end])) != 4 * n
            or np.max(error, initial=0.0) > 1e-9 * ring.outer_radius
        ):
            raise GeometryError(f"{what}: the cut reached the module ends")
        tris = ids[tris]
        cap = (tris < 4 * n).all(axis=1) & (
            (tris // (2 * n)).min(axis=1) == (tris // (2 * n)).max(axis=1)
        )
        if cap.sum() != 4 * n:
            raise GeometryError(f"{what}: unexpected end caps ({int(cap.sum())} triangles)")
        interior = points[inner]
        z = interior[:, 2]
        top = margin + (cut.stop.length if cut.stop is not None else 0.0)
        stop = cut.in_stop(interior) & (z > margin + _Z_TOL) & (z <= top + _Z_TOL)
        return cls(
            interior=_frozen(interior),
            faces=_frozen(tris[~cap]),
            local_levels=_frozen(levels),
            stop_mask=_frozen(stop),
        )

    def place(self, global_levels: np.ndarray) -> np.ndarray:
        """Interior vertices moved to a notch: z on a slice snaps to `global_levels` (the
        same slices, exact global values), other z are shifted by the module's base."""
        z = self.interior[:, 2]
        out = self.interior.copy()
        out[:, 2] = z + global_levels[0]
        gap = np.abs(z[:, None] - self.local_levels[None, :])
        nearest = np.argmin(gap, axis=1)
        snap = gap[np.arange(len(z)), nearest] <= _Z_TOL
        out[snap, 2] = global_levels[nearest[snap]]
        return out

    def global_faces(self, low_level: int, high_level: int, offset: int, n: int) -> np.ndarray:
        """Template faces in the tube's vertex numbering (end loops at the given levels,
        interior vertices from `offset`)."""
        f = self.faces
        end, slot = f // (2 * n), f % (2 * n)
        level = np.where(end == 0, low_level, high_level)
        return np.where(f < 4 * n, 2 * n * level + slot, f - 4 * n + offset)


def _blank(
    width: float, margin: float, subdivisions: int, ring: _Polygon
) -> tuple[m3d.Manifold, np.ndarray]:
    """The uncut module: a closed sliced annulus from 0 to width + 2 margin with full rings
    at both notch ends and `subdivisions` bands between them; and its slice levels (mm)."""
    slices = margin + width * np.arange(subdivisions + 1) / subdivisions
    slices[-1] = margin + width
    levels = np.concatenate([[0.0], slices, [width + 2.0 * margin]])
    faces = np.concatenate(
        [
            ring.band_faces(np.arange(len(levels) - 1), np.arange(1, len(levels))),
            ring.cap_faces(0, top=False),
            ring.cap_faces(len(levels) - 1, top=True),
        ]
    )
    # A face id per band quad keeps manifold3d (>= 4) from merging the coplanar bands of a
    # wall and collapsing the slice rings as colinear vertices: the beams need them to bend.
    # band_faces lists, per surface and level pair, the n first and then the n second
    # triangles of the quads.
    n, bands = ring.n, len(levels) - 1
    quads = np.tile(np.arange(n), 2)[None, :] + n * np.arange(2 * bands)[:, None]
    ids = np.concatenate([quads.ravel(), 2 * bands * n + np.arange(4 * n)]).astype(np.uint64)
    blank = m3d.Manifold(m3d.Mesh64(ring.loops(levels), faces.astype(np.uint64), face_id=ids))
    if blank.status() != m3d.Error.NoError:
        raise GeometryError(f"tube module blank: invalid annulus ({blank.status().name})")
    return blank, _frozen(levels)


# ----------------------------------------------------------------------------------------
# Checks and bookkeeping
# ----------------------------------------------------------------------------------------


def _pieces(
    z: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    piece_starts: np.ndarray,
    piece_lengths: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Piece of every z (notch ends go to the ring side) and z within that piece."""
    index = np.searchsorted(starts + _Z_TOL, z, side="left") + np.searchsorted(
        ends - _Z_TOL, z, side="right"
    )
    local = np.clip(z - piece_starts[index], 0.0, piece_lengths[index])
    return index.astype(np.int32), local


def _verify_manifold(vertices: np.ndarray, faces: np.ndarray) -> tuple[int, float]:
    """Genus and volume of a mesh that must be one closed, oriented, edge-manifold surface.

    The same conditions manifold3d checks when it ingests a mesh (finite vertices, indices in
    range, every edge used once in each direction), done in numpy: ingesting the whole tube
    into manifold3d costs ~40 ms, this ~5 ms. The tests also feed every mesh to manifold3d.
    """
    nv = len(vertices)
    if not np.isfinite(vertices).all():
        raise GeometryError("tube mesh: non-finite vertex coordinates")
    if faces.min(initial=0) < 0 or faces.max(initial=0) >= nv:
        raise GeometryError("tube mesh: face index out of range")
    a, b, c = faces.T
    if np.any((a == b) | (b == c) | (c == a)):
        raise GeometryError("tube mesh: degenerate triangle (repeated vertex)")
    if np.bincount(faces.ravel(), minlength=nv).min() == 0:
        raise GeometryError("tube mesh: unreferenced vertices")
    tail = faces.ravel()
    head = faces[:, [1, 2, 0]].ravel()
    # Undirected edge id times 2, plus 1 when it runs downhill: in a closed oriented
    # manifold each edge appears exactly twice, once each way, so the sorted keys pair up
    # as (2k, 2k + 1) with every k distinct.
    key = np.sort((np.minimum(tail, head) * nv + np.maximum(tail, head)) * 2 + (tail > head))
    even, odd = key[0::2], key[1::2]
    if (
        len(key) % 2
        or np.any(even % 2)
        or not np.array_equal(odd, even + 1)
        or np.any(even[1:] == even[:-1])
    ):
        raise GeometryError(
            "tube mesh: not a closed oriented manifold (an edge is open, repeated or "
            "used twice in the same direction)"
        )
    graph = coo_matrix((np.ones(len(tail), dtype=np.int8), (tail, head)), shape=(nv, nv))
    parts, _ = connected_components(graph, directed=False)
    if parts != 1:
        raise GeometryError(f"tube mesh: {parts} separate parts, expected one")
    euler = nv - len(tail) // 2 + len(faces)
    x, y, z = vertices.T
    triple = (
        x[a] * (y[b] * z[c] - z[b] * y[c])
        + y[a] * (z[b] * x[c] - x[b] * z[c])
        + z[a] * (x[b] * y[c] - y[b] * x[c])
    )
    volume = float(triple.sum()) / 6.0
    return 1 - euler // 2, volume


def _volume_budget(
    cuts: tuple[NotchCut, ...], widths: np.ndarray, length: float, ring: _Polygon
) -> tuple[float, float, float]:
    """(analytic, expected, tolerance) volumes, mm^3.

    Analytic: the circular annulus times L minus every notch's removed area times its width,
    plus every stop tooth's section area times its length.
    Expected: the same with the uncut length taken at the exact polygon-annulus area. The
    notches' material may differ from its circular value only in the circular segments
    between the polygon edges and the circles that touch material: at most
    (fraction + 2 arcs / n) of each circle's segment total, per notch width.
    """
    r_o, r_i, n = ring.outer_radius, ring.inner_radius, ring.n
    step = 2.0 * math.pi / n
    circle = math.pi * (r_o**2 - r_i**2)
    polygon = 0.5 * n * math.sin(step) * (r_o**2 - r_i**2)
    segment = {r: math.pi * r * r - 0.5 * n * r * r * math.sin(step) for r in (r_o, r_i)}
    cut_length = float(np.sum(widths))
    teeth = sum(c.stop.area * c.stop.length for c in cuts if c.stop is not None)
    analytic = (
        circle * length - sum(c.removed_area * w for c, w in zip(cuts, widths, strict=True)) + teeth
    )
    expected = (
        polygon * (length - cut_length)
        + sum(c.material_area * w for c, w in zip(cuts, widths, strict=True))
        + teeth
    )
    tolerance = 0.0
    for cut, width in zip(cuts, widths, strict=True):
        for r, seg in segment.items():
            fraction = max(cut.material_fraction(r), cut.material_fraction(r * math.cos(step / 2)))
            tolerance += width * seg * min(1.0, fraction + 2.0 * cut.material_arcs / n)
            if cut.stop is not None:  # the tooth: one more arc on the circle, over its length
                fraction = max(
                    cut.stop.material_fraction(r),
                    cut.stop.material_fraction(r * math.cos(step / 2)),
                )
                tolerance += cut.stop.length * seg * min(1.0, fraction + 2.0 / n)
    return analytic, expected, tolerance + 1e-9 * abs(expected)


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.flags.writeable = False
    return array


_CACHE: BuildCache[TubeMesh] = BuildCache(CACHE_SIZE)
_MODULES: BuildCache[_Module] = BuildCache(MODULE_CACHE_SIZE)
_BLANKS: BuildCache[tuple[m3d.Manifold, np.ndarray]] = BuildCache(16)
