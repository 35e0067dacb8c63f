"""Files a tab can download, generated in memory: the design (TOML/JSON) and the
manufacturing/review files as `notchtube export` writes them (one function makes the
file set for both: `notchtube.geometry.export.export_payload`).

Returns (filename, bytes); never touches the server's file system, and no filename comes
from the browser (names derive from the design name, reduced to safe characters). A DXF
or SVG travels with its JSON sidecar, as the command line writes them, in one zip.
"""

from __future__ import annotations

import io
import json
import re
import zipfile
from pathlib import PurePath

from notchtube.geometry.export import export_payload
from notchtube.geometry.review import vertex_colours
from notchtube.geometry.tube import tube_mesh
from notchtube.solvers.bending import State
from notchtube.solvers.design import Design, to_toml

MESH_FORMATS = ("stl", "3mf", "glb")
"""Straight as-cut tube meshes."""
PATTERN_FORMATS = ("dxf", "svg")
"""Unrolled laser cut patterns (sent with their sidecar, in a zip)."""
_TARGET = {"stl": "stl", "3mf": "threemf", "glb": "glb", "dxf": "dxf", "svg": "svg"}
"""Download format -> `export_payload` argument."""
ZIP_DATE = (2020, 1, 1, 0, 0, 0)
"""Fixed member time stamp: the same design gives the same zip bytes."""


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


def zip_bytes(files: list[tuple[str, bytes]]) -> bytes:
    """A deflated zip of (member name, bytes), in order, with fixed time stamps."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in files:
            info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            archive.writestr(info, data)
    return buffer.getvalue()


def export_set(design: Design, fmt: str) -> list[tuple[str, bytes]]:
    """The files `notchtube export --<fmt> <stem>.<fmt>` writes for the straight as-cut
    tube: (file name, bytes); a DXF or SVG with its `<stem>.json` sidecar."""
    if fmt not in _TARGET:
        raise ValueError(f"unknown export format {fmt!r}")
    stem = safe_stem(design.name)
    payload = export_payload(design, **{_TARGET[fmt]: f"{stem}.{fmt}"})
    return [(PurePath(path).name, data) for path, data in payload]


def export_file(design: Design, fmt: str) -> tuple[str, bytes]:
    """One download of the straight as-cut tube: "stl", "3mf" or "glb" as the file
    itself; "dxf" or "svg" as `<stem>-<fmt>.zip` holding the pattern and its sidecar."""
    files = export_set(design, fmt)
    if fmt in PATTERN_FORMATS:
        return f"{safe_stem(design.name)}-{fmt}.zip", zip_bytes(files)
    return files[0]


def review_file(state: State, colour_mode: str) -> tuple[str, bytes]:
    """The bent review assembly (tube + gripper) of the pose of `state` as a GLB with
    per-vertex colours of `colour_mode`, as `notchtube export --deformed --glb` writes it."""
    design = state.design
    colours = vertex_colours(tube_mesh(design), state, colour_mode)
    name = f"{safe_stem(design.name)}-review.glb"
    payload = export_payload(design, glb=name, deformed=True, chain=state.chain, colours=colours)
    return name, payload[0][1]
