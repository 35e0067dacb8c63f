"""The design-key table (solvers/design `Limit` metadata): every slider key is in it,
slider ranges lie inside the validated ranges, and the README's key table is generated."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from notchtube.app.dashboard._controls import all_controls
from notchtube.solvers.design import (
    TABLES,
    Design,
    check_value,
    keys_markdown,
    limit,
    limits_for,
    preset_names,
)
from notchtube.solvers.sections import depth_range

ROOT = Path(__file__).resolve().parent.parent
SLIDERS = [spec for spec in all_controls() if spec.kind in ("slider", "int")]


def test_every_control_key_is_in_the_table() -> None:
    keys = {f"{t}.{f}" for t, cls in TABLES.items() for f in cls.__dataclass_fields__}
    for spec in all_controls():
        assert spec.key in keys, spec.key
        lim = limit(spec.key)
        if spec.kind == "dropdown":
            assert spec.options == lim.choices and lim.choices
        if spec.kind == "int":
            assert lim.integer
    labels = [spec.label for spec in all_controls()]
    assert len(labels) == len(set(labels))


def test_every_key_has_a_unit_or_none_and_help() -> None:
    for table, cls in TABLES.items():
        for name in cls.__dataclass_fields__:
            lim = limit(f"{table}.{name}")
            assert lim.help, f"{table}.{name}"
            assert lim.unit in ("", "mm", "MPa", "N", "deg", "rad")


@pytest.mark.parametrize("preset", preset_names())
@pytest.mark.parametrize("spec", SLIDERS, ids=[s.key for s in SLIDERS])
def test_slider_range_lies_inside_the_validated_range(preset: str, spec) -> None:
    design = Design.preset(preset)
    rng = limits_for(design, spec.key)
    assert rng.lo <= rng.hi and rng.step > 0.0
    assert rng.unit == limit(spec.key).unit
    for value in (rng.lo, 0.5 * (rng.lo + rng.hi), rng.hi):
        value = round(value) if spec.kind == "int" else value
        check_value(design, spec.key, value)  # the key's own rule for this design
    # The cross-key rules a slider's own key reports (minimum beam, closure) hold too.
    if spec.key in ("notches.depth", "notches.width", "notches.count"):
        for value in (rng.lo, rng.hi):
            design.with_values({spec.key: int(value) if spec.kind == "int" else value})


def test_default_depth_slider_ends_at_the_minimum_beam_limit() -> None:
    design = Design.default()
    t, n = design.tube, design.notches
    deepest = depth_range(
        t.outer_radius, t.inner_radius, n.pattern, n.walls, design.manufacturing.min_beam_width
    )[1]
    rng = limits_for(design, "notches.depth")
    assert rng.hi == deepest
    assert rng.hi < t.outer_radius  # not the old 5 mm on a 1.5 mm radius
    assert 0.0 < rng.lo < n.depths[0] < rng.hi


def test_validation_messages_come_from_the_table() -> None:
    design = Design.default()
    with pytest.raises(ValueError, match=r"tube.inner_diameter: 3 is out of range: must be > 0 "
                       r"and < outer_diameter 3 mm"):  # fmt: skip
        design.with_values({"tube.inner_diameter": 3.0})
    with pytest.raises(ValueError, match=re.escape("must be in (0, 50] mm")):
        design.with_values({"tube.outer_diameter": 60.0})


def test_readme_key_table_is_generated() -> None:
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "keys_table.py")],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    assert out == keys_markdown()
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = re.search(r"<!-- keys-table: start[^\n]*-->\n(.*?)<!-- keys-table: end -->", readme,
                      re.S)  # fmt: skip
    assert block is not None, "README.md lost its keys-table markers"
    assert block.group(1) == out, "README key table is stale: run scripts/keys_table.py"
