"""Round trips of the exported files (STL, 3MF, GLB, DXF/SVG/JSON) and atomic writing."""

from __future__ import annotations

import io
import json
import os
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
import trimesh
from notchtube.geometry import export
from notchtube.geometry.colours import piece_colours
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.export import (
    deformed_assembly,
    export_files,
    glb_bytes,
    stl_bytes,
    straight_assembly,
    threemf_bytes,
)
from notchtube.geometry.tube import tube_mesh
from notchtube.solvers.design import Design, DesignError

D1 = Design.default()
CORE = "{http://schemas.microsoft.com/3dmanufacturing/core/2015/02}"


def angles(d: Design, total_deg: float = 80.0) -> np.ndarray:
    return np.full(d.notches.count, np.radians(total_deg) / d.notches.count)


def chain(d: Design):  # type: ignore[no-untyped-def]
    from notchtube.geometry.bend import chain_for

    return chain_for(d, angles(d))


def read_3mf(data: bytes) -> list[trimesh.Trimesh]:
    """Our own minimal 3MF reader (stdlib XML), one mesh per object."""
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        assert {"[Content_Types].xml", "_rels/.rels", "3D/3dmodel.model"} <= set(z.namelist())
        root = ET.fromstring(z.read("3D/3dmodel.model"))
    assert root.get("unit") == "millimeter"
    out = []
    for obj in root.iter(f"{CORE}object"):
        v = [[float(e.get(k, "nan")) for k in "xyz"] for e in obj.iter(f"{CORE}vertex")]
        f = [[int(e.get(k, "-1")) for k in ("v1", "v2", "v3")] for e in obj.iter(f"{CORE}triangle")]
        out.append(trimesh.Trimesh(np.array(v), np.array(f), process=False))
    return out


@pytest.mark.parametrize("values", [{}, {"notches.pattern": "unilateral", "notches.depth": 2.4}])
def test_stl_round_trip(values: dict) -> None:
    d = D1.with_values(values)
    mesh = tube_mesh(d)
    back = trimesh.load(io.BytesIO(stl_bytes(straight_assembly(d))), file_type="stl")
    assert back.is_watertight and back.is_winding_consistent
    assert len(back.faces) == len(mesh.faces)
    assert back.volume == pytest.approx(mesh.volume_mm3, rel=1e-6)


def test_3mf_round_trip() -> None:
    mesh = tube_mesh(D1)
    data = threemf_bytes(straight_assembly(D1), "D1 <ref> & co")
    (back,) = read_3mf(data)
    assert back.is_watertight and back.is_winding_consistent
    assert back.volume == pytest.approx(mesh.volume_mm3, rel=1e-6)
    import lxml  # noqa: F401  trimesh reads 3MF with lxml and networkx (test extra)

    scene = trimesh.load(io.BytesIO(data), file_type="3mf")
    (loaded,) = scene.geometry.values()
    assert loaded.is_watertight
    assert loaded.volume == pytest.approx(mesh.volume_mm3, rel=1e-6)


def test_glb_has_vertex_colours() -> None:
    mesh = tube_mesh(D1)
    scene = trimesh.load(io.BytesIO(glb_bytes(straight_assembly(D1))), file_type="glb")
    (tube,) = scene.geometry.values()
    assert tube.visual.kind == "vertex"
    assert len(tube.vertices) == len(mesh.vertices)
    colours = np.asarray(tube.visual.vertex_colors)
    assert np.array_equal(colours, piece_colours(mesh.piece_index))


def test_deformed_assembly_mounts_the_gripper_on_the_tip() -> None:
    c = chain(D1)
    meshes = deformed_assembly(D1, c, jaw_angle_deg=20.0)
    assert [m.name for m in meshes] == ["tube", "body", "moving_jaw", "coupler", "pull_rod"]
    tip = c.tip_frame()
    body = meshes[1].vertices
    base = (body - tip[:3, 3]) @ tip[:3, :3]  # body in the tip frame
    assert base[:, 2].min() == pytest.approx(0.0, abs=1e-9)  # sits on the tip face
    assert np.hypot(base[:, 0], base[:, 1]).max() <= D1.tube.outer_radius + 1e-9
    scene = trimesh.load(io.BytesIO(glb_bytes(meshes)), file_type="glb")
    assert len(scene.geometry) == 5
    assert all(g.visual.kind == "vertex" for g in scene.geometry.values())
    back = trimesh.load(io.BytesIO(stl_bytes(meshes)), file_type="stl")
    assert back.is_watertight  # every shell closed
    assert len(read_3mf(threemf_bytes(meshes))) == 5


def test_custom_colours_must_match_the_vertices() -> None:
    with pytest.raises(GeometryError, match="colours"):
        straight_assembly(D1, np.zeros((3, 4), dtype=np.uint8))


def test_export_files_writes_everything(tmp_path: Path) -> None:
    result = export_files(
        D1,
        stl=tmp_path / "t.stl",
        threemf=tmp_path / "t.3mf",
        glb=tmp_path / "t.glb",
        dxf=tmp_path / "cut.dxf",
        svg=tmp_path / "cut.svg",
    )
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["cut.dxf", "cut.json", "cut.svg", "t.3mf", "t.glb", "t.stl"]
    for path, size in result.files.items():
        assert Path(path).stat().st_size == size > 0
    assert json.loads((tmp_path / "cut.json").read_text())["design"]["name"] == D1.name


def test_export_deformed_from_angles(tmp_path: Path) -> None:
    export_files(D1, glb=tmp_path / "a.glb", deformed=True, angles_rad=angles(D1))
    scene = trimesh.load(tmp_path / "a.glb")
    assert len(scene.geometry) == 5


def test_a_failed_write_leaves_no_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "t.stl"

    def broken_replace(src: str, dst: str) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(GeometryError, match="No space left"):
        export_files(D1, stl=target)
    assert list(tmp_path.iterdir()) == []  # neither the file nor a temporary


def test_a_failed_export_writes_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(*args: object) -> bytes:
        raise GeometryError("glb: broken on purpose")

    monkeypatch.setattr(export, "glb_bytes", broken)
    with pytest.raises(GeometryError, match="on purpose"):
        export_files(D1, stl=tmp_path / "t.stl", glb=tmp_path / "t.glb")
    assert list(tmp_path.iterdir()) == []


def test_an_existing_file_survives_a_failed_rewrite(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "cut.dxf"
    export_files(D1, dxf=target)
    before = target.read_bytes()
    monkeypatch.setattr(os, "replace", lambda *a: (_ for _ in ()).throw(OSError(5, "I/O error")))
    with pytest.raises(GeometryError, match="I/O error"):
        export_files(D1.with_values({"notches.count": 3}), dxf=target)
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.dxf", "cut.json"]


@pytest.mark.parametrize(
    ("targets", "key"),
    [
        ({"dxf": "p.dxf", "svg": "p.json"}, "--dxf sidecar"),
        ({"stl": "same", "threemf": "same"}, "--3mf"),
        ({"svg": "cut.svg", "sidecar": "cut.svg"}, "--svg sidecar"),
    ],
)
def test_an_output_may_not_overwrite_another(tmp_path: Path, targets: dict, key: str) -> None:
    paths = {flag: tmp_path / name for flag, name in targets.items()}
    with pytest.raises(DesignError) as info:
        export_files(D1, **paths)
    assert info.value.key == key and "is the same file as" in str(info.value)
    assert list(tmp_path.iterdir()) == []


def test_an_output_may_not_overwrite_the_design(tmp_path: Path) -> None:
    design = tmp_path / "part.json"
    design.write_text("{}")
    with pytest.raises(DesignError, match=r"--dxf sidecar: .* is the same file as design"):
        export_files(D1, dxf=tmp_path / "part.dxf", inputs=[("design", design)])
    assert design.read_text() == "{}" and sorted(p.name for p in tmp_path.iterdir()) == [
        "part.json"
    ]


def test_a_multi_file_export_that_cannot_write_one_writes_none(tmp_path: Path) -> None:
    """A missing folder is refused before anything is built or written."""
    with pytest.raises(
        DesignError, match=r"--glb: cannot write .*t.glb': the folder .* does not exist"
    ):
        export_files(D1, stl=tmp_path / "t.stl", glb=tmp_path / "missing" / "t.glb")
    assert list(tmp_path.iterdir()) == []
