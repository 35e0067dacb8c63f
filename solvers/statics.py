"""Planar statics: the bending moment of in-plane forces about notch middles.

One sign convention for every caller (positive bends towards +x); no kinematics here.
"""

from __future__ import annotations

import numpy as np


def force_moment(point: np.ndarray, force: np.ndarray, mid: np.ndarray) -> np.ndarray:
    """(N,) N mm about every notch middle `mid` (N, 2) of one `force` (2,) N acting
    through `point` (2,) mm; (x, z) coordinates, positive bends towards +x."""
    return (mid[:, 0] - point[0]) * force[1] - (mid[:, 1] - point[1]) * force[0]


def load_moments(points: np.ndarray, forces: np.ndarray, mid: np.ndarray) -> np.ndarray:
    """(N,) N mm about every `mid` (N, 2) of the forces (K, 2) N at `points` (K, 2) mm,
    all taken as acting on the distal body of every notch (the caller filters)."""
    return sum(
        (force_moment(p, f, mid) for p, f in zip(points, forces, strict=True)),
        start=np.zeros(len(mid)),
    )
