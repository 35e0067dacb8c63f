"""Sweep spec files (TOML): parsing and validation, before any cluster starts.

Format (docs in README.md, example in examples/sweep-d1-depth-width.toml)::

    [sweep]
    base = "default"        # preset name, or a design file (relative to the spec)
    task = "check"          # solve | check | fea | fea-cell | fea-chain
    sampling = "grid"       # grid: every combination; lhs: Latin hypercube
    samples = 32            # lhs only: number of points
    seed = 0                # lhs only
    chunk = 0               # points per dask task (0: automatic)

    [set]                   # fixed overrides of the base design (optional)
    cables.friction = 0.15

    [task]                  # task settings (see `notchtube.app.sweep.tasks`)
    bending_tension = 1.0

    [axes.notches.depth]    # one table per swept design key
    min = 0.9
    max = 1.3
    count = 5               # grid: values from min to max inclusive
    [axes.notches.pattern]
    values = ["bilateral", "unilateral"]

Every problem raises `SpecError` (a `DesignError`): one line naming the spec key, the value
and the limit.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from notchtube.app.sweep.tasks import Task, get_task
from notchtube.solvers.design import (
    INT_KEYS,
    MAX_DESIGN_BYTES,
    SECTIONS,
    STRING_KEYS,
    Design,
    DesignError,
    parse_design_text,
    preset_names,
    read_bounded,
)

MAX_POINTS = 1_000_000
"""The most points one sweep may have."""
MAX_AXIS_VALUES = 100_000
"""The most values one grid axis may have."""
MAX_CORNERS = 64
"""Combinations of the other axes' end values tried before a range end is refused."""
SAMPLINGS = ("grid", "lhs")


class SpecError(DesignError):
    """A bad sweep spec; ``str()`` is the one-line ``"<key>: <what is wrong>"``."""


@dataclass(frozen=True)
class Axis:
    """One swept design key: a numeric range (`low`..`high`, `count` values for a grid)
    or an explicit list of `values`."""

    key: str
    """Dotted design key, e.g. ``notches.depth``."""
    low: float | None = None
    high: float | None = None
    count: int | None = None
    """Grid values from `low` to `high` inclusive (None for an LHS range)."""
    values: tuple[Any, ...] | None = None
    """Explicit values (grid: each one; lhs: drawn stratified)."""

    @property
    def integer(self) -> bool:
        """A whole-number key (``notches.count``...): values are rounded."""
        return self.key.rpartition(".")[2] in INT_KEYS

    def ends(self) -> tuple[Any, ...]:
        """The values whose validity stands for the axis: both ends or every listed value."""
        if self.values is not None:
            return self.values
        assert self.low is not None and self.high is not None
        return (self.low, self.high) if self.low != self.high else (self.low,)


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: base design, task and settings, and the sampled axes."""

    path: str
    """The spec file ("" when built in code)."""
    base: Design
    """The base design with `fixed` applied."""
    base_source: str
    """Preset name or design file path, as resolved."""
    task: Task
    settings: dict[str, Any]
    """Every task setting, defaults filled in (None: the design's / the solver's value)."""
    axes: tuple[Axis, ...]
    sampling: str
    """"grid" or "lhs"."""
    samples: int | None = None
    """lhs: number of points."""
    seed: int = 0
    """lhs: seed of scipy.stats.qmc.LatinHypercube."""
    chunk: int = 0
    """Points per dask task (0: automatic)."""
    fixed: dict[str, Any] = field(default_factory=dict)
    """The ``[set]`` overrides (dotted keys)."""

    @property
    def input_files(self) -> list[tuple[str, str | None]]:
        """(name, path) of the files the spec reads (for output-path checks)."""
        files: list[tuple[str, str | None]] = [("spec", self.path or None)]
        if self.base_source not in preset_names():
            files.append(("sweep.base", self.base_source))
        return files

    def point_count(self) -> int:
        """Number of points before de-duplication."""
        if self.sampling == "lhs":
            return int(self.samples or 0)
        return math.prod(_grid_size(a) for a in self.axes)


def _grid_size(axis: Axis) -> int:
    return len(axis.values) if axis.values is not None else int(axis.count or 0)


_SECTIONS_ALLOWED = {
    "sweep": {"base", "task", "sampling", "samples", "seed", "chunk"},
}
_AXIS_KEYS = {"min", "max", "count", "values"}


def load_spec(path: str | os.PathLike[str]) -> SweepSpec:
    """Read and validate a spec file (TOML); raises `SpecError`."""
    raw = read_bounded(path, MAX_DESIGN_BYTES, key="spec")
    try:
        data = parse_design_text(raw, json_format=False, source=str(path), key="spec")
    except DesignError as exc:
        raise SpecError(exc.key, exc.message) from None
    return parse_spec(data, folder=Path(path).parent, path=str(path))


def parse_spec(
    data: Mapping[str, Any], *, folder: str | os.PathLike[str] = ".", path: str = ""
) -> SweepSpec:
    """Validate a parsed spec table (relative design paths from `folder`)."""
    try:
        return _parse(data, Path(folder), path)
    except SpecError:
        raise
    except DesignError as exc:
        raise SpecError(exc.key, exc.message) from None


def _parse(data: Mapping[str, Any], folder: Path, path: str) -> SweepSpec:
    for name in data:
        if name not in ("sweep", "set", "task", "axes"):
            raise SpecError(str(name), "unknown table; known: sweep, set, task, axes")
        if not isinstance(data[name], dict):
            raise SpecError(str(name), f"must be a table, got {_show(data[name])}")
    head = dict(data.get("sweep", {}))
    for key in head:
        if key not in _SECTIONS_ALLOWED["sweep"]:
            known = ", ".join(sorted(_SECTIONS_ALLOWED["sweep"]))
            raise SpecError(f"sweep.{key}", f"unknown key; known keys: {known}")
    if "task" not in head:
        raise SpecError("sweep.task", "is missing (solve, check, fea, fea-cell or fea-chain)")
    task = get_task(head["task"])
    sampling = head.get("sampling", "grid")
    if sampling not in SAMPLINGS:
        raise SpecError("sweep.sampling", f"{_show(sampling)} must be 'grid' or 'lhs'")
    samples = None
    if sampling == "lhs":
        if "samples" not in head:
            raise SpecError("sweep.samples", "is missing (number of Latin-hypercube points)")
        samples = _whole("sweep.samples", head["samples"], 1, MAX_POINTS)
    elif "samples" in head:
        raise SpecError("sweep.samples", "applies to sampling = 'lhs' only")
    seed = _whole("sweep.seed", head.get("seed", 0), 0, 2**63 - 1)
    chunk = _whole("sweep.chunk", head.get("chunk", 0), 0, 10_000)

    base_source, base = _base(head.get("base", "default"), folder)
    fixed = _dotted("set", data.get("set", {}))
    if fixed:
        base = base.with_values(fixed)

    settings = _settings(task, data.get("task", {}))
    axes = _axes(data.get("axes", {}), sampling)
    if not axes:
        raise SpecError("axes", "has no axis; add e.g. [axes.notches.depth] min, max, count")
    spec = SweepSpec(
        path=path,
        base=base,
        base_source=base_source,
        task=task,
        settings=settings,
        axes=tuple(axes),
        sampling=sampling,
        samples=samples,
        seed=seed,
        chunk=chunk,
        fixed=fixed,
    )
    total = spec.point_count()
    if total > MAX_POINTS:
        raise SpecError("axes", f"the grid has {total} points; the limit is {MAX_POINTS}")
    _check_limits(spec)
    return spec


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _whole(key: str, value: Any, low: int, high: int) -> int:
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise SpecError(key, f"{_show(value)} is not a whole number")
    if not low <= value <= high:
        raise SpecError(key, f"{value} is out of range: must be in [{low}, {high}]")
    return value


def _base(source: Any, folder: Path) -> tuple[str, Design]:
    if not isinstance(source, str) or not source:
        raise SpecError("sweep.base", f"{_show(source)} must be a preset name or a design file")
    if source.endswith((".toml", ".json")) or os.sep in source or "/" in source:
        file = Path(source)
        if not file.is_absolute():
            file = folder / file
        try:
            return str(file), Design.load(file)
        except DesignError as exc:
            key = "sweep.base" if exc.key == "file" else exc.key
            raise SpecError(key, f"{exc.message} (base design {str(file)!r})") from None
    try:
        return source, Design.preset(source)
    except DesignError as exc:
        raise SpecError("sweep.base", exc.message) from None


def _dotted(prefix: str, table: Mapping[str, Any]) -> dict[str, Any]:
    """``{"cables": {"friction": 0.1}}`` or ``{"cables.friction": 0.1}`` -> dotted keys."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        if isinstance(value, dict):
            for sub, item in _dotted(prefix, value).items():
                out[f"{key}.{sub}"] = item
        else:
            out[str(key)] = value
    return out


def _design_key(key: str, where: str) -> None:
    section, _, name = key.partition(".")
    if section not in SECTIONS or not name:
        known = ", ".join(SECTIONS)
        raise SpecError(where, f"{key!r} is not a design key (section.key; sections: {known})")
    allowed = set(SECTIONS[section].__dataclass_fields__)
    if name not in allowed:
        raise SpecError(
            where, f"{key!r} is not a design key; {section} has: {', '.join(sorted(allowed))}"
        )


def _settings(task: Task, table: Mapping[str, Any]) -> dict[str, Any]:
    values = {s.name: s.default for s in task.settings}
    for name, value in table.items():
        setting = task.setting(name)
        if setting is None:
            known = ", ".join(s.name for s in task.settings) or "none"
            raise SpecError(
                f"task.{name}", f"unknown setting of task {task.name!r}; known: {known}"
            )
        values[name] = setting.coerce(value)
    return values


def _axes(table: Mapping[str, Any], sampling: str) -> list[Axis]:
    found: list[tuple[str, dict[str, Any]]] = []

    def walk(prefix: str, node: Mapping[str, Any]) -> None:
        for name, value in node.items():
            key = f"{prefix}.{name}" if prefix else str(name)
            if not isinstance(value, dict):
                raise SpecError(
                    f"axes.{key}", f"{_show(value)} must be a table of min, max, count or values"
                )
            if not any(isinstance(v, dict) for v in value.values()):  # a leaf: an axis
                found.append((key, value))
            else:
                walk(key, value)

    walk("", table)
    return [_axis(key, body, sampling) for key, body in found]


def _axis(key: str, body: Mapping[str, Any], sampling: str) -> Axis:
    where = f"axes.{key}"
    _design_key(key, where)
    for name in body:
        if name not in _AXIS_KEYS:
            raise SpecError(f"{where}.{name}", "unknown key; known keys: count, max, min, values")
    name = key.rpartition(".")[2]
    if "values" in body:
        if set(body) - {"values"}:
            raise SpecError(where, "give either values or min/max(/count), not both")
        values = body["values"]
        if not isinstance(values, list) or not values:
            raise SpecError(f"{where}.values", f"{_show(values)} must be a non-empty list")
        if len(values) > MAX_AXIS_VALUES:
            raise SpecError(
                f"{where}.values", f"has {len(values)} values; the limit is {MAX_AXIS_VALUES}"
            )
        return Axis(key, values=tuple(values))
    if name in STRING_KEYS:
        allowed = ", ".join(repr(v) for v in STRING_KEYS[name])
        raise SpecError(where, f"a text key needs values = [...] (of {allowed})")
    for end in ("min", "max"):
        if end not in body:
            raise SpecError(f"{where}.{end}", "is missing (or give values = [...])")
        value = body[end]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SpecError(f"{where}.{end}", f"{_show(value)} is not a number")
        if not math.isfinite(value):
            raise SpecError(f"{where}.{end}", f"{value} is not a finite number")
    low, high = float(body["min"]), float(body["max"])
    if low > high:
        raise SpecError(f"{where}.max", f"{high:g} is out of range: must be >= min {low:g}")
    if name in INT_KEYS and math.ceil(low) > math.floor(high):
        raise SpecError(f"{where}.max", f"[{low:g}, {high:g}] holds no whole number")
    count = None
    if sampling == "grid":
        if "count" not in body:
            raise SpecError(f"{where}.count", "is missing (number of grid values, >= 1)")
        count = _whole(f"{where}.count", body["count"], 1, MAX_AXIS_VALUES)
    elif "count" in body:
        raise SpecError(f"{where}.count", "applies to sampling = 'grid' only (lhs: sweep.samples)")
    return Axis(key, low=low, high=high, count=count)


def axis_value(axis: Axis, value: Any) -> Any:
    """A sampled value as the design takes it (whole-number keys rounded)."""
    if axis.integer and isinstance(value, float):
        return round(value)
    return value


def _check_limits(spec: SweepSpec) -> None:
    """Refuse an axis value outside its key's validated limits.

    Each end of each axis (every listed value) is applied to the base design; a
    `DesignError` naming the axis key itself refuses the spec, unless some combination of
    the other axes' ends (up to `MAX_CORNERS`) accepts the value (a coupled limit: e.g. a
    deeper notch in a swept larger tube). Other invalid points become rows with an error.
    """
    for axis in spec.axes:
        others = [a for a in spec.axes if a is not axis]
        corners = list(
            itertools.islice(itertools.product(*(a.ends() for a in others)), MAX_CORNERS)
        )
        for raw in axis.ends():
            value = axis_value(axis, raw)
            error = _own_error(spec.base, axis.key, {axis.key: value})
            if error is None:
                continue
            if others and any(
                _own_error(
                    spec.base,
                    axis.key,
                    {
                        axis.key: value,
                        **{a.key: axis_value(a, v) for a, v in zip(others, corner, strict=True)},
                    },
                )
                is None
                for corner in corners
            ):
                continue
            which = "value" if axis.values is not None else ("min" if raw == axis.low else "max")
            where = f"axes.{axis.key}.{which}"
            if error.key != axis.key:
                where += f" ({error.key})"
            raise SpecError(where, error.message)


def _own_error(base: Design, key: str, values: dict[str, Any]) -> DesignError | None:
    """The error of `values` on `base` if it names `key` (or an element of it)."""
    try:
        base.with_values(values)
    except DesignError as exc:
        if exc.key == key or exc.key.startswith(f"{key}["):
            return exc
    return None
