"""A simple parametric mesh of the three-bar hybrid gripper, posed at a jaw angle (manifold3d).

Builds body, moving jaw, coupler and pull-rod in the gripper's own frame; must not solve forces.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import manifold3d as m3d
import numpy as np
from notchtube.geometry.cache import BuildCache
from notchtube.geometry.errors import GeometryError
from notchtube.solvers.design import Design, DesignError, Gripper
from notchtube.solvers.gripper import JAW_FLOOR, groove_geometry, linkage_pose

CIRCLE_SEGMENTS = 32
"""Polygon vertices of every pin, boss and body cylinder."""

PART_COLOURS = {
    "body": (176, 182, 190, 255),
    "moving_jaw": (214, 160, 60, 255),
    "coupler": (90, 110, 200, 255),
    "pull_rod": (120, 120, 120, 255),
}
"""RGBA of each part in the review mesh."""


@dataclass(frozen=True, eq=False)
class PartMesh:
    """One rigid part: a closed manifold triangle mesh, mm."""

    name: str
    """"body", "moving_jaw", "coupler" or "pull_rod"."""
    vertices: np.ndarray
    """(n, 3) float64 mm."""
    faces: np.ndarray
    """(m, 3) int64."""
    volume_mm3: float
    """Enclosed volume, mm^3."""

    @property
    def colour(self) -> tuple[int, int, int, int]:
        """RGBA of the part."""
        return PART_COLOURS[self.name]


@dataclass(frozen=True, eq=False)
class GripperMesh:
    """The gripper at one jaw angle in its own frame: z along the pull-rod axis, base at
    z = 0 (the segment tip), jaw contact point at z = gripper.length; jaws close in x-z,
    the fixed jaw's clamping face is the plane x = 0 and the moving jaw opens towards +x.
    Mount it with `mounted(chain.tip_frame())`."""

    parts: tuple[PartMesh, ...]
    """Body (with the fixed jaw, groove and pivot pin), moving jaw, coupler, pull-rod."""
    pivot: np.ndarray
    """(3,) mm, jaw pivot O."""
    tail_pin: np.ndarray
    """(3,) mm, pin C on the moving jaw's tail, a from O."""
    rod_pin: np.ndarray
    """(3,) mm, pin B on the pull-rod, b from C."""
    contact_point: np.ndarray
    """(3,) mm, jaw contact point, L_j from O on the fixed jaw's face."""
    jaw_angle_deg: float
    """psi, deg opening."""
    beta_deg: float
    """beta, deg between the coupler and the pull-rod axis."""
    groove_depth_mm: float
    """mm, depth of the V groove (0 when it does not fit the jaw and was left out)."""

    def part(self, name: str) -> PartMesh:
        """The part called `name`."""
        return next(p for p in self.parts if p.name == name)

    def mounted(self, frame: np.ndarray) -> GripperMesh:
        """The same gripper moved by the 4x4 transform `frame` (e.g. the tube's tip frame)."""
        rot, shift = np.asarray(frame)[:3, :3], np.asarray(frame)[:3, 3]

        def move(p: np.ndarray) -> np.ndarray:
            return p @ rot.T + shift

        return replace(
            self,
            parts=tuple(replace(p, vertices=move(p.vertices)) for p in self.parts),
            pivot=move(self.pivot),
            tail_pin=move(self.tail_pin),
            rod_pin=move(self.rod_pin),
            contact_point=move(self.contact_point),
        )


def gripper_mesh(design: Design, jaw_angle_deg: float | None = None) -> GripperMesh:
    """The gripper of `design` sized to its tube, at `jaw_angle_deg` (default
    ``gripper.jaw_angle``). Part shapes are cached; posing costs a few array transforms."""
    g = design.gripper
    psi = g.jaw_angle if jaw_angle_deg is None else float(jaw_angle_deg)
    try:
        pose = linkage_pose(g, psi)
    except DesignError as exc:
        raise GeometryError(f"gripper mesh: {exc}") from None
    shapes = _SHAPES.get(
        (design.tube.outer_radius, replace(g, jaw_angle=0.0, input_force=0.0)),
        lambda: _Shapes.build(design.tube.outer_radius, g),
    )
    gamma, beta = np.radians(float(pose.gamma_deg)), np.radians(float(pose.beta_deg))
    pivot = shapes.pivot
    tail = pivot + g.lever_arm * np.array([-np.sin(gamma), 0.0, -np.cos(gamma)])
    rod = pivot - np.array([0.0, 0.0, float(pose.slider_position_mm)])
    poses = {
        "body": np.eye(4),
        "moving_jaw": _about(pivot, np.radians(psi)),
        "coupler": _about(np.zeros(3), -beta, shift=rod),
        "pull_rod": _about(np.zeros(3), 0.0, shift=rod),
    }
    parts = tuple(
        replace(part, vertices=part.vertices @ poses[part.name][:3, :3].T + poses[part.name][:3, 3])
        for part in shapes.parts
    )
    return GripperMesh(
        parts=parts,
        pivot=pivot.copy(),
        tail_pin=tail,
        rod_pin=rod,
        contact_point=np.array([0.0, 0.0, g.length]),
        jaw_angle_deg=psi,
        beta_deg=float(pose.beta_deg),
        groove_depth_mm=shapes.groove_depth_mm,
    )


def _about(centre: np.ndarray, angle: float, shift: np.ndarray | None = None) -> np.ndarray:
    """4x4: rotate by `angle` (rad) about the y axis through `centre`, then add `shift`."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.eye(4)
    out[:3, :3] = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
    out[:3, 3] = centre - out[:3, :3] @ centre + (0.0 if shift is None else shift)
    return out


@dataclass(frozen=True, eq=False)
class _Shapes:
    """Part shapes in the home pose: jaw closed (psi = 0) with its pivot at `pivot`; the
    coupler from B = origin along +z (length b); the pull-rod ending at B = origin and
    reaching back to the base at closed jaw (at least two pin radii long)."""

    parts: tuple[PartMesh, ...]
    pivot: np.ndarray
    groove_depth_mm: float

    @classmethod
    def build(cls, outer_radius: float, g: Gripper) -> _Shapes:
        """Model every part with manifold3d primitives and booleans, then check it."""
        r = outer_radius
        z_o = g.length - g.jaw_length
        gap = 0.04 * r
        y_in, y_out = 0.45 * r, 0.85 * r
        jaw_half = y_in - gap
        r_pin, r_hub, r_boss, r_rod = 0.12 * r, 0.3 * r, 0.1 * r, 0.15 * r
        rod_home = z_o - float(linkage_pose(g, 0.0).slider_position_mm)
        # The sleeve stops short of the linkage, but is at least 0.1 r_o long (a pivot close
        # to the base leaves the linkage reaching into the tube, rod pin B below z = 0).
        z_sleeve = max(min(max(rod_home - 3 * r_boss, 0.1 * g.length), z_o - r_hub - gap), 0.1 * r)
        z_fixed = z_o + r_hub + gap

        cylinder_z = _cylinder_z(r, -1.0, g.length + r)
        sleeve = _box((-r, r), (-r, r), (0.0, z_sleeve)) - _cylinder_z(0.35 * r, -1.0, g.length)
        plates = [
            _box((-r, r), (lo, hi), (z_sleeve - gap, max(z_fixed + 0.3 * r, z_sleeve + r)))
            for lo, hi in ((y_in, y_out), (-y_out, -y_in))
        ]
        window = (z_sleeve + 0.15 * r, z_o - r_hub - gap)  # shows the linkage from the side
        if window[1] > window[0]:
            plates = [p - _box((-0.7 * r, 0.7 * r), (-r, r), window) for p in plates]
        pin = _cylinder_y(r_pin, y_out, (0.0, z_o))
        tip = g.length + 0.4 * r
        try:
            groove = groove_geometry(g)
            depth = groove.depth_mm
        except DesignError:
            depth = 0.0
        # The fixed jaw is thick enough to keep JAW_FLOOR r_o of material under the groove's
        # apex (validation keeps the groove within (1 - JAW_FLOOR) r_o of the face).
        jaw_thickness = min(max(0.5 * r, depth + JAW_FLOOR * r), r)
        slab = _box((-jaw_thickness, 0.0), (-y_out, y_out), (z_fixed, tip))
        rounded_end = _box((-r, r), (-y_out, y_out), (z_fixed - r, tip - y_out)) + _cylinder_x(
            y_out, (tip - y_out, 0.0), (-r, r)
        )
        spatula = slab ^ rounded_end
        body = m3d.Manifold.batch_boolean([sleeve, *plates, pin, spatula], m3d.OpType.Add)
        body = m3d.Manifold.batch_boolean([body, cylinder_z], m3d.OpType.Intersect)
        if depth > 0.0:
            body = body - _groove(depth, g.groove_half_angle, z_o + g.groove_position, y_out)

        gamma0 = np.radians(g.lever_angle)
        tail = np.array([-g.lever_arm * np.sin(gamma0), z_o - g.lever_arm * np.cos(gamma0)])
        hub = _cylinder_y(r_hub, jaw_half, (0.0, z_o))
        lever = m3d.Manifold.batch_hull([hub, _cylinder_y(r_boss, jaw_half, tuple(tail))])
        plate = _box((0.0, 0.4 * r), (-jaw_half, jaw_half), (z_o, g.length + 0.2 * r))
        jaw = m3d.Manifold.batch_boolean([lever, plate], m3d.OpType.Add)
        jaw = jaw - _cylinder_y(1.15 * r_pin, y_out, (0.0, z_o))

        coupler = m3d.Manifold.batch_hull(
            [
                _cylinder_y(r_boss, 0.2 * r, (0.0, 0.0)),
                _cylinder_y(r_boss, 0.2 * r, (0.0, g.coupler_length)),
            ]
        )
        pull_rod = m3d.Manifold.batch_boolean(
            [
                _cylinder_z(r_rod, -max(rod_home, 2 * r_boss), 0.0),
                _cylinder_y(r_boss, 0.25 * r, (0.0, 0.0)),
            ],
            m3d.OpType.Add,
        )
        parts = tuple(
            _checked(name, solid)
            for name, solid in (
                ("body", body),
                ("moving_jaw", jaw),
                ("coupler", coupler),
                ("pull_rod", pull_rod),
            )
        )
        return cls(parts=parts, pivot=np.array([0.0, 0.0, z_o]), groove_depth_mm=depth)


def _checked(name: str, solid: m3d.Manifold) -> PartMesh:
    """Mesh of one part; raises `GeometryError` unless it is one valid solid."""
    status = solid.status()
    if status != m3d.Error.NoError:
        raise GeometryError(f"gripper mesh: {name} failed in manifold3d ({status.name})")
    pieces = len(solid.decompose())
    if pieces != 1 or solid.volume() <= 0.0:
        raise GeometryError(f"gripper mesh: {name} is {pieces} pieces, expected one solid")
    mesh = solid.to_mesh64()
    vertices = np.array(mesh.vert_properties)[:, :3]
    faces = np.array(mesh.tri_verts).astype(np.int64)
    return PartMesh(name=name, vertices=vertices, faces=faces, volume_mm3=float(solid.volume()))


def _box(x: tuple[float, float], y: tuple[float, float], z: tuple[float, float]) -> m3d.Manifold:
    """Axis-aligned box over the given ranges, mm."""
    size = (x[1] - x[0], y[1] - y[0], z[1] - z[0])
    return m3d.Manifold.cube(size).translate((x[0], y[0], z[0]))


def _cylinder_z(radius: float, z0: float, z1: float) -> m3d.Manifold:
    """Cylinder on the z axis from z0 to z1, mm."""
    return m3d.Manifold.cylinder(z1 - z0, radius, radius, CIRCLE_SEGMENTS).translate((0, 0, z0))


def _cylinder_y(radius: float, half_length: float, xz: tuple[float, float]) -> m3d.Manifold:
    """Cylinder along y, |y| <= half_length, axis through (x, z) = `xz`, mm."""
    c = m3d.Manifold.cylinder(2 * half_length, radius, radius, CIRCLE_SEGMENTS, center=True)
    return c.rotate((90.0, 0.0, 0.0)).translate((xz[0], 0.0, xz[1]))


def _cylinder_x(radius: float, zy: tuple[float, float], x: tuple[float, float]) -> m3d.Manifold:
    """Cylinder along x from x[0] to x[1], axis through (z, y) = `zy`, mm."""
    c = m3d.Manifold.cylinder(x[1] - x[0], radius, radius, CIRCLE_SEGMENTS)
    return c.rotate((0.0, 90.0, 0.0)).translate((x[0], zy[1], zy[0]))


def _groove(depth: float, half_angle_deg: float, z: float, half_width: float) -> m3d.Manifold:
    """V prism along y with its apex `depth` below the face x = 0 at axial position z."""
    rise = 0.05 * depth
    spread = (depth + rise) * np.tan(np.radians(half_angle_deg))
    # Polygon in (x, z) -> CrossSection (u, v) = (z, x), extruded along y.
    profile = m3d.CrossSection([np.array([[z, -depth], [z + spread, rise], [z - spread, rise]])])
    prism = m3d.Manifold.extrude(profile, 2 * half_width + 2.0).translate((0, 0, -half_width - 1))
    # Extrusion runs along local z: map (u, v, w) = (z, x, y) -> (x, y, z).
    return prism.transform(
        np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    )


_SHAPES: BuildCache[_Shapes] = BuildCache(8)
