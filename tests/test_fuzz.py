"""Property-based fuzzing: whatever validates solves, checks, meshes and exports with finite,
JSON-serialisable results; whatever cannot is a `DesignError` at construction.

The sampler covers the validated range of every key (solvers/design.py `_validate` and the
section/gripper checks it calls): both patterns and wall types, per-notch lists, stop gaps,
rest angles, gripper geometry, extreme tensions. It draws through a small `Draw` interface
so that the same sampler serves Hypothesis here and `scripts/fuzz.py` (plain `random`).
"""

from __future__ import annotations

import io
import json
import math
import re
import time
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from notchtube.solvers.design import Design, DesignError
from notchtube.solvers.sections import depth_range


class Draw(Protocol):
    """Source of random choices (Hypothesis `draw` or `random.Random`)."""

    def uniform(self, lo: float, hi: float) -> float: ...
    def integer(self, lo: int, hi: int) -> int: ...
    def choice(self, options: Sequence[Any]) -> Any: ...
    def boolean(self, p: float = 0.5) -> bool: ...


def sample_values(draw: Draw) -> dict[str, Any]:
    """Dotted design keys spanning every key's validated range (some combinations are
    invalid on purpose: validation must reject them with a DesignError)."""

    def frac(lo: float = 0.0, hi: float = 1.0) -> float:
        return draw.uniform(lo, hi)

    def log(lo: float, hi: float) -> float:
        return min(hi, max(lo, math.exp(draw.uniform(math.log(lo), math.log(hi)))))

    od = log(0.3, 50.0) if draw.boolean(0.3) else draw.uniform(0.8, 4.0)
    idia = od * frac(0.3, 0.97)
    r_o, r_i = od / 2, idia / 2
    pattern = draw.choice(["bilateral", "unilateral"])
    walls = draw.choice(["radial", "parallel"])
    count = draw.integer(1, 200) if draw.boolean(0.15) else draw.integer(1, 30)
    kerf = log(0.005, 1.0) if draw.boolean(0.2) else 0.025
    min_beam = log(0.01, 1.0) if draw.boolean(0.2) else 0.1
    lowest, deepest = depth_range(r_o, r_i, pattern, walls, min_beam)
    top = (r_o if pattern == "bilateral" else 2 * r_o) * 1.001

    def depth() -> float:
        if draw.boolean(0.9) and deepest > lowest:
            return lowest + (deepest - lowest) * frac(0.001, 1.0)
        return frac(0.0, top)

    def width() -> float:
        return kerf + log(1e-4, 20.0) if draw.boolean(0.3) else kerf + od * frac(0.02, 0.4)

    def spacing() -> float:
        return log(1e-3, 50.0) if draw.boolean(0.3) else od * frac(0.05, 0.5)

    per_notch = draw.boolean(0.3)
    v: dict[str, Any] = {
        "tube.outer_diameter": od,
        "tube.inner_diameter": idia,
        "material.youngs_modulus": log(1000.0, 1e6) if draw.boolean(0.3) else 50000.0,
        "material.first_yield_stress": log(1.0, 1e7) if draw.boolean(0.3) else 450.0,
        "material.recoverable_strain": frac(0.001, 0.2),
        "material.poisson_ratio": frac(0.0, 0.499),
        "manufacturing.kerf": kerf,
        "manufacturing.min_beam_width": min_beam,
        "manufacturing.laser_resolution": log(1e-4, 1.0),
        "manufacturing.fillet_radius": frac(0.0, 0.05) if draw.boolean(0.8) else frac(0.0, 1.0),
        "notches.pattern": pattern,
        "notches.walls": walls,
        "notches.count": count,
        "notches.depth": [depth() for _ in range(count)] if per_notch else depth(),
        "notches.width": [width() for _ in range(count)] if per_notch else width(),
        "notches.spacing": [spacing() for _ in range(count - 1)] if per_notch else spacing(),
        "notches.base_length": log(1e-3, 200.0),
        "notches.tip_length": log(1e-3, 200.0),
        "cables.bending_tension": log(1e-3, 1000.0) if draw.boolean(0.8) else 0.0,
        "cables.gripper_tension": log(1e-3, 1000.0) if draw.boolean(0.6) else 0.0,
        "cables.friction": frac(0.0, 2.0) if draw.boolean(0.3) else frac(0.0, 0.4),
        "cables.gripper_anchor_offset": frac(0.0, 100.0) if draw.boolean(0.2) else frac(0, 5),
        "cables.gripper_actuator_distance": log(1e-3, 2000.0),
        "load.transverse_tip_force": frac(0.0, 100.0),
        "load.safety_factor": frac(1.0, 20.0),
        "model.max_iterations": draw.integer(1, 100000) if draw.boolean(0.1) else 300,
        "model.tolerance": log(1e-12, 1e-3),
        "model.relaxation": frac(0.01, 1.0),
    }
    v["material.plateau_modulus"] = v["material.youngs_modulus"] * frac(0.0, 1.0)
    cable = r_i * frac(0.01, 0.99) if draw.boolean(0.3) else min(0.2, 0.5 * r_i)
    v["cables.cable_diameter"] = cable
    v["cables.bending_cable_offset"] = (r_i - 0.5 * cable) * frac(0.0, 1.0)
    widths = v["notches.width"] if per_notch else [v["notches.width"]]
    if draw.boolean(0.3):
        v["notches.stop_gap"] = min(widths) * frac(0.0, 1.0)
    if draw.boolean(0.3):
        # Rest angles up to about the closure (h / r_o, deg), some beyond it on purpose.
        reach = math.degrees(min(widths) / r_o) * 1.05

        def rest() -> float:
            return max(-45.0, min(45.0, reach * frac(-1.0, 1.0)))

        v["notches.rest_angle"] = [rest() for _ in range(count)] if per_notch else rest()
    if draw.boolean(0.6):  # gripper geometry, scaled to the tube (default gripper otherwise)
        length = log(0.1, 100.0) if draw.boolean(0.2) else min(100.0, od * frac(1.0, 5.0))
        jaw = length * frac(0.05, 1.0)
        arm = jaw * frac(0.1, 1.5)
        lever_angle = frac(1.0, 179.0)
        max_jaw = frac(0.5, min(120.0, 179.5 - lever_angle))
        v.update(
            {
                "gripper.length": length,
                "gripper.jaw_length": jaw,
                "gripper.lever_arm": min(arm, 20.0),
                "gripper.coupler_length": min(20.0, min(arm, 20.0) * frac(0.9, 2.5)),
                "gripper.lever_angle": lever_angle,
                "gripper.max_jaw_angle": max_jaw,
                "gripper.jaw_angle": max_jaw * frac(0.0, 1.0),
                "gripper.groove_position": jaw * frac(0.05, 1.0),
                "gripper.groove_half_angle": frac(5.0, 85.0),
                "gripper.needle_diameters": [
                    od * frac(0.02, 0.5) for _ in range(draw.integer(1, 3))
                ],
                "gripper.input_force": frac(0.0, 1000.0),
            }
        )
    return v


# ----------------------------------------------------------------------------------------
# One design through everything
# ----------------------------------------------------------------------------------------


def _finite_json(what: str, data: Any) -> None:
    """Assert `data` is JSON with only finite numbers (json.dumps(allow_nan=False))."""
    try:
        json.dumps(data, allow_nan=False)
    except ValueError as exc:
        raise AssertionError(f"{what}: not finite JSON ({exc})") from None


def _finite_mesh(what: str, vertices: np.ndarray, faces: np.ndarray) -> None:
    assert len(faces) and np.isfinite(vertices).all(), f"{what}: empty or non-finite mesh"


def _well_formed_xml(what: str, data: bytes) -> None:
    try:
        ET.fromstring(data)
    except ET.ParseError as exc:
        raise AssertionError(f"{what}: not well-formed XML ({exc})") from None


def exercise(values: dict[str, Any], *, meshes: bool = True) -> dict[str, float] | None:
    """Build the design of `values`; None when validation rejects it (a DesignError).

    Otherwise solve both branches, check, report the gripper and, with `meshes`, mesh the
    tube and gripper, bend the tube and write every export in memory. Raises on any crash
    or non-finite output. Returns timings in ms: `solve_warm_ms` (the loading solve run a
    second time, caches built) and `total_ms`.
    """
    from notchtube.solvers.bending import solve
    from notchtube.solvers.gripper import gripper_report
    from notchtube.solvers.stress import check

    start = time.perf_counter()
    try:
        design = Design.default().with_values(values)
    except DesignError as exc:
        assert str(exc).startswith(f"{exc.key}: ") and "\n" not in str(exc)
        return None
    states = [solve(design, unloading=branch) for branch in (False, True)]
    t0 = time.perf_counter()
    solve(design)
    warm = (time.perf_counter() - t0) * 1e3
    for state in states:
        _finite_json("solve", state.to_dict())
    _finite_json("check", check(design).to_dict())
    _finite_json("gripper", gripper_report(design.gripper).to_dict())
    if meshes:
        _meshes_and_exports(design, states[0].angles)
    return {"solve_warm_ms": warm, "total_ms": (time.perf_counter() - start) * 1e3}


def _meshes_and_exports(design: Design, angles: np.ndarray) -> None:
    from notchtube.geometry import bend_tube, chain_for, gripper_mesh, tube_mesh
    from notchtube.geometry.cutpattern import cut_pattern, dxf_bytes, svg_bytes
    from notchtube.geometry.export import (
        glb_bytes,
        stl_bytes,
        straight_assembly,
        threemf_bytes,
    )

    tube = tube_mesh(design)
    _finite_mesh("tube", tube.vertices, tube.faces)
    for part in gripper_mesh(design).parts:
        _finite_mesh(f"gripper {part.name}", part.vertices, part.faces)
        assert part.volume_mm3 > 0.0
    chain = chain_for(design, angles)
    bent = bend_tube(tube, chain)
    _finite_mesh("bent tube", bent.vertices, tube.faces)
    from notchtube.geometry.export import deformed_assembly

    straight = straight_assembly(design)
    deformed = deformed_assembly(design, chain)
    assert stl_bytes(straight)
    assert glb_bytes(deformed)[:4] == b"glTF"
    with zipfile.ZipFile(io.BytesIO(threemf_bytes(deformed, design.name))) as archive:
        for name in archive.namelist():
            if name.endswith((".model", ".rels", ".xml")):
                _well_formed_xml(f"3MF {name}", archive.read(name))
    pattern = cut_pattern(design)
    assert dxf_bytes(pattern)
    _well_formed_xml("SVG", svg_bytes(pattern, design.name))


# ----------------------------------------------------------------------------------------
# Hypothesis adapters and the CI-budget properties
# ----------------------------------------------------------------------------------------


class _HypothesisDraw:
    def __init__(self, draw: Callable[[st.SearchStrategy[Any]], Any]) -> None:
        self._draw = draw

    def uniform(self, lo: float, hi: float) -> float:
        return self._draw(st.floats(lo, hi, allow_nan=False, allow_infinity=False))

    def integer(self, lo: int, hi: int) -> int:
        return self._draw(st.integers(lo, hi))

    def choice(self, options: Sequence[Any]) -> Any:
        return self._draw(st.sampled_from(list(options)))

    def boolean(self, p: float = 0.5) -> bool:
        # Shrinks towards False: the sampler's common (default-like) branch.
        return self._draw(st.floats(0.0, 1.0)) > 1.0 - p


@st.composite
def design_values(draw: Callable[[st.SearchStrategy[Any]], Any]) -> dict[str, Any]:
    """Hypothesis strategy of `sample_values` dicts."""
    return sample_values(_HypothesisDraw(draw))


@settings(
    max_examples=120,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(design_values())
def test_valid_designs_solve_check_and_report(values: dict[str, Any]) -> None:
    exercise(values, meshes=False)


@settings(
    max_examples=30,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(design_values())
def test_valid_designs_mesh_and_export(values: dict[str, Any]) -> None:
    exercise(values, meshes=True)


names = st.text(max_size=60)
per_notch_lists = st.integers(1, 12).flatmap(
    lambda n: st.tuples(
        st.just(n),
        st.lists(st.floats(0.2, 1.2), min_size=n, max_size=n),
        st.lists(st.floats(0.1, 0.3), min_size=n, max_size=n),
        st.lists(st.floats(0.05, 2.0), min_size=max(n - 1, 0), max_size=max(n - 1, 0)),
    )
)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(names, per_notch_lists, st.sampled_from([".toml", ".json"]))
def test_save_load_round_trip_is_exact(name: str, lists: tuple, suffix: str) -> None:
    count, depths, widths, spacings = lists
    values = {
        "name": name,
        "notches.count": count,
        "notches.depth": depths,
        "notches.width": widths,
        "notches.spacing": spacings if count > 1 else 0.5,
    }
    try:
        design = Design.default().with_values(values)
    except DesignError as exc:
        # Only names no file can carry are rejected: control characters, lone surrogates.
        assert exc.key == "name", exc
        assert any(
            0xD800 <= ord(c) <= 0xDFFF or ord(c) < 0x20 or 0x7F <= ord(c) <= 0x9F for c in name
        ) or ({chr(0xFFFE), chr(0xFFFF)} & set(name))
        return
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"design{suffix}"
        design.save(path)
        assert Design.load(path) == design


@pytest.mark.parametrize(
    ("name", "fragment"),
    [("a\ud800b", "lone surrogate U+D800"), ("tab\there", "U+0009"), ("x\x00", "U+0000")],
)
def test_names_no_file_can_carry_are_rejected(name: str, fragment: str) -> None:
    with pytest.raises(DesignError, match=re.escape(fragment)) as err:
        Design.from_dict(json.loads(json.dumps({"name": name})))
    assert err.value.key == "name"


def test_emoji_name_saves_and_loads_as_toml(tmp_path: Path) -> None:
    design = Design.default().with_values({"name": 'wrist 🤖 "v2" \\ é'})
    design.save(tmp_path / "d.toml")
    assert Design.load(tmp_path / "d.toml").name == design.name
