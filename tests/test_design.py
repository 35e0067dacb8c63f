"""Design files: defaults, validation messages, overrides, TOML/JSON round trips."""

from __future__ import annotations

import json
import os
import tomllib

import pytest
from notchtube.solvers import Design, DesignError
from notchtube.solvers.design import PRESET_DIR, parse_design_text, preset_names


def test_default_is_reference_design_d1() -> None:
    d = Design.default()
    assert d.tube.outer_diameter == 3.0 and d.tube.inner_diameter == 2.5
    assert d.notches.count == 12 and d.notches.pattern == "bilateral"
    assert d.notches.depths == (1.3954,) * 12
    assert d.notches.segment_length == pytest.approx(2.0 + 12 * 0.25 + 11 * 0.75 + 1.0)
    assert d.material.youngs_modulus == 50000.0
    assert d.load.transverse_tip_force == 1.0


def test_default_preset_lists_every_key() -> None:
    raw = tomllib.loads((PRESET_DIR / "default.toml").read_text())
    assert raw == json.loads(json.dumps(Design.default().to_dict()))


def test_all_presets_load() -> None:
    names = preset_names()
    assert "default" in names and len(names) >= 3
    patterns = {Design.preset(name).notches.pattern for name in names}
    assert patterns == {"bilateral", "unilateral"}


def test_partial_file_takes_defaults(tmp_path) -> None:
    path = tmp_path / "d.toml"
    path.write_text("[notches]\ncount = 20\ndepth = 1.2\n")
    d = Design.load(path)
    assert d.notches.count == 20 and d.notches.depth == 1.2
    assert d.tube == Design.default().tube


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_save_load_round_trip(tmp_path, suffix: str) -> None:
    d = Design.default().with_values(
        {
            "notches.depth": [1.2 + 0.01 * j for j in range(12)],
            "name": "round trip",
            "cables.friction": 0.1,
        }
    )
    path = tmp_path / f"design{suffix}"
    d.save(path)
    assert Design.load(path) == d
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temp file left behind


def test_save_is_atomic_on_failure(tmp_path, monkeypatch) -> None:
    path = tmp_path / "d.toml"
    Design.default().save(path)
    before = path.read_bytes()

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(OSError):
        Design.default().with_values({"notches.count": 5}).save(path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["d.toml"]


def test_per_notch_lists_and_broadcast() -> None:
    d = Design.default().with_values({"notches.count": 3, "notches.spacing": [0.5, 0.7]})
    assert d.notches.spacings == (0.5, 0.7)
    assert d.notches.notch_starts == pytest.approx((2.0, 2.75, 3.7))
    assert d.notches.widths == (0.25, 0.25, 0.25)


@pytest.mark.parametrize(
    ("values", "key", "fragment"),
    [
        ({"notches.depth": 1.6}, "notches.depth", "< outer radius 1.5"),
        ({"notches.depth": 1.45}, "notches.depth", "min_beam_width"),
        ({"tube.inner_diameter": 3.0}, "tube.inner_diameter", "< outer_diameter 3"),
        ({"notches.width": [0.2] * 3}, "notches.width", "needs 12"),
        ({"notches.spacing": [0.5] * 12}, "notches.spacing", "needs 11"),
        ({"cables.bending_tension": -1}, "cables.bending_tension", "[0, 1000]"),
        ({"notches.count": "x"}, "notches.count", "whole number"),
        ({"notches.count": 2.5}, "notches.count", "whole number"),
        ({"notches.pattern": "zigzag"}, "notches.pattern", "'bilateral' or 'unilateral'"),
        ({"notches.cuont": 3}, "notches.cuont", "unknown key"),
        ({"notches.spacing": 0.0}, "notches.spacing", "may not overlap"),
        ({"notches.width": 0.02}, "notches.width", "kerf"),
        ({"material.plateau_modulus": 60000}, "material.plateau_modulus", "youngs_modulus"),
        ({"notches.pattern": "unilateral", "notches.depth": 0.2}, "notches.depth", "> wall"),
        ({"cables.bending_cable_offset": 1.2}, "cables.bending_cable_offset", "inner radius minus"),
        ({"gripper.jaw_angle": 90}, "gripper.jaw_angle", "max_jaw_angle"),
        ({"tube.outer_diameter": True}, "tube.outer_diameter", "not a number"),
        ({"notches.depth": [1.3] * 11 + [1.6]}, "notches.depth[12]", "outer radius"),
    ],
)
def test_validation_names_key_value_and_limit(values, key, fragment) -> None:
    with pytest.raises(DesignError) as info:
        Design.default().with_values(values)
    assert info.value.key == key
    message = str(info.value)
    assert message.startswith(f"{key}: ")
    assert fragment in message
    assert "\n" not in message


def test_unknown_section_and_syntax_errors() -> None:
    with pytest.raises(DesignError, match="unknown section"):
        Design.from_dict({"tubes": {"outer_diameter": 3}})
    with pytest.raises(DesignError) as info:
        parse_design_text(b"[tube\nouter = ", json_format=False)
    assert info.value.key == "file" and "not valid TOML" in str(info.value)
    with pytest.raises(DesignError, match="not valid JSON"):
        parse_design_text(b"{", json_format=True)
    with pytest.raises(DesignError, match="cannot read"):
        Design.load("/nonexistent/design.toml")


def test_preset_unknown_lists_known() -> None:
    with pytest.raises(DesignError, match=r"known: .*default"):
        Design.preset("nope")


def test_load_section_and_classmethod_coexist(tmp_path) -> None:
    d = Design.default()
    assert d.load.transverse_tip_force == 1.0
    path = tmp_path / "x.toml"
    d.save(path)
    assert Design.load(path).load == d.load


def test_geometry_key_ignores_tensions() -> None:
    d = Design.default()
    assert d.geometry_key() == d.with_values({"cables.bending_tension": 3.0}).geometry_key()
    assert d.geometry_key() != d.with_values({"notches.count": 13}).geometry_key()
