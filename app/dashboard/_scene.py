"""The 3D scene of one browser tab: the bent tube coloured in notch bands, gripper, cables,
load arrow, straight outline, a subdued millimetre floor grid, the FE skin, the baseline
ghost and the camera. The FE skin and the baseline ghost stand beside the tube on the -x
side (the segment bends towards +x), never over it, so nothing tints the tube's colours.

`colouring` picks each scene part's colour for a colour mode (the governing criterion by
default; geometry.colours holds the scales); `prepare` turns a solved state into arrays on
the worker thread (no viser calls); `SceneView.push` sends them, reusing nodes so a tension
change only sends bent vertices and recolours. `framing_for` fits the camera to the region
the segment can sweep, in the free part of the view beside the control panel. Must not
solve or validate designs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import viser
from notchtube.app.dashboard._sections import (
    RING_GROUPS,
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
from notchtube.geometry.colours import (
    NEUTRAL,
    ColourScale,
    GoverningField,
    band_colours,
    governing_field,
    governing_scale,
)
from notchtube.solvers.bending import State, bending_cable_points, jaw_point, segment_model
from notchtube.solvers.chain import Chain
from notchtube.solvers.design import Design

if TYPE_CHECKING:
    from notchtube.app.dashboard._baseline import BaselineGhost

BENDING_CABLE_RGB = (40, 90, 220)
GRIPPER_CABLE_RGB = (230, 140, 20)
GHOST_RGB = (150, 150, 160)
RING_RGB = tuple(int(c) for c in NEUTRAL)
"""Rigid base and tip in the scalar colour modes (geometry.colours.NEUTRAL)."""
PHANTOM_SEGMENTS = 48
"""Segments of each end circle of the straight tube's phantom outline."""
PHANTOM_THICKNESS_PX = 1.5
"""Line width of the phantom outline, screen pixels."""
LOAD_RGB = (25, 25, 25)
"""Near-black: no colour scale uses it, so the load arrow never reads as a verdict."""
LOAD_ARROW_FRACTION = 0.3
"""Length of the transverse-load arrow as a fraction of the segment-plus-gripper length
(the label gives the force; any force > 0 draws the same arrow)."""
GRID_CELL_RGB = (236, 236, 240)
GRID_SECTION_RGB = (205, 205, 214)
"""Subdued floor grid: 1 mm cells, 10 mm sections."""
CAMERA_AZIMUTH_DEG = -35.0
"""The camera turns this far about z from the -y view (negative: towards -x), so the
transverse load (along y) shows as an arrow, not a dot."""
CAMERA_ELEVATION_DEG = 18.0
"""Camera height above the bending plane's horizon."""
CAMERA_FOV_DEG = 40.0
"""Vertical field of view set on the client camera."""
VIEW_ASPECT = 1280.0 / 800.0
"""Assumed canvas aspect (the 1280 x 800 window the dashboard is laid out for)."""
PANEL_FRACTION = 400.0 / 1280.0
"""Share of the canvas width covered by viser's control panel (right side, "large")."""
LEGEND_FRACTION = 100.0 / 800.0
"""Share of the canvas height the legend overlay's strip covers at the top of the view."""
LEGEND_FEA_FRACTION = 180.0 / 800.0
"""The same with the FE skin's legend row below it."""
FRAME_FILL = 0.9
"""Fraction of the free view (height, or width beside the panel) the sweep fills."""
SWEEP_POSES = 5
"""Poses from the unloaded to the fully closed segment that the framing covers."""
GRIPPER_CABLE_POINTS = 96
"""The gripper-cable polyline is resampled to this many points (fixed node size)."""
FEA_SKIN_NODE = "/fea/skin"
"""Scene node of the FE skin ("Verify with FEA")."""
FEA_LABEL_NODE = "/fea/label"
"""Scene label naming the FE skin and what colours it."""
FEA_SKIN_GAP_OD = 1.5
"""The FE skin stands this many outer diameters left (-x) of the straight segment, on the
side the segment never bends to, so it never overlaps the tube."""
FEA_SKIN_LABEL = "FE skin: von Mises utilisation σ_vm / (σ_y / SF), transverse load"
"""What the FE skin shows (its scene label and overlay legend)."""


def scene_note(design: Design) -> str:
    """What the non-tube scene elements mean (shown with the colour legend)."""
    force = design.load.transverse_tip_force
    load = (
        f"Black arrow: the {force:g} N transverse tip load at the jaw contact point (along +y)."
        if force > 0.0
        else "No transverse tip load (load.transverse_tip_force = 0)."
    )
    return (
        f"{load} Blue line: bending cable; orange: gripper cable. Floor grid: 1 mm cells, "
        "10 mm sections. Grey outline: the straight tube."
    )


@dataclass(frozen=True)
class Framing:
    """Where the camera looks for a design (independent of the tensions)."""

    look_at: tuple[float, float, float]
    """mm, the point the camera turns about (right of the sweep's centre by the panel's
    share, so the segment sits in the middle of the free view)."""
    position: tuple[float, float, float]
    """mm, camera position."""
    reach_mm: float
    """mm, straight length of segment plus gripper (the sweep radius)."""
    low: tuple[float, float, float]
    """mm, lowest corner of the box the segment sweeps (gripper included)."""
    high: tuple[float, float, float]
    """mm, highest corner of that box."""
    fov_deg: float = CAMERA_FOV_DEG
    """Vertical field of view, degrees."""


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
    """mm, node position (`fea_skin_position`): left (-x) of the straight segment."""
    peak_utilisation: float
    """Largest vertex utilisation (dimensionless)."""
    scale: ColourScale | None = None
    """The colour scale of `rgba` (its legend goes beside the view's)."""


def fea_skin(
    design: Design, vertices: np.ndarray, triangles: np.ndarray, von_mises: np.ndarray
) -> FeaSkin:
    """Colour an FE skin (mm, MPa) by utilisation σ_vm / (σ_y / SF) and place it beside
    the tube (`fea_skin_position`; no viser calls)."""
    utilisation = np.asarray(von_mises, dtype=float) / design.allowable_stress
    points = np.asarray(vertices, dtype=np.float32)
    return FeaSkin(
        vertices=points,
        triangles=np.asarray(triangles, dtype=np.uint32),
        rgba=scalar_colours(utilisation, utilisation_scale(design)),
        position=fea_skin_position(design, points),
        peak_utilisation=float(np.nanmax(utilisation)) if utilisation.size else 0.0,
        scale=utilisation_scale(design),
    )


def fea_skin_position(design: Design, vertices: np.ndarray) -> tuple[float, float, float]:
    """mm, where the FE skin (vertices in the tube frame, mm) stands: its largest x
    FEA_SKIN_GAP_OD outer diameters left (-x) of the straight tube's wall, on the side
    the segment never bends to, level with the base. The camera re-frames to include it
    (`SceneView.show_fea_skin`)."""
    od = design.tube.outer_diameter
    right = float(np.max(vertices[:, 0])) if len(vertices) else 0.5 * od
    return (-0.5 * od - FEA_SKIN_GAP_OD * od - right, 0.0, 0.0)


@dataclass(frozen=True, eq=False)
class Colouring:
    """One colour per scene part of a layout (`_sections.LAYOUTS`) and what they mean."""

    layout: str
    """"bands" (scalar modes: N notch bands, then the rigid base and tip) or "pieces"
    (sections mode: N notches, then RING_GROUPS ring groups)."""
    rgb: np.ndarray
    """(parts, 3) uint8, in the layout's part order."""
    legend: Legend
    """PNG legend (geometry.colours)."""
    text: str
    """What the colours mean in this view (long form, for the panel)."""
    title: str
    """One line naming what is coloured (the overlay's heading)."""
    caption: str
    """One line about this pose: which criterion governs where, the worst notch."""
    governing: GoverningField | None = None
    """Both criteria per notch at this pose (every scalar mode computes it)."""


def colouring(state: State, mode: str, utilisation: np.ndarray) -> Colouring:
    """Part colours for a colour mode: "governing" (the worse of the knocked-down stress
    utilisation and the strain / recoverable strain per notch), "utilisation" (stress at
    this pose, as the model computes it), "strain" (peak bending strain) or "sections".
    In the scalar modes each notch band (the notch and its neighbouring ring halves) has
    its notch's colour; the rigid base and tip are neutral."""
    design = state.design
    count = len(state.angles)
    if mode == "sections":
        sections = _legend(None)
        rgb = piece_colours(np.arange(2 * count + 1))[:, :3]
        groups = rgb[0 : 2 * RING_GROUPS : 2]
        return Colouring(
            "pieces",
            np.vstack([rgb[1::2], groups]),
            sections,
            sections.text,
            "Sections: rings grey, notches blue / orange",
            f"{count} notches",
        )
    field = governing_field(design, utilisation, state.strains)
    scale: ColourScale
    if mode == "governing":
        scale, values = governing_scale(design), field.value
        title = "Governing criterion at this pose: worse of stress and strain, % of its limit"
        worst = int(np.argmax(values))
        which = "strain" if field.strain_governs[worst] else "stress"
        caption = (
            f"{field.caption()}. Worst at this pose: notch {worst + 1}, {which} "
            f"{100 * values[worst]:.0f} %"
        )
        what = (
            "Each notch band (the notch and the halves of its neighbouring rings) is drawn "
            "in the colour of its worse criterion at this pose: the stress utilisation under "
            f"the transverse load x {field.knock_down:.3g} model knock-down (as the check "
            "judges it), or the bending strain / recoverable strain."
        )
    elif mode == "utilisation":
        scale, values = utilisation_scale(design), np.asarray(utilisation, dtype=float)
        title = "Stress utilisation at this pose (model value, no knock-down)"
        worst = int(np.argmax(values))
        caption = f"Worst at this pose: notch {worst + 1}, utilisation {values[worst]:.2f}"
        what = "Each notch band is drawn in the colour of its largest utilisation at this pose."
    else:
        scale, values = strain_scale(design), np.asarray(state.strains, dtype=float)
        title = "|Bending strain| at this pose, %"
        worst = int(np.argmax(values))
        caption = f"Worst at this pose: notch {worst + 1}, strain {100 * values[worst]:.2f} %"
        what = "Each notch band is drawn in the colour of its largest bending strain."
    bands = scale.describe().replace(" Rings are rigid and show 0.", "")
    text = f"{bands}\n\n{what} Base and tip are rigid (no strain) and drawn light grey."
    return Colouring(
        "bands", band_colours(values, scale), _legend(scale), text, title, caption, field
    )


def sweep_points(design: Design) -> np.ndarray:
    """(P, 3) mm, outline points of the segment and gripper from the unloaded to the fully
    closed pose (SWEEP_POSES poses): what the camera must keep in view."""
    model = segment_model(design)
    radius = 0.5 * design.tube.outer_diameter
    reach = design.gripper.length
    starts = np.asarray(model.starts)
    z = np.concatenate([[0.0], starts, starts + model.widths, [model.length]])
    out = []
    for t in np.linspace(0.0, 1.0, SWEEP_POSES):
        chain = Chain.from_design(design, model.rest + t * (model.closure - model.rest))
        for x in (-radius, radius):
            out.append(chain.map_points(np.column_stack([np.full_like(z, x), 0 * z, z])))
        jaw = jaw_point(chain, reach)
        out.append(np.array([[jaw[0] + dx, 0.0, jaw[1] + dz] for dx in (-radius, radius)
                             for dz in (-radius, radius)]))  # fmt: skip
    points = np.vstack(out)
    side = np.array([0.0, radius, 0.0])
    return np.vstack([points - side, points + side])


def camera_axes(azimuth_deg: float, elevation_deg: float) -> tuple[np.ndarray, ...]:
    """(towards the camera, screen right, screen up) unit vectors for a camera turned
    `azimuth_deg` about z from the -y view and raised `elevation_deg`."""
    a, e = np.radians(azimuth_deg), np.radians(elevation_deg)
    back = np.array([np.sin(a) * np.cos(e), -np.cos(a) * np.cos(e), np.sin(e)])
    right = np.cross(-back, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    return back, right, np.cross(right, -back)


def frame_points(
    points: np.ndarray, reach_mm: float, top_fraction: float = LEGEND_FRACTION
) -> Framing:
    """Camera framing that fits `points` (mm) into FRAME_FILL of the free view, centred
    there: the canvas left of the control panel (PANEL_FRACTION of the width) and below
    the legend overlay's strip (`top_fraction` of the height)."""
    back, right, up = camera_axes(CAMERA_AZIMUTH_DEG, CAMERA_ELEVATION_DEG)
    low, high = points.min(axis=0), points.max(axis=0)
    centre = 0.5 * (low + high)
    rel = points - centre
    u, v, w = rel @ right, rel @ up, rel @ back
    half_height = np.tan(0.5 * np.radians(CAMERA_FOV_DEG))
    half_width = half_height * VIEW_ASPECT
    free_u, free_v = 1.0 - PANEL_FRACTION, 1.0 - top_fraction  # shares of width and height
    u0, v0 = 0.5 * (u.max() + u.min()), 0.5 * (v.max() + v.min())
    # each point must fit with its own depth (perspective): distance along the view axis
    need_u = np.abs(u - u0) / (FRAME_FILL * free_u * half_width) + w
    need_v = np.abs(v - v0) / (FRAME_FILL * free_v * half_height) + w
    distance = float(max(need_u.max(), need_v.max()))
    target = centre + u0 * right + v0 * up
    # aim right of and above the target, so the target shows at the free view's centre
    aim = target + distance * (
        PANEL_FRACTION * half_width * right + top_fraction * half_height * up
    )
    position = aim + distance * back
    return Framing(
        look_at=tuple(float(c) for c in aim),
        position=tuple(float(c) for c in position),
        reach_mm=reach_mm,
        low=tuple(float(c) for c in low),
        high=tuple(float(c) for c in high),
    )


_FRAMINGS: BuildCache[Framing] = BuildCache(16)


def framing_for(design: Design) -> Framing:
    """Camera framing of the region the segment and gripper can sweep (unloaded to fully
    closed), seen obliquely from -y and above, centred in the free view; cached per
    design without its tensions (a tension change never moves the camera)."""

    def build() -> Framing:
        reach = design.notches.segment_length + design.gripper.length
        return frame_points(sweep_points(design), reach)

    return _FRAMINGS.get(design.mechanics_key(), build)


_LEGENDS: BuildCache[Legend] = BuildCache(16)


def _legend(scale: Any) -> Legend:
    return _LEGENDS.get(("legend", scale), lambda: legend(scale))


def phantom_outline(vertices: np.ndarray) -> np.ndarray:
    """(N, 2, 3) mm line segments outlining the straight tube whose mesh has `vertices`
    (segment frame, axis along z): four generators at 0°, 90°, 180° and 270° of the outer
    radius and a circle at either end, as a phantom line in a drawing."""
    radius = float(np.hypot(vertices[:, 0], vertices[:, 1]).max())
    z0, z1 = float(vertices[:, 2].min()), float(vertices[:, 2].max())
    angles = np.linspace(0.0, 2.0 * np.pi, PHANTOM_SEGMENTS + 1)
    ring = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
    out = []
    for z in (z0, z1):
        points = np.column_stack([ring, np.full(len(ring), z)])
        out.append(np.stack([points[:-1], points[1:]], axis=1))
    quarter = ring[: PHANTOM_SEGMENTS : PHANTOM_SEGMENTS // 4]
    out.append(
        np.stack(
            [
                np.column_stack([quarter, np.full(4, z0)]),
                np.column_stack([quarter, np.full(4, z1)]),
            ],
            axis=1,
        )
    )
    return np.concatenate(out).astype(np.float32)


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
    split = cached_split(mesh, colour.layout)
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


class FeaLegend(Protocol):
    """Where the scene reports the FE skin it shows (the overlay legend)."""

    def show_fea(self, skin: FeaSkin | None, legend: Legend | None) -> None:
        """Show the FE skin's legend (None: no skin shown)."""


class SceneView:
    """The scene nodes of one client; `push` must run inside the client's atomic()."""

    def __init__(
        self, scene: viser.SceneApi, camera: Any, fea_legend: FeaLegend | None = None
    ) -> None:
        self.scene = scene
        self.camera = camera
        self.fea_legend = fea_legend
        self._framing: Framing | None = None
        """Framing of the design's sweep (last pushed frame)."""
        self.camera_framing: Framing | None = None
        """Framing the camera was last set to (the sweep, plus the FE skin when shown)."""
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
        self._load_label: Any = None
        self._fea: Any = None
        self._fea_label: Any = None
        self._fea_box: np.ndarray | None = None
        """(2, 3) mm, the FE skin's world bounding box (low, high) while shown."""
        self._baseline: BaselineGhost | None = None
        self._baseline_node: Any = None
        self._baseline_label: Any = None
        self.baseline_box: np.ndarray | None = None
        """(2, 3) mm, the baseline ghost's world bounding box (low, high) while shown."""
        # Software WebGL (2 cores) pays per pixel for environment lighting, shadow maps,
        # extra lights and the shader grid: one ambient and one key light, no shadows,
        # and a grid only where the segment can reach (measured ~5x cheaper per frame).
        scene.configure_environment_map(None)
        scene.configure_default_lights(enabled=False, cast_shadow=False)
        scene.add_light_ambient("/lights/ambient", intensity=1.1)
        scene.add_light_directional("/lights/key", intensity=1.5, position=(-25.0, -40.0, 40.0))
        self._grid: Any = None

    @property
    def notch_nodes(self) -> int:
        """Number of notch (or notch band) nodes in the scene (N once a frame is pushed)."""
        return sum(
            name.startswith(("/segment/tube/notch_", "/segment/tube/band_")) for name in self._tube
        )

    @property
    def fea_skin_shown(self) -> bool:
        """True while an FE skin node exists (visible or hidden)."""
        return self._fea is not None

    def show_fea_skin(self, skin: FeaSkin, visible: bool) -> None:
        """Replace the FE skin node by `skin` (a per-vertex-coloured trimesh) with its
        label and overlay legend, and widen the camera framing to include it."""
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
        top = np.asarray(skin.position) + np.array([0.0, 0.0, float(np.max(skin.vertices[:, 2]))])
        self._fea_label = self.scene.add_label(
            FEA_LABEL_NODE,
            f"FE skin, von Mises utilisation (peak {skin.peak_utilisation:.2f})",
            position=tuple(float(c) for c in top),
            anchor="bottom-left",
            visible=visible,
        )
        low = np.asarray(skin.vertices.min(axis=0), dtype=float) + skin.position
        high = np.asarray(skin.vertices.max(axis=0), dtype=float) + skin.position
        self._fea_box = np.array([low, high])
        self._place_baseline()  # left of the skin now
        self._frame_all()
        if self.fea_legend is not None:
            self.fea_legend.show_fea(skin, None if skin.scale is None else _legend(skin.scale))

    def set_fea_skin_visible(self, visible: bool) -> None:
        """Show or hide the FE skin and its label (no-op without one)."""
        if self._fea is not None and self._fea.visible != visible:
            self._fea.visible = visible
            self._fea_label.visible = visible

    def remove_fea_skin(self) -> None:
        """Remove the FE skin, its label and legend, and frame the segment alone again
        (no-op without one)."""
        if self._fea is None:
            return
        self._fea.remove()
        self._fea_label.remove()
        self._fea = self._fea_label = None
        self._fea_box = None
        self._place_baseline()
        self._frame_all()
        if self.fea_legend is not None:
            self.fea_legend.show_fea(None, None)

    # -- baseline ghost -------------------------------------------------------------------
    @property
    def baseline_shown(self) -> bool:
        """True while a baseline ghost node exists."""
        return self._baseline_node is not None

    def show_baseline(self, ghost: BaselineGhost) -> None:
        """Draw the pinned baseline's `ghost` (translucent, with a label) beside the tube,
        replacing an earlier one, and widen the camera framing to include it."""
        from notchtube.app.dashboard._baseline import (
            BASELINE_LABEL_NODE,
            BASELINE_NODE,
            BASELINE_OPACITY,
            BASELINE_RGB,
        )

        self.remove_baseline(reframe=False)
        self._baseline = ghost
        self._baseline_node = self.scene.add_mesh_simple(
            BASELINE_NODE,
            ghost.vertices,
            ghost.faces,
            color=BASELINE_RGB,
            opacity=BASELINE_OPACITY,
            cast_shadow=False,
            receive_shadow=False,
        )
        self._baseline_label = self.scene.add_label(
            BASELINE_LABEL_NODE, ghost.label, anchor="bottom-center"
        )
        self._place_baseline()
        self._frame_all()

    def remove_baseline(self, reframe: bool = True) -> None:
        """Remove the baseline ghost and its label (no-op without one); frame the rest."""
        if self._baseline_node is None:
            return
        self._baseline_node.remove()
        self._baseline_label.remove()
        self._baseline = self._baseline_node = self._baseline_label = None
        self.baseline_box = None
        if reframe:
            self._frame_all()

    def _free_left_x(self) -> float | None:
        """mm, the left-most x of what stands at the tube: its sweep (straight to fully
        closed) and the FE skin when shown; None before the first frame."""
        if self._framing is None:
            return None
        left = float(self._framing.low[0])
        if self._fea_box is not None:
            left = min(left, float(self._fea_box[0, 0]))
        return left

    def _place_baseline(self) -> None:
        """Move the ghost and its label beside what stands at the tube."""
        ghost, left = self._baseline, self._free_left_x()
        if ghost is None or left is None:
            return
        position = np.asarray(ghost.position(left), dtype=float)
        low = ghost.vertices.min(axis=0).astype(float) + position
        high = ghost.vertices.max(axis=0).astype(float) + position
        self.baseline_box = np.array([low, high])
        self._baseline_node.position = tuple(float(c) for c in position)
        top = (0.5 * (low[0] + high[0]), 0.0, float(high[2]))
        self._baseline_label.position = tuple(float(c) for c in top)

    def _frame_all(self) -> None:
        """Frame the sweep together with the FE skin and the baseline ghost when shown."""
        if self._framing is None:
            return
        boxes = [b for b in (self._fea_box, self.baseline_box) if b is not None]
        framing = self._framing
        if boxes:
            corners = np.concatenate([np.array([framing.low, framing.high]), *boxes])
            top = LEGEND_FEA_FRACTION if self._fea_box is not None else LEGEND_FRACTION
            framing = frame_points(corners, framing.reach_mm, top)
        if self.camera_framing != framing:
            self._frame_camera(framing)

    def push(self, frame: SceneFrame, *, show_ghost: bool, show_cables: bool) -> None:
        """Send a frame (node reuse: poses, vertices and colours are updated in place)."""
        reframe = frame.framing != self._framing
        if reframe:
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
        if reframe:
            self._framing = frame.framing
            self._place_baseline()
            self._frame_all()

    # -- tube ---------------------------------------------------------------------------
    def _push_tube(self, frame: SceneFrame) -> None:
        """One node per part of the frame's layout (notch bands and the rigid ends, or
        notches and ring groups), bent in place and coloured per part."""
        split, parts, rgb = frame.split, frame.bent.parts, frame.colouring.rgb
        rebuild = split is not self._split
        names = [f"/segment/tube/{name}" for name in split.names]
        if rebuild:
            for name in set(self._tube) - set(names):
                self._tube.pop(name).remove()
                self._tube_rgb.pop(name)
        for name, part, vertices, colour in zip(names, split.parts, parts, rgb, strict=True):
            self._mesh_node(name, vertices, part.faces, tuple(int(c) for c in colour), rebuild)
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
        """The straight tube as a phantom outline (lines, no surface): a translucent solid
        lay over the bent tube near the base and tinted its stress colours."""
        if self._ghost is None or mesh is not self._ghost_mesh:
            if self._ghost is not None:
                self._ghost.remove()
            self._ghost = self.scene.add_line_segments(
                "/segment/ghost",
                phantom_outline(mesh.vertices),
                GHOST_RGB,
                thickness=PHANTOM_THICKNESS_PX,
                thickness_units="screen",
                visible=visible,
            )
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
        """The transverse load as an arrow onto the jaw contact point along +y, with a
        label giving the force (hidden when there is no load)."""
        if frame.load_n <= 0.0:
            for handle in (self._load, self._load_label):
                if handle is not None and handle.visible:
                    handle.visible = False
            return
        length = LOAD_ARROW_FRACTION * frame.framing.reach_mm
        start = frame.jaw - np.array([0.0, length, 0.0])
        points = np.array([[start, frame.jaw]], dtype=np.float32)
        text = f"{frame.load_n:g} N transverse load"
        if self._load is None:
            radius = 0.012 * frame.framing.reach_mm
            self._load = self.scene.add_arrows(
                "/segment/load",
                points,
                LOAD_RGB,
                shaft_radius=radius,
                head_radius=2.5 * radius,
                head_length=6.0 * radius,
            )
            self._load_label = self.scene.add_label(
                "/segment/load_label", text, position=tuple(start), anchor="top-center"
            )
            return
        self._load.points = points
        self._load_label.position = tuple(float(c) for c in start)
        if self._load_label.text != text:
            self._load_label.text = text
        for handle in (self._load, self._load_label):
            if not handle.visible:
                handle.visible = True

    def _push_grid(self, framing: Framing) -> None:
        """A subdued millimetre floor grid under the region the segment can sweep."""
        low, high = np.asarray(framing.low), np.asarray(framing.high)
        width = float(np.ceil((high[0] - low[0]) / 10.0) * 10.0 + 10.0)
        depth = float(max(10.0, np.ceil(0.4 * width / 10.0) * 10.0))
        centre = (0.5 * (low[0] + high[0]), 0.0, min(float(low[2]), 0.0))
        if self._grid is not None:
            self._grid.remove()
        self._grid = self.scene.add_grid(
            "/grid",
            width=width,
            height=depth,
            plane="xy",
            cell_size=1.0,
            section_size=10.0,
            position=centre,
            cell_color=GRID_CELL_RGB,
            section_color=GRID_SECTION_RGB,
            shadow_opacity=0.0,
        )

    def _frame_camera(self, framing: Framing) -> None:
        self.camera_framing = framing
        camera = self.camera
        camera.up_direction = (0.0, 0.0, 1.0)
        camera.fov = float(np.radians(framing.fov_deg))
        camera.position = framing.position
        camera.look_at = framing.look_at
