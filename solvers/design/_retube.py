"""Change the tube of a design in one step: the outer and inner diameter together, with the
values that depend on them rescaled so the result is valid (the dashboard's "Change
tube" action).

Going from a 3.0/2.5 mm tube to 2.0/1.6 mm one key at a time walks through a chain of
errors (ID >= OD, the depth beyond the new radius, the cable offset beyond the new bore).
`retube` applies the new diameters and, in the same step:

- always scales the notch depth with the outer radius and the bending-cable offset with
  the inner radius (the cut and the cable keep their place relative to the wall);
- scales the keys that the new tube makes invalid (cable diameter with the inner radius;
  notch width and stop gap with the outer radius, which keeps each notch's closure angle
  about the same) only when they are invalid;

each value clamped into its valid range for the new design (the key table, `valid_range`).
Anything else the new tube makes invalid is a `DesignError` naming that key.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from notchtube.solvers.design._draft import draft, valid_range
from notchtube.solvers.design._limits import limit
from notchtube.solvers.design._schema import Design, DesignError
from notchtube.solvers.design._validate import check_value

ALWAYS_SCALED: dict[str, str] = {
    "notches.depth": "outer",
    "cables.bending_cable_offset": "inner",
}
"""Keys scaled with the tube on every change: dotted key -> the radius they follow."""
SCALED_WHEN_INVALID: dict[str, str] = {
    "cables.cable_diameter": "inner",
    "notches.width": "outer",
    "notches.stop_gap": "outer",
}
"""Keys scaled only when the new tube makes them invalid, in the order they are tried."""
DIGITS = 4
"""Rescaled values are rounded to 0.1 µm (decimal places of a mm)."""


@dataclass(frozen=True)
class Rescaled:
    """One value `retube` changed besides the diameters."""

    key: str
    """Dotted design key."""
    old: float | tuple[float, ...]
    new: float | tuple[float, ...]
    """mm (a tuple for a per-notch list)."""
    factor: float
    """The radius ratio it was scaled by (new / old)."""
    clamped: bool
    """Some value was moved onto the edge of its valid range after scaling."""

    def text(self) -> str:
        """One clause, e.g. "notches.depth 1.3954 → 0.9303 mm (× 0.667)"."""
        clamp = ", clamped to its limit" if self.clamped else ""
        return f"{self.key} {_shown(self.old)} → {_shown(self.new)} mm (× {self.factor:.3g}{clamp})"


@dataclass(frozen=True)
class Retube:
    """What `retube` did."""

    design: Design
    """The valid design on the new tube."""
    rescaled: tuple[Rescaled, ...]
    """The values changed besides the diameters, in the order they were changed."""

    def message(self) -> str:
        """One line for the user: the new tube and every rescaled value."""
        tube = self.design.tube
        head = f"Changed the tube to OD {tube.outer_diameter:g} / ID {tube.inner_diameter:g} mm"
        if not self.rescaled:
            return f"{head}; nothing else needed rescaling."
        return f"{head}; rescaled " + "; ".join(r.text() for r in self.rescaled) + "."


def _shown(value: float | tuple[float, ...]) -> str:
    if isinstance(value, tuple):
        if len(set(value)) == 1:
            return f"{value[0]:g} (each)"
        return f"[{value[0]:g} … {value[-1]:g}]"
    return f"{value:g}"


def _base_key(dotted: str) -> str:
    """``notches.depth[3]`` -> ``notches.depth``."""
    return dotted.split("[", 1)[0]


def _own_range(design: Design, dotted: str) -> tuple[float, float]:
    """The closed interval of a key's own bounds for `design` (a draft), without the reach
    of the rules of other keys; an open bound one slider step inside."""
    lim = limit(dotted)
    lo, hi = lim.bounds(design)
    return lo + (lim.step if lim.lo_open else 0.0), hi - (lim.step if lim.hi_open else 0.0)


def _scaled(
    design: Design, values: dict[str, Any], dotted: str, factor: float, reach: bool = True
) -> tuple[float | tuple[float, ...], bool]:
    """The value of `dotted` in `design` times `factor`, rounded to `DIGITS`, each value
    clamped into its valid range for the draft of `values` (with `reach`: also within the
    rules of other keys that bound it); and whether any was clamped."""
    section, _, name = dotted.partition(".")
    old = getattr(getattr(design, section), name)
    current = draft(design, values)
    lo, hi = valid_range(current, dotted)[:2] if reach else _own_range(current, dotted)
    clamped = False

    def one(value: float) -> float:
        nonlocal clamped
        scaled = round(value * factor, DIGITS)
        inside = min(max(scaled, lo), hi)
        clamped = clamped or inside != scaled
        return inside

    if isinstance(old, tuple):
        return tuple(one(v) for v in old), clamped
    if name == "stop_gap" and old == 0.0:
        return 0.0, False  # a plain notch stays plain
    return one(float(old)), clamped


def retube(design: Design, outer_diameter: float, inner_diameter: float) -> Retube:
    """`design` on a tube of `outer_diameter` / `inner_diameter` mm with the dependent
    values rescaled (module docstring). Raises `DesignError` naming the key for a bad
    diameter or for a value the new tube makes invalid that is not rescaled."""
    tube = {
        "tube.outer_diameter": float(outer_diameter),
        "tube.inner_diameter": float(inner_diameter),
    }
    for dotted, value in tube.items():
        check_value(draft(design, tube), dotted, value)
    radius = {
        "outer": tube["tube.outer_diameter"] / design.tube.outer_diameter,
        "inner": tube["tube.inner_diameter"] / design.tube.inner_diameter,
    }
    values: dict[str, Any] = dict(tube)
    rescaled: list[Rescaled] = []

    def rescale(dotted: str, which: str, reach: bool = True) -> None:
        section, _, name = dotted.partition(".")
        old = getattr(getattr(design, section), name)
        new, clamped = _scaled(design, values, dotted, radius[which], reach)
        values[dotted] = list(new) if isinstance(new, tuple) else new
        if new != old:
            rescaled.append(Rescaled(dotted, old, new, radius[which], clamped))

    for dotted, which in ALWAYS_SCALED.items():
        if dotted == "cables.bending_cable_offset" and "cables.cable_diameter" not in values:
            _fit_cable(design, values, rescale)
        rescale(dotted, which)
    for _ in range(len(SCALED_WHEN_INVALID) + 1):
        try:
            result = design.with_values(values)
        except DesignError as exc:
            dotted = _base_key(exc.key)
            if dotted == "notches.count":  # the total closure: narrower notches (or gap)
                dotted = "notches.stop_gap" if design.notches.stop_gap > 0.0 else "notches.width"
            scaled_with = SCALED_WHEN_INVALID.get(dotted)
            if scaled_with is None or dotted in values:
                raise DesignError(
                    exc.key,
                    f"{exc.message} (on the new {outer_diameter:g}/{inner_diameter:g} mm tube; "
                    "change it first, then the tube)",
                ) from None
            rescale(dotted, scaled_with)
            continue
        return Retube(result, tuple(rescaled))
    raise AssertionError("unreachable: every rescalable key is tried once")


def _fit_cable(design: Design, values: dict[str, Any], rescale: Any) -> None:
    """Scale the cable diameter first when it does not fit the new bore (the cable
    offset's limit depends on it; the offset is rescaled next, so only the cable's own
    bounds count here)."""
    lo, hi = _own_range(draft(design, values), "cables.cable_diameter")
    if not lo <= design.cables.cable_diameter <= hi:
        rescale("cables.cable_diameter", SCALED_WHEN_INVALID["cables.cable_diameter"], False)
