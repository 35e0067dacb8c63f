"""Exact notch angles on the friction branches (docs/model.md §5 without gripper tension or
in-plane tip load), vectorised over poses: the poses the stress sweep samples.
"""

from __future__ import annotations

import numpy as np
from notchtube.solvers.design import MAX_TENSION_N, Design
from notchtube.solvers.stress._segment import Segment, segment

POSES_PER_BRANCH = 48
"""Poses sampled on each friction branch, evenly spaced in the total angle Theta."""
FIRST_PASS_POSES = 24
"""Poses of the first pass (even in tension) that locate where Theta moves."""
BRANCHES = ("loading", "unloading")


def branch_angles(design: Design, tensions: np.ndarray, branch: str = "loading") -> np.ndarray:
    """(P, N) rad: notch angles on a friction branch for bending tensions (P,) in N, with
    no gripper tension and no in-plane tip load.

    Exact for that case: the cable moment does not depend on the shape, so notch j only
    sees T_in,j = F_b exp(-+mu sum_{k<j} |theta_k|) and the fixed point of docs/model.md §5 is
    solved notch by notch from the base (a tabulated inverse, vectorised over the poses).
    """
    if branch not in BRANCHES:
        raise ValueError(f"branch: {branch!r} must be one of {BRANCHES}")
    seg = segment(design)
    tensions = np.atleast_1d(np.asarray(tensions, dtype=float))
    tensions = np.clip(tensions, 0.0, 0.25 * seg.unloading_offset)
    unloading = np.full(tensions.shape, branch == "unloading")
    return poses(seg, tensions, unloading)


def poses(seg: Segment, tensions: np.ndarray, unloading: np.ndarray) -> np.ndarray:
    """(P, N) notch angles for tensions (P,) N, each row on its own branch."""
    mu = seg.design.cables.friction
    sign = np.where(unloading, mu, -mu)
    shift = np.where(unloading, seg.unloading_offset, 0.0)
    out = np.empty((len(tensions), seg.count))
    t_in = tensions.copy()
    for j in range(seg.count):
        theta = np.interp(t_in + shift, seg.tension_nodes[j], seg.angle_nodes[j])
        out[:, j] = theta
        t_in *= np.exp(sign * np.abs(theta))
    return out


def sample_poses(
    seg: Segment, names: tuple[str, ...], samples: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Branch index (P,), tensions (P,) N and angles (P, N) rad: `samples` poses per branch
    from F_b = 0 to the tension closing every notch, evenly spaced in Theta (a first pass
    even in tension locates where Theta moves; the second inverts Theta(F_b))."""
    first = FIRST_PASS_POSES
    top = np.array([min(seg.closing_tension[name], MAX_TENSION_N) for name in names])
    if not np.all(np.isfinite(top)):
        top = np.zeros(len(names))
    unloading = np.array([name == "unloading" for name in names])
    coarse = (top[:, None] * np.linspace(0.0, 1.0, first)).ravel()
    total = poses(seg, coarse, np.repeat(unloading, first)).sum(axis=1).reshape(len(names), -1)
    tensions = np.empty((len(names), samples))
    for b in range(len(names)):
        run = np.maximum.accumulate(total[b])
        keep = np.concatenate([[True], np.diff(run) > 0.0])
        grid = coarse.reshape(len(names), -1)[b]
        tensions[b] = np.interp(np.linspace(run[0], run[-1], samples), run[keep], grid[keep])
        tensions[b, 0], tensions[b, -1] = 0.0, top[b]
    flat_unloading = np.repeat(unloading, samples)
    branch = np.repeat(np.arange(len(names)), samples)
    return branch, tensions.ravel(), poses(seg, tensions.ravel(), flat_unloading)
