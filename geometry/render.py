"""A small software renderer: coloured triangle meshes to a PNG image, without a GPU.

Orthographic projection along a view direction, a z-buffer, per-vertex colours
interpolated across each face (as a glTF viewer shows COLOR_0) and flat, two-sided Lambert
shading per face (ambient plus diffuse from a light near the camera). Supersampled and
box-filtered for smooth edges. numpy and Pillow only; must not build or bend meshes.

Units: vertex coordinates in any length unit (mm for the project's meshes); the image
scale is `Rendering.pixels_per_unit` pixels per that unit.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from notchtube.geometry.errors import GeometryError

AMBIENT = 0.35
"""Share of a face's colour lit regardless of its orientation (0..1)."""
MAX_FRAGMENTS = 2_000_000
"""Candidate pixels tested at once (bounds the memory of one rasterisation chunk)."""
MAX_PIXELS = 4096
"""Largest image width or height, pixels (before supersampling)."""
DEFAULT_GREY = (180, 180, 180)
"""sRGB of a mesh without colours."""


class Renderable(Protocol):
    """A triangle mesh with optional per-vertex colours (e.g. `geometry.export.ExportMesh`)."""

    @property
    def vertices(self) -> np.ndarray:
        """(n, 3) float coordinates."""
        ...

    @property
    def faces(self) -> np.ndarray:
        """(m, 3) int vertex indices."""
        ...

    @property
    def colours(self) -> np.ndarray | None:
        """(n, 3) or (n, 4) uint8 sRGB(A) per vertex, or None (grey)."""
        ...


@dataclass(frozen=True, eq=False)
class RenderMesh:
    """A plain `Renderable`."""

    vertices: np.ndarray
    faces: np.ndarray
    colours: np.ndarray | None = None


def from_trimesh(mesh: Any) -> RenderMesh:
    """A `RenderMesh` of a `trimesh.Trimesh` (its vertex colours, or grey)."""
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    colours = None
    visual = getattr(mesh, "visual", None)
    if visual is not None and getattr(visual, "kind", None) == "vertex":
        colours = np.asarray(visual.vertex_colors, dtype=np.uint8)
    return RenderMesh(vertices, faces, colours)


@dataclass(frozen=True)
class View:
    """A camera for `render`: orthographic, looking along `direction`."""

    name: str
    """Caption, e.g. "side"."""
    direction: tuple[float, float, float]
    """From the camera towards the scene (need not be unit length)."""
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    """World direction shown upwards (projected; any vector not along `direction`)."""


@dataclass(frozen=True, eq=False)
class Rendering:
    """A rendered image."""

    png: bytes
    """The image, PNG (RGB)."""
    width: int
    height: int
    pixels_per_unit: float
    """Image pixels per unit length of the vertex coordinates."""
    coverage: np.ndarray
    """(height, width) float in [0, 1]: share of each pixel covered by a mesh."""


def camera_basis(view: View) -> np.ndarray:
    """(3, 3) rows: image right, image up and the viewing direction (unit vectors, a
    right-handed frame: right x up = -direction, i.e. towards the camera)."""
    forward = np.asarray(view.direction, dtype=float)
    norm = float(np.linalg.norm(forward))
    if not np.isfinite(norm) or norm == 0.0:
        raise GeometryError(f"render: view {view.name!r} has no direction")
    forward = forward / norm
    up = np.asarray(view.up, dtype=float)
    right = np.cross(forward, up)
    if np.linalg.norm(right) < 1e-9 * max(float(np.linalg.norm(up)), 1.0):
        fallback = np.array([0.0, 1.0, 0.0]) if abs(forward[2]) > 0.9 else np.array([0, 0, 1.0])
        right = np.cross(forward, fallback)
    right = right / np.linalg.norm(right)
    return np.stack([right, np.cross(right, forward), forward])


def render(
    meshes: Sequence[Renderable],
    view: View,
    width: int = 640,
    height: int = 480,
    *,
    pixels_per_unit: float | None = None,
    margin: float = 0.05,
    background: tuple[int, int, int] = (255, 255, 255),
    supersample: int = 2,
    cull: bool = True,
) -> Rendering:
    """Draw `meshes` as seen along `view` into a `width` x `height` PNG.

    The scene is centred; `pixels_per_unit` None fits its projection into the image with
    `margin` (share of each side) left free. Faces are shaded flat: colour x (AMBIENT +
    (1 - AMBIENT) |n . l|), with the light l from the camera, a little above and to the
    left. `cull` skips faces whose normal (counter-clockwise winding) points away from the
    camera, which closed, outward-oriented meshes never show. Raises `GeometryError` for a
    bad size or mesh."""
    if not (1 <= width <= MAX_PIXELS and 1 <= height <= MAX_PIXELS):
        raise GeometryError(f"render: image {width} x {height} must be 1 ... {MAX_PIXELS} px")
    if not 1 <= supersample <= 4:
        raise GeometryError(f"render: supersample {supersample} must be 1 ... 4")
    vertices, faces, colours = _merge(meshes)
    basis = camera_basis(view)
    screen = vertices @ basis.T  # columns: right, up, depth (larger = farther)
    ss = int(supersample)
    w, h = width * ss, height * ss
    if len(vertices):
        lo, hi = screen[:, :2].min(axis=0), screen[:, :2].max(axis=0)
    else:
        lo = hi = np.zeros(2)
    centre = 0.5 * (lo + hi)
    if pixels_per_unit is None:
        extent = np.maximum(hi - lo, 1e-12)
        free = 1.0 - 2.0 * margin
        pixels_per_unit = float(min(width * free / extent[0], height * free / extent[1]))
    if not (np.isfinite(pixels_per_unit) and pixels_per_unit > 0.0):
        raise GeometryError(f"render: pixels_per_unit {pixels_per_unit!r} must be > 0")
    scale = pixels_per_unit * ss
    px = (screen[:, 0] - centre[0]) * scale + 0.5 * w
    py = 0.5 * h - (screen[:, 1] - centre[1]) * scale
    shade, facing = _shading(vertices, faces, basis)
    if cull:
        faces, shade = faces[facing], shade[facing]
    raster = _Raster(px[faces], py[faces], screen[:, 2][faces], colours[faces], shade, w, h)
    raster.draw()
    rgb = np.rint(raster.cbuf).astype(np.uint8)  # drawn colours are clipped to [0, 255]
    rgb[~raster.covered] = np.asarray(background, dtype=np.uint8)
    rgb = rgb.reshape(h, w, 3)
    coverage = raster.covered.reshape(h, w).astype(np.float32)
    if ss > 1:  # box filter: the mean of each ss x ss block
        coverage = coverage.reshape(height, ss, w).sum(axis=1)
        coverage = coverage.reshape(height, width, ss).sum(axis=2) / (ss * ss)
        rgb = _downsample(rgb, width, height)
    return Rendering(
        png=_png(rgb),
        width=width,
        height=height,
        pixels_per_unit=float(pixels_per_unit),
        coverage=coverage.astype(float),
    )


def _downsample(rgb: np.ndarray, width: int, height: int) -> np.ndarray:
    """(height, width, 3) uint8: the box-filtered (block mean) image."""
    from PIL import Image

    return np.asarray(Image.fromarray(rgb).resize((width, height), Image.Resampling.BOX))


def _merge(meshes: Sequence[Renderable]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All meshes as one: (N, 3) float vertices, (M, 3) int faces, (N, 3) float sRGB."""
    vs, fs, cs = [], [], []
    offset = 0
    for k, mesh in enumerate(meshes):
        v = np.asarray(mesh.vertices, dtype=float)
        f = np.asarray(mesh.faces, dtype=np.int64)
        if v.ndim != 2 or v.shape[1] != 3 or (f.size and (f.ndim != 2 or f.shape[1] != 3)):
            raise GeometryError(f"render: mesh {k} needs (n, 3) vertices and (m, 3) faces")
        if f.size and (f.min() < 0 or f.max() >= len(v)):
            raise GeometryError(f"render: mesh {k} has a face index outside its vertices")
        if not np.all(np.isfinite(v)):
            raise GeometryError(f"render: mesh {k} has a non-finite vertex")
        c = getattr(mesh, "colours", None)
        if c is None:
            c = np.tile(np.asarray(DEFAULT_GREY, dtype=float), (len(v), 1))
        else:
            c = np.asarray(c, dtype=float)
            if c.shape not in ((len(v), 3), (len(v), 4)):
                raise GeometryError(f"render: mesh {k} colours must be ({len(v)}, 3 or 4)")
            c = c[:, :3]
        vs.append(v)
        fs.append(f.reshape(-1, 3) + offset)
        cs.append(c)
        offset += len(v)
    if not vs:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), np.zeros((0, 3))
    return np.concatenate(vs), np.concatenate(fs), np.concatenate(cs)


def _shading(
    vertices: np.ndarray, faces: np.ndarray, basis: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(M,) Lambert factor per face (two-sided, light from the camera, slightly up-left)
    and (M,) bool: the face's normal points towards the camera (or is undefined)."""
    if not len(faces):
        return np.zeros(0), np.zeros(0, dtype=bool)
    tri = vertices[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(normal, axis=1)
    normal = normal / np.where(length > 0.0, length, 1.0)[:, None]
    right, up, forward = basis
    light = -forward + 0.45 * up - 0.3 * right
    light /= np.linalg.norm(light)
    facing = (normal @ forward <= 0.0) | (length == 0.0)
    return AMBIENT + (1.0 - AMBIENT) * np.abs(normal @ light), facing


class _Raster:
    """Screen-space triangles (pixel units, y down) and the z-buffer they are drawn into.

    Depth and colour are affine in the pixel position over a face (an orthographic view),
    so each face keeps their coefficients (value = a + b x + c y) and a fragment costs a
    gather and two multiply-adds. Pixel centres are at (i + 0.5, j + 0.5)."""

    def __init__(
        self,
        x: np.ndarray,
        y: np.ndarray,
        z: np.ndarray,
        rgb: np.ndarray,
        shade: np.ndarray,
        w: int,
        h: int,
    ) -> None:
        self.x, self.y, self.w = x, y, w  # (M, 3) each
        area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
        self.live = np.abs(area) > 1e-12
        inv = np.where(self.live, 1.0 / np.where(self.live, area, 1.0), 0.0)
        # barycentric weight of vertex i (opposite edge a-b): A_i + B_i x + C_i y
        coef = np.empty((len(x), 3, 3))  # (face, vertex, [A, B, C])
        for i, (a, b) in enumerate(((1, 2), (2, 0), (0, 1))):
            dx, dy = x[:, b] - x[:, a], y[:, b] - y[:, a]
            coef[:, i, 0] = (dy * x[:, a] - dx * y[:, a]) * inv
            coef[:, i, 1] = -dy * inv
            coef[:, i, 2] = dx * inv
        self.zc = np.einsum("fi,fik->fk", z, coef)  # (M, 3)
        self.rgbc = np.einsum("fic,fik->fkc", rgb * shade[:, None, None], coef)  # (M, 3, 3)
        self.x0 = np.maximum(np.ceil(x.min(axis=1) - 0.5), 0).astype(np.int64)
        self.x1 = np.minimum(np.floor(x.max(axis=1) - 0.5), w - 1).astype(np.int64)
        self.y0 = np.maximum(np.ceil(y.min(axis=1) - 0.5), 0).astype(np.int64)
        self.y1 = np.minimum(np.floor(y.max(axis=1) - 0.5), h - 1).astype(np.int64)
        self.zbuf = np.full(h * w, np.inf)
        self.cbuf = np.zeros((h * w, 3))

    @property
    def covered(self) -> np.ndarray:
        """(h * w,) bool: a face was drawn at the pixel."""
        return np.isfinite(self.zbuf)

    def draw(self) -> None:
        """Every face with a non-zero area that covers a pixel centre, in chunks of faces
        of about MAX_FRAGMENTS candidate pixels (rows x box width)."""
        live = self.live & (self.x1 >= self.x0) & (self.y1 >= self.y0)
        index = np.flatnonzero(live)
        if not len(index):
            return
        cost = np.cumsum((self.y1 - self.y0 + 1)[index] * (self.x1 - self.x0 + 2)[index])
        bounds = np.searchsorted(cost, np.arange(MAX_FRAGMENTS, cost[-1], MAX_FRAGMENTS))
        for part in np.split(index, np.unique(bounds)):
            if len(part):
                self._fill(part)

    def _fill(self, index: np.ndarray) -> None:
        """Faces `index` into the z-buffer, scan line by scan line: each (face, pixel row)
        gives the span of pixel centres inside the triangle on that row."""
        rows = self.y1[index] - self.y0[index] + 1
        face = np.repeat(index, rows)
        row = self.y0[face] + np.arange(len(face)) - np.repeat(np.cumsum(rows) - rows, rows)
        yc = row + 0.5
        xs, ys = self.x[face], self.y[face]
        left = np.full(len(face), np.inf)
        right = np.full(len(face), -np.inf)
        for a, b in ((0, 1), (1, 2), (2, 0)):
            ya, yb, xa, xb = ys[:, a], ys[:, b], xs[:, a], xs[:, b]
            crosses = (np.minimum(ya, yb) <= yc) & (yc <= np.maximum(ya, yb)) & (ya != yb)
            xi = xa + (yc - ya) * (xb - xa) / np.where(crosses, yb - ya, 1.0)
            left = np.where(crosses, np.minimum(left, xi), left)
            right = np.where(crosses, np.maximum(right, xi), right)
        c0 = np.maximum(np.ceil(left - 0.5 - 1e-9), self.x0[face])
        c1 = np.minimum(np.floor(right - 0.5 + 1e-9), self.x1[face])
        ok = np.isfinite(c0) & np.isfinite(c1) & (c1 >= c0)
        face, row, c0 = face[ok], row[ok], c0[ok].astype(np.int64)
        count = c1[ok].astype(np.int64) - c0 + 1
        if not len(face):
            return
        span = np.repeat(np.arange(len(face)), count)  # the span of each fragment
        frag, frag_row = face[span], row[span]
        col = (c0 - (np.cumsum(count) - count))[span] + np.arange(len(span))
        cx, cy = col + 0.5, frag_row + 0.5
        zc = self.zc[frag]
        z = zc[:, 0] + zc[:, 1] * cx + zc[:, 2] * cy
        pix = frag_row * self.w + col
        np.minimum.at(self.zbuf, pix, z)
        win = z <= self.zbuf[pix]  # the nearest so far (a later chunk may still cover it)
        c = self.rgbc[frag[win]]
        colour = c[:, 0] + c[:, 1] * cx[win, None] + c[:, 2] * cy[win, None]
        self.cbuf[pix[win]] = np.clip(colour, 0.0, 255.0)


def _png(pixels: np.ndarray) -> bytes:
    """PNG bytes of (h, w, 3) uint8 pixels."""
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="PNG", compress_level=4)
    return buffer.getvalue()
