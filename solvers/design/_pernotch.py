"""Per-notch lists (`notches.depth`, `width`, `spacing`, `rest_angle`): one value for every
notch (every ring between notches for `spacing`), edited one value at a time or shifted
as a whole.

A scalar control over a graded list shows the list's mean; moving it shifts every value
by the same difference (`shift_to_mean`), so the grading is kept, and the shift stops
where the first value reaches its limit. One value is set with `with_notch_value`; a new
notch count resamples the lists (`resampled_lists`).
"""

from __future__ import annotations

from dataclasses import dataclass

from notchtube.solvers.design._draft import valid_range
from notchtube.solvers.design._schema import PER_NOTCH, Design, DesignError

_EXPANDED = {
    "depth": "depths",
    "width": "widths",
    "spacing": "spacings",
    "rest_angle": "rest_angles_deg",
}
"""Per-notch key -> the `Notches` property with one value per notch (or ring)."""


def _name(dotted: str) -> str:
    section, _, name = dotted.partition(".")
    if section != "notches" or name not in PER_NOTCH:
        raise ValueError(f"{dotted} is not a per-notch key")
    return name


def notch_values(design: Design, dotted: str) -> tuple[float, ...]:
    """Every value of a per-notch key, base first (count values; count - 1 for spacing)."""
    return tuple(getattr(design.notches, _EXPANDED[_name(dotted)]))


def is_list(design: Design, dotted: str) -> bool:
    """Whether the design gives `dotted` as a per-notch list (not one number)."""
    return isinstance(getattr(design.notches, _name(dotted)), tuple)


def mean_value(design: Design, dotted: str) -> float:
    """Mean of the values of a per-notch key (its one value when it is a number)."""
    values = notch_values(design, dotted)
    return float(sum(values) / len(values)) if values else 0.0


def mean_range(design: Design, dotted: str, lo: float, hi: float) -> tuple[float, float]:
    """The means a shift of the whole list can reach while every value stays in [lo, hi]
    (e.g. a slider's range from `limits_for`): [lo + mean - min, hi - (max - mean)]. For a
    list wider than [lo, hi] both ends are the current mean."""
    values = notch_values(design, dotted)
    if not values:
        return lo, hi
    mean = mean_value(design, dotted)
    low, high = lo + (mean - min(values)), hi - (max(values) - mean)
    return (low, high) if low <= high else (mean, mean)


@dataclass(frozen=True)
class Shift:
    """A per-notch list shifted to a new mean."""

    values: tuple[float, ...]
    """The shifted list (base first)."""
    delta: float
    """The shift applied to every value (unit of the key)."""
    requested: float
    """The shift asked for (new mean - old mean)."""

    @property
    def limited(self) -> bool:
        """The shift stopped short of the request at the limit of some value."""
        return abs(self.delta - self.requested) > 1e-12


def shift_to_mean(design: Design, dotted: str, mean: float) -> Shift:
    """The per-notch list of `dotted` shifted by (mean - its mean), the shift limited so
    every value stays in the key's valid range for `design` (`valid_range`)."""
    values = notch_values(design, dotted)
    requested = float(mean) - mean_value(design, dotted)
    lo, hi = valid_range(design, dotted)[:2]
    delta = min(max(requested, lo - min(values)), hi - max(values))
    if (lo - min(values)) > (hi - max(values)):  # already wider than the range: no shift
        delta = 0.0
    return Shift(tuple(round(v + delta, 12) for v in values), delta, requested)


def with_notch_value(design: Design, dotted: str, index: int, value: float) -> tuple[float, ...]:
    """The per-notch list of `dotted` with value `index` (0-based, base first) replaced
    by `value` (a single number becomes a list first). DesignError for an index outside
    the list."""
    values = list(notch_values(design, dotted))
    if not 0 <= index < len(values):
        raise DesignError(
            f"{dotted}[{index + 1}]", f"there is no value {index + 1}; the list has {len(values)}"
        )
    values[index] = float(value)
    return tuple(values)


def resample(values: tuple[float, ...], length: int) -> tuple[float, ...]:
    """`values` (base first) linearly interpolated onto `length` evenly spaced points over
    the same span, base and tip values kept (one value: repeated)."""
    if length <= 0:
        return ()
    if len(values) == 1 or length == 1:
        return (float(values[0]),) * length
    out = []
    for k in range(length):
        x = k * (len(values) - 1) / (length - 1)
        j = min(int(x), len(values) - 2)
        t = x - j
        out.append(round(values[j] + t * (values[j + 1] - values[j]), 12))
    return tuple(out)


def resampled_lists(design: Design, count: int) -> dict[str, list[float]]:
    """Dotted key -> the per-notch list resampled for `count` notches, for every key the
    design gives as a list (none: an empty dict)."""
    out: dict[str, list[float]] = {}
    for name, offset in PER_NOTCH.items():
        value = getattr(design.notches, name)
        if isinstance(value, tuple):
            out[f"notches.{name}"] = list(resample(value, count + offset))
    return out
