"""Timings of the geometry operations that must stay fast (for `notchtube bench`).

Measures wall time over repeated runs and reports median and p95 in ms; asserts nothing.
"""

from __future__ import annotations

import numpy as np
from notchtube.geometry.bend import bend_tube, bending_strain, chain_for
from notchtube.geometry.colours import scalar_colours, strain_scale
from notchtube.geometry.cutpattern import cut_pattern, dxf_bytes
from notchtube.geometry.tube import build_tube_mesh, clear_cache, tube_mesh
from notchtube.solvers.design import Design
from notchtube.solvers.timing import timeit

TARGETS_MS = {
    "geometry_tube_build_20_notches_64_segments": 60.0,
    "geometry_bend_recolour_20_notches": 5.0,
    "geometry_dxf_export_20_notches": 50.0,
}
"""Median targets, ms."""


def benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """Uncached 20-notch 64-segment tube build, bend + strain recolour of its vertices, and
    the DXF cut pattern of the same design; each entry also carries its `target_ms`."""
    design = Design.default().with_values({"notches.count": 20})
    repeat = 10 if quick else 40
    count = design.notches.count
    angles = np.full(count, np.radians(90.0) / count)
    mesh = tube_mesh(design)
    chain = chain_for(design, angles)
    neutral = np.zeros(count)  # bilateral notches bend about the tube axis
    scale = strain_scale(design)

    def build() -> None:
        clear_cache()  # also drops the notch modules: a genuinely new geometry
        build_tube_mesh(design)

    def bend_and_recolour() -> None:
        bend_tube(mesh, chain)
        scalar_colours(bending_strain(mesh, angles, neutral), scale)

    out = {
        "geometry_tube_build_20_notches_64_segments": timeit(build, repeat),
        "geometry_bend_recolour_20_notches": timeit(bend_and_recolour, 5 * repeat),
        "geometry_dxf_export_20_notches": timeit(lambda: dxf_bytes(cut_pattern(design)), repeat),
    }
    for name, row in out.items():
        row["target_ms"] = TARGETS_MS[name]
    return out
