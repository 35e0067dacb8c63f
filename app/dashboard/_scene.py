"""The 3D scene of one browser tab: the bent, coloured tube, gripper, cables, load arrow,
straight ghost, millimetre grid and camera framing.

`prepare` turns a solved state into arrays on the worker thread (no viser calls);
`SceneView.push` sends them, reusing nodes so a tension change only moves rings, bends
the thin notches and recolours. Must not solve or validate designs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import viser
from notchtube.app.dashboard._sections import (
    BentSections,
    SectionMeshes,
    bend_sections,
    cached_split,
)
from notchtube.geometry import (
    GripperMesh,
    Legend,
    TubeMesh,
    gripper_mesh,
    legend,
    piece_colours,
    scalar_colours,
    strain_scale,
    tube_mesh,
    utilisation_scale,
)
from notchtube.geometry.cache import BuildCache
from notchtube.solvers.bending import State, bending_cable_points, jaw_point
from notchtube.solvers.design import Design

BENDING_CABLE_RGB = (40, 90, 220)
GRIPPER_CABLE_RGB = (230, 140, 20)
GHOST_RGB = (150, 150, 160)
RING_RGB = (205, 205, 212)
GHOST_OPACITY = 0.18
LOAD_RGB = (200, 30, 160)
LOAD_MM_PER_N = 2.0
"""Length of the transverse-load arrow per newton of tip force, mm/N."""
SCENE_NOTE = (
    f"Magenta arrow: transverse tip load at the jaw contact point, {LOAD_MM_PER_N:g} mm per N. "
    "Blue line: bending cable; orange: gripper cable. Grid: 1 mm cells, 10 mm sections."
)
"""What the non-tube scene elements mean (shown with the colour legend)."""
GRID_OFFSET_MM = 6.0
"""The grid plane sits this far behind the bending plane (+y, away from the camera)."""
GRIPPER_CABLE_POINTS = 96
"""The gripper-cable polyline is resampled to this many points (fixed node size)."""
FEA_SKIN_NODE = "/fea/skin"
"""Scene node of the FE skin ("Verify with FEA")."""
FEA_SKIN_OFFSET_OD = 2.0
"""The FE skin sits this many outer diameters beside the tube (+y), so they never overlap."""


@dataclass(frozen=True)
class Framing:
    """Where the camera looks for a design (independent of the tensions)."""

    look_at: tuple[float, float, float]
    """mm, centre of the region the segment can sweep."""
    position: tuple[float, float, float]
    """mm, camera position."""
    reach_mm: float
    """mm, straight length of segment plus gripper (the sweep radius)."""


@dataclass(frozen=True, eq=False)
class FeaSkin:
    """The FE skin ready to send: per-vertex utilisation colours, placed beside the tube."""

    vertices: np.ndarray
    """(V, 3) float32 mm, undeformed, tube frame."""
    triangles: np.ndarray
    """(T, 3) uint32 vertex indices."""
    rgba: np.ndarray
    """(V, 4) uint8, utilisation σ_vm / (σ_y / SF) on `utilisation_scale(design)`."""
    position: tuple[float, float, float]
    """mm, node position: +y by FEA_SKIN_OFFSET_OD outer diameters."""
    peak_utilisation: float
    """Largest vertex utilisation (dimensionless)."""


def fea_skin(
    design: Design, vertices: np.ndarray, triangles: np.ndarray, von_mises: np.ndarray
) -> FeaSkin:
    """Colour an FE skin (mm, MPa) by utilisation σ_vm / (σ_y / SF) (no viser calls)."""
    utilisation = np.asarray(von_mises, dtype=float) / design.allowable_stress
    offset = FEA_SKIN_OFFSET_OD * design.tube.outer_diameter
    return FeaSkin(
        vertices=np.asarray(vertices, dtype=np.float32),
        triangles=np.asarray(triangles, dtype=np.uint32),
        rgba=scalar_colours(utilisation, utilisation_scale(design)),
        position=(0.0, float(offset), 0.0),
        peak_utilisation=float(np.nanmax(utilisation)) if utilisation.size else 0.0,
    )


@dataclass(frozen=True)
class Colouring:
    """One colour per axial piece and what the colours mean."""

    rgb: np.ndarray
    """(2N+1, 3) uint8, base first."""
    legend: Legend
    """PNG legend (geometry.colours)."""
    text: str
    """What the colours mean in this view."""


@dataclass(frozen=True, eq=False)
class SceneFrame:
    """Everything the scene shows for one state (mm, segment frame)."""

    mesh: TubeMesh
    """The straight as-cut tube (ghost; identity tells a geometry change)."""
    split: SectionMeshes
    """Its per-section submeshes."""
    bent: BentSections
    """Section poses and bent notch vertices."""
    colouring: Colouring
    gripper: GripperMesh
    """Gripper in its own frame at the design's jaw angle."""
    tip_frame: np.ndarray
    """4x4 transform of the segment tip (mounts the gripper)."""
    bending_cable: np.ndarray
    """(K, 3) bending-cable polyline."""
    gripper_cable: np.ndarray | None
    """(GRIPPER_CABLE_POINTS, 3) gripper-cable polyline incl. the wrap, or None."""
    jaw: np.ndarray
    """(3,) jaw contact point."""
    load_n: float
    """Transverse tip force (N, along +y)."""
    framing: Framing
    cable_thickness_mm: float


def framing_for(design: Design) -> Framing:
    """Camera framing covering the straight segment plus gripper and its bent sweep, seen
    from -y (the bending plane x-z faces the camera); the aim point sits right of the
    sweep's centre so the segment stays clear of the control panel."""
    length = design.notches.segment_length + design.gripper.length
    sweep = (0.35 * length, 0.0, 0.45 * length)
    distance = 1.0 * length + 3.0 * design.tube.outer_diameter
    aim = (sweep[0] + 0.3 * length, 0.0, sweep[2])
    position = (aim[0] + 0.12 * distance, -distance, aim[2] + 0.22 * distance)
    return Framing(look_at=aim, position=position, reach_mm=length)


_LEGENDS: BuildCache[Legend] = BuildCache(16)


def _legend(scale: Any) -> Legend:
    return _LEGENDS.get(("legend", scale), lambda: legend(scale))


def colouring(state: State, mode: str, utilisation: np.ndarray) -> Colouring:
    """Section colours for a colour mode: per-notch utilisation (stress check), per-notch
    max strain, or the sections palette. Rings are rigid and carry no strain."""
    design = state.design
    count = 2 * len(state.angles) + 1
    if mode == "sections":
        sections = _legend(None)
        return Colouring(piece_colours(np.arange(count))[:, :3], sections, sections.text)
    per_piece = np.zeros(count)
    if mode == "utilisation":
        scale = utilisation_scale(design)
        per_piece[1::2] = utilisation
        what = "Each notch is drawn in the colour of its largest utilisation at this pose."
    else:
        scale = strain_scale(design)
        per_piece[1::2] = state.strains
        what = "Each notch is drawn in the colour of its largest bending strain at this pose."
    rgb = scalar_colours(per_piece, scale)[:, :3]
    rgb[0::2] = RING_RGB
    bands = scale.describe().replace(" Rings are rigid and show 0.", "")
    text = f"{bands}\n\n{what} Base, rings and tip are rigid (no strain) and drawn light grey."
    return Colouring(rgb, _legend(scale), text)


def _resample(polyline: np.ndarray, count: int) -> np.ndarray:
    """(count, 3) points evenly spaced by arc length along a (K, 3) polyline."""
    steps = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(steps)])
    if s[-1] <= 0.0:
        return np.repeat(polyline[:1], count, axis=0)
    t = np.linspace(0.0, s[-1], count)
    return np.column_stack([np.interp(t, s, polyline[:, i]) for i in range(3)])


def prepare(state: State, colour: Colouring) -> SceneFrame:
    """Arrays for the scene of `state` (numpy only; safe on the worker thread)."""
    design = state.design
    mesh = tube_mesh(design)
    split = cached_split(mesh)
    chain = state.chain
    jaw_xz = jaw_point(chain, design.gripper.length)
    path = state.gripper_path
    gripper_cable = None if path is None else _resample(path.points(), GRIPPER_CABLE_POINTS)
    return SceneFrame(
        mesh=mesh,
        split=split,
        bent=bend_sections(split, chain),
        colouring=colour,
        gripper=gripper_mesh(design),
        tip_frame=chain.tip_frame(),
        bending_cable=bending_cable_points(state),
        gripper_cable=gripper_cable,
        jaw=np.array([jaw_xz[0], 0.0, jaw_xz[1]]),
        load_n=design.load.transverse_tip_force,
        framing=framing_for(design),
        cable_thickness_mm=design.cables.cable_diameter,
    )


def _segments(polyline: np.ndarray) -> np.ndarray:
    """(K, 3) polyline -> (K-1, 2, 3) float32 line segments."""
    return np.stack([polyline[:-1], polyline[1:]], axis=1).astype(np.float32)


def _wxyz(matrix: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) of the rotation part of a 4x4 chain frame, which turns
    about y only (the bending plane is x-z)."""
    half = 0.5 * np.arctan2(matrix[0, 2], matrix[0, 0])
    return np.array([np.cos(half), 0.0, np.sin(half), 0.0])


class SceneView:
    """The scene nodes of one client; `push` must run inside the client's atomic()."""

    def __init__(self, scene: viser.SceneApi, camera: Any) -> None:
        self.scene = scene
        self.camera = camera
        self._framing: Framing | None = None
        self._split: SectionMeshes | None = None
        self._tube: dict[str, Any] = {}
        self._tube_rgb: dict[str, tuple[int, int, int]] = {}
        self._ghost: Any = None
        self._ghost_mesh: TubeMesh | None = None
        self._gripper_frame: Any = None
        self._gripper_parts: dict[str, Any] = {}
        self._gripper: GripperMesh | None = None
        self._lines: dict[str, Any] = {}
        self._load: Any = None
        self._fea: Any = None
        # Software WebGL (2 cores) pays per pixel for environment lighting, shadow maps,
        # extra lights and the shader grid: one ambient and one key light, no shadows,
        # and a grid only where the segment can reach (measured ~5x cheaper per frame).
        scene.configure_environment_map(None)
        scene.configure_default_lights(enabled=False, cast_shadow=False)
        scene.add_light_ambient("/lights/ambient", intensity=1.1)
        scene.add_light_directional("/lights/key", intensity=1.5, position=(15.0, -40.0, 40.0))
        self._grid: Any = None

    @property
    def notch_nodes(self) -> int:
        """Number of notch nodes in the scene (N once a frame is pushed)."""
        return sum(name.startswith("/segment/tube/notch_") for name in self._tube)

    @property
    def fea_skin_shown(self) -> bool:
        """True while an FE skin node exists (visible or hidden)."""
        return self._fea is not None

    def show_fea_skin(self, skin: FeaSkin, visible: bool) -> None:
        """Replace the FE skin node by `skin` (a per-vertex-coloured trimesh)."""
        import trimesh

        mesh = trimesh.Trimesh(
            vertices=skin.vertices, faces=skin.triangles, vertex_colors=skin.rgba, process=False
        )
        self.remove_fea_skin()
        self._fea = self.scene.add_mesh_trimesh(
            FEA_SKIN_NODE,
            mesh,
            position=skin.position,
            visible=visible,
            cast_shadow=False,
            receive_shadow=False,
        )

    def set_fea_skin_visible(self, visible: bool) -> None:
        """Show or hide the FE skin (no-op without one)."""
        if self._fea is not None and self._fea.visible != visible:
            self._fea.visible = visible

    def remove_fea_skin(self) -> None:
        """Remove the FE skin (no-op without one)."""
        if self._fea is not None:
            self._fea.remove()
            self._fea = None

    def push(self, frame: SceneFrame, *, show_ghost: bool, show_cables: bool) -> None:
        """Send a frame (node reuse: poses, vertices and colours are updated in place)."""
        if frame.framing != self._framing:
            self._push_grid(frame.framing)
        self._push_tube(frame)
        self._push_ghost(frame.mesh, show_ghost)
        self._push_gripper(frame)
        thickness = max(frame.cable_thickness_mm, 0.05)
        self._line(
            "/segment/bending_cable", frame.bending_cable, BENDING_CABLE_RGB, thickness, show_cables
        )
        if frame.gripper_cable is not None:
            self._line(
                "/segment/gripper_cable",
                frame.gripper_cable,
                GRIPPER_CABLE_RGB,
                thickness,
                show_cables,
            )
        elif "/segment/gripper_cable" in self._lines:
            self._lines["/segment/gripper_cable"].visible = False
        self._push_load(frame)
        if frame.framing != self._framing:
            self._frame_camera(frame.framing)

    # -- tube ---------------------------------------------------------------------------
    def _push_tube(self, frame: SceneFrame) -> None:
        """Notch parts (own colour each) and the merged ring groups, bent in place."""
        split, bent, rgb = frame.split, frame.bent, frame.colouring.rgb
        rebuild = split is not self._split
        parts = [
            (f"/segment/tube/ring_{g}", part, bent.rings[g], rgb[2 * g])
            for g, part in enumerate(split.rings)
        ] + [
            (f"/segment/tube/notch_{j + 1:03d}", part, bent.notches[j], rgb[2 * j + 1])
            for j, part in enumerate(split.notches)
        ]
        for name, part, vertices, colour in parts:
            self._mesh_node(name, vertices, part.faces, tuple(int(c) for c in colour), rebuild)
        for name in set(self._tube) - {name for name, *_ in parts}:
            self._tube.pop(name).remove()
            self._tube_rgb.pop(name)
        self._split = split

    def _mesh_node(
        self,
        name: str,
        vertices: np.ndarray,
        faces: np.ndarray,
        colour: tuple[int, ...],
        rebuild: bool,
    ) -> None:
        """Create a mesh node, or update its vertices (and faces/colour when changed)."""
        handle = self._tube.get(name)
        rgb = (colour[0], colour[1], colour[2])
        if handle is None:
            self._tube[name] = self.scene.add_mesh_simple(
                name, vertices, faces, color=rgb, cast_shadow=False, receive_shadow=False
            )
            self._tube_rgb[name] = rgb
            return
        if rebuild:
            handle.faces = faces
        handle.vertices = vertices
        if self._tube_rgb[name] != rgb:
            handle.color = rgb
            self._tube_rgb[name] = rgb

    def _push_ghost(self, mesh: TubeMesh, visible: bool) -> None:
        if self._ghost is None:
            self._ghost = self.scene.add_mesh_simple(
                "/segment/ghost",
                mesh.vertices,
                mesh.faces,
                color=GHOST_RGB,
                opacity=GHOST_OPACITY,
                cast_shadow=False,
                receive_shadow=False,
            )
        elif mesh is not self._ghost_mesh:
            self._ghost.faces = mesh.faces.astype(np.uint32)
            self._ghost.vertices = mesh.vertices.astype(np.float32)
        self._ghost_mesh = mesh
        if self._ghost.visible != visible:
            self._ghost.visible = visible

    # -- gripper ------------------------------------------------------------------------
    def _push_gripper(self, frame: SceneFrame) -> None:
        if self._gripper_frame is None:
            self._gripper_frame = self.scene.add_frame("/segment/gripper", show_axes=False)
        self._gripper_frame.wxyz = _wxyz(frame.tip_frame)
        self._gripper_frame.position = frame.tip_frame[:3, 3]
        gripper = frame.gripper
        if self._gripper is gripper:
            return
        for part in gripper.parts:
            handle = self._gripper_parts.get(part.name)
            if handle is None:
                self._gripper_parts[part.name] = self.scene.add_mesh_simple(
                    f"/segment/gripper/{part.name}",
                    part.vertices,
                    part.faces,
                    color=part.colour[:3],
                    cast_shadow=False,
                    receive_shadow=False,
                )
            else:
                handle.faces = part.faces.astype(np.uint32)
                handle.vertices = part.vertices.astype(np.float32)
        self._gripper = gripper

    # -- cables and load ----------------------------------------------------------------
    def _line(
        self,
        name: str,
        polyline: np.ndarray,
        rgb: tuple[int, int, int],
        thickness: float,
        visible: bool,
    ) -> None:
        segments = _segments(polyline)
        handle = self._lines.get(name)
        if handle is not None and handle.points.shape != segments.shape:
            handle.remove()
            handle = None
        if handle is None:
            handle = self.scene.add_line_segments(name, segments, rgb, thickness=thickness)
            self._lines[name] = handle
        else:
            handle.points = segments
            if handle.thickness != thickness:
                handle.thickness = thickness
        if handle.visible != visible:
            handle.visible = visible

    def _push_load(self, frame: SceneFrame) -> None:
        length = frame.load_n * LOAD_MM_PER_N
        if length <= 0.0:
            if self._load is not None:
                self._load.visible = False
            return
        start = frame.jaw - np.array([0.0, length, 0.0])
        points = np.array([[start, frame.jaw]], dtype=np.float32)
        if self._load is None:
            radius = 0.08
            self._load = self.scene.add_arrows(
                "/segment/load",
                points,
                LOAD_RGB,
                shaft_radius=radius,
                head_radius=2.5 * radius,
                head_length=6.0 * radius,
            )
        else:
            self._load.points = points
            self._load.visible = True

    def _push_grid(self, framing: Framing) -> None:
        """A millimetre grid behind the bending plane, sized to the reachable region."""
        size = float(np.ceil(framing.reach_mm / 10.0) * 10.0 + 10.0)
        centre = (framing.look_at[0], GRID_OFFSET_MM, framing.look_at[2])
        if self._grid is not None:
            self._grid.remove()
        self._grid = self.scene.add_grid(
            "/grid",
            width=size,
            height=size,
            plane="xz",
            cell_size=1.0,
            section_size=10.0,
            position=centre,
            cell_color=(222, 222, 228),
            section_color=(170, 170, 180),
            shadow_opacity=0.0,
        )

    def _frame_camera(self, framing: Framing) -> None:
        self._framing = framing
        camera = self.camera
        camera.up_direction = (0.0, 0.0, 1.0)
        camera.position = framing.position
        camera.look_at = framing.look_at
