"""Per-notch lists (solvers/design/_pernotch.py): shifting a graded list keeps its
differences and stops at the first value's limit; one value is set in place."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from notchtube.solvers.design import (
    Design,
    DesignError,
    is_list,
    limits_for,
    mean_range,
    mean_value,
    notch_values,
    resample,
    resampled_lists,
    shift_to_mean,
    valid_range,
    with_notch_value,
)

DEPTHS = [1.30 + 0.01 * j for j in range(12)]


@pytest.fixture(scope="module")
def graded(d1: Design) -> Design:
    return d1.with_values({"notches.depth": DEPTHS})


def test_values_and_mean(d1: Design, graded: Design) -> None:
    assert not is_list(d1, "notches.depth") and is_list(graded, "notches.depth")
    assert notch_values(d1, "notches.depth") == (1.3954,) * 12
    assert len(notch_values(d1, "notches.spacing")) == 11
    assert mean_value(graded, "notches.depth") == pytest.approx(sum(DEPTHS) / 12)
    with pytest.raises(ValueError, match="not a per-notch key"):
        notch_values(d1, "tube.outer_diameter")


def test_shift_keeps_the_grading(graded: Design) -> None:
    mean = mean_value(graded, "notches.depth")
    shift = shift_to_mean(graded, "notches.depth", mean - 0.05)
    assert not shift.limited and shift.delta == pytest.approx(-0.05)
    assert [b - a for a, b in zip(DEPTHS, shift.values, strict=True)] == pytest.approx([-0.05] * 12)
    moved = graded.with_values({"notches.depth": list(shift.values)})
    assert mean_value(moved, "notches.depth") == pytest.approx(mean - 0.05)


def test_shift_stops_at_the_minimum_beam_limit(graded: Design) -> None:
    """The deepest notch (1.41 mm) reaches the min-beam limit (1.44 mm for D1) first."""
    deepest = valid_range(graded, "notches.depth").hi
    assert deepest == pytest.approx(1.44, abs=1e-9)
    shift = shift_to_mean(graded, "notches.depth", mean_value(graded, "notches.depth") + 0.2)
    assert shift.limited and shift.requested == pytest.approx(0.2)
    assert shift.delta == pytest.approx(deepest - max(DEPTHS))
    assert max(shift.values) == pytest.approx(deepest)
    graded.with_values({"notches.depth": list(shift.values)})  # valid


def test_mean_range_ends_are_valid_shifts(graded: Design) -> None:
    lo, hi = limits_for(graded, "notches.depth")[:2]
    low, high = mean_range(graded, "notches.depth", lo, hi)
    spread_low = mean_value(graded, "notches.depth") - min(DEPTHS)
    assert low == pytest.approx(lo + spread_low)
    for end in (low, high):
        shift = shift_to_mean(graded, "notches.depth", end)
        assert not shift.limited
        assert min(shift.values) >= lo - 1e-12 and max(shift.values) <= hi + 1e-12
        graded.with_values({"notches.depth": list(shift.values)})


def test_one_value_set_in_place(d1: Design) -> None:
    values = with_notch_value(d1, "notches.width", 2, 0.3)
    assert values == (0.25, 0.25, 0.3) + (0.25,) * 9
    design = d1.with_values({"notches.width": list(values)})
    assert design.notches.widths[2] == 0.3 and is_list(design, "notches.width")
    with pytest.raises(DesignError) as info:
        with_notch_value(d1, "notches.spacing", 11, 0.5)
    assert info.value.key == "notches.spacing[12]" and "the list has 11" in str(info.value)


@settings(
    max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(target=st.floats(-5.0, 5.0), key=st.sampled_from(["notches.depth", "notches.spacing"]))
def test_any_shift_target_gives_a_valid_list(graded: Design, target: float, key: str) -> None:
    shift = shift_to_mean(graded, key, target)
    lo, hi = valid_range(graded, key)[:2]
    assert all(lo - 1e-12 <= v <= hi + 1e-12 for v in shift.values)
    before = notch_values(graded, key)
    diffs = [b - a for a, b in zip(before, shift.values, strict=True)]
    assert max(diffs) - min(diffs) < 1e-9  # one shift for every value
    graded.with_values({key: list(shift.values)})


def test_resample_keeps_the_ends_and_a_linear_grading() -> None:
    assert resample((1.0, 2.0, 3.0), 5) == (1.0, 1.5, 2.0, 2.5, 3.0)
    assert resample((1.0, 3.0), 3) == (1.0, 2.0, 3.0)
    assert resample((1.2,), 4) == (1.2,) * 4
    linear = tuple(1.3 + 0.01 * j for j in range(12))
    assert resample(linear, 20) == pytest.approx([1.3 + 0.11 * k / 19 for k in range(20)])
    assert resample(resample(linear, 23), 12) == pytest.approx(linear)  # linear: exact


def test_resampled_lists_fit_a_new_count(graded: Design) -> None:
    lists = resampled_lists(graded, 20)
    assert set(lists) == {"notches.depth"} and len(lists["notches.depth"]) == 20
    spaced = graded.with_values({"notches.spacing": [0.7 + 0.01 * j for j in range(11)]})
    lists = resampled_lists(spaced, 5)
    assert len(lists["notches.spacing"]) == 4 and len(lists["notches.depth"]) == 5
    spaced.with_values({"notches.count": 5, **lists})  # valid
    assert resampled_lists(Design.default(), 20) == {}
