"""Unvalidated drafts of a design, for reading the key table's design-dependent bounds of a
design that is still being put together (a new tube with the old depths, ...).

A `Design` validates on construction, so the bounds of a key for a design that is not
yet valid cannot be read from a `Design`. The tables themselves (`Tube`, `Notches`, ...)
do not validate: a draft is the design's tables with some dotted keys replaced, and it
has every attribute the `Limit` callables read.
"""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace
from typing import Any, cast

from notchtube.solvers.design._limits import SliderRange, limits_for
from notchtube.solvers.design._schema import TABLES, Design


def draft(design: Design, values: dict[str, Any]) -> Design:
    """`design`'s tables with the dotted keys of `values` replaced (lists become tuples),
    not validated. Only for the key table's bounds (`limits_for`, `Limit.bounds`)."""
    tables: dict[str, Any] = {table: getattr(design, table) for table in TABLES}
    for dotted, value in values.items():
        table, _, name = dotted.partition(".")
        if isinstance(value, list):
            value = tuple(float(v) for v in value)
        tables[table] = dataclasses.replace(tables[table], **{name: value})
    return cast(Design, SimpleNamespace(name=design.name, **tables))


def valid_range(design: Design, dotted: str) -> SliderRange:
    """The closed interval every value of `dotted` must lie in for `design` (a `Design`
    or a `draft`): its valid range with the design-dependent bounds and the reach of its
    other rules, an open bound one slider step inside (`limits_for` without the typical
    slider range)."""
    return limits_for(design, dotted, typical=False)
