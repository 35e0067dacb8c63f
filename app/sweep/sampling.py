"""Sweep points: the full grid, or a seeded Latin-hypercube sample (scipy.stats.qmc)."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
from notchtube.app.sweep.spec import Axis, SweepSpec, axis_value
from scipy.stats import qmc


def _clean(value: float) -> float:
    """A grid value without float noise (12 significant digits: 0.9 + 0.1 is 1.0)."""
    return float(f"{value:.12g}")


def grid_values(axis: Axis) -> list[Any]:
    """The grid values of one axis, in order (whole-number keys rounded)."""
    if axis.values is not None:
        return [axis_value(axis, v) for v in axis.values]
    assert axis.low is not None and axis.high is not None and axis.count is not None
    raw = np.linspace(axis.low, axis.high, axis.count)
    return [axis_value(axis, _clean(float(v))) for v in raw]


def grid_points(axes: tuple[Axis, ...] | list[Axis]) -> list[dict[str, Any]]:
    """Every combination of the axes' grid values; the last axis varies fastest."""
    columns = [grid_values(a) for a in axes]
    return [
        {a.key: v for a, v in zip(axes, combo, strict=True)}
        for combo in itertools.product(*columns)
    ]


def lhs_points(
    axes: tuple[Axis, ...] | list[Axis], samples: int, seed: int = 0
) -> list[dict[str, Any]]:
    """`samples` Latin-hypercube points (scipy.stats.qmc.LatinHypercube, seeded: the same
    spec gives the same points). A range axis is uniform on [min, max] (whole-number keys:
    each whole number of [min, max] equally likely); a values axis draws its values
    stratified, each equally likely."""
    unit = qmc.LatinHypercube(d=len(axes), rng=np.random.default_rng(seed)).random(samples)
    points: list[dict[str, Any]] = [{} for _ in range(samples)]
    for column, axis in enumerate(axes):
        u = unit[:, column]
        if axis.values is not None:
            n = len(axis.values)
            picks = [axis.values[min(int(x * n), n - 1)] for x in u]
            values = [axis_value(axis, v) for v in picks]
        elif axis.integer:
            assert axis.low is not None and axis.high is not None
            lo, hi = math.ceil(axis.low), math.floor(axis.high)
            values = [min(lo + int(x * (hi - lo + 1)), hi) for x in u]
        else:
            assert axis.low is not None and axis.high is not None
            values = [float(axis.low + x * (axis.high - axis.low)) for x in u]
        for point, value in zip(points, values, strict=True):
            point[axis.key] = value
    return points


def spec_points(spec: SweepSpec) -> list[dict[str, Any]]:
    """The points of a spec, in order (duplicates kept; the engine merges them by key)."""
    if spec.sampling == "lhs":
        return lhs_points(spec.axes, int(spec.samples or 0), spec.seed)
    return grid_points(spec.axes)
