"""As-cut tetrahedral mesh of a tube's proximal notches: gmsh (OpenCASCADE) tube minus filleted
windows, graded 10-node tetrahedra, converted to a scikit-fem MeshTet2; geometry only, no physics.

The second, independent FE set-up next to the structured hexahedra of `mesh.py`. The cut
comes from the project's one description: the walls of every notch are `section_walls` of
`section_for` (radial walls: planes through the axis at the section's angles; parallel
walls: planes x = offset). Each window is a prism between two consecutive walls over the
notch's axial extent; its four wall-to-face edges are rounded with
`manufacturing.fillet_radius` (the corner radius the laser leaves, constant through the
wall), so the re-entrant corner is smooth and its peak stress finite. With a zero radius
the windows stay sharp (a singular corner: a stress there grows without bound under
refinement). A size field grades the tetrahedra towards the fillets (or sharp corner
edges); the refinement level halves the sizes there.

A stop tooth (`notches.stop_gap` > 0, `solvers.stop`) is left out on purpose: it hangs from
one ring and carries no load until it touches the distal face, and the FE has no contact,
so below closure the plain windows here are the as-cut stiffness and stresses (the tube
mesh and the cut pattern draw the tooth).

gmsh keeps one global model: `GMSH_LOCK` serialises its use, and it is initialised without
its signal handler (``interruptible=False``), so meshing works from any thread.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import numpy as np
from notchtube.solvers.design import Design
from notchtube.solvers.fea.mesh import AxialPart, PartLookup, Wall, section_walls
from notchtube.solvers.sections import NotchSection, section_for
from skfem import Dofs, ElementTetP2, MeshTet1, MeshTet2
from skfem.quadrature import get_quadrature
from skfem.refdom import RefTet

GMSH_LOCK = threading.Lock()
"""gmsh has one global state: one mesher at a time in this process."""
MAX_LEVEL = 4
"""Largest accepted refinement level of the as-cut mesh."""
ARC_ELEMENTS = 4.0
"""Tetrahedron edges along a quarter fillet arc at level 1 (doubled every level)."""
MIN_ARC_ELEMENTS = 2.0
"""Fewest tetrahedron edges along a quarter fillet arc anywhere, the coarse (not refined)
corners included: a quadratic edge bent over much more than 45 degrees of arc folds its
cell (negative Jacobian, an indefinite stiffness)."""
SHARP_SIZE = 0.08
"""Element size at a sharp corner edge at level 1, as a fraction of the notch width h."""
GRADING = 0.5
"""Growth of the element size with distance from the fillets (mm per mm)."""
BEAM_CELLS = 2.0
"""Elements across the narrower of beam width and notch width h at level 1 (+1 per level)."""
FILLET_CAP = 0.45
"""The fillet radius is capped at this fraction of the notch width h (two fillets per face)."""
_FAR = 3.0
"""Cutter extent beyond the outer radius (in outer radii)."""


@dataclass(frozen=True)
class Corner:
    """One sharp window corner line of the unfilleted cut (a fillet is grown about it)."""

    notch: int
    """0-based notch."""
    z: float
    """mm, axial plane of the notch face."""
    wall: Wall
    """The cut wall meeting that face."""


@dataclass(frozen=True, eq=False)
class CutMesh(PartLookup):
    """The as-cut quadratic tetrahedral mesh and what it was built from."""

    mesh: MeshTet2
    """scikit-fem mesh, mm; doflocs (3, nodes) ordered as `Dofs(mesh, ElementTetP2())`."""
    cell_part: np.ndarray
    """(E,) index into `parts` of every cell (by the cell's centroid)."""
    parts: tuple[AxialPart, ...]
    """Axial pieces, base first (k0, k1 index `planes`)."""
    planes: np.ndarray
    """mm, the axial planes bounding the parts."""
    sections: tuple[NotchSection, ...]
    """Section of every modelled notch, base first."""
    corners: tuple[Corner, ...]
    """Every window corner line of the modelled notches."""
    fillet_radius: float
    """mm, corner radius modelled (0: sharp windows)."""
    level: int
    """Refinement level."""
    corner_size: float
    """mm, element size at the fillets (sharp corner edges)."""
    notch_size: float
    """mm, element size in the notches (with `focus`: in the focused notch; the others have
    their level-1 size)."""
    straightened: int = 0
    """Curved edges made straight because their cells folded (`unfold`; 0 normally)."""

    @property
    def elements(self) -> int:
        """Number of tetrahedra."""
        return int(self.mesh.t.shape[1])

    @property
    def nodes(self) -> int:
        """Number of nodes (vertices and edge nodes)."""
        return int(self.mesh.doflocs.shape[1])

    @property
    def length(self) -> float:
        """mm, axial length of the model."""
        return float(self.planes[-1])


def modelled_fillet(design: Design, notches: int) -> float:
    """mm, the corner radius the as-cut model uses: `manufacturing.fillet_radius`, capped at
    FILLET_CAP of the narrowest modelled notch width (0 stays 0: sharp windows)."""
    narrowest = min(design.notches.widths[:notches])
    return min(design.manufacturing.fillet_radius, FILLET_CAP * narrowest)


def _window_polygons(section: NotchSection) -> list[list[tuple[float, float]]]:
    """Cross-section outlines (mm) of the cut windows of a section: the polar gaps between
    consecutive material pieces of `section_walls`, closed beyond the outer radius."""
    pieces = section_walls(section)
    far = _FAR * section.outer_radius
    r_mid = 0.5 * (section.inner_radius + section.outer_radius)
    near = 0.5 * section.inner_radius
    turn = 2.0 * math.pi
    out = []
    for index, piece in enumerate(pieces):
        start, end = piece[1], pieces[(index + 1) % len(pieces)][0]  # window: end -> next start
        lo = float(start.phi(r_mid))
        hi = float(end.phi(r_mid))
        span = (hi - lo) % turn
        steps = max(2, math.ceil(span / (math.pi / 8.0)))
        arc = [lo + span * s / steps for s in range(steps + 1)]
        if start.angle is not None and end.angle is not None:
            points = [(near * math.cos(lo), near * math.sin(lo))]
            points += [(far * math.cos(a), far * math.sin(a)) for a in arc]
            points += [(near * math.cos(lo + span), near * math.sin(lo + span))]
        else:  # parallel walls x = offset: the window is the half-plane beyond the line
            assert start.offset is not None and end.offset is not None
            y_far = far
            points = [(start.offset, -y_far if not start.upper else y_far)]
            points += [(far * math.cos(a), far * math.sin(a)) for a in arc[1:-1]]
            points += [(end.offset, y_far if end.upper else -y_far)]
        out.append(points)
    return out


def _on_wall(wall: Wall, x: float, y: float, tol: float) -> bool:
    """Whether (x, y) (mm) lies on the wall's trace."""
    if wall.angle is not None:
        return abs(-math.sin(wall.angle) * x + math.cos(wall.angle) * y) < tol and (
            math.cos(wall.angle) * x + math.sin(wall.angle) * y > 0.0
        )
    assert wall.offset is not None
    return abs(x - wall.offset) < tol


def _line_distance(corner: Corner, points: np.ndarray) -> np.ndarray:
    """(P,) mm, distance of points (3, P) from a corner line."""
    w = corner.wall
    dz = points[2] - corner.z
    if w.angle is not None:
        c, s = math.cos(w.angle), math.sin(w.angle)
        along = c * points[0] + s * points[1]
        across = -s * points[0] + c * points[1]
        return np.sqrt(across**2 + np.minimum(along, 0.0) ** 2 + dz**2)
    assert w.offset is not None
    return np.sqrt((points[0] - w.offset) ** 2 + dz**2)


def corner_distance(tube: CutMesh, points: np.ndarray) -> np.ndarray:
    """(len(corners), P) mm, distance of points (3, P) from every corner line."""
    return np.array([_line_distance(c, points) for c in tube.corners])


def _parts(
    design: Design, notches: int, plain_length: float | None
) -> tuple[np.ndarray, tuple[AxialPart, ...]]:
    """Axial planes (mm) and parts: base, notch / ring pairs (or one uncut piece)."""
    n = design.notches
    if plain_length is not None:
        return np.array([0.0, plain_length]), (AxialPart("base", -1, 0.0, plain_length, 0, 1),)
    planes = [0.0, n.base_length]
    parts = [AxialPart("base", -1, 0.0, n.base_length, 0, 1)]
    for j in range(notches):
        start, width = n.notch_starts[j], n.widths[j]
        end = n.notch_starts[j + 1] if j < n.count - 1 else n.segment_length
        k = len(planes) - 1
        planes += [start + width, end]
        parts.append(AxialPart("notch", j, start, start + width, k, k + 1))
        parts.append(AxialPart("ring", j, start + width, end, k + 1, k + 2))
    return np.array(planes), tuple(parts)


def build_cut_mesh(
    design: Design,
    notches: int = 3,
    level: int = 2,
    *,
    fillet_radius: float | None = None,
    plain_length: float | None = None,
    focus: tuple[float, float, float] | None = None,
) -> CutMesh:
    """As-cut tetrahedral mesh (mm) of the `notches` most proximal notches, base and rings.

    The model runs from the clamped base (z = 0) to the end of the ring after notch
    `notches`, as `mesh.build_mesh`. `level` (1 … MAX_LEVEL) sets the element size at the
    fillets (ARC_ELEMENTS x 2^(level-1) edges along a quarter arc; sharp corners
    SHARP_SIZE h / 2^(level-1)) and in the notches. `fillet_radius` (mm) overrides the
    design's (`modelled_fillet`). `plain_length` (mm) builds an uncut tube of that length
    instead (beam-theory checks; sized like the rings). `focus` (x, y, z mm, a corner
    point) refines only the corner line nearest to it and its notch by `level`; the other
    corners and notches keep their level-1 sizes (the refinement study of one governing
    corner: at level 2 of D1's three notches 15 % fewer cells than refining every notch,
    the governing stress the same within 0.1 %).
    """
    n = design.notches
    if isinstance(notches, bool) or not isinstance(notches, int) or not 1 <= notches <= n.count:
        raise ValueError(f"notches: {notches!r} must be a whole number in [1, {n.count}]")
    if isinstance(level, bool) or not isinstance(level, int) or not 1 <= level <= MAX_LEVEL:
        raise ValueError(f"refinement: {level!r} must be a whole number in [1, {MAX_LEVEL}]")
    radius = modelled_fillet(design, notches) if fillet_radius is None else float(fillet_radius)
    if not (math.isfinite(radius) and radius >= 0.0):
        raise ValueError(f"fillet_radius: {fillet_radius!r} must be a number >= 0 mm")
    sections = tuple(section_for(design, d) for d in n.depths[:notches])
    r_o, r_i = design.tube.outer_radius, design.tube.inner_radius
    pieces = [section_walls(s) for s in sections]  # raises DesignError for unmeshable walls
    planes, parts = _parts(design, notches, plain_length)
    corners: list[Corner] = []
    if plain_length is None:
        for j, piece in enumerate(pieces):
            z0 = n.notch_starts[j]
            for z in (z0, z0 + n.widths[j]):
                walls = {w for pair in piece for w in pair}
                corners += [Corner(j, z, w) for w in sorted(walls, key=repr)]
    scale = 2.0 ** (level - 1)
    narrow = min(
        [n.widths[j] for j in range(notches)]
        + [s.beam_area / (r_o - r_i) for s in sections]  # mean beam width
    )
    notch_size = narrow / (BEAM_CELLS + level - 1)
    base_notch_size = narrow / BEAM_CELLS  # level 1
    ring_size = max(notch_size, r_o - r_i)
    if radius > 0.0:
        corner_size = 0.5 * math.pi * radius / (ARC_ELEMENTS * scale)
    else:
        corner_size = SHARP_SIZE * min(n.widths[:notches]) / scale
    corner_size = min(corner_size, notch_size)
    coarse_size = 0.5 * notch_size
    if radius > 0.0:
        coarse_size = min(coarse_size, 0.5 * math.pi * radius / MIN_ARC_ELEMENTS)
    fine: list[Corner] = corners
    spans = []  # (z0, z1, element size) of every notch
    if plain_length is None:
        spans = [(n.notch_starts[j], n.notch_starts[j] + n.widths[j], notch_size)
                 for j in range(notches)]  # fmt: skip
    if focus is not None and corners:
        point = np.array(focus, dtype=float)[:, None]
        nearest = int(np.argmin([float(_line_distance(c, point)[0]) for c in corners]))
        fine = [corners[nearest]]
        spans = [(z0, z1, size if j == fine[0].notch else base_notch_size)
                 for j, (z0, z1, size) in enumerate(spans)]  # fmt: skip
    length = float(planes[-1])
    nodes, tets = _gmsh_tets(
        r_o, r_i, length, sections, design, radius, corners, plain_length,
        (corner_size, coarse_size, ring_size), fine, spans,
    )  # fmt: skip
    mesh, straightened = _skfem_mesh(nodes, tets)
    centre = mesh.p[:, mesh.t].mean(axis=1)
    part = np.clip(np.searchsorted(planes, centre[2], side="right") - 1, 0, len(parts) - 1)
    return CutMesh(
        mesh=mesh,
        cell_part=part,
        parts=parts,
        planes=planes,
        sections=sections,
        corners=tuple(corners),
        fillet_radius=radius,
        level=level,
        corner_size=corner_size,
        notch_size=notch_size,
        straightened=straightened,
    )


def _gmsh_tets(
    r_o: float,
    r_i: float,
    length: float,
    sections: tuple[NotchSection, ...],
    design: Design,
    radius: float,
    corners: list[Corner],
    plain_length: float | None,
    sizes: tuple[float, float, float],
    fine: list[Corner],
    spans: list[tuple[float, float, float]],
) -> tuple[np.ndarray, np.ndarray]:
    """gmsh: build the solid, mesh it with 10-node tetrahedra; (3, nodes) mm and (10, E).
    `sizes`: corner, coarse corner and ring sizes (mm); `spans`: (z0, z1, size) mm of every
    notch."""
    import gmsh

    n = design.notches
    with GMSH_LOCK:
        gmsh.initialize(readConfigFiles=False, run=False, interruptible=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.model.add("notchtube-as-cut")
            occ = gmsh.model.occ
            outer = occ.addCylinder(0.0, 0.0, 0.0, 0.0, 0.0, length, r_o)
            inner = occ.addCylinder(0.0, 0.0, -1.0, 0.0, 0.0, length + 2.0, r_i)
            body, _ = occ.cut([(3, outer)], [(3, inner)])
            cutters: list[tuple[int, int]] = []
            if plain_length is None:
                for j, section in enumerate(sections):
                    z0, h = n.notch_starts[j], n.widths[j]
                    walls = [w for pair in section_walls(section) for w in pair]
                    for outline in _window_polygons(section):
                        cutters.append(_cutter(occ, outline, z0, h, walls, radius))
            if cutters:
                body, _ = occ.cut(body, cutters)
            occ.synchronize()
            _size_fields(gmsh, r_o, corners, fine, radius, sizes, spans)
            gmsh.option.setNumber("Mesh.ElementOrder", 2)
            gmsh.option.setNumber("Mesh.HighOrderOptimize", 0)
            gmsh.option.setNumber("Mesh.SecondOrderLinear", 0)
            gmsh.option.setNumber("Mesh.Algorithm3D", 10)  # HXT
            gmsh.option.setNumber("Mesh.MaxNumThreads3D", 1)
            gmsh.option.setNumber("Mesh.Optimize", 1)
            gmsh.model.mesh.generate(3)
            tags, coords, _ = gmsh.model.mesh.getNodes()
            types, _, element_nodes = gmsh.model.mesh.getElements(3)
            if list(types) != [11]:
                raise RuntimeError(f"gmsh returned element types {list(types)}, not 10-node tets")
        finally:
            gmsh.finalize()
    index = np.empty(int(tags.max()) + 1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(len(tags))
    points = coords.reshape(-1, 3).T.copy()
    tets = index[element_nodes[0].astype(np.int64)].reshape(-1, 10).T
    return points, tets


def _cutter(
    occ: object, outline: list[tuple[float, float]], z0: float, h: float, walls: list[Wall],
    radius: float,
) -> tuple[int, int]:  # fmt: skip
    """One window: the outline extruded over [z0, z0 + h], its wall-to-face edges filleted."""
    points = [occ.addPoint(x, y, z0) for x, y in outline]  # type: ignore[attr-defined]
    lines = [occ.addLine(points[i], points[(i + 1) % len(points)])  # type: ignore[attr-defined]
             for i in range(len(points))]  # fmt: skip
    loop = occ.addCurveLoop(lines)  # type: ignore[attr-defined]
    surface = occ.addPlaneSurface([loop])  # type: ignore[attr-defined]
    extruded = occ.extrude([(2, surface)], 0.0, 0.0, h)  # type: ignore[attr-defined]
    volume = next(tag for dim, tag in extruded if dim == 3)
    if radius <= 0.0:
        return (3, volume)
    occ.synchronize()  # type: ignore[attr-defined]
    import gmsh

    edges = gmsh.model.getBoundary(
        gmsh.model.getBoundary([(3, volume)], oriented=False), combined=False, oriented=False
    )
    chosen = []
    tol = 1e-4 * h  # OpenCASCADE pads bounding boxes by its tolerance (1e-7 mm)
    for _, curve in {(d, abs(t)) for d, t in edges}:
        _, _, zl, _, _, zh = occ.getBoundingBox(1, curve)  # type: ignore[attr-defined]
        if zh - zl > tol or not (abs(zl - z0) < tol or abs(zl - z0 - h) < tol):
            continue
        mx, my, _ = occ.getCenterOfMass(1, curve)  # type: ignore[attr-defined]
        if any(_on_wall(w, mx, my, tol) for w in walls):
            chosen.append(curve)
    result = occ.fillet([volume], chosen, [radius], removeVolume=True)  # type: ignore[attr-defined]
    return (3, result[0][1])


ENTITY_SAMPLES = 5
"""Parameter values per direction at which a curve or surface is tested for lying at a corner."""


def _entity_distance(model: object, dim: int, tag: int, group: list[Corner]) -> float:
    """mm, how far the curve or surface (dim, tag) reaches from its nearest corner line of
    `group`: the largest distance of ENTITY_SAMPLES (squared, for a surface) points over its
    parameter range. A fillet lies within its radius of its sharp corner line; a cylinder
    or face that merely has its bounding-box centre on a corner line (the centre of a
    cylinder piece is on the axis, which the radial wall lines meet) reaches far beyond."""
    low, high = model.getParametrizationBounds(dim, tag)  # type: ignore[attr-defined]
    axes = [np.linspace(a, b, ENTITY_SAMPLES) for a, b in zip(low, high, strict=True)]
    params = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1)
    points = np.reshape(model.getValue(dim, tag, params), (-1, 3)).T  # type: ignore[attr-defined]
    return min(float(_line_distance(c, points).max()) for c in group)


def _size_fields(
    gmsh: object,
    r_o: float,
    corners: list[Corner],
    fine: list[Corner],
    radius: float,
    sizes: tuple[float, float, float],
    notch_spans: list[tuple[float, float, float]],
) -> None:
    """Mesh sizes (mm): the corner size at the fillets (or sharp corner edges) of `fine`,
    the coarse corner size at the other corners, both growing by GRADING; each notch's
    size (z0, z1, size of `notch_spans`) in it, the ring size elsewhere."""
    corner_size, coarse_size, ring_size = sizes
    g = gmsh  # the module
    model = g.model  # type: ignore[attr-defined]
    field = model.mesh.field
    dim = 2 if radius > 0.0 else 1
    fields = []
    for group, size in ((fine, corner_size), ([c for c in corners if c not in fine], coarse_size)):
        targets = []
        reach = radius * (1.0 + 1e-3) if radius > 0.0 else 1e-6
        for _, tag in model.getEntities(dim) if group else []:
            if _entity_distance(model, dim, tag, group) < reach:
                targets.append(tag)
        if not targets:
            continue
        distance = field.add("Distance")
        field.setNumbers(distance, "SurfacesList" if dim == 2 else "CurvesList", targets)
        field.setNumber(distance, "Sampling", 30)
        threshold = field.add("Threshold")
        field.setNumber(threshold, "InField", distance)
        field.setNumber(threshold, "SizeMin", size)
        field.setNumber(threshold, "SizeMax", ring_size)
        field.setNumber(threshold, "DistMin", 0.5 * radius)
        field.setNumber(threshold, "DistMax", 0.5 * radius + (ring_size - size) / GRADING)
        fields.append(threshold)
    for z0, z1, notch_size in notch_spans:
        box = field.add("Box")
        field.setNumber(box, "VIn", notch_size)
        field.setNumber(box, "VOut", ring_size)
        for key, value in (("XMin", -2 * r_o), ("XMax", 2 * r_o), ("YMin", -2 * r_o),
                           ("YMax", 2 * r_o), ("ZMin", z0), ("ZMax", z1)):  # fmt: skip
            field.setNumber(box, key, value)
        field.setNumber(box, "Thickness", 2.0 * (ring_size - notch_size) / GRADING)
        fields.append(box)
    if fields:
        low = field.add("Min")
        field.setNumbers(low, "FieldsList", fields)
        field.setAsBackgroundMesh(low)
    for key in ("Mesh.MeshSizeExtendFromBoundary", "Mesh.MeshSizeFromPoints",
                "Mesh.MeshSizeFromCurvature"):  # fmt: skip
        g.option.setNumber(key, 0)  # type: ignore[attr-defined]
    g.option.setNumber("Mesh.MeshSizeMax", ring_size)  # type: ignore[attr-defined]
    g.option.setNumber("Mesh.MeshSizeMin", 0.5 * corner_size)  # type: ignore[attr-defined]


_SAMPLES = np.hstack([ElementTetP2.doflocs.T, get_quadrature(RefTet, 5)[0]])
"""(3, 24) reference points where a cell's Jacobian is checked: its 10 nodes and the points
of the stiffness quadrature (`elastic.TET_INTORDER`)."""
_SAMPLE_GRADS = np.array([ElementTetP2().lbasis(_SAMPLES, a)[1] for a in range(10)])
"""(10, 3, 24) reference gradients of the 10 quadratic basis functions at `_SAMPLES`."""


def folded_cells(mesh: MeshTet2) -> np.ndarray:
    """Indices of the cells whose curved (quadratic) mapping folds: the Jacobian determinant
    at a node or quadrature point is <= 0 or has the opposite sign of the straight cell's.
    A folded cell is not a valid element (its stiffness has no meaning; with a
    negative-weight rule it is indefinite)."""
    return _folded(mesh.doflocs, mesh.dofs.element_dofs)


def _folded(doflocs: np.ndarray, element_dofs: np.ndarray) -> np.ndarray:
    """`folded_cells` of node positions (3, N) mm and the cells' nodes (10, E) in
    scikit-fem's ElementTetP2 order (vertices first): the Jacobian at every sample is
    Σ_a x_a ⊗ ∇φ_a, one matrix product for all cells."""
    x = doflocs[:, element_dofs].transpose(2, 0, 1)  # (E, 3, 10)
    jac = (x @ _SAMPLE_GRADS.reshape(10, -1)).reshape(len(x), 3, 3, -1)  # (E, 3, 3, P)
    (a, b, c), (d, e, f), (g, h, i) = jac.transpose(1, 2, 0, 3)  # rows of (3, 3, E, P)
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)  # (E, P)
    v = x[:, :, :4]  # (E, 3, 4) the vertices
    straight = np.einsum(
        "ei,ei->e",
        np.cross(v[:, :, 1] - v[:, :, 0], v[:, :, 2] - v[:, :, 0]),
        v[:, :, 3] - v[:, :, 0],
    )
    return np.flatnonzero((det * np.sign(straight)[:, None]).min(axis=1) <= 0.0)


def _skfem_mesh(points: np.ndarray, tets: np.ndarray) -> tuple[MeshTet2, int]:
    """scikit-fem quadratic tet mesh from gmsh's nodes (3, N) and 10-node cells (10, E): the
    vertices make a MeshTet1, and every edge dof takes the coordinates of gmsh's node on it
    (matched by position, so gmsh's local edge order does not matter). gmsh curves the
    boundary edges onto the geometry without checking the cells; a cell that this folds
    (a thin cell under a tight fillet) has its edges made straight, repeated until no cell
    folds (it ends: a straight-sided cell of gmsh's valid linear mesh never folds). Also
    returns the number of edges straightened."""
    vertex_ids, t = np.unique(tets[:4], return_inverse=True)
    t = t.reshape(4, -1)
    linear = MeshTet1(np.ascontiguousarray(points[:, vertex_ids]), np.ascontiguousarray(t))
    dofs = Dofs(linear, ElementTetP2())
    edge_dofs = dofs.element_dofs[4:]  # (6, E)
    p = linear.p
    # skfem edge k of a cell joins the vertices of linear.edges[:, t2e[k]]
    ends = linear.edges[:, linear.t2e]  # (2, 6, E)
    middle = 0.5 * (p[:, ends[0]] + p[:, ends[1]])  # (3, 6, E)
    gmsh_mid = points[:, tets[4:]]  # (3, 6, E)
    gap = np.linalg.norm(middle[:, :, None, :] - gmsh_mid[:, None, :, :], axis=0)  # (6, 6, E)
    match = np.argmin(gap, axis=1)  # (6, E): gmsh node of skfem edge k
    doflocs = np.zeros((3, dofs.N))
    doflocs[:, : p.shape[1]] = p
    cols = np.arange(tets.shape[1])
    for k in range(6):
        doflocs[:, edge_dofs[k]] = gmsh_mid[:, match[k], cols]
    straight = np.zeros(dofs.N, dtype=bool)
    while True:
        folded = _folded(doflocs, dofs.element_dofs)
        if len(folded) == 0:
            return MeshTet2(doflocs, linear.t), int(straight.sum())
        if straight[edge_dofs[:, folded]].all():  # straight and still folded: flat cells
            raise RuntimeError(f"gmsh returned {len(folded)} degenerate (flat) tetrahedra")
        for k in range(6):
            doflocs[:, edge_dofs[k, folded]] = middle[:, k, folded]
            straight[edge_dofs[k, folded]] = True
