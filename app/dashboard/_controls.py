"""Design-key controls: the slider/dropdown/text specs and the handle <-> design mapping.

Reads and writes GUI handle values against dotted design keys; never builds a Design
itself (the session validates) and never does heavy work in a callback.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import viser
from notchtube.solvers.design import (
    PER_NOTCH,
    Design,
    DesignError,
    SliderRange,
    excerpt,
    is_list,
    limit,
    limits_for,
    mean_range,
    resampled_lists,
    shift_to_mean,
)

NUMBERS_TEXT_CHARS = 1000
"""Longest text of a list-valued input (e.g. needle diameters), characters."""


@dataclass(frozen=True)
class ControlSpec:
    """One GUI input bound to one dotted design key. A slider's range, step and unit come
    from the design-key table for the current design (`limits_for`), not from here."""

    key: str
    """Dotted design key, e.g. ``notches.count``."""
    label: str
    """Label shown in the panel (unique: the browser tests select by it)."""
    kind: str = "slider"
    """"slider", "int" (integer slider), "dropdown" or "numbers" (comma-separated list)."""
    hint: str | None = None
    """Hover text (default: the key's help in the design-key table)."""

    @property
    def options(self) -> tuple[str, ...]:
        """Dropdown choices (the key's choices in the design-key table)."""
        return limit(self.key).choices if self.kind == "dropdown" else ()

    def slider_range(self, design: Design) -> SliderRange:
        """(lo, hi, step, unit, help) of a slider for `design`."""
        return limits_for(design, self.key)

    def hover(self) -> str:
        """The hover text: `hint`, else the key's help and unit."""
        if self.hint is not None:
            return self.hint
        lim = limit(self.key)
        return f"{lim.help} ({lim.unit})" if lim.unit else lim.help


S = ControlSpec

DESIGN_CONTROLS: tuple[tuple[str, tuple[ControlSpec, ...]], ...] = (
    (
        "Tube",
        (
            S("tube.outer_diameter", "Outer diameter (mm)"),
            S("tube.inner_diameter", "Inner diameter (mm)"),
        ),
    ),
    (
        "Material",
        (
            S("material.youngs_modulus", "Young's modulus E1 (MPa)"),
            S("material.first_yield_stress", "First yield stress (MPa)"),
            S("material.plateau_modulus", "Plateau modulus E2 (MPa)"),
            S("material.recoverable_strain", "Recoverable strain"),
            S("material.poisson_ratio", "Poisson ratio"),
        ),
    ),
    (
        "Notches",
        (
            S("notches.pattern", "Pattern", kind="dropdown"),
            S("notches.walls", "Walls", kind="dropdown"),
            S("notches.count", "Notch count", kind="int"),
            S(
                "notches.depth",
                "Notch depth (mm)",
                hint="bilateral: per side; unilateral: across the diameter; at most the "
                "depth that leaves manufacturing.min_beam_width at the ID",
            ),
            S("notches.width", "Notch width (mm)"),
            S("notches.spacing", "Notch spacing (mm)"),
            S("notches.base_length", "Base length (mm)"),
            S("notches.tip_length", "Tip length (mm)"),
        ),
    ),
    (
        "Cables",
        (
            S(
                "cables.bending_cable_offset",
                "Bending cable offset (mm)",
                hint="from the tube axis, on the +x wall; at most inner radius minus cable radius",
            ),
            S("cables.cable_diameter", "Cable diameter (mm)"),
        ),
    ),
)

ACTUATION_CONTROLS: tuple[ControlSpec, ...] = (
    S("cables.bending_tension", "Bending tension (N)"),
    S("cables.gripper_tension", "Gripper tension (N)"),
    S("cables.friction", "Friction coefficient"),
)

GRIPPER_CONTROLS: tuple[ControlSpec, ...] = (
    S("gripper.jaw_angle", "Jaw angle (deg)"),
    S("gripper.input_force", "Input force (N)"),
    S(
        "gripper.needle_diameters",
        "Needle diameters (mm)",
        kind="numbers",
        hint="comma-separated, e.g. 0.4, 0.8",
    ),
)

LOAD_CONTROLS: tuple[ControlSpec, ...] = (
    S("load.transverse_tip_force", "Transverse tip force (N)"),
    S("load.safety_factor", "Safety factor"),
)


def all_controls() -> tuple[ControlSpec, ...]:
    """Every design control, in panel order (tests)."""
    design = tuple(spec for _, specs in DESIGN_CONTROLS for spec in specs)
    return (*ACTUATION_CONTROLS, *design, *GRIPPER_CONTROLS, *LOAD_CONTROLS)


@dataclass(frozen=True)
class Edit:
    """One input the user moved away from the design, parsed into a design value."""

    key: str
    """Dotted design key."""
    label: str
    """The input's label (what the status line calls it)."""
    value: Any
    """The design value to set (a list for a per-notch list)."""
    entered: Any
    """What the input shows (the slider value, the typed text)."""
    note: str = ""
    """What the edit did beyond setting the value (a shifted per-notch list), or ""."""
    also: tuple[tuple[str, Any], ...] = ()
    """Further (dotted key, value) pairs that apply with this edit or not at all (the
    per-notch lists resampled for a new notch count)."""

    def values(self) -> dict[str, Any]:
        """Every dotted key this edit sets, with its value."""
        return {self.key: self.value, **dict(self.also)}


def per_notch_key(key: str) -> bool:
    """Whether a dotted key may be a per-notch list (depth, width, spacing, rest angle)."""
    section, _, name = key.partition(".")
    return section == "notches" and name in PER_NOTCH


def number(key: str, value: Any) -> float:
    """`value` as a finite float, else a DesignError naming the input and the value (a
    crafted client can send anything as a slider value)."""
    try:
        result = float(value)
    except (TypeError, ValueError):
        result = math.nan
    if isinstance(value, bool) or not math.isfinite(result):
        raise DesignError(key, f"{excerpt(value)} is not a finite number")
    return result


def design_value(design: Design, key: str) -> Any:
    """The value of a dotted key in a design (tuples for per-notch lists)."""
    section, _, name = key.partition(".")
    return getattr(getattr(design, section), name)


def _mean(value: Any) -> Any:
    if isinstance(value, tuple):
        return float(sum(value) / len(value)) if value else 0.0
    return value


def _format_numbers(values: tuple[float, ...]) -> str:
    return ", ".join(f"{v:g}" for v in values)


def offered(key: str, value: Any, options: Sequence[str]) -> str:
    """`value` when it is one of the `options` the panel offered, else a DesignError naming
    the input, the value and the choices. Every dropdown value the server uses goes
    through this: a crafted client can send any value (and viser lets it rewrite the
    handle's own option list, so the handle is no reference)."""
    if isinstance(value, str) and value in options:
        return value
    raise DesignError(key, f"{excerpt(value)} is not one of the choices ({', '.join(options)})")


def bounded(key: str, value: Any, lo: float, hi: float) -> float:
    """`value` as a float when it is a finite number in [lo, hi] (the range the panel
    offered), else a DesignError naming the input, the value and the range."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if isinstance(value, bool) or not lo <= number <= hi:
        raise DesignError(key, f"{excerpt(value)} is outside the offered range {lo:g} to {hi:g}")
    return number


def parse_numbers(key: str, text: str) -> list[float]:
    """Comma- or space-separated numbers (a list-valued key typed by hand)."""
    if len(text) > NUMBERS_TEXT_CHARS:
        raise DesignError(
            key, f"{len(text)} characters typed; the limit is {NUMBERS_TEXT_CHARS} characters"
        )
    parts = [p for p in text.replace(",", " ").split() if p]
    values: list[float] = []
    for part in parts:
        try:
            value = float(part)
        except ValueError:
            raise DesignError(key, f"{part!r} is not a number (type e.g. 0.4, 0.8)") from None
        if not math.isfinite(value):
            raise DesignError(key, f"{part!r} is not a finite number")
        values.append(value)
    if not values:
        raise DesignError(key, "needs at least one number")
    return values


MAX_DECIMALS = 12
"""Most decimal places a shown number keeps (below the 1e-12 rounding of per-notch lists)."""


def step_decimals(step: float) -> int:
    """Decimal places of a slider `step` (0.005 -> 3, 0.1 -> 1, 500 -> 0), at most
    `MAX_DECIMALS`: the precision a number of that key is shown with."""
    digits = 0
    while digits < MAX_DECIMALS and abs(step - round(step, digits)) > 1e-9 * abs(step):
        digits += 1
    return digits


def shown_number(value: float, step: float) -> float:
    """`value` rounded to the decimals of `step`, for display only (0.30000000000000004
    -> 0.3, a list mean 1.2448559 -> 1.2449 for a 0.0001 mm step); never validated."""
    return round(float(value), step_decimals(step)) + 0.0  # + 0.0: no -0.0


def number_text(value: float, step: float) -> str:
    """`value` as text with at most the decimals of `step`, trailing zeros dropped."""
    text = f"{shown_number(value, step):.{step_decimals(step)}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


NOISE = 1e-9
"""Fraction of a grid unit by which an exact bound may miss a round end through float
round-off (1.5499999999999998 for 1.65 - 0.1); such an end is kept when it validates."""


def _inward(
    lo: float, hi: float, unit: float, decimals: int, valid: Callable[[float], bool]
) -> tuple[float, float] | None:
    """(lo, hi) moved inward onto multiples of `unit` (cleaned to `decimals` places). An
    end outside the exact bound is stepped inside, unless it misses the bound by float
    round-off only and `valid` accepts it (validation keeps exact limits: this never
    offers a value it rejects). None when no multiple of `unit` lies inside."""
    low = round(math.ceil(lo / unit - 1e-6) * unit, decimals)
    if low < lo and not (lo - low <= NOISE * unit and valid(low)):
        low = round(low + unit, decimals)
    high = round(math.floor(hi / unit + 1e-6) * unit, decimals)
    if high > hi and not (high - hi <= NOISE * unit and valid(high)):
        high = round(high - unit, decimals)
    return (low + 0.0, high + 0.0) if low <= high else None


def rounded_bounds(
    lo: float, hi: float, step: float, valid: Callable[[float], bool] = lambda _v: False
) -> tuple[float, float]:
    """The slider ends shown for the exact range [lo, hi]: moved inward onto the `step`
    grid (0.20000000000000018 -> 0.2, 0.7853981633966629 -> 0.785 for a 0.005 step), so
    every value the slider offers still passes validation, which keeps the exact limits;
    `valid(value)` says whether a round end just outside [lo, hi] by float round-off
    validates. A range with no multiple of the step inside takes the next finer decimal
    that fits; a single point (lo == hi, a list as wide as its range) is rounded like a
    value."""
    if lo == hi:
        return shown_number(lo, step), shown_number(hi, step)
    decimals = step_decimals(step)
    grids = [(step, decimals)] + [(10.0**-d, d) for d in range(decimals + 1, MAX_DECIMALS + 1)]
    for unit, places in grids:
        ends = _inward(lo, hi, unit, places, valid)
        if ends is not None:
            return ends
    return lo, hi


def _validates(spec: ControlSpec, design: Design, value: float) -> bool:
    """Whether moving the slider of `spec` to `value` gives a valid design (a per-notch
    list shifted to that mean in full, else the key set to it)."""
    try:
        if per_notch_key(spec.key) and is_list(design, spec.key):
            shift = shift_to_mean(design, spec.key, value)
            if shift.limited:
                return False
            design.with_values({spec.key: list(shift.values)})
        else:
            design.with_values({spec.key: value})
    except DesignError:
        return False
    return True


def slider_bounds(spec: ControlSpec, design: Design) -> tuple[float, float]:
    """(lo, hi) of a slider for `design`: the key's range (`limits_for`), or for a
    per-notch list the means a shift of the whole list can reach within it; moved inward
    onto the key's step for display (`rounded_bounds`)."""
    rng = spec.slider_range(design)
    lo, hi = rng.lo, rng.hi
    if per_notch_key(spec.key) and is_list(design, spec.key):
        lo, hi = mean_range(design, spec.key, lo, hi)
    return rounded_bounds(lo, hi, rng.step, lambda value: _validates(spec, design, value))


class Control:
    """A GUI handle bound to a design key: shows design values, reports user changes."""

    def __init__(self, spec: ControlSpec, handle: Any) -> None:
        self.spec = spec
        self.handle = handle

    @classmethod
    def add(
        cls, gui: viser.GuiApi, spec: ControlSpec, design: Design, on_change: Callable[[], None]
    ) -> Control:
        """Create the handle in the current GUI container, showing `design`'s value."""
        value = cls._shown(spec, design)
        hint = spec.hover()
        if spec.kind == "dropdown":
            handle = gui.add_dropdown(spec.label, spec.options, initial_value=value, hint=hint)
        elif spec.kind == "numbers":
            handle = gui.add_text(spec.label, value, hint=hint)
        elif spec.kind == "int":
            rng = spec.slider_range(design)
            lo, hi = int(min(rng.lo, value)), int(max(rng.hi, value))
            handle = gui.add_slider(spec.label, lo, hi, int(rng.step), int(value), hint=hint)
        else:
            rng = spec.slider_range(design)
            lo, hi = slider_bounds(spec, design)
            lo, hi = min(lo, value), max(hi, value)
            handle = gui.add_slider(
                spec.label, float(lo), float(hi), float(rng.step), float(value), hint=hint
            )
        handle.on_update(lambda _event: on_change())
        return cls(spec, handle)

    @staticmethod
    def _shown(spec: ControlSpec, design: Design) -> Any:
        value = design_value(design, spec.key)
        if spec.kind == "numbers":
            return _format_numbers(value)
        if spec.kind == "int":
            return int(value)
        if spec.kind == "dropdown":
            return str(value)
        if isinstance(value, tuple):  # the mean of a per-notch list, rounded for display
            return shown_number(_mean(value), limit(spec.key).step)
        return float(value)

    def shown(self, design: Design) -> Any:
        """The value this control displays for `design` (the mean of a per-notch list)."""
        return self._shown(self.spec, design)

    def slider_bounds(self, design: Design) -> tuple[float, float]:
        """(lo, hi) of this slider for `design` (`slider_bounds`)."""
        return slider_bounds(self.spec, design)

    def _set_bounds(self, lo: float, hi: float) -> None:
        if self.spec.kind == "int":
            lo, hi = int(lo), int(hi)
        order = ("max", "min") if lo > self.handle.max else ("min", "max")
        for name in order:  # never min > max in between
            bound = lo if name == "min" else hi
            if getattr(self.handle, name) != bound:
                setattr(self.handle, name, bound)

    def show(self, design: Design) -> None:
        """Display `design`'s value; a slider takes the range computed for `design`,
        widened when the value is outside it."""
        value = self.shown(design)
        if self.spec.kind in ("slider", "int"):
            lo, hi = self.slider_bounds(design)
            self._set_bounds(min(lo, value), max(hi, value))
        self.handle.value = value

    def show_range(self, design: Design) -> None:
        """Give a slider the range computed for `design` (its value untouched; the range
        is widened to hold the design's value and the value the handle shows)."""
        if self.spec.kind not in ("slider", "int"):
            return
        lo, hi = self.slider_bounds(design)
        values = [self.shown(design)]
        with contextlib.suppress(DesignError):  # a crafted value: the next update rejects it
            values.append(number(self.spec.key, self.handle.value))
        self._set_bounds(min(lo, *values), max(hi, *values))

    def override(self, design: Design) -> Edit | None:
        """The edit, when the user moved this control away from `design` (None when it
        shows `design`'s value). A slider over a per-notch list shifts the whole list by
        the difference from its mean (within the key's limits) instead of flattening it.
        Raises DesignError for a value that cannot be parsed."""
        current = self.handle.value
        if current == self.shown(design):
            return None
        spec = self.spec
        if spec.kind == "numbers":
            return Edit(spec.key, spec.label, parse_numbers(spec.key, str(current)), current)
        if spec.kind == "dropdown":
            return Edit(spec.key, spec.label, offered(spec.key, current, spec.options), current)
        if per_notch_key(spec.key) and is_list(design, spec.key):
            return self._shift(design, number(spec.key, current))
        if spec.key == "notches.count":
            return _count_edit(spec, design, current)
        return Edit(spec.key, spec.label, current, current)

    def _shift(self, design: Design, mean: float) -> Edit:
        """Shift the per-notch list of this control's key so its mean becomes `mean`."""
        shift = shift_to_mean(design, self.spec.key, mean)
        unit = limit(self.spec.key).unit
        name = self.spec.key.partition(".")[2].replace("_", " ")
        note = (
            f"Shifted all {len(shift.values)} per-notch {name} values by {shift.delta:+.4g} "
            f"{unit} (the grading is kept)"
        )
        if shift.limited:
            note += (
                f"; {shift.requested:+.4g} {unit} would take a value past its limit, so the "
                "shift stops there"
            )
        return Edit(self.spec.key, self.spec.label, list(shift.values), mean, note + ".")


def _count_edit(spec: ControlSpec, design: Design, count: Any) -> Edit:
    """A new notch count; the design's per-notch lists are resampled to it in the same
    edit (linear interpolation, base and tip values kept)."""
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 1000:
        return Edit(spec.key, spec.label, count, count)  # validation names the limit
    lists = resampled_lists(design, count)
    if not lists:
        return Edit(spec.key, spec.label, count, count)
    names = ", ".join(key.partition(".")[2].replace("_", " ") for key in lists)
    note = (
        f"Resampled the per-notch {names} list{'s' if len(lists) > 1 else ''} to {count} notches."
    )
    return Edit(spec.key, spec.label, count, count, note, tuple(lists.items()))
