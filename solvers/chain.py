"""Planar kinematic chain of a notched segment: rigid rings and constant-curvature notches.

Maps straight (as-cut) coordinates to the bent configuration, vectorised; no mechanics,
no mesh or UI imports. Frames live on the tube axis; notches bend about their neutral axis.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from notchtube.solvers.design import Design


def _chord(phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sin(phi)/phi (exact at 0) and exp(i phi): length factor and direction of the chord
    of an arc turning by 2 phi."""
    turn = np.exp(1j * phi)
    flat = phi == 0.0
    sinc = turn.imag / np.where(flat, 1.0, phi)
    sinc[flat] = 1.0
    return sinc, turn


def _sinc(phi: np.ndarray) -> np.ndarray:
    """sin(phi)/phi, exact at 0."""
    return _chord(np.asarray(phi, dtype=float))[0]


def _versinc(phi: np.ndarray) -> np.ndarray:
    """(1 - cos(phi))/phi, exact at 0."""
    half = 0.5 * phi
    return half * _sinc(half) ** 2


@dataclass(frozen=True)
class Chain:
    """Pieces along the segment: base, notch 1, ring 1, ..., notch N, tip (2N + 1 pieces).

    Every piece k starts at straight axial position `starts[k]` (mm), has straight length
    `lengths[k]` (mm), bends by `angles[k]` (rad, 0 for rings) about a line parallel to y
    at x = `neutral_x[k]` (mm from the tube axis). Bending is in the x-z plane towards +x.
    """

    starts: np.ndarray
    """(2N+1,) mm, straight z of each piece's proximal face."""
    lengths: np.ndarray
    """(2N+1,) mm, straight length of each piece."""
    angles: np.ndarray
    """(2N+1,) rad, bend of each piece (zero for rings)."""
    neutral_x: np.ndarray
    """(2N+1,) mm, x of the bending axis of each piece (zero for rings)."""
    headings: np.ndarray
    """(2N+1,) rad, rotation about y of each piece's proximal frame (cumulative angle)."""
    points: np.ndarray
    """(2N+1,) complex mm, each piece's proximal tube-axis point as z + i x, bent."""
    rotations: np.ndarray
    """(2N+1,) complex, exp(i heading): the unit axis direction as z + i x."""

    @functools.cached_property
    def origins(self) -> np.ndarray:
        """(2N+1, 2) mm, (x, z) of each piece's proximal tube-axis point, bent."""
        return np.column_stack((self.points.imag, self.points.real))

    @classmethod
    def build(
        cls,
        notch_starts: np.ndarray,
        widths: np.ndarray,
        notch_angles: np.ndarray,
        notch_neutral_x: np.ndarray,
        segment_length: float,
    ) -> Chain:
        """Chain from per-notch data (base first): straight start z (mm), width h (mm),
        angle theta (rad) and neutral-axis x (mm); the last piece ends at segment_length."""
        return ChainLayout.of(notch_starts, widths, notch_neutral_x, segment_length).chain(
            np.asarray(notch_angles, dtype=float)
        )

    @classmethod
    def from_design(cls, design: Design, angles_rad: np.ndarray) -> Chain:
        """Chain of a `solvers.design.Design` for the given notch angles (rad, base first)."""
        from notchtube.solvers.sections import section_for

        notches = design.notches
        neutral = np.array([section_for(design, d).neutral_x for d in notches.depths])
        return cls.build(
            np.array(notches.notch_starts),
            np.array(notches.widths),
            np.asarray(angles_rad, dtype=float),
            neutral,
            notches.segment_length,
        )

    # -- queries ------------------------------------------------------------------------
    @property
    def count(self) -> int:
        """Number of notches N."""
        return (len(self.lengths) - 1) // 2

    @property
    def total_length(self) -> float:
        """Straight length of the segment, mm."""
        return float(self.starts[-1] + self.lengths[-1])

    def piece_of(self, z: np.ndarray) -> np.ndarray:
        """Index of the piece holding each straight z (beyond the ends: first/last piece)."""
        k = np.searchsorted(self.starts, z, side="right") - 1
        return np.clip(k, 0, len(self.starts) - 1)

    def map_points(self, points: np.ndarray) -> np.ndarray:
        """(n, 3) straight coordinates (x, y, z) in mm -> (n, 3) bent coordinates in mm.

        Points beyond the segment tip (z > total length, e.g. the gripper) follow the tip
        piece rigidly; points below the base follow the base piece.
        """
        pts = np.asarray(points, dtype=float)
        k = self.piece_of(pts[:, 2])
        return self._map(k, pts[:, 0], pts[:, 1], pts[:, 2] - self.starts[k])

    def map_local(self, piece: np.ndarray, x: np.ndarray, z_local: np.ndarray) -> np.ndarray:
        """Bent (x, z) of points given by piece index, straight x and z within the piece."""
        out = self._map(np.asarray(piece), np.asarray(x, dtype=float), np.zeros_like(x), z_local)
        return out[:, [0, 2]]

    def _map(self, k: np.ndarray, x: np.ndarray, y: np.ndarray, zl: np.ndarray) -> np.ndarray:
        """Bent (x, y, z) of points in pieces `k` at straight x, y and z within the piece.

        Rigid pieces (and points beyond a piece) map straight; only points in bending
        pieces pay for the arc map. Trigonometry of the headings is per piece.
        """
        theta = self.angles[k]
        lx = np.array(x, dtype=float)
        lz = np.array(zl, dtype=float)
        bend = theta != 0.0
        if bend.any():
            kb = k[bend]
            length = self.lengths[kb]
            lx[bend], lz[bend] = _arc_offset(
                lx[bend], lz[bend] / length, length, theta[bend], self.neutral_x[kb]
            )
        c, s = self._heading_trig
        c, s = c[k], s[k]
        origins = self.origins[k]
        out = np.empty((len(k), 3))
        out[:, 0] = origins[:, 0] + c * lx + s * lz
        out[:, 1] = y
        out[:, 2] = origins[:, 1] - s * lx + c * lz
        return out

    @functools.cached_property
    def _heading_trig(self) -> tuple[np.ndarray, np.ndarray]:
        """cos and sin of every piece's heading."""
        return np.cos(self.headings), np.sin(self.headings)

    def heading_at(self, z: np.ndarray) -> np.ndarray:
        """Rotation about y (rad) of the cross-section at straight z."""
        z = np.asarray(z, dtype=float)
        k = self.piece_of(z)
        frac = np.clip(
            (z - self.starts[k]) / np.where(self.lengths[k] > 0, self.lengths[k], 1), 0, 1
        )
        return self.headings[k] + frac * self.angles[k]

    def frame_at(self, z: float) -> np.ndarray:
        """4x4 homogeneous transform of the cross-section frame at straight z (mm)."""
        origin = self.map_points(np.array([[0.0, 0.0, z]]))[0]
        phi = float(self.heading_at(np.array([z]))[0])
        c, s = np.cos(phi), np.sin(phi)
        frame = np.eye(4)
        frame[:3, :3] = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
        frame[:3, 3] = origin
        return frame

    def tip_frame(self) -> np.ndarray:
        """4x4 transform of the segment tip (distal face centre, z axis = tip tangent)."""
        return self._tip_frame.copy()

    @functools.cached_property
    def _tip_frame(self) -> np.ndarray:
        return self.frame_at(self.total_length)

    def tip_point(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, z) mm of the distal face centre and the unit tip tangent (x, z)."""
        rot = self.rotations[-1]
        tip = self.points[-1] + self.lengths[-1] * rot
        return np.array([tip.imag, tip.real]), np.array([rot.imag, rot.real])

    def notch_midpoints_complex(self) -> np.ndarray:
        """(N,) complex z + i x of each notch's neutral-axis midpoint."""
        theta = self.angles[1::2]
        sinc, turn = _chord(0.25 * theta)
        local = 1j * self.neutral_x[1::2] + 0.5 * self.lengths[1::2] * sinc * turn
        return self.points[1::2] + self.rotations[1::2] * local

    def notch_midpoints(self) -> tuple[np.ndarray, np.ndarray]:
        """(N, 2) bent (x, z) of each notch's neutral-axis midpoint and (N,) heading there."""
        mid = self.notch_midpoints_complex()
        return np.column_stack((mid.imag, mid.real)), self.headings[1::2] + 0.5 * self.angles[1::2]

    @property
    def bending_angle(self) -> float:
        """Total bending angle Theta = sum of notch angles, rad."""
        return float(np.sum(self.angles))


def _arc_offset(
    x: np.ndarray,
    frac: np.ndarray,
    length: np.ndarray,
    theta: np.ndarray,
    xn: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Local (x, z) of a point at straight offset x and fraction `frac` along a piece of
    straight length `length` bending by `theta` about the axis at x = xn.

    The neutral axis keeps its length; sections stay plane and normal to it.
    """
    phi = frac * theta
    arc = frac * length
    nx = xn + arc * _versinc(phi)
    nz = arc * _sinc(phi)
    r = x - xn
    lx = nx + r * np.cos(phi)
    lz = nz - r * np.sin(phi)
    return lx, lz


@dataclass(frozen=True)
class ChainLayout:
    """The angle-independent part of a chain (piece starts, lengths, neutral axes), so that
    `chain(theta)` does only the work that changes with the notch angles."""

    starts: np.ndarray
    """(2N+1,) mm, straight z of each piece's proximal face."""
    lengths: np.ndarray
    """(2N+1,) mm, straight length of each piece."""
    neutral_x: np.ndarray
    """(2N+1,) mm, bending-axis x of each piece (0 for rings)."""
    widths: np.ndarray
    """(N,) mm, notch widths."""
    notch_neutral_x: np.ndarray
    """(N,) mm, neutral-axis x of each notch."""
    steps: np.ndarray
    """(2N+1,) complex mm, straight steps (z + i x) of the rigid pieces; notches filled per pose."""

    @classmethod
    def of(
        cls,
        notch_starts: np.ndarray,
        widths: np.ndarray,
        notch_neutral_x: np.ndarray,
        segment_length: float,
    ) -> ChainLayout:
        """Layout from per-notch straight start z, width h and neutral-axis x (mm)."""
        widths = np.asarray(widths, dtype=float)
        xn = np.asarray(notch_neutral_x, dtype=float)
        pieces = 2 * len(widths) + 1
        starts = np.empty(pieces)
        starts[0] = 0.0
        starts[1::2] = notch_starts
        starts[2::2] = starts[1::2] + widths
        lengths = np.empty(pieces)
        lengths[:-1] = starts[1:] - starts[:-1]
        lengths[-1] = segment_length - starts[-1]
        nx = np.zeros(pieces)
        nx[1::2] = xn
        return cls(starts, lengths, nx, widths, xn, lengths.astype(complex))

    def chain(self, theta: np.ndarray) -> Chain:
        """The chain for notch angles theta (N,) rad, base first (one pose of `batch`)."""
        return self.batch(np.asarray(theta, dtype=float)[None, :]).chain(0)

    def batch(self, theta: np.ndarray) -> ChainBatch:
        """The chains of P poses at once, notch angles theta (P, N) rad, base first.

        Every piece's step in the plane is a complex number z + i x: rigid pieces move along
        their axis; a notch moves its tube-axis point along the chord of an arc of radius
        h/theta + x_n, i.e. (h + x_n theta) sinc(theta/2), at half the notch angle.
        """
        theta = np.asarray(theta, dtype=float)
        poses, pieces = len(theta), len(self.lengths)
        angles = np.zeros((poses, pieces))
        angles[:, 1::2] = theta
        headings = np.zeros((poses, pieces))
        np.cumsum(angles[:, :-1], axis=1, out=headings[:, 1:])
        sinc, turn = _chord(0.5 * theta)
        rotations = np.exp(1j * headings)
        steps = np.repeat(self.steps[None, :], poses, axis=0)
        steps[:, 1::2] = (self.widths + self.notch_neutral_x * theta) * sinc * turn
        steps *= rotations
        points = np.zeros((poses, pieces), dtype=complex)
        np.cumsum(steps[:, :-1], axis=1, out=points[:, 1:])
        return ChainBatch(self, angles, headings, points, rotations, steps)


@dataclass(frozen=True)
class ChainBatch:
    """The chains of P poses of one layout (arrays (P, 2N+1), pieces as in `Chain`), for
    work vectorised over poses x notches (solvers/stress)."""

    layout: ChainLayout
    angles: np.ndarray
    """(P, 2N+1) rad, bend of each piece (zero for rings)."""
    headings: np.ndarray
    """(P, 2N+1) rad, heading of each piece's proximal frame."""
    points: np.ndarray
    """(P, 2N+1) complex mm, each piece's proximal tube-axis point as z + i x."""
    rotations: np.ndarray
    """(P, 2N+1) complex, exp(i heading) of each piece's proximal frame."""
    steps: np.ndarray
    """(P, 2N+1) complex mm, tube-axis step across each piece (its chord for a notch)."""

    def __len__(self) -> int:
        return len(self.points)

    def chain(self, pose: int) -> Chain:
        """The `Chain` of one pose."""
        lay = self.layout
        return Chain(
            lay.starts,
            lay.lengths,
            self.angles[pose],
            lay.neutral_x,
            self.headings[pose],
            self.points[pose],
            self.rotations[pose],
        )

    def tip_points(self, beyond: float = 0.0) -> np.ndarray:
        """(P,) complex mm, the tube-axis point `beyond` mm past the distal face, along
        the tip tangent (0: the distal face centre)."""
        return self.points[:, -1] + (self.layout.lengths[-1] + beyond) * self.rotations[:, -1]

    def notch_axis_points(self, fraction: float) -> tuple[np.ndarray, np.ndarray]:
        """(P, N) complex: the tube-axis point at `fraction` (0 proximal face, 1 distal)
        along each notch, and the unit direction of the section there, exp(i heading)."""
        theta = self.angles[:, 1::2]
        lay = self.layout
        sinc, turn = _chord(0.5 * fraction * theta)
        local = fraction * lay.widths * sinc * turn + 1j * lay.notch_neutral_x * (1.0 - turn * turn)
        rot = self.rotations[:, 1::2]
        return self.points[:, 1::2] + rot * local, rot * turn * turn
