"""Timings of the geometry operations that must stay fast (for `notchtube bench`).

Measures wall time over repeated runs and reports median and p95 in ms; asserts nothing.
"""

from __future__ import annotations

from notchtube.geometry.bend import bend_tube, chain_for
from notchtube.geometry.colours import scalar_colours, strain_scale
from notchtube.geometry.cutpattern import cut_pattern, dxf_bytes
from notchtube.geometry.review import vertex_strain
from notchtube.geometry.tube import build_tube_mesh, clear_cache, tube_mesh
from notchtube.solvers.bending import solve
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
    state = solve(design, 1.5)
    mesh = tube_mesh(design)
    chain = chain_for(design, state.angles)
    scale = strain_scale(design)

    def build() -> None:
        clear_cache()  # also drops the notch modules: a genuinely new geometry
        build_tube_mesh(design)

    def bend_and_recolour() -> None:
        bend_tube(mesh, chain)
        scalar_colours(vertex_strain(mesh, state), scale)

    out = {
        "geometry_tube_build_20_notches_64_segments": timeit(build, repeat),
        "geometry_bend_recolour_20_notches": timeit(bend_and_recolour, 5 * repeat),
        "geometry_dxf_export_20_notches": timeit(lambda: dxf_bytes(cut_pattern(design)), repeat),
    }
    for name, row in out.items():
        row["target_ms"] = TARGETS_MS[name]
    return out
