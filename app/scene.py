"""The 3D scene of one browser tab: bent segment, cables, gripper, load arrow, ghost, grid.

`prepare` turns a solved state into plain arrays (worker thread, no viser calls);
`SceneView.push` sends them to the client. Must not solve or validate designs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser

from solvers.bending import State, bending_cable_points, jaw_point
from solvers.design import Design

BENDING_CABLE_RGB = (40, 90, 220)
GRIPPER_CABLE_RGB = (230, 140, 20)
WALL_RGB = (70, 70, 80)
GHOST_RGB = (170, 170, 175)
LOAD_RGB = (200, 30, 160)
LOAD_MM_PER_N = 2.0
"""Length of the transverse-load arrow per newton of tip force, mm/N."""


@dataclass(frozen=True)
class Framing:
    """Where the camera looks for a design (independent of the tensions)."""

    look_at: tuple[float, float, float]
    """mm, centre of the region the segment can sweep."""
    position: tuple[float, float, float]
    """mm, camera position."""


@dataclass(frozen=True)
class SceneFrame:
    """Everything the scene shows for one state, as arrays in mm (segment frame)."""

    geometry_key: tuple[Any, ...]
    """Design.geometry_key() of the state's design (mesh rebuild when it changes)."""
    walls: np.ndarray
    """(2, K, 3) bent outer-wall lines on the -x and +x sides (x-z plane)."""
    centreline: np.ndarray
    """(K, 3) bent tube axis."""
    ghost: np.ndarray
    """(2, 2, 3) straight as-cut outer-wall lines."""
    bending_cable: np.ndarray
    """(K, 3) bending-cable polyline."""
    gripper_cable: np.ndarray | None
    """(K, 3) gripper-cable polyline incl. the wrap, or None when unloaded."""
    tip_frame: np.ndarray
    """4x4 transform of the segment tip."""
    jaw: np.ndarray
    """(3,) jaw contact point."""
    load_n: float
    """Transverse tip force (N, along +y)."""
    framing: Framing
    """Camera framing for this design."""
    cable_thickness_mm: float
    """Drawn cable diameter, mm."""


def framing_for(design: Design) -> Framing:
    """Camera framing covering the straight segment plus gripper and its bent sweep."""
    length = design.notches.segment_length + design.gripper.length
    centre = (0.3 * length, 0.0, 0.55 * length)
    distance = 1.9 * length + 4.0 * design.tube.outer_diameter
    position = (centre[0] + 0.25 * distance, centre[1] - distance, centre[2] + 0.2 * distance)
    return Framing(look_at=centre, position=position)


def _axis_samples(design: Design, per_mm: float = 8.0) -> np.ndarray:
    """Straight z stations (mm) along the segment, dense enough to show each notch."""
    n = design.notches
    stations = [np.linspace(0.0, n.segment_length, max(2, int(n.segment_length * per_mm)))]
    for start, width in zip(n.notch_starts, n.widths, strict=True):
        stations.append(np.linspace(start, start + width, 5))
    return np.unique(np.concatenate(stations))


def prepare(state: State) -> SceneFrame:
    """Arrays for the scene of `state` (pure numpy; safe on the worker thread)."""
    design = state.design
    chain = state.chain
    z = _axis_samples(design)
    r_o = design.tube.outer_radius
    zeros = np.zeros_like(z)
    walls = np.stack(
        [chain.map_points(np.column_stack([zeros + sign * r_o, zeros, z])) for sign in (-1, 1)]
    )
    centreline = chain.map_points(np.column_stack([zeros, zeros, z]))
    length = design.notches.segment_length
    ghost = np.array([[[s * r_o, 0.0, 0.0], [s * r_o, 0.0, length]] for s in (-1, 1)])
    jaw_xz = jaw_point(chain, design.gripper.length)
    gripper = state.gripper_path.points() if state.gripper_path is not None else None
    return SceneFrame(
        geometry_key=design.geometry_key(),
        walls=walls,
        centreline=centreline,
        ghost=ghost,
        bending_cable=bending_cable_points(state),
        gripper_cable=gripper,
        tip_frame=chain.tip_frame(),
        jaw=np.array([jaw_xz[0], 0.0, jaw_xz[1]]),
        load_n=design.load.transverse_tip_force,
        framing=framing_for(design),
        cable_thickness_mm=design.cables.cable_diameter,
    )


def _segments(polyline: np.ndarray) -> np.ndarray:
    """(K, 3) polyline -> (K-1, 2, 3) line segments."""
    return np.stack([polyline[:-1], polyline[1:]], axis=1).astype(np.float32)


def _rotation_wxyz(matrix: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) of a 3x3 rotation."""
    return viser.transforms.SO3.from_matrix(matrix[:3, :3]).wxyz


class SceneView:
    """The scene nodes of one client; `push` must run inside the client's atomic()."""

    def __init__(self, scene: viser.SceneApi, camera: Any) -> None:
        self.scene = scene
        self.camera = camera
        self._framing: Framing | None = None
        self._gripper_cable: Any = None
        self._load: Any = None
        self.scene.add_grid(
            "/grid",
            width=60.0,
            height=60.0,
            plane="xz",
            cell_size=1.0,
            section_size=10.0,
            position=(10.0, 6.0, 10.0),
            cell_color=(215, 215, 220),
            section_color=(160, 160, 170),
        )

    def push(self, frame: SceneFrame, *, show_ghost: bool, show_cables: bool) -> None:
        """Send a frame: wall lines, cables, load arrow, ghost; re-frame on a new design size."""
        scene = self.scene
        for side, line in zip(("minus_x", "plus_x"), frame.walls, strict=True):
            scene.add_line_segments(
                f"/segment/wall_{side}", _segments(line), WALL_RGB, thickness=0.08
            )
        scene.add_line_segments(
            "/segment/centreline", _segments(frame.centreline), (120, 120, 130), thickness=0.03
        )
        ghost = scene.add_line_segments(
            "/segment/ghost", frame.ghost.astype(np.float32), GHOST_RGB, thickness=0.05
        )
        ghost.visible = show_ghost
        thickness = max(frame.cable_thickness_mm, 0.05)
        bending = scene.add_line_segments(
            "/segment/bending_cable",
            _segments(frame.bending_cable),
            BENDING_CABLE_RGB,
            thickness=thickness,
        )
        bending.visible = show_cables
        if frame.gripper_cable is not None:
            gripper = scene.add_line_segments(
                "/segment/gripper_cable",
                _segments(frame.gripper_cable),
                GRIPPER_CABLE_RGB,
                thickness=thickness,
            )
            gripper.visible = show_cables
            self._gripper_cable = gripper
        elif self._gripper_cable is not None:
            self._gripper_cable.remove()
            self._gripper_cable = None
        self._push_load(frame)
        if frame.framing != self._framing:
            self._frame_camera(frame.framing)

    def _push_load(self, frame: SceneFrame) -> None:
        length = frame.load_n * LOAD_MM_PER_N
        if length <= 0.0:
            if self._load is not None:
                self._load.visible = False
            return
        start = frame.jaw - np.array([0.0, length, 0.0])
        points = np.array([[start, frame.jaw]], dtype=np.float32)
        radius = max(0.04, 0.02 * math.sqrt(length))
        self._load = self.scene.add_arrows(
            "/segment/load",
            points,
            LOAD_RGB,
            shaft_radius=radius,
            head_radius=2.5 * radius,
            head_length=6.0 * radius,
        )

    def _frame_camera(self, framing: Framing) -> None:
        self._framing = framing
        camera = self.camera
        camera.up_direction = (0.0, 0.0, 1.0)
        camera.position = framing.position
        camera.look_at = framing.look_at
