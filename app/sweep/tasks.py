"""The sweep task registry: one place mapping a task name to its callable, its settings and
the flattening of its output into scalar columns.

A task runs on a dask worker: `Task.run(design, settings)` returns the task's result object
(anything with `.to_dict()`, or a dict); `Task.flatten` turns that dict into scalar columns
(see `flatten`). Solver modules are imported lazily inside the callables, so importing the
registry costs nothing and a task whose module does not exist yet fails per point with a
clear error instead of breaking the sweep.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from notchtube.app.present._json import finite
from notchtube.solvers.design import MAX_TENSION_N, Design, DesignError
from notchtube.solvers.fea.cell import ENDS as CELL_ENDS

Scalar = bool | int | float | str | None


@dataclass(frozen=True)
class Setting:
    """One task setting of a sweep spec's ``[task]`` table."""

    name: str
    kind: type
    """float, int or bool."""
    default: Any
    """Value when the spec leaves it out (None: the design's own value / the solver's)."""
    low: float | None = None
    high: float | None = None
    unit: str = ""
    doc: str = ""
    choices: tuple[str, ...] = ()
    """Allowed words of a str setting."""

    def coerce(self, value: Any) -> Any:
        """The validated value; raises `DesignError("task.<name>", ...)` naming the value
        and the limit."""
        key = f"task.{self.name}"
        if self.kind is str:
            if value not in self.choices:
                allowed = " or ".join(repr(c) for c in self.choices)
                raise DesignError(key, f"{value!r} must be {allowed}")
            return value
        if self.kind is bool:
            if not isinstance(value, bool):
                raise DesignError(key, f"{value!r} must be true or false")
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise DesignError(key, f"{value!r} is not a number")
        if self.kind is int:
            if isinstance(value, float) and not value.is_integer():
                raise DesignError(key, f"{value!r} is not a whole number")
            value = int(value)
        else:
            value = float(value)
            if not math.isfinite(value):
                raise DesignError(key, f"{value} is not a finite number")
        lo_ok = self.low is None or value >= self.low
        hi_ok = self.high is None or value <= self.high
        if not (lo_ok and hi_ok):
            lo = "-inf" if self.low is None else f"{self.low:g}"
            hi = "inf" if self.high is None else f"{self.high:g}"
            raise DesignError(key, f"{value:g} is out of range: must be in [{lo}, {hi}]{self.unit}")
        return value


Flatten = Callable[[dict[str, Any]], dict[str, Scalar]]


def _json(value: Any) -> str:
    """Compact JSON of a list or table (non-finite numbers as null)."""
    return json.dumps(finite(value), separators=(",", ":"), allow_nan=False)


def flatten(
    data: Mapping[str, Any], prefix: str = "out.", drop: tuple[str, ...] = ()
) -> dict[str, Scalar]:
    """Scalar columns of a task's `to_dict()`.

    Nested tables become dotted columns (``out.governing.notch``); numbers, booleans,
    strings and None stay as they are; lists (per-notch values, messages, tables of rows)
    become one compact JSON string column each, so every point has the same columns
    whatever its notch count. Top-level keys in `drop` (bulky plot data) are left out.
    """
    out: dict[str, Scalar] = {}
    for key, value in data.items():
        if key in drop:
            continue
        name = f"{prefix}{key}"
        if hasattr(value, "tolist") and not isinstance(value, (int, float)):
            value = value.tolist()
        if isinstance(value, dict):
            out.update(flatten(value, prefix=f"{name}."))
        elif isinstance(value, (list, tuple)):
            out[name] = _json(value)
        elif value is None or isinstance(value, (bool, int, float, str)):
            out[name] = value
        else:
            out[name] = str(value)
    return out


def _flatten_check(data: dict[str, Any]) -> dict[str, Scalar]:
    """`check`: every key but ``curves`` (the plot's pose-by-pose data, kB per point)."""
    return flatten(data, drop=("curves",))


def _flatten_cell(data: dict[str, Any]) -> dict[str, Scalar]:
    """`fea-cell`: the 6x6 ``compliance`` as 36 columns ``out.compliance_ij`` (i, j = 1..6,
    row i, column j), the rest as `flatten`."""
    out = flatten(data, drop=("compliance",))
    matrix = data.get("compliance")
    if matrix is not None:
        rows = matrix.tolist() if hasattr(matrix, "tolist") else matrix
        for i, row in enumerate(rows, start=1):
            for j, value in enumerate(row, start=1):
                out[f"out.compliance_{i}{j}"] = float(value)
    return out


def _run_solve(design: Design, settings: Mapping[str, Any]) -> Any:
    from notchtube.solvers.bending import solve

    return solve(
        design,
        settings.get("bending_tension"),
        settings.get("gripper_tension"),
        unloading=bool(settings.get("unloading", False)),
    )


def _run_check(design: Design, settings: Mapping[str, Any]) -> Any:
    from notchtube.solvers.stress import check

    return check(design, settings.get("bending_tension"), settings.get("gripper_tension"))


def _refinement(settings: Mapping[str, Any]) -> int:
    value = settings.get("refinement")
    if value is None:
        from notchtube.solvers.fea.mesh import DEFAULT_REFINEMENT

        return int(DEFAULT_REFINEMENT)
    return int(value)


def _run_fea(design: Design, settings: Mapping[str, Any]) -> Any:
    from notchtube.solvers.fea import verify

    notches = int(settings.get("notches", 3))
    if notches > design.notches.count:
        raise DesignError(
            "task.notches",
            f"{notches} is out of range: must be in [1, notches.count = {design.notches.count}]",
        )
    return verify(
        design,
        notches=notches,
        refinement=_refinement(settings),
        bending_tension=settings.get("bending_tension"),
    )


def _run_cell(design: Design, settings: Mapping[str, Any]) -> Any:
    from notchtube.solvers.fea.cell import characterise_cell

    notch = int(settings.get("notch", 0))
    if notch >= design.notches.count:
        raise DesignError(
            "task.notch",
            f"{notch} is out of range: must be in [0, notches.count - 1 = "
            f"{design.notches.count - 1}] (0 = the most proximal notch)",
        )
    return characterise_cell(
        design,
        notch=notch,
        refinement=settings.get("refinement"),  # None: the module's CELL_REFINEMENT
        ends=settings.get("ends", "periodic"),
    )


def _run_chain(design: Design, settings: Mapping[str, Any]) -> Any:
    from notchtube.solvers.fea.cell import whole_chain

    return whole_chain(design, _refinement(settings))


@dataclass(frozen=True)
class Task:
    """A sweepable evaluation."""

    name: str
    run: Callable[[Design, Mapping[str, Any]], Any]
    """(design, settings) -> result with `.to_dict()` (or a dict). Raise `DesignError` for
    a bad input; any exception becomes the point's error."""
    settings: tuple[Setting, ...] = ()
    flatten: Flatten = field(default=flatten)
    seconds_per_point: float = 0.01
    """s, rough cost of one point: sets how many points one dask task evaluates."""
    doc: str = ""

    def setting(self, name: str) -> Setting | None:
        """The setting called `name`, or None."""
        return next((s for s in self.settings if s.name == name), None)

    def evaluate(self, design: Design, settings: Mapping[str, Any]) -> dict[str, Scalar]:
        """Run and flatten one point."""
        result = self.run(design, settings)
        data = result.to_dict() if hasattr(result, "to_dict") else dict(result)
        return self.flatten(data)


_TENSIONS = (
    Setting(
        "bending_tension",
        float,
        None,
        0.0,
        MAX_TENSION_N,
        " N",
        "bending-cable tension (default: the design's cables.bending_tension)",
    ),
    Setting(
        "gripper_tension",
        float,
        None,
        0.0,
        MAX_TENSION_N,
        " N",
        "gripper-cable tension (default: the design's cables.gripper_tension)",
    ),
)
_REFINEMENT = Setting(
    "refinement", int, None, 1, 3, "", "mesh refinement 1..3 (default: solvers.fea's)"
)

TASKS: dict[str, Task] = {}
"""Registered tasks by name (`register`)."""


def register(task: Task) -> Task:
    """Add (or replace) a task of the registry; returns it."""
    TASKS[task.name] = task
    return task


register(
    Task(
        "solve",
        _run_solve,
        (*_TENSIONS, Setting("unloading", bool, False, doc="unloading branch")),
        seconds_per_point=0.002,
        doc="quasi-static shape (notchtube solve)",
    )
)
register(
    Task(
        "check",
        _run_check,
        _TENSIONS,
        _flatten_check,
        seconds_per_point=0.008,
        doc="stress check over the bending range (notchtube check), without `curves`",
    )
)
register(
    Task(
        "fea",
        _run_fea,
        (
            Setting("notches", int, 3, 1, 200, "", "proximal notches modelled"),
            _REFINEMENT,
            _TENSIONS[0],
        ),
        seconds_per_point=10.0,
        doc="finite-element verification (notchtube fea)",
    )
)
register(
    Task(
        "fea-cell",
        _run_cell,
        (
            Setting("notch", int, 0, 0, 199, "", "notch index, 0 = most proximal"),
            Setting("refinement", int, None, 1, 3, "", "mesh level (default: the cell's own)"),
            Setting(
                "ends",
                str,
                "periodic",
                doc="end conditions of the cell",
                choices=CELL_ENDS,
            ),
        ),
        _flatten_cell,
        seconds_per_point=5.0,
        doc="notch-cell characterisation (6x6 compliance and stress influence coefficients)",
    )
)


def get_task(name: Any) -> Task:
    """The registered task `name`; raises `DesignError("sweep.task", ...)` naming the
    known tasks."""
    if not isinstance(name, str) or name not in TASKS:
        known = ", ".join(sorted(TASKS))
        raise DesignError("sweep.task", f"{name!r} is not a task; known: {known}")
    return TASKS[name]


register(
    Task(
        "fea-chain",
        _run_chain,
        (_REFINEMENT,),
        seconds_per_point=10.0,
        doc="whole-chain FEA under unit moments and unit notch wrenches: each cell's "
        "rotation and every notch's corner stresses (the twist's chain factors and the "
        "corner-stress tables of the corrections)",
    )
)
