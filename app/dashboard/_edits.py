"""Panel edits applied to the last good design: the valid ones apply, each invalid one is
rejected with its reason, so the panel never shows a value the design does not have.

The session reverts the input of every rejected edit to the design's value and names it in
the status line (label, key, value and limit). No viser here: pure functions of designs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from notchtube.app.dashboard._controls import Edit
from notchtube.app.dashboard.text import error_text, quoted
from notchtube.solvers.design import Design, DesignError

TUBE_KEYS = ("tube.outer_diameter", "tube.inner_diameter")
"""Keys whose rejection points to the Change tube action."""


@dataclass(frozen=True)
class Rejected:
    """An input whose value was not applied."""

    key: str
    """Dotted design key of the input."""
    label: str
    """The input's label."""
    entered: Any
    """What the input showed."""
    error: DesignError
    """Why: the key (possibly another one the value makes invalid), value and limit."""

    def text(self) -> str:
        """One markdown-safe clause naming the input, the value entered and the reason."""
        entered = self.entered
        if isinstance(entered, bool) or not isinstance(entered, int | float):
            shown = quoted(entered)
        else:
            shown = str(entered) if isinstance(entered, int) else f"{entered:g}"
        return f"{self.label} {shown} was not applied: {error_text(self.error)}"


@dataclass(frozen=True)
class Outcome:
    """What `apply_edits` made of the edits."""

    design: Design
    """The base design with every applied edit."""
    applied: tuple[Edit, ...]
    rejected: tuple[Rejected, ...]


def apply_edits(base: Design, edits: Sequence[Edit]) -> Outcome:
    """Apply `edits` to `base`: all at once when they validate together, else one by one
    in order (again while a pass applies one more: an edit may need an earlier one), each
    on top of those already applied. An edit that never validates is rejected with the
    error of its last attempt."""
    if not edits:
        return Outcome(base, (), ())
    try:
        return Outcome(base.with_values(_values(edits)), tuple(edits), ())
    except DesignError:
        pass
    design, applied = base, []
    pending, errors = list(edits), dict[str, DesignError]()
    progress = True
    while pending and progress:
        progress = False
        for edit in list(pending):
            values = _values((*applied, edit))
            try:
                design = base.with_values(values)
            except DesignError as exc:
                errors[edit.key] = exc
                continue
            applied.append(edit)
            pending.remove(edit)
            progress = True
    rejected = tuple(Rejected(e.key, e.label, e.entered, errors[e.key]) for e in pending)
    return Outcome(design, tuple(applied), rejected)


def _values(edits: Sequence[Edit]) -> dict[str, Any]:
    """Every dotted key the edits set (a later edit of a key wins)."""
    out: dict[str, Any] = {}
    for edit in edits:
        out.update(edit.values())
    return out


def rejection_notice(rejected: Sequence[Rejected]) -> str:
    """The status line for rejected inputs: each named with its reason, and what happened."""
    hint = ""
    if any(r.key in TUBE_KEYS for r in rejected):
        hint = " To change both diameters at once use Change tube (Design › Tube)."
    fields = "field shows its value" if len(rejected) == 1 else "fields show their values"
    return (
        "**Error:** "
        + " · ".join(r.text() for r in rejected)
        + f" — kept the last good design; the {fields} again.{hint}"
    )
