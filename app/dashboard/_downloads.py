"""Files a tab can download, generated in memory: the design (TOML/JSON) and the
manufacturing/review files exactly as `notchtube export` writes them.

Returns (filename, bytes); never touches the server's file system, and no filename comes
from the browser (names derive from the design name, reduced to safe characters).
"""

from __future__ import annotations

import json
import re

from notchtube.geometry.cutpattern import cut_pattern, dxf_bytes, sidecar_bytes, svg_bytes
from notchtube.geometry.export import (
    deformed_assembly,
    glb_bytes,
    stl_bytes,
    straight_assembly,
    threemf_bytes,
)
from notchtube.geometry.review import vertex_colours
from notchtube.geometry.tube import tube_mesh
from notchtube.solvers.bending import State
from notchtube.solvers.design import Design, to_toml

MESH_FORMATS = ("stl", "3mf", "glb")
"""Straight as-cut tube meshes."""
PATTERN_FORMATS = ("dxf", "svg")
"""Unrolled laser cut patterns."""


def safe_stem(name: str) -> str:
    """A file stem from a design name: letters, digits, '-', '_' only; never empty."""
    stem = re.sub(r"[^A-Za-z0-9_-]+", "-", name).strip("-")[:60]
    return stem or "design"


def design_file(design: Design, json_format: bool) -> tuple[str, bytes]:
    """The design file (every key, defaults included)."""
    stem = safe_stem(design.name)
    if json_format:
        return f"{stem}.json", (json.dumps(design.to_dict(), indent=2) + "\n").encode()
    return f"{stem}.toml", to_toml(design.to_dict()).encode()


def export_file(design: Design, fmt: str) -> tuple[str, bytes]:
    """One export format ("stl", "3mf", "glb", "dxf", "svg", or "json" for the cut
    pattern's sidecar) of the straight as-cut tube."""
    stem = safe_stem(design.name)
    if fmt in MESH_FORMATS:
        meshes = straight_assembly(design)
        data = {
            "stl": lambda: stl_bytes(meshes),
            "3mf": lambda: threemf_bytes(meshes, design.name),
            "glb": lambda: glb_bytes(meshes),
        }[fmt]()
        return f"{stem}.{fmt}", data
    pattern = cut_pattern(design)
    if fmt == "dxf":
        return f"{stem}.dxf", dxf_bytes(pattern)
    if fmt == "svg":
        return f"{stem}.svg", svg_bytes(pattern, design.name)
    if fmt == "json":
        return f"{stem}-cut-pattern.json", sidecar_bytes(design, pattern)
    raise ValueError(f"unknown export format {fmt!r}")


def review_file(state: State, colour_mode: str) -> tuple[str, bytes]:
    """The bent review assembly (tube + gripper) of the pose of `state` as a GLB with
    per-vertex colours of `colour_mode`, as `notchtube export --deformed --glb` writes it."""
    design = state.design
    colours = vertex_colours(tube_mesh(design), state, colour_mode)
    meshes = deformed_assembly(design, state.chain, colours)
    return f"{safe_stem(design.name)}-review.glb", glb_bytes(meshes)
