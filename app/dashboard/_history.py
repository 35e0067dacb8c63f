"""Undo/redo history of one tab's committed designs: bounded, with slider drags coalesced.

Pure (no viser, no designs, no threads): the values are opaque and compared with ``==``.
The session records every design it commits (`History.record`); Undo and Redo move a
cursor and hand back the value to load, which, once committed, equals the current entry
and so records nothing. A run of changes to the same keys closer together than
`COALESCE_S` (one continuous slider drag) is one step. Not thread-safe: the caller
serialises access.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass
from typing import Generic, TypeVar

T = TypeVar("T")

HISTORY_STEPS = 100
"""Most entries kept (the oldest are dropped; the origin is kept for Reset)."""
COALESCE_S = 0.5
"""s: a change to the same keys within this time of the previous one joins its step."""


@dataclass(frozen=True)
class Step(Generic[T]):
    """One entry of the history."""

    value: T
    keys: frozenset[Hashable]
    """What changed from the entry before (empty for the first entry)."""
    at: float
    """s (any monotonic clock), when the entry was last recorded or extended."""


class History(Generic[T]):
    """Entries ``[0 .. len)``, a cursor on the current one, and the origin (the value the
    history started from, what Reset returns to)."""

    def __init__(
        self,
        initial: T,
        *,
        steps: int = HISTORY_STEPS,
        coalesce_s: float = COALESCE_S,
        now: float = 0.0,
    ) -> None:
        if steps < 2:
            raise ValueError(f"steps: {steps} is too few; a history needs at least 2")
        self._steps = steps
        self._coalesce_s = coalesce_s
        self._entries: list[Step[T]] = [Step(initial, frozenset(), now)]
        self._cursor = 0
        self._join = False  # may the next record extend the current entry?
        self.origin = initial
        """The value the history started from (Reset)."""

    # -- reading ------------------------------------------------------------------------
    @property
    def current(self) -> T:
        """The value at the cursor (what the tab shows once its load is committed)."""
        return self._entries[self._cursor].value

    @property
    def can_undo(self) -> bool:
        """True when there is an earlier entry."""
        return self._cursor > 0

    @property
    def can_redo(self) -> bool:
        """True when an undone entry can be redone."""
        return self._cursor < len(self._entries) - 1

    @property
    def position(self) -> tuple[int, int]:
        """(cursor, number of entries): entry ``cursor`` of ``[0, entries)`` is current."""
        return self._cursor, len(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    # -- writing ------------------------------------------------------------------------
    def record(self, value: T, keys: frozenset[Hashable], now: float) -> bool:
        """Record a committed `value` that changed `keys` at time `now` (s).

        Nothing happens when `value` equals the current entry (e.g. an undo being
        committed). Otherwise the entries after the cursor (undone ones) are dropped and
        `value` becomes a new entry, or replaces the current one when it changes the
        same non-empty `keys` within `coalesce_s` of it, the current entry is not the
        first one and no `barrier` came in between. Returns True when an entry was added
        or replaced."""
        if value == self.current:
            return False
        del self._entries[self._cursor + 1 :]
        top = self._entries[self._cursor]
        if (
            self._join
            and self._cursor > 0
            and keys
            and keys == top.keys
            and 0.0 <= now - top.at < self._coalesce_s
        ):
            self._entries[self._cursor] = Step(value, keys, now)
            return True
        self._entries.append(Step(value, frozenset(keys), now))
        if len(self._entries) > self._steps:
            del self._entries[0]
        self._cursor = len(self._entries) - 1
        self._join = True
        return True

    def barrier(self) -> None:
        """The next `record` starts a new entry (a load, an undo, a redo)."""
        self._join = False

    def undo(self) -> T | None:
        """Move back one entry; its value, or None when there is none."""
        if not self.can_undo:
            return None
        self._cursor -= 1
        self._join = False
        return self.current

    def redo(self) -> T | None:
        """Move forward one entry; its value, or None when there is none."""
        if not self.can_redo:
            return None
        self._cursor += 1
        self._join = False
        return self.current
