"""Validation of a built `Design`: every key against its `Limit` in the key table, in a
fixed order, plus the rules that tie several keys together (list lengths, the minimum
beam, closure, the gripper linkage). Raises `DesignError(key, message)` naming the key,
the value and the limit (docs/model.md §2.4).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from notchtube.solvers.design._limits import limit
from notchtube.solvers.design._schema import (
    MAX_NOTCH_CLOSURE_DEG,
    MAX_TOTAL_CLOSURE_DEG,
    PER_NOTCH,
    Design,
    DesignError,
    Notches,
)


def _shown(value: float) -> str:
    """`value` with :g, or exactly (repr) when :g would round it onto a limit."""
    short = f"{value:g}"
    return short if float(short) == value else repr(float(value))


def check_value(design: Design, dotted: str, value: float, shown_key: str | None = None) -> None:
    """Raise `DesignError(shown_key or dotted, ...)` unless `value` lies in the key's range
    for `design` (its `Limit` bounds; the cross-key rules of `validate` come on top)."""
    lim = limit(dotted)
    lo, hi = lim.bounds(design)
    lo_ok = value > lo if lim.lo_open else value >= lo
    hi_ok = value < hi if lim.hi_open else value <= hi + lim.slack
    if not (lo_ok and hi_ok):
        raise DesignError(
            shown_key or dotted, f"{_shown(value)} is out of range: {lim.range_text(design)}"
        )


def _per_notch_key(n: Notches, key: str, j: int) -> str:
    """Dotted key of notch j (0-based): ``notches.key`` for one value, ``notches.key[j+1]``
    for a per-notch list."""
    return f"notches.{key}[{j + 1}]" if isinstance(getattr(n, key), tuple) else f"notches.{key}"


def _check_each(d: Design, dotted: str) -> None:
    """`check_value` for a key, or for each value of a per-notch list."""
    table, _, name = dotted.partition(".")
    value = getattr(getattr(d, table), name)
    if name in PER_NOTCH:
        expanded = {
            "depth": d.notches.depths,
            "width": d.notches.widths,
            "spacing": d.notches.spacings,
            "rest_angle": d.notches.rest_angles_deg,
        }[name]
        for j, each in enumerate(expanded):
            check_value(d, dotted, each, _per_notch_key(d.notches, name, j))
    elif isinstance(value, tuple):
        for j, each in enumerate(value):
            check_value(d, dotted, each, f"{dotted}[{j + 1}]")
    else:
        check_value(d, dotted, value)


def _validate_lists(d: Design) -> None:
    n = d.notches
    for key, offset in PER_NOTCH.items():
        value = getattr(n, key)
        if isinstance(value, tuple):
            want = n.count + offset
            if len(value) != want:
                what = "count" if offset == 0 else "count - 1"
                raise DesignError(
                    f"notches.{key}",
                    f"list has {len(value)} values; it needs {want} (one per notch: {what} = {want})",
                )


def _validate_depths(d: Design) -> None:
    """Depths against the cut's range (solvers/sections.py `depth_range`, docs/model.md §2.4)."""
    from notchtube.solvers.sections import beam_width_at_id, depth_range

    n, r_o, r_i = d.notches, d.tube.outer_radius, d.tube.inner_radius
    min_beam_width = d.manufacturing.min_beam_width
    lowest, deepest = depth_range(r_o, r_i, n.pattern, n.walls, min_beam_width)
    member = "beam" if n.pattern == "bilateral" else "spine"
    for j, depth in enumerate(n.depths):
        key = _per_notch_key(n, "depth", j)
        check_value(d, "notches.depth", depth, key)
        if depth > deepest:
            width = beam_width_at_id(r_o, r_i, depth, n.pattern, n.walls)
            text = (
                f"the deepest cut that leaves one is {deepest:.4g} mm"
                if deepest > lowest
                else f"no {n.walls}-wall {n.pattern} depth leaves one in this tube"
            )
            raise DesignError(
                key,
                f"{depth:g} leaves a {width:.4g} mm {member} at the ID; the limit is "
                f"manufacturing.min_beam_width {min_beam_width:g} mm ({text})",
            )


def _validate_closure(d: Design) -> None:
    """Closure angle of every notch (<= `MAX_NOTCH_CLOSURE_DEG`), of the segment (<=
    `MAX_TOTAL_CLOSURE_DEG`) and rest angles within closure (docs/model.md §4)."""
    from notchtube.solvers.sections import contact_radius, notch_closure_angle

    n, r_o, r_i = d.notches, d.tube.outer_radius, d.tube.inner_radius
    total = 0.0
    gap_key = "notches.stop_gap" if n.stop_gap > 0.0 else None
    for j, (depth, width, rest) in enumerate(
        zip(n.depths, n.widths, n.rest_angles_deg, strict=True)
    ):
        r_t = contact_radius(r_o, r_i, depth, n.pattern, n.walls)
        closure = math.degrees(notch_closure_angle(width, n.stop_gap, r_t))
        total += closure
        if closure > MAX_NOTCH_CLOSURE_DEG:
            key = gap_key or _per_notch_key(n, "width", j)
            what = f"stop gap {n.stop_gap:g}" if gap_key else f"width {width:g}"
            raise DesignError(
                key,
                f"{what} mm closes notch {j + 1} through {closure:.4g} deg (gap / r_t, r_t = "
                f"{r_t:.4g} mm); the limit is {MAX_NOTCH_CLOSURE_DEG:g} deg per notch "
                "(use a narrower notch or a stop gap)",
            )
        if abs(rest) > closure * (1.0 + 1e-12):
            raise DesignError(
                _per_notch_key(n, "rest_angle", j),
                f"{rest:g} deg is beyond notch {j + 1}'s closure angle {closure:.4g} deg (the "
                f"notch would start closed); must be within ±{closure:.4g} deg",
            )
    if total > MAX_TOTAL_CLOSURE_DEG:
        raise DesignError(
            "notches.count",
            f"{n.count} notches close through {total:.4g} deg in total; the limit is "
            f"{MAX_TOTAL_CLOSURE_DEG:g} deg (beyond one full turn the segment runs into "
            "itself): use fewer or narrower notches, or a stop gap",
        )


def _validate_stop(d: Design) -> None:
    """The stop tooth the laser must cut: gap, length, width and slots (solvers/stop.py)."""
    from notchtube.solvers.stop import check_stop

    check_stop(d)


def _validate_linkage(d: Design) -> None:
    """The three-bar lever: lever_angle + max_jaw_angle < 180 deg, and a coupler long
    enough for loop closure a sin(gamma) = b sin(beta) over the jaw range."""
    g = d.gripper
    top = g.lever_angle + g.max_jaw_angle
    if not top < 180.0:
        raise DesignError(
            "gripper.max_jaw_angle",
            f"{_shown(g.max_jaw_angle)} is out of range: lever_angle + max_jaw_angle = "
            f"{top:g} deg must stay below 180 deg",
        )
    gam = [math.radians(g.lever_angle), math.radians(top)]
    if g.lever_angle < 90.0 < top:
        gam.append(math.pi / 2)
    reach = g.lever_arm * max(math.sin(x) for x in gam)
    if not g.coupler_length > reach:
        raise DesignError(
            "gripper.coupler_length",
            f"{_shown(g.coupler_length)} is out of range: must exceed lever_arm * sin(gamma) = "
            f"{reach:.4g} mm over the jaw range (otherwise the linkage locks)",
        )


def _validate_needle_count(d: Design) -> None:
    count = len(d.gripper.needle_diameters)
    if not 1 <= count <= 10:
        raise DesignError("gripper.needle_diameters", f"has {count} values; 1 to 10 allowed")


def _validate_gripper_report(d: Design) -> None:
    from notchtube.solvers.gripper import check_gripper

    check_gripper(d.gripper, d.tube.outer_radius)  # the report's own checks: one copy


Step = str | Callable[[Design], None]

ORDER: tuple[Step, ...] = (
    "tube.outer_diameter",
    "tube.inner_diameter",
    "material.youngs_modulus",
    "material.first_yield_stress",
    "material.plateau_modulus",
    "material.recoverable_strain",
    "material.poisson_ratio",
    "manufacturing.kerf",
    "manufacturing.min_beam_width",
    "manufacturing.laser_resolution",
    "manufacturing.fillet_radius",
    "notches.count",
    _validate_lists,
    _validate_depths,
    "notches.width",
    "notches.spacing",
    "notches.base_length",
    "notches.tip_length",
    "notches.stop_gap",
    "notches.stop_width",
    "notches.rest_angle",
    _validate_closure,
    _validate_stop,
    "cables.bending_tension",
    "cables.gripper_tension",
    "cables.friction",
    "cables.cable_diameter",
    "cables.bending_cable_offset",
    "cables.gripper_anchor_offset",
    "cables.gripper_actuator_distance",
    "gripper.length",
    "gripper.max_jaw_angle",
    "gripper.jaw_angle",
    "gripper.jaw_length",
    "gripper.lever_arm",
    "gripper.coupler_length",
    "gripper.lever_angle",
    _validate_linkage,
    "gripper.groove_position",
    "gripper.groove_half_angle",
    _validate_needle_count,
    "gripper.needle_diameters",
    "gripper.input_force",
    _validate_gripper_report,
    "load.transverse_tip_force",
    "load.safety_factor",
    "optimisation.notched_length",
    "optimisation.max_tip_deflection",
    "optimisation.max_bending_tension",
    "optimisation.min_spacing",
    "optimisation.max_width",
    "model.max_iterations",
    "model.tolerance",
    "model.relaxation",
)
"""The order of the checks: a key (its `Limit`) or a rule that ties keys together. The
first failure is reported, so a key is checked after the keys its bounds depend on."""


def validate(design: Design) -> None:
    """Raise the first `DesignError` of `ORDER` (pattern, walls and kinds are checked while
    parsing, `_parse.py`)."""
    for step in ORDER:
        if isinstance(step, str):
            _check_each(design, step)
        else:
            step(design)
