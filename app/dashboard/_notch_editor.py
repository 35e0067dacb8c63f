"""Per-notch editing in the Notches folder: pick a per-notch key and a notch, type its value.

The value box always shows the value of the design at the selected notch (the selection
callbacks refresh it at once from the last design shown, which is cheap); an edit of the
box becomes a per-notch list with that one value changed (`with_notch_value`), applied by
the session like any other edit. Below it, the whole list, base first.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import viser
from notchtube.app.dashboard._controls import Edit, number, number_text, offered
from notchtube.solvers.design import (
    Design,
    DesignError,
    is_list,
    limit,
    limits_for,
    notch_values,
    with_notch_value,
)

PER_NOTCH_INPUTS: tuple[tuple[str, str], ...] = (
    ("notches.depth", "Depth (mm)"),
    ("notches.width", "Width (mm)"),
    ("notches.spacing", "Spacing after the notch (mm)"),
    ("notches.rest_angle", "Rest angle (deg)"),
)
"""(dotted key, choice label) of the keys edited per notch."""
KEY_LABEL = "Per-notch key"
NOTCH_LABEL = "Notch number"
VALUE_LABEL = "Value at this notch"
VALUE_STEP = 0.0001
"""Step of the value box, mm or deg: it shows (and takes) four decimals."""
_KEYS = {label: key for key, label in PER_NOTCH_INPUTS}
_LABELS = {key: label for key, label in PER_NOTCH_INPUTS}


def values_markdown(design: Design, key: str, index: int) -> str:
    """The whole list of `key` (base first), the selected value (0-based `index`) bold;
    each value shown to the key's slider step or the value box's `VALUE_STEP`, whichever
    is finer (a list shifted by the scalar slider holds values such as 1.2062944; the
    design keeps them exactly)."""
    values = notch_values(design, key)
    lim = limit(key)
    unit = lim.unit
    if not values:
        return f"*{_LABELS[key]}: none (a single notch has no ring after it).*"
    texts = [number_text(v, min(lim.step, VALUE_STEP)) for v in values]
    cells = [f"**{t}**" if j == index else t for j, t in enumerate(texts)]
    what = "ring after notch" if key == "notches.spacing" else "notch"
    if is_list(design, key):
        head = f"Per-notch list, {what} 1 → {len(values)} ({unit})"
    else:
        head = f"One value for every {what} ({unit}); setting one {what} makes it a per-notch list"
    return f"{head}: " + ", ".join(cells)


class NotchEditor:
    """The per-notch inputs of one tab (built in the current GUI container)."""

    def __init__(self, gui: viser.GuiApi, design: Design, on_change: Callable[[], None]) -> None:
        self._lock = threading.RLock()
        self._design = design
        self._showing: tuple[str, int] | None = None
        """(key, 0-based index) whose value the value box shows."""
        labels = tuple(label for _, label in PER_NOTCH_INPUTS)
        self.which = gui.add_dropdown(
            KEY_LABEL, labels, initial_value=labels[0], hint="The per-notch key to edit"
        )
        self.index = gui.add_number(
            NOTCH_LABEL, 1, min=1, max=max(1, design.notches.count), step=1, hint="1 = base"
        )
        self.value = gui.add_number(VALUE_LABEL, 0.0, step=VALUE_STEP, hint="Set this notch only")
        self.values = gui.add_markdown("")
        self.which.on_update(lambda _e: self._select())
        self.index.on_update(lambda _e: self._select())
        self.value.on_update(lambda _e: on_change())
        self.show(design)

    # -- reading ------------------------------------------------------------------------
    def _selection(self) -> tuple[str, int] | None:
        """The selected (key, 0-based index), or None for a value the panel did not offer."""
        try:
            label = offered(KEY_LABEL, self.which.value, tuple(_KEYS))
            index = int(number(NOTCH_LABEL, self.index.value)) - 1
        except DesignError:
            return None
        return _KEYS[label], index

    def override(self, design: Design) -> Edit | None:
        """The edit when the value box was changed away from `design`'s value at the
        notch it shows (a changed selection is not an edit). DesignError for a value
        that is not a number."""
        with self._lock:
            selection, showing = self._selection(), self._showing
        if selection is None or selection != showing:
            return None
        key, index = selection
        values = notch_values(design, key)
        if not 0 <= index < len(values):
            return None
        label = f"{_LABELS[key]} of notch {index + 1}"
        entered = number(f"{key}[{index + 1}]", self.value.value)
        if entered == values[index]:
            return None
        new = with_notch_value(design, key, index, entered)
        name = key.partition(".")[2].replace("_", " ")
        note = f"Set the {name} of notch {index + 1} to {entered:g} {limit(key).unit}."
        return Edit(key, label, list(new), entered, note)

    # -- writing ------------------------------------------------------------------------
    def _select(self) -> None:
        """Selection callback: show the selected value of the last design shown."""
        with self._lock:
            self._refresh(self._design)

    def show(self, design: Design) -> None:
        """Show `design` (its value at the selected notch, the list, the ranges)."""
        with self._lock:
            self._design = design
            self._refresh(design)

    def _refresh(self, design: Design) -> None:
        selection = self._selection()
        if selection is None:  # a crafted selection: back to the first key, notch 1
            self.which.value = PER_NOTCH_INPUTS[0][1]
            selection = (PER_NOTCH_INPUTS[0][0], 0)
        key, index = selection
        values = notch_values(design, key)
        last = max(1, len(values))
        index = min(max(index, 0), last - 1)
        _set(self.index, "max", last)
        _set(self.index, "value", index + 1)
        if values:
            rng = limits_for(design, key)
            value = values[index]
            _set(self.value, "step", rng.step)
            lo, hi = min(rng.lo, value), max(rng.hi, value)
            if self.value.max is not None and lo > self.value.max:  # never min > max
                _set(self.value, "max", hi)
                _set(self.value, "min", lo)
            else:
                _set(self.value, "min", lo)
                _set(self.value, "max", hi)
            _set(self.value, "value", value)
        _set(self.value, "disabled", not values)
        self._showing = (key, index)
        text = values_markdown(design, key, index)
        _set(self.values, "content", text)


def _set(handle: Any, name: str, value: Any) -> None:
    """Set a handle property only when it changes (each set is a message to the browser)."""
    if getattr(handle, name) != value:
        setattr(handle, name, value)
