"""Structured cylindrical hexahedral mesh (27-node hexahedra) of a tube's proximal notches.
Grid lines fall on every cut wall and notch face and cut cells are dropped; geometry only, no physics.

Cells are laid out in (r, φ, z): radial layers between the inner and outer radius; polar
sectors whose boundaries include every cut wall (radial walls are lines of constant φ,
parallel walls lines φ(r) with r cos φ = const); axial layers whose planes include every
notch face. A notch keeps the cells of its beams (spine) and drops the others. The
quadratic geometry interpolates (r, φ, z) exactly at all 27 nodes of a cell, so cylinders
and walls are represented to third order without a mesher.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from notchtube.solvers.design import Design, DesignError
from notchtube.solvers.sections import NotchSection, section_for
from skfem import Dofs, ElementHex2, MeshHex1, MeshHex2

GROWTH = 1.5
"""Size ratio of neighbouring cells in the graded transitions."""
DEFAULT_REFINEMENT = 2
"""Refinement level of `notchtube fea`: D1, three notches, ~3300 cells, ~15 s, ~2 GB."""
MAX_REFINEMENT = 3
"""Largest accepted level (D1, three notches: ~9100 cells, 265k unknowns: ~7.4 GB with the
sparse LU, so `solve_elastic` uses CG + AMG there, slower but far smaller; level 1 is the
coarse mesh of the tests, ~650 cells, its corner stresses are not converged)."""


@dataclass(frozen=True)
class Wall:
    """A cut wall seen in the cross-section: radial (constant angle) or parallel (x = const)."""

    angle: float | None
    """rad in [0, 2π) for a radial wall, None for a parallel one."""
    offset: float | None
    """mm, x of a parallel wall (None for a radial one)."""
    upper: bool
    """Parallel wall on the y > 0 half (True) or the y < 0 half."""

    def phi(self, radius: np.ndarray | float) -> np.ndarray:
        """Polar angle (rad, in [0, 2π)) of the wall at `radius` (mm)."""
        r = np.asarray(radius, dtype=float)
        if self.angle is not None:
            return np.full_like(r, self.angle)
        assert self.offset is not None
        half = np.arccos(np.clip(self.offset / r, -1.0, 1.0))
        return half if self.upper else 2.0 * math.pi - half


def _radial(angle: float) -> Wall:
    return Wall(angle % (2.0 * math.pi), None, True)


def section_walls(section: NotchSection) -> tuple[tuple[Wall, Wall], ...]:
    """Material pieces (beams or spine) of a notch section as (start, end) walls, counter-
    clockwise in φ from +x. Raises `DesignError` for parallel walls that miss the lumen."""
    r_i, a = section.inner_radius, section.half_angle
    if section.walls == "parallel":
        offset = section.outer_radius - section.depth  # beams |x| <= c, spine x <= r_o - g
        if abs(offset) >= r_i:
            raise DesignError(
                "notches.walls",
                f"parallel cut walls at |x| = {abs(offset):g} mm miss the lumen (inner radius "
                f"{r_i:g} mm): the FEA mesh needs walls from the ID to the OD; use radial walls",
            )
        if section.pattern == "bilateral":
            c = offset
            return (
                (Wall(None, c, True), Wall(None, -c, True)),
                (Wall(None, -c, False), Wall(None, c, False)),
            )
        return ((Wall(None, offset, True), Wall(None, offset, False)),)
    if section.pattern == "bilateral":
        top, bottom = 0.5 * math.pi, 1.5 * math.pi
        return (
            (_radial(top - a), _radial(top + a)),
            (_radial(bottom - a), _radial(bottom + a)),
        )
    return ((_radial(math.pi - a), _radial(math.pi + a)),)


@dataclass(frozen=True)
class AxialPart:
    """An axial piece of the model between two grid planes."""

    kind: str
    """"base" (clamped tube before the first notch), "notch" or "ring" (after a notch)."""
    notch: int
    """0-based notch the piece belongs to (a ring belongs to the notch before it); -1 base."""
    z0: float
    """mm, proximal plane."""
    z1: float
    """mm, distal plane."""
    k0: int
    """Index of the proximal plane in `HexMesh.z`."""
    k1: int
    """Index of the distal plane in `HexMesh.z`."""


class PartLookup:
    """Part queries shared by the FE meshes (hexahedral `HexMesh`, as-cut `CutMesh`): both
    have `parts` (base, notches, rings, tip along z) and `cell_part` (part of each cell)."""

    parts: tuple[AxialPart, ...]
    cell_part: np.ndarray

    def part_cells(self, index: int) -> np.ndarray:
        """Cell indices of part `index`."""
        return np.flatnonzero(self.cell_part == index)

    def notch_part(self, notch: int, kind: str = "notch") -> int:
        """Index in `parts` of notch `notch` (0-based) or of the ring after it."""
        for index, part in enumerate(self.parts):
            if part.kind == kind and part.notch == notch:
                return index
        raise IndexError(f"no {kind} for notch {notch}")


@dataclass(frozen=True, eq=False)
class HexMesh(PartLookup):
    """The quadratic hexahedral mesh and the structured grid it came from."""

    mesh: MeshHex2
    """scikit-fem mesh, mm; doflocs (3, nodes) ordered as `Dofs(mesh, ElementHex2())`."""
    radii: np.ndarray
    """(n_r + 1,) mm, radial grid."""
    phi: np.ndarray
    """(J + 1, 2 n_r + 1) rad: polar grid lines at the radial nodes and mid-layers (row J
    is row 0 + 2π)."""
    z: np.ndarray
    """(n_z + 1,) mm, axial grid planes."""
    cells: np.ndarray
    """(3, E) grid index (i radial, j polar, k axial) of every kept cell."""
    grid: np.ndarray
    """(3, nodes) half-cell grid index of every node: radial 0..2 n_r, polar 0..2 J - 1
    (periodic), axial 0..2 n_z."""
    cell_part: np.ndarray
    """(E,) index into `parts` of every cell."""
    parts: tuple[AxialPart, ...]
    """Axial pieces, base first."""
    sections: tuple[NotchSection, ...]
    """Section of every modelled notch, base first."""
    material: np.ndarray
    """(K, J) bool: polar sector j is material (a beam or the spine) in notch k."""
    divisions: Divisions
    """Divisions the mesh was built with."""

    @property
    def elements(self) -> int:
        """Number of hexahedra."""
        return self.mesh.t.shape[1]

    @property
    def nodes(self) -> int:
        """Number of nodes (27-node cells: vertices, edge, face and cell midpoints)."""
        return self.mesh.doflocs.shape[1]

    @property
    def length(self) -> float:
        """mm, axial length of the model."""
        return float(self.z[-1])


def _graded(length: float, first: float, cap: float, both: bool) -> list[float]:
    """Cell sizes (mm or rad, summing to `length`): `first` at one end (both=False) or both
    ends, growing by GROWTH up to `cap`, uniform in the middle."""
    ends = 2 if both else 1
    ramp: list[float] = []
    size = first
    while size < cap and ends * (sum(ramp) + size) + size <= length:
        ramp.append(size)
        size = min(size * GROWTH, cap)
    rest = length - ends * sum(ramp)
    middle = max(1, math.ceil(rest / size - 1e-9))
    return ramp + [rest / middle] * middle + (ramp[::-1] if both else [])


@dataclass(frozen=True)
class Divisions:
    """How finely the mesh resolves the notches (`Divisions.level` maps a refinement level)."""

    wall: int
    """Radial cell layers through the wall."""
    beam: int
    """Polar cells across the narrowest beam (graded towards its cut walls)."""
    notch: int
    """Axial cells along the narrowest notch (graded towards its faces)."""

    @classmethod
    def level(cls, refinement: int) -> Divisions:
        """Level n: n wall layers, 2 n cells across a beam and along a notch."""
        if isinstance(refinement, bool) or not isinstance(refinement, int):
            raise ValueError(f"refinement: {refinement!r} must be a whole number")
        if not 1 <= refinement <= MAX_REFINEMENT:
            raise ValueError(f"refinement: {refinement} must be in [1, {MAX_REFINEMENT}]")
        return cls(refinement, 2 * refinement, 2 * refinement)


def _divisions(refinement: int | Divisions) -> Divisions:
    return refinement if isinstance(refinement, Divisions) else Divisions.level(refinement)


def _symmetric(length: float, count: int) -> list[float]:
    """`count` cell sizes summing to `length`, growing by GROWTH from both ends towards the
    middle (at most GROWTH^3 times the end cells)."""
    weights = [GROWTH ** min(i, count - 1 - i, 3) for i in range(count)]
    return [length * w / sum(weights) for w in weights]


def _polar_grid(
    sections: tuple[NotchSection, ...], radii_q: np.ndarray, divisions: Divisions
) -> tuple[np.ndarray, np.ndarray]:
    """Polar grid lines (J + 1, len(radii_q)) rad and the material mask (K, J)."""
    r_mid = float(radii_q[len(radii_q) // 2])
    pieces = [section_walls(s) for s in sections]
    walls = {w for piece in pieces for pair in piece for w in pair}
    order = sorted(walls, key=lambda w: float(w.phi(r_mid)))
    at = np.array([w.phi(r_mid) for w in order])
    gaps = np.diff(np.append(at, at[0] + 2.0 * math.pi))
    mids = at + 0.5 * gaps

    def inside(angle: float, piece: tuple[Wall, Wall]) -> bool:
        lo, hi = float(piece[0].phi(r_mid)), float(piece[1].phi(r_mid))
        return (angle - lo) % (2.0 * math.pi) < (hi - lo) % (2.0 * math.pi)

    solid = np.array([[any(inside(m, p) for p in piece) for m in mids] for piece in pieces])
    beam_widths = [(float(p[1].phi(r_mid)) - float(p[0].phi(r_mid))) % (2.0 * math.pi)
                   for piece in pieces for p in piece]  # fmt: skip
    narrowest = min(beam_widths)
    fine = _symmetric(narrowest, divisions.beam)[0]
    cap = math.pi / (3.0 * divisions.beam)
    lines: list[np.ndarray] = []
    mask: list[np.ndarray] = []
    for g, wall in enumerate(order):
        nxt = order[(g + 1) % len(order)]
        lo = wall.phi(radii_q)
        hi = nxt.phi(radii_q)
        hi = np.where(hi <= lo, hi + 2.0 * math.pi, hi)
        if solid[:, g].any():
            count = max(round(divisions.beam * gaps[g] / narrowest), math.ceil(gaps[g] / cap))
            sizes = _symmetric(gaps[g], max(1, count))
        else:
            sizes = _graded(gaps[g], fine, cap, both=True)
        fractions = np.concatenate([[0.0], np.cumsum(sizes)[:-1]]) / gaps[g]
        lines.extend(lo + f * (hi - lo) for f in fractions)
        mask.extend([solid[:, g]] * len(sizes))
    phi = np.array(lines)
    phi = np.vstack([phi, phi[:1] + 2.0 * math.pi])
    return phi, np.array(mask).T


def _axial_grid(
    design: Design, count: int, divisions: Divisions, plain_length: float | None, plain_cells: int
) -> tuple[np.ndarray, tuple[AxialPart, ...]]:
    """Axial planes (mm) and the parts: base, then notch / ring pairs (or one uncut piece of
    `plain_length` in `plain_cells` equal cells)."""
    n = design.notches
    wall = design.tube.outer_radius - design.tube.inner_radius
    if plain_length is not None:
        pieces = [("base", -1, 0.0, plain_length, [1.0] * plain_cells)]
    else:
        narrowest = min(n.widths[:count])
        fine = _symmetric(narrowest, divisions.notch)[0]
        cap = 4.0 * wall / divisions.notch
        base = _graded(n.base_length, fine, 2.0 * cap, both=False)[::-1]
        pieces = [("base", -1, 0.0, n.base_length, base)]
        for j in range(count):
            start, width = n.notch_starts[j], n.widths[j]
            end = n.notch_starts[j + 1] if j < n.count - 1 else n.segment_length
            cells = max(1, round(divisions.notch * width / narrowest))
            pieces.append(("notch", j, start, start + width, _symmetric(width, cells)))
            pieces.append(
                ("ring", j, start + width, end, _graded(end - start - width, fine, cap, True))
            )
    planes, parts = [0.0], []
    for kind, j, z0, z1, sizes in pieces:
        k0 = len(planes) - 1
        steps = np.cumsum(sizes) / sum(sizes)
        planes.extend((z0 + (z1 - z0) * steps).tolist())
        planes[-1] = z1
        parts.append(AxialPart(kind, j, z0, z1, k0, len(planes) - 1))
    return np.array(planes), tuple(parts)


def build_mesh(
    design: Design,
    notches: int = 3,
    refinement: int | Divisions = DEFAULT_REFINEMENT,
    *,
    plain_length: float | None = None,
    plain_cells: int = 12,
) -> HexMesh:
    """Mesh of the `notches` most proximal notches with the base and their rings (mm).

    The model runs from the clamped segment base (z = 0) to the end of the ring after notch
    `notches` (the tip piece when that is the last notch). `refinement` (1 coarse … 3) sets
    the wall layers (= level), cells across a beam and along a notch (2 x level) and the
    graded transitions (ratio GROWTH) into the rings and the base. `plain_length` (mm)
    instead builds an uncut tube of that length in `plain_cells` equal axial cells on the
    same polar grid and wall layers (beam-theory checks).
    """
    n = design.notches
    if isinstance(notches, bool) or not isinstance(notches, int) or not 1 <= notches <= n.count:
        raise ValueError(f"notches: {notches!r} must be a whole number in [1, {n.count}]")
    divisions = _divisions(refinement)
    sections = tuple(section_for(design, d) for d in n.depths[:notches])
    r_o, r_i = design.tube.outer_radius, design.tube.inner_radius
    radii = np.linspace(r_i, r_o, divisions.wall + 1)
    radii_q = np.linspace(r_i, r_o, 2 * divisions.wall + 1)
    phi, material = _polar_grid(sections, radii_q, divisions)
    z, parts = _axial_grid(design, notches, divisions, plain_length, plain_cells)
    n_i, n_j, n_k = len(radii) - 1, phi.shape[0] - 1, len(z) - 1
    part_of_layer = np.empty(n_k, dtype=int)
    for index, piece in enumerate(parts):
        part_of_layer[piece.k0 : piece.k1] = index
    ii, jj, kk = (a.ravel() for a in np.meshgrid(*map(np.arange, (n_i, n_j, n_k)), indexing="ij"))
    part = part_of_layer[kk]
    keep = np.ones(len(ii), dtype=bool)
    for index, piece in enumerate(parts):
        if piece.kind == "notch":
            keep &= ~((part == index) & ~material[piece.notch][jj])
    ii, jj, kk, part = ii[keep], jj[keep], kk[keep], part[keep]
    corners = ElementHex2.doflocs[:8].astype(int)  # reference vertex of t[v], axes (r, φ, z)

    def vertex(i: np.ndarray, j: np.ndarray, k: np.ndarray) -> np.ndarray:
        return (k * n_j + j % n_j) * (n_i + 1) + i

    t = np.array([vertex(ii + a, jj + b, kk + c) for a, b, c in corners])
    used, t = np.unique(t, return_inverse=True)
    t = t.reshape(8, -1)
    vi = used % (n_i + 1)
    vj = (used // (n_i + 1)) % n_j
    vk = used // ((n_i + 1) * n_j)
    angle = phi[vj, 2 * vi]
    p = np.vstack([radii[vi] * np.cos(angle), radii[vi] * np.sin(angle), z[vk]])
    linear = MeshHex1(p, t.astype(np.int32))
    dofs = Dofs(linear, ElementHex2())
    ref = ElementHex2.doflocs  # (27, 3): reference positions 0, 0.5, 1 along (r, φ, z)
    sample = 2 * ii[None, :] + np.rint(2.0 * ref[:, :1]).astype(int)
    eta, zeta = ref[:, 1:2], ref[:, 2:3]
    ang = (1.0 - eta) * phi[jj[None, :], sample] + eta * phi[jj[None, :] + 1, sample]
    rad = radii_q[sample]
    zz = z[kk][None, :] + zeta * (z[kk + 1] - z[kk])[None, :]
    doflocs = np.zeros((3, dofs.N))
    for axis, values in enumerate((rad * np.cos(ang), rad * np.sin(ang), zz)):
        doflocs[axis, dofs.element_dofs] = values
    grid = np.zeros((3, dofs.N), dtype=np.int64)
    steps = np.rint(2.0 * ref).astype(np.int64)  # (27, 3) half-cell steps
    for axis, base in enumerate((ii, jj, kk)):
        grid[axis, dofs.element_dofs] = 2 * base[None, :] + steps[:, axis : axis + 1]
    grid[1] %= 2 * n_j
    return HexMesh(
        mesh=MeshHex2(doflocs, linear.t),
        radii=radii,
        phi=phi,
        z=z,
        cells=np.vstack([ii, jj, kk]),
        grid=grid,
        cell_part=part,
        parts=parts,
        sections=sections,
        material=material,
        divisions=divisions,
    )
