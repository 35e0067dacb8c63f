"""`retube` (solvers/design/_retube.py): a new tube with the dependent values rescaled in
one step, each within its limits; geometric similarity keeps every notch's closure angle."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from notchtube.solvers.design import Design, DesignError, retube, valid_range
from notchtube.solvers.sections import contact_radius, depth_range, notch_closure_angle


def _changed(before: Design, after: Design) -> set[str]:
    old, new = before.to_dict(), after.to_dict()
    return {
        f"{table}.{key}"
        for table, values in new.items()
        if isinstance(values, dict)
        for key, value in values.items()
        if old[table][key] != value
    }


def _closures(design: Design) -> list[float]:
    t, n = design.tube, design.notches
    return [
        notch_closure_angle(
            w, n.stop_gap, contact_radius(t.outer_radius, t.inner_radius, d, n.pattern, n.walls)
        )
        for d, w in zip(n.depths, n.widths, strict=True)
    ]


def test_d1_to_a_2_0_by_1_6_tube_in_one_step(d1: Design) -> None:
    """The issue's walk through four errors (ID, depth, cable offset) is one call."""
    result = retube(d1, 2.0, 1.6)
    new = result.design
    assert (new.tube.outer_diameter, new.tube.inner_diameter) == (2.0, 1.6)
    # Depth with the outer radius (1.3954 * 1.0 / 1.5), inside the minimum-beam limit.
    assert new.notches.depth == pytest.approx(round(1.3954 * 2.0 / 3.0, 4), abs=1e-12)
    deepest = depth_range(1.0, 0.8, "bilateral", "radial", d1.manufacturing.min_beam_width)[1]
    assert new.notches.depth <= deepest
    # The cable offset with the inner radius (1.15 * 0.64 = 0.736) exceeds the new bore's
    # limit r_i - cable radius = 0.7: clamped onto it.
    assert new.cables.bending_cable_offset == pytest.approx(0.8 - 0.1, abs=1e-12)
    assert _changed(d1, new) == {
        "tube.outer_diameter",
        "tube.inner_diameter",
        "notches.depth",
        "cables.bending_cable_offset",
    }
    keys = [r.key for r in result.rescaled]
    assert keys == ["notches.depth", "cables.bending_cable_offset"]
    assert [r.clamped for r in result.rescaled] == [False, True]
    message = result.message()
    assert "OD 2 / ID 1.6 mm" in message
    assert "notches.depth 1.3954 → 0.9303 mm" in message
    assert "cables.bending_cable_offset 1.15 → 0.7 mm" in message and "clamped" in message


def test_same_tube_changes_nothing(d1: Design) -> None:
    result = retube(d1, 3.0, 2.5)
    assert result.design == d1 and result.rescaled == ()
    assert "nothing else needed rescaling" in result.message()


def test_scaling_up_and_back_restores_the_design(d1: Design) -> None:
    """Without clamping, the rescaling is a pure similarity: twice the tube and back."""
    big = retube(d1, 6.0, 5.0)
    assert not any(r.clamped for r in big.rescaled)
    assert big.design.notches.depth == pytest.approx(2 * 1.3954)
    assert big.design.cables.bending_cable_offset == pytest.approx(2 * 1.15)
    assert retube(big.design, 3.0, 2.5).design == d1


def test_similar_smaller_tube_keeps_each_notch_closure_angle(d1: Design) -> None:
    """Half the tube (OD and ID) with wide notches: the closure would double past 360 deg,
    so the widths are halved too and every notch closes through the same angle (r_t is
    homogeneous of degree 1 in the radii and the depth)."""
    wide = d1.with_values({"notches.depth": 1.2, "notches.width": 0.7})
    result = retube(wide, 1.5, 1.25)
    assert "notches.width" in [r.key for r in result.rescaled]
    assert result.design.notches.width == pytest.approx(0.35)
    assert result.design.notches.depth == pytest.approx(0.6)
    assert _closures(result.design) == pytest.approx(_closures(wide), rel=1e-9)
    assert math.degrees(sum(_closures(result.design))) <= 360.0


def test_stop_gap_is_scaled_when_it_governs_the_closure(d1: Design) -> None:
    gapped = d1.with_values({"notches.width": 0.7, "notches.stop_gap": 0.6})
    result = retube(gapped, 1.5, 1.2)
    assert result.design.notches.stop_gap == pytest.approx(0.3)
    assert result.design.notches.width == 0.7  # the gap closes the notch, not the width


def test_graded_depths_are_scaled_value_by_value(d1: Design) -> None:
    depths = [1.2 + 0.01 * j for j in range(12)]
    graded = d1.with_values({"notches.depth": depths})
    new = retube(graded, 2.0, 1.6).design.notches.depth
    assert isinstance(new, tuple) and len(new) == 12
    assert new == pytest.approx([round(d * 2.0 / 3.0, 4) for d in depths], abs=1e-12)


def test_a_cable_too_thick_for_the_new_bore_is_scaled_first(d1: Design) -> None:
    result = retube(d1, 2.0, 0.4)
    cables = result.design.cables
    assert cables.cable_diameter == pytest.approx(0.2 * 0.4 / 2.5)
    assert cables.bending_cable_offset <= 0.2 - 0.5 * cables.cable_diameter + 1e-12
    assert [r.key for r in result.rescaled][:2] == ["notches.depth", "cables.cable_diameter"]


@pytest.mark.parametrize(
    ("outer", "inner", "key", "words"),
    [
        (
            2.0,
            2.5,
            "tube.inner_diameter",
            "2.5 is out of range: must be > 0 and < outer_diameter 2",
        ),
        (math.nan, 1.0, "tube.outer_diameter", "nan is out of range: must be in (0, 50] mm"),
        (60.0, 2.0, "tube.outer_diameter", "60 is out of range"),
        (3.0, 0.0, "tube.inner_diameter", "0 is out of range"),
        (0.3, 0.2, "gripper.groove_half_angle", "change it first, then the tube"),
    ],
)
def test_bad_tubes_name_the_key_the_value_and_the_limit(
    d1: Design, outer: float, inner: float, key: str, words: str
) -> None:
    with pytest.raises(DesignError) as info:
        retube(d1, outer, inner)
    assert info.value.key == key
    assert words in str(info.value)
    assert "\n" not in str(info.value)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    outer=st.floats(1.0, 12.0),
    ratio=st.floats(0.55, 0.95),
    preset=st.sampled_from(["default", "unilateral-wrist", "d1-earlier"]),
)
def test_any_tube_gives_a_valid_design_or_names_the_key(
    outer: float, ratio: float, preset: str
) -> None:
    design = Design.preset(preset)
    inner = outer * ratio
    try:
        result = retube(design, outer, inner)
    except DesignError as exc:
        assert exc.key and "change it first" in str(exc)
        return
    new = result.design  # validated on construction
    assert new.tube.outer_diameter == outer and new.tube.inner_diameter == inner
    for r in result.rescaled:
        lo, hi = valid_range(new, r.key)[:2]
        for value in r.new if isinstance(r.new, tuple) else (r.new,):
            assert lo - 1e-9 <= value <= hi + 1e-9, (r.key, value, lo, hi)
    changed = _changed(design, new) - {"tube.outer_diameter", "tube.inner_diameter"}
    assert changed == {r.key for r in result.rescaled}
