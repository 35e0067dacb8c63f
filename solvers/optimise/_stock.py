"""The stock-tube catalogue: read a TOML or CSV list of tubes with the design-file limits."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from notchtube.solvers.design import (
    MAX_DESIGN_BYTES,
    STATIC_DIR,
    DesignError,
    csv_rows,
    excerpt,
    parse_design_text,
    read_bounded,
)

STOCK_FILE = STATIC_DIR / "stock_tubes.toml"
"""The shipped catalogue of superelastic Nitinol tubes."""


@dataclass(frozen=True)
class StockTube:
    """One tube of the catalogue."""

    name: str
    outer_diameter: float
    """mm."""
    inner_diameter: float
    """mm."""

    @property
    def wall(self) -> float:
        """mm."""
        return 0.5 * (self.outer_diameter - self.inner_diameter)


MAX_STOCK_TUBES = 1000
"""Tubes a stock catalogue may list (each is optimised in turn)."""


def load_stock(path: str | Path | None = None) -> tuple[StockTube, ...]:
    """Read a catalogue: TOML with `[[tube]]` tables (name, outer_diameter, inner_diameter
    in mm) or CSV with the same columns; None reads the shipped catalogue. Read with the
    design-file limits (size, nesting, integer digits) and at most MAX_STOCK_TUBES tubes;
    anything else is a `DesignError("stock" or "stock[i]", ...)`."""
    path = Path(path) if path is not None else STOCK_FILE
    raw = read_bounded(path, MAX_DESIGN_BYTES, "stock")
    source = repr(str(path))
    rows: list[Any]
    if path.suffix.lower() == ".csv":
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError:
            raise DesignError("stock", f"{source} is not UTF-8 text") from None
        table = csv_rows(text, key="stock", max_rows=MAX_STOCK_TUBES, max_columns=16)
        header = [h.lower() for h in table[0][1]] if table else []
        rows = [dict(zip(header, cells, strict=False)) for _, cells in table[1:]]
    else:
        tubes_value = parse_design_text(raw, json_format=False, source=source, key="stock").get(
            "tube", []
        )
        if not isinstance(tubes_value, list):
            raise DesignError(
                "stock.tube", f"{excerpt(tubes_value)} must be an array of [[tube]] tables"
            )
        rows = tubes_value
        if len(rows) > MAX_STOCK_TUBES:
            raise DesignError(
                "stock", f"{source} lists {len(rows)} tubes; the limit is {MAX_STOCK_TUBES}"
            )
    tubes = []
    for i, row in enumerate(rows, start=1):
        if not isinstance(row, dict):
            raise DesignError(f"stock[{i}]", f"{excerpt(row)} must be a table")
        try:
            od, inner = _stock_mm(row["outer_diameter"]), _stock_mm(row["inner_diameter"])
        except (KeyError, TypeError, ValueError, OverflowError):
            raise DesignError(
                f"stock[{i}]", "needs finite numeric outer_diameter and inner_diameter (mm)"
            ) from None
        if not 0.0 < inner < od <= 50.0:
            raise DesignError(
                f"stock[{i}]", f"inner_diameter {inner:g} must be in (0, {od:g}), OD <= 50 mm"
            )
        name = row.get("name")
        if name is not None and not isinstance(name, str):
            raise DesignError(f"stock[{i}].name", f"{excerpt(name)} is not a string")
        tubes.append(StockTube(str(name or f"{od:g} x {inner:g}")[:200], od, inner))
    if not tubes:
        raise DesignError("stock", f"{str(path)!r} lists no tubes")
    return tuple(tubes)


def _stock_mm(value: Any) -> float:
    """A catalogue diameter, mm: a finite number (TOML) or numeric text (CSV)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise TypeError(type(value).__name__)
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(value)
    return number
