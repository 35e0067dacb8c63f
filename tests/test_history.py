"""Undo/redo history of the dashboard (app/dashboard/_history.py), without a browser."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from notchtube.app.dashboard._history import COALESCE_S, History

K = frozenset({"cables.bending_tension"})
D = frozenset({"notches.depth"})


def test_undo_redo_walk_the_recorded_values() -> None:
    h = History("a")
    assert not h.can_undo and not h.can_redo and h.undo() is None and h.redo() is None
    assert h.record("b", K, 1.0) and h.record("c", D, 2.0)
    assert h.undo() == "b" and h.undo() == "a" and h.undo() is None
    assert h.current == "a" and h.can_redo and not h.can_undo
    assert h.redo() == "b" and h.redo() == "c" and h.redo() is None
    assert h.position == (2, 3)


def test_committing_the_undone_value_records_nothing() -> None:
    h = History("a")
    h.record("b", K, 1.0)
    target = h.undo()
    assert not h.record(target, K, 1.1)  # the session commits the undo: no new entry
    assert h.position == (0, 2) and h.can_redo


def test_a_new_change_after_undo_drops_the_redo_branch() -> None:
    h = History("a")
    h.record("b", K, 1.0)
    h.record("c", D, 2.0)
    h.undo()
    assert h.record("x", D, 3.0)
    assert not h.can_redo and h.current == "x"
    assert h.undo() == "b" and h.undo() == "a"


def test_a_drag_of_one_slider_is_one_step() -> None:
    h = History(0.0)
    t = 10.0
    for value in (0.1, 0.2, 0.3, 0.4):  # 0.2 s apart: one continuous drag
        t += 0.2
        h.record(value, K, t)
    assert h.position == (1, 2) and h.current == 0.4
    assert h.undo() == 0.0


def test_changes_apart_in_time_or_key_are_separate_steps() -> None:
    h = History(0)
    h.record(1, K, 1.0)
    h.record(2, K, 1.0 + COALESCE_S)  # exactly the coalescing time later: a new step
    h.record(3, D, 1.0 + COALESCE_S + 0.1)  # another key right after: a new step
    h.record(4, K | D, 1.0 + COALESCE_S + 0.2)  # other key set: a new step
    assert len(h) == 5
    assert [h.undo() for _ in range(4)] == [3, 2, 1, 0]


def test_no_coalescing_into_the_first_entry_after_undo_or_after_a_barrier() -> None:
    h = History(0)
    h.record(1, K, 1.0)
    h.undo()  # back at the origin
    h.record(2, K, 1.1)  # a new step, not a rewrite of the origin
    assert h.position == (1, 2) and h.undo() == 0
    h.redo()
    h.record(3, K, 1.2)  # after a redo: the redone entry is kept
    assert h.position == (2, 3)
    h.barrier()  # e.g. a preset was loaded
    h.record(4, K, 1.3)
    assert h.position == (3, 4)


def test_the_history_is_bounded_and_keeps_its_origin() -> None:
    h = History(-1, steps=10)
    for i in range(25):
        h.record(i, frozenset({i}), float(i))
    assert len(h) == 10 and h.current == 24
    values = [h.undo() for _ in range(9)]
    assert values == list(range(23, 14, -1)) and h.undo() is None
    assert h.origin == -1
    with pytest.raises(ValueError, match="steps"):
        History(0, steps=1)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.one_of(
            st.tuples(st.just("record"), st.integers(0, 5), st.sampled_from("ab")),
            st.tuples(st.just("undo"), st.just(0), st.just("")),
            st.tuples(st.just("redo"), st.just(0), st.just("")),
        ),
        max_size=60,
    )
)
def test_history_matches_a_plain_list_model(ops: list[tuple[str, int, str]]) -> None:
    """Without coalescing (records 1 s apart) the history is a list and a cursor."""
    h: History[int] = History(0, steps=1000)
    model, cursor, t = [0], 0, 0.0
    for op, value, key in ops:
        t += 1.0
        if op == "record":
            changed = h.record(value, frozenset(key), t)
            assert changed == (value != model[cursor])
            if changed:
                del model[cursor + 1 :]
                model.append(value)
                cursor = len(model) - 1
        elif op == "undo":
            expected = model[cursor - 1] if cursor > 0 else None
            assert h.undo() == expected
            cursor = max(cursor - 1, 0)
        else:
            expected = model[cursor + 1] if cursor + 1 < len(model) else None
            assert h.redo() == expected
            cursor = min(cursor + 1, len(model) - 1)
        assert h.current == model[cursor] and h.position == (cursor, len(model))
