"""Mesh and manufacturing files (STL, 3MF, GLB, DXF, SVG, JSON) as bytes, and written atomically.

Serialises what tube, bend, gripper_mesh and cutpattern built; must not model geometry itself.
"""

from __future__ import annotations

import io
import os
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np
from notchtube.geometry.bend import ChainLike, bend_tube, chain_for
from notchtube.geometry.colours import piece_colours
from notchtube.geometry.cutpattern import (
    DEFAULT_KERF_MODE,
    GLB_UNITS,
    cut_pattern,
    dxf_bytes,
    sidecar_bytes,
    svg_bytes,
)
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.gripper_mesh import gripper_mesh
from notchtube.geometry.tube import tube_mesh
from notchtube.solvers.design import (
    Design,
    FileWriteError,
    atomic_write_files,
    check_output_paths,
)

PathLike = str | os.PathLike[str]


@dataclass(frozen=True, eq=False)
class ExportMesh:
    """One named, coloured triangle mesh of an export (mm)."""

    name: str
    """"tube", or a gripper part name."""
    vertices: np.ndarray
    """(n, 3) float64 mm."""
    faces: np.ndarray
    """(m, 3) int64, counter-clockwise from outside."""
    colours: np.ndarray
    """(n, 4) uint8 RGBA per vertex."""


def straight_assembly(design: Design, colours: np.ndarray | None = None) -> list[ExportMesh]:
    """The straight as-cut tube (for manufacturing); `colours` (n, 4) uint8 per vertex,
    default the sections palette."""
    mesh = tube_mesh(design)
    return [_tube(mesh.vertices, mesh.faces, mesh.piece_index, colours)]


def deformed_assembly(
    design: Design,
    chain: ChainLike,
    colours: np.ndarray | None = None,
    jaw_angle_deg: float | None = None,
) -> list[ExportMesh]:
    """The review assembly: the tube bent through `chain` and the gripper (at
    `jaw_angle_deg`, default the design's) mounted on the chain's tip frame."""
    mesh = tube_mesh(design)
    bent = bend_tube(mesh, chain)
    gripper = gripper_mesh(design, jaw_angle_deg).mounted(bent.tip_frame)
    parts = [
        ExportMesh(
            name=p.name,
            vertices=p.vertices,
            faces=p.faces,
            colours=np.tile(np.array(p.colour, dtype=np.uint8), (len(p.vertices), 1)),
        )
        for p in gripper.parts
    ]
    return [_tube(bent.vertices, mesh.faces, mesh.piece_index, colours), *parts]


def _tube(
    vertices: np.ndarray, faces: np.ndarray, pieces: np.ndarray, colours: np.ndarray | None
) -> ExportMesh:
    rgba = piece_colours(pieces) if colours is None else np.asarray(colours, dtype=np.uint8)
    if rgba.shape != (len(vertices), 4):
        raise GeometryError(f"export: colours must be ({len(vertices)}, 4) RGBA, got {rgba.shape}")
    return ExportMesh(name="tube", vertices=vertices, faces=faces, colours=rgba)


# ----------------------------------------------------------------------------------------
# Formats
# ----------------------------------------------------------------------------------------


def stl_bytes(meshes: list[ExportMesh]) -> bytes:
    """Binary STL of all meshes together (float32 coordinates, mm)."""
    import trimesh

    merged = trimesh.util.concatenate([_trimesh(m, colour=False) for m in meshes])
    data: bytes = merged.export(file_obj=None, file_type="stl")
    return data


GLB_SCALE = 0.001
"""m per mm: glTF's unit is the metre, so every GLB's vertices are the mm geometry times this."""


def glb_bytes(meshes: list[ExportMesh]) -> bytes:
    """Binary glTF scene in metres (glTF's unit; vertices = mm geometry x `GLB_SCALE`), one
    node per mesh, with per-vertex colours (COLOR_0). The scene's extras say so."""
    import trimesh

    scene = trimesh.Scene()
    scene.metadata.update(
        {"units": GLB_UNITS, "source_units": "mm", "scale_from_source": GLB_SCALE}
    )
    for m in meshes:
        mesh = _trimesh(m, colour=True)
        mesh.apply_scale(GLB_SCALE)
        scene.add_geometry(mesh, geom_name=m.name, node_name=m.name)
    return scene.export(file_type="glb")


def threemf_bytes(meshes: list[ExportMesh], title: str = "") -> bytes:
    """3MF package (core specification, unit millimeter), one object per mesh.

    Written with the standard library: trimesh's 3MF writer needs lxml, which the project
    does not depend on. Coordinates keep 10 significant digits.
    """
    ns = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"
    objects, items = [], []
    for k, m in enumerate(meshes, start=1):
        v = "".join(
            f'<vertex x="{x:.10g}" y="{y:.10g}" z="{z:.10g}"/>' for x, y, z in m.vertices.tolist()
        )
        t = "".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in m.faces.tolist())
        objects.append(
            f'<object id="{k}" type="model" name={quoteattr(m.name)}><mesh>'
            f"<vertices>{v}</vertices><triangles>{t}</triangles></mesh></object>"
        )
        items.append(f'<item objectid="{k}"/>')
    model = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<model unit="millimeter" xml:lang="en-US" xmlns="{ns}">'
        '<metadata name="Application">notchtube</metadata>'
        f'<metadata name="Title">{escape(title or "notchtube")}</metadata>'
        f"<resources>{''.join(objects)}</resources><build>{''.join(items)}</build></model>\n"
    )
    types = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
        '<Default Extension="rels" '
        'ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
        '<Default Extension="model" '
        'ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>\n'
    )
    rels = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
        '<Relationship Target="/3D/3dmodel.model" Id="rel0" '
        'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>\n'
    )
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr("[Content_Types].xml", types)
        z.writestr("_rels/.rels", rels)
        z.writestr("3D/3dmodel.model", model)
    return buffer.getvalue()


def _trimesh(mesh: ExportMesh, colour: bool):  # returns a trimesh.Trimesh (untyped)
    import trimesh

    return trimesh.Trimesh(
        vertices=np.asarray(mesh.vertices, dtype=float),
        faces=np.asarray(mesh.faces),
        vertex_colors=mesh.colours if colour else None,
        process=False,
    )


# ----------------------------------------------------------------------------------------
# Files
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ExportResult:
    """What `export_files` wrote."""

    files: dict[str, int]
    """Path -> bytes written, in writing order."""


def export_files(
    design: Design,
    *,
    stl: PathLike | None = None,
    threemf: PathLike | None = None,
    glb: PathLike | None = None,
    dxf: PathLike | None = None,
    svg: PathLike | None = None,
    sidecar: PathLike | None = None,
    deformed: bool = False,
    chain: ChainLike | None = None,
    angles_rad: np.ndarray | None = None,
    colours: np.ndarray | None = None,
    inputs: Sequence[tuple[str, PathLike | None]] = (),
    kerf: str = DEFAULT_KERF_MODE,
) -> ExportResult:
    """Write the requested files (the `notchtube export` flags): the file set of
    `export_payload`, written atomically.

    Refuses (`DesignError`, before anything is built) an output that is the same file as
    another output or as one of `inputs` ((name, path) pairs, e.g. the design file read).
    Every file's bytes are produced before the first is written, and all files are
    written with `atomic_write_files`: all-or-nothing for the usual failures (full disk,
    read-only file system, missing folder); should a final rename fail, the
    `GeometryError` names exactly the files already written.
    """
    side = sidecar_path(dxf, svg, sidecar)
    outputs = [
        ("--stl", stl),
        ("--3mf", threemf),
        ("--glb", glb),
        ("--dxf", dxf),
        ("--svg", svg),
        ("--dxf sidecar" if dxf else "--svg sidecar", side),
    ]
    check_output_paths(outputs, inputs)
    jobs = export_payload(
        design,
        stl=stl,
        threemf=threemf,
        glb=glb,
        dxf=dxf,
        svg=svg,
        sidecar=sidecar,
        deformed=deformed,
        chain=chain,
        angles_rad=angles_rad,
        colours=colours,
        kerf=kerf,
    )
    try:
        atomic_write_files(jobs)
    except FileWriteError as exc:
        raise GeometryError(f"export: {exc.message}") from None
    return ExportResult(files={str(path): len(data) for path, data in jobs})


def sidecar_path(
    dxf: PathLike | None, svg: PathLike | None, sidecar: PathLike | None = None
) -> PathLike | None:
    """Where the JSON sidecar of a DXF/SVG goes: `sidecar`, else the DXF's (or SVG's)
    path with suffix ".json"; None without a DXF or SVG."""
    if not (dxf or svg):
        return None
    return sidecar or Path(dxf or svg).with_suffix(".json")  # type: ignore[arg-type]


def export_payload(
    design: Design,
    *,
    stl: PathLike | None = None,
    threemf: PathLike | None = None,
    glb: PathLike | None = None,
    dxf: PathLike | None = None,
    svg: PathLike | None = None,
    sidecar: PathLike | None = None,
    deformed: bool = False,
    chain: ChainLike | None = None,
    angles_rad: np.ndarray | None = None,
    colours: np.ndarray | None = None,
    kerf: str = DEFAULT_KERF_MODE,
) -> list[tuple[PathLike, bytes]]:
    """The file set of `notchtube export` in memory: (path or file name, bytes) of every
    requested file, in writing order. `export_files` writes it; the dashboard sends it.

    Meshes are the straight as-cut tube, or with `deformed` the review assembly (bent
    tube + gripper) through `chain`, else the chain of `angles_rad` (rad, base first), else
    the design's own cable tensions solved with `solvers.bending.solve`. A DXF or SVG gets
    a JSON sidecar (design and program version) at `sidecar_path`. `kerf` ("nominal" or
    "compensated", `cutpattern.KERF_MODES`) sets the DXF/SVG paths; STL/3MF are in mm, the
    GLB in metres (`glb_bytes`).
    """
    jobs: list[tuple[PathLike, bytes]] = []
    if stl or threemf or glb:
        meshes = (
            deformed_assembly(design, _chain(design, chain, angles_rad), colours)
            if deformed
            else straight_assembly(design, colours)
        )
        if stl:
            jobs.append((stl, stl_bytes(meshes)))
        if threemf:
            jobs.append((threemf, threemf_bytes(meshes, design.name)))
        if glb:
            jobs.append((glb, glb_bytes(meshes)))
    if dxf or svg:
        pattern = cut_pattern(design, kerf)
        if dxf:
            jobs.append((dxf, dxf_bytes(pattern)))
        if svg:
            jobs.append((svg, svg_bytes(pattern, design.name)))
        side = sidecar_path(dxf, svg, sidecar)
        assert side is not None
        jobs.append((side, sidecar_bytes(design, pattern)))
    return jobs


def _chain(design: Design, chain: ChainLike | None, angles_rad: np.ndarray | None) -> ChainLike:
    if chain is not None:
        return chain
    if angles_rad is not None:
        return chain_for(design, angles_rad)
    from notchtube.solvers.bending import solve

    return solve(design).chain
