"""The cut of one notch in the cross-section plane: cutter polygons, windows, material area,
and the stop tooth left standing in the contact-side window (`solvers.stop`).

Pure numpy plane geometry shared by the mesh build and the cut pattern; no mesh, no files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from notchtube.solvers.design import Design
from notchtube.solvers.sections import beam_half_angle, cut_offset, window_half_angle
from notchtube.solvers.stop import StopTooth, stop_teeth

_TANGENT_TOL = 1e-9
"""Relative (to r_o) band in which a parallel cut counts as tangent to the bore."""


@dataclass(frozen=True)
class NotchCut:
    """What one notch removes from the tube section (x, y), mm; z plays no part here.

    Frame (mechanics reference §1): bilateral cuts come from +-x and leave beams on +-y,
    a unilateral cut comes from +x and leaves the spine on -x. Polar angles are measured
    from +x towards +y.
    """

    pattern: str
    """"bilateral" or "unilateral"."""
    walls: str
    """"radial" (cut walls are planes through the tube axis) or "parallel" (planes x = const)."""
    outer_radius: float
    """r_o, mm."""
    inner_radius: float
    """r_i, mm."""
    depth: float
    """d (bilateral, per side) or g (unilateral, across the diameter), mm."""
    stop: StopTooth | None = None
    """The stop tooth standing in the +x window from the proximal face (None: plain)."""

    # -- the cut as seen on the outer surface -------------------------------------------
    @property
    def window_centres(self) -> tuple[float, ...]:
        """Polar angle of the centre of every window this notch cuts, rad."""
        return (0.0, math.pi) if self.pattern == "bilateral" else (0.0,)

    @property
    def window_half_angle(self) -> float:
        """Half the polar angle each window spans on the outer surface, rad."""
        return window_half_angle(self.outer_radius, self.depth, self.pattern, self.walls)

    @property
    def spine_angle(self) -> float:
        """Unilateral radial walls: polar angle phi the spine spans, rad (0 otherwise)."""
        if self.pattern != "unilateral" or self.walls != "radial":
            return 0.0
        return 2.0 * beam_half_angle(self.outer_radius, self.depth, self.pattern, self.walls)

    @property
    def _alpha(self) -> float:
        """Bilateral beam half-angle alpha, rad (solvers/sections.py)."""
        return beam_half_angle(self.outer_radius, self.depth, self.pattern, self.walls)

    # -- topology -----------------------------------------------------------------------
    @property
    def tangent_to_bore(self) -> bool:
        """A bilateral parallel cut whose wall just touches the bore (c = r_i): topology is
        decided by rounding, so both through and blind are accepted for it."""
        if self.pattern != "bilateral" or self.walls != "parallel":
            return False
        c = cut_offset(self.outer_radius, self.depth)
        return abs(c - self.inner_radius) <= _TANGENT_TOL * self.outer_radius

    @property
    def through(self) -> bool:
        """The cut reaches the bore (opens windows through the wall)."""
        if self.pattern == "bilateral" and self.walls == "parallel":
            return cut_offset(self.outer_radius, self.depth) < self.inner_radius
        return True  # radial walls always cross the wall; g > wall for unilateral cuts

    @property
    def through_windows(self) -> int:
        """Windows through the wall: 2 (bilateral), 1 (unilateral), 0 (blind flats)."""
        return len(self.window_centres) if self.through else 0

    # -- areas --------------------------------------------------------------------------
    @property
    def material_area(self) -> float:
        """Exact area of the remaining section (beams or spine), mm^2."""
        r_o, r_i, d = self.outer_radius, self.inner_radius, self.depth
        if self.pattern == "bilateral":
            if self.walls == "radial":
                return 2.0 * self._alpha * (r_o**2 - r_i**2)
            c = cut_offset(r_o, d)
            return 2.0 * (_strip_half(r_o, c) - _strip_half(r_i, min(c, r_i)))
        if self.walls == "radial":
            return 0.5 * self.spine_angle * (r_o**2 - r_i**2)
        offset = d - r_o
        return _segment_below(r_o, offset) - _segment_below(r_i, offset)

    @property
    def removed_area(self) -> float:
        """Area the cut removes from the annulus, mm^2."""
        return math.pi * (self.outer_radius**2 - self.inner_radius**2) - self.material_area

    def material_fraction(self, radius: float) -> float:
        """Fraction (0..1) of the circle of `radius` (mm, r_i..r_o) left as material."""
        r_o, d = self.outer_radius, self.depth
        if self.pattern == "bilateral":
            if self.walls == "radial":
                return 2.0 * self._alpha / math.pi
            return 2.0 * math.asin(min(1.0, cut_offset(r_o, d) / radius)) / math.pi
        if self.walls == "radial":
            return self.spine_angle / (2.0 * math.pi)
        return math.acos(max(-1.0, min(1.0, (d - r_o) / radius))) / math.pi

    @property
    def material_arcs(self) -> int:
        """Separate material arcs on a circle through the cut (beams: 2, spine: 1)."""
        return 2 if self.pattern == "bilateral" else 1

    # -- cutter -------------------------------------------------------------------------
    def cutter_polygons(self) -> list[np.ndarray]:
        """Counter-clockwise (k, 2) polygons (mm) whose union is the region the laser
        removes, reaching from inside the bore to well outside the tube."""
        r_o, r_i, d = self.outer_radius, self.inner_radius, self.depth
        far = 2.0 * r_o
        if self.walls == "parallel":
            x0 = cut_offset(r_o, d)
            box = np.array([[x0, -far], [far, -far], [far, far], [x0, far]])
            return [box, -box] if self.pattern == "bilateral" else [box]
        half = self.window_half_angle
        wedge = _wedge(half, 0.5 * r_i, far)
        return [wedge, -wedge] if self.pattern == "bilateral" else [wedge]

    def stop_polygon(self) -> np.ndarray:
        """Counter-clockwise (k, 2) polygon (mm) of the stop tooth's cross-section, reaching
        beyond the cutter radially (the tooth is this polygon within the annulus); it spans
        |phi| <= beta (radial walls) or |y| <= r_o sin(beta), x > 0 (parallel walls)."""
        if self.stop is None:
            raise ValueError("stop_polygon: this notch has no stop tooth")
        far = 2.5 * self.outer_radius
        if self.walls == "parallel":
            k = self.stop.half_width
            return np.array([[0.0, -k], [far, -k], [far, k], [0.0, k]])
        return _wedge(self.stop.half_angle, 0.25 * self.inner_radius, far)

    def in_stop(self, points: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """(n,) bool: which section points (n, 2+) mm lie in the stop tooth's angular span."""
        if self.stop is None:
            return np.zeros(len(points), dtype=bool)
        x, y = points[:, 0], points[:, 1]
        if self.walls == "parallel":
            return (x > 0.0) & (np.abs(y) <= self.stop.half_width + tol * self.outer_radius)
        return (x > 0.0) & (np.abs(np.arctan2(y, x)) <= self.stop.half_angle + tol)


def notch_cuts(design: Design) -> tuple[NotchCut, ...]:
    """The cut of every notch of `design`, base first, with its stop tooth (if any)."""
    n, t = design.notches, design.tube
    return tuple(
        NotchCut(n.pattern, n.walls, t.outer_radius, t.inner_radius, depth, stop)
        for depth, stop in zip(n.depths, stop_teeth(design), strict=True)
    )


def _wedge(half_angle: float, inner: float, outer: float) -> np.ndarray:
    """Polygon bounded by the two radial lines at +-half_angle, between radii `inner` and
    `outer` (the outer chords, at most 90 deg apart, stay beyond outer * cos 45 deg)."""
    out = np.linspace(-half_angle, half_angle, 5)
    inn = np.array([half_angle, 0.0, -half_angle])
    return np.concatenate(
        [
            outer * np.stack([np.cos(out), np.sin(out)], axis=1),
            inner * np.stack([np.cos(inn), np.sin(inn)], axis=1),
        ]
    )


def _strip_half(r: float, k: float) -> float:
    """Area of {|x| <= k, y > 0} in the disc of radius r (mechanics reference F_A), mm^2."""
    return k * math.sqrt(max(r * r - k * k, 0.0)) + r * r * math.asin(min(k / r, 1.0))


def _segment_below(r: float, offset: float) -> float:
    """Area of {x < -offset} in the disc of radius r, mm^2."""
    if offset >= r:
        return 0.0
    if offset <= -r:
        return math.pi * r * r
    phi = 2.0 * math.acos(offset / r)
    return 0.5 * r * r * (phi - math.sin(phi))
