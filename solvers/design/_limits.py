"""The one table of design keys: unit, valid range, slider range and help of every key.

Each key's `Limit` lives in the field metadata of its schema dataclass (`_schema.py`), so
a key and its limits are declared together. Validation (`_validate.py`), the dashboard's
sliders (`limits_for`), the CLI help and the README key table (`scripts/keys_table.py`)
all read it. Bounds that depend on the design (ID < OD, depth up to the minimum-beam
limit, ...) are callables of the `Design`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any, NamedTuple

if TYPE_CHECKING:
    from notchtube.solvers.design._schema import Design

MAX_NAME_CHARS = 200
"""Longest design name, characters."""

Bound = float | Callable[["Design"], float]
"""A static bound, or a callable giving it for a design."""


@dataclass(frozen=True)
class Limit:
    """Unit, valid range and slider hints of one design key (per value of a list key)."""

    unit: str = ""
    """Unit shown after values ("mm", "MPa", "N", "deg", "rad"; "" dimensionless)."""
    name: str = ""
    """Human name in labels, e.g. "Young's modulus E1" (`key_label`; "" = from the key)."""
    help: str = ""
    """One line: what the key means."""
    lo: Bound = -math.inf
    hi: Bound = math.inf
    lo_open: bool = False
    """The value must be > lo (else >= lo)."""
    hi_open: bool = False
    """The value must be < hi (else <= hi)."""
    slack: float = 0.0
    """Round-off validation allows above hi (not offered by sliders)."""
    rule: Callable[[Design], str] | None = None
    """Text of the limit in error messages when the bounds depend on the design."""
    doc: str | None = None
    """The range in words for the README key table (default: from the static bounds)."""
    reach: Callable[[Design], tuple[float, float]] | None = None
    """Further (inclusive) bounds on one value for all notches that other rules of this
    key enforce (minimum beam, closure limits): sliders stay within them."""
    typical: tuple[float, float] | None = None
    """Slider range before it is clipped to the valid range (None: the valid range)."""
    step: float = 0.01
    """Slider step."""
    choices: tuple[str, ...] = ()
    """Allowed strings of a text key."""
    integer: bool = False
    """A whole number."""
    per_notch: int | None = None
    """A number or a list of count + per_notch values (0: one per notch; -1: per ring)."""
    listed: bool = False
    """Always a list of numbers (e.g. gripper.needle_diameters)."""

    def bounds(self, design: Design) -> tuple[float, float]:
        """(lo, hi) for `design`."""
        lo = self.lo(design) if callable(self.lo) else self.lo
        hi = self.hi(design) if callable(self.hi) else self.hi
        return float(lo), float(hi)

    def range_text(self, design: Design) -> str:
        """The limit as error messages state it, e.g. "must be in (0, 50] mm"."""
        if self.rule is not None:
            return self.rule(design)
        lo, hi = self.bounds(design)
        left, right = "(" if self.lo_open else "[", ")" if self.hi_open else "]"
        unit = f" {self.unit}" if self.unit else ""
        return f"must be in {left}{lo:g}, {hi:g}{right}{unit}"

    def static_text(self) -> str:
        """The range in words (README, CLI help)."""
        if self.doc is not None:
            return self.doc
        if self.choices:
            return " or ".join(f'"{c}"' for c in self.choices)
        if callable(self.lo) or callable(self.hi):
            raise ValueError("a design-dependent range needs its `doc` text")
        left, right = "(" if self.lo_open else "[", ")" if self.hi_open else "]"
        text = f"{left}{self.lo:g}, {self.hi:g}{right}"
        return f"whole number in {text}" if self.integer else text


def key(**kwargs: Any) -> Any:
    """A dataclass field carrying its `Limit` (keyword arguments of `Limit`)."""
    return field(metadata={"limit": Limit(**kwargs)})


class SliderRange(NamedTuple):
    """What `limits_for` gives a slider: range and step for the current design."""

    lo: float
    hi: float
    step: float
    unit: str
    help: str


def table_limits() -> dict[str, Limit]:
    """Dotted key -> `Limit`, in file order (every key of the design file but `name`)."""
    from notchtube.solvers.design._schema import TABLES

    return {
        f"{table}.{f.name}": f.metadata["limit"]
        for table, cls in TABLES.items()
        for f in fields(cls)
    }


_LIMITS: dict[str, Limit] = {}


def limit(dotted: str) -> Limit:
    """The `Limit` of a dotted key (KeyError for an unknown key)."""
    if not _LIMITS:
        _LIMITS.update(table_limits())
    return _LIMITS[dotted]


def key_label(dotted: str) -> str:
    """A key's human name with its unit, e.g. "Young's modulus E1 (MPa)": the `name` of
    its `Limit` (else the key's last part with spaces) and its unit in brackets."""
    lim = limit(dotted)
    name = lim.name or dotted.rpartition(".")[2].replace("_", " ").capitalize()
    return f"{name} ({lim.unit})" if lim.unit else name


def limits_for(design: Design, dotted: str, typical: bool = True) -> SliderRange:
    """(lo, hi, step, unit, help) of a numeric key for `design`: the key's valid range
    (with the design-dependent bounds and `reach`) intersected with its typical slider
    range (not with `typical=False`); an open bound is kept one step inside. Every value
    in [lo, hi] passes the key's own rules for this design (tests/test_limits.py)."""
    lim = limit(dotted)
    if lim.choices:
        raise ValueError(f"{dotted} is a choice of {lim.choices}, not a number")
    lo, hi = lim.bounds(design)
    lo_open, hi_open = lim.lo_open, lim.hi_open
    if lim.reach is not None:
        reach_lo, reach_hi = lim.reach(design)
        if reach_lo > lo or (reach_lo == lo and lo_open):
            lo, lo_open = reach_lo, False
        if reach_hi < hi or (reach_hi == hi and hi_open):
            hi, hi_open = reach_hi, False
    if typical and lim.typical is not None:
        if lim.typical[0] > lo:
            lo, lo_open = lim.typical[0], False
        if lim.typical[1] < hi:
            hi, hi_open = lim.typical[1], False
    step = lim.step
    if lo_open:
        lo = lo + step
    if hi_open:
        hi = hi - step
    if lim.integer:
        lo, hi = float(math.ceil(lo)), float(math.floor(hi))
    return SliderRange(float(lo), float(max(lo, hi)), step, lim.unit, lim.help)


def key_rows() -> list[tuple[str, str, str, str]]:
    """(key, unit, range, help) of every design key, in file order (README, CLI help)."""
    rows = [("name", "", f"text, at most {MAX_NAME_CHARS} characters", "Name of the design")]
    for dotted, lim in table_limits().items():
        rng = lim.static_text()
        if lim.per_notch is not None:
            length = "count" if lim.per_notch == 0 else "count − 1"
            rng += f" (each value of a number or a list of {length})"
        rows.append((dotted, lim.unit, rng, lim.help))
    return rows


def keys_markdown() -> str:
    """The README's key table (Markdown), generated from the table."""
    lines = ["| key | unit | range | meaning |", "|---|---|---|---|"]
    for dotted, unit, rng, text in key_rows():
        cells = (f"`{dotted}`", unit, rng, text)
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"
