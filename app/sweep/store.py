"""Sweep results on disk: one row per point, Parquet or CSV by the file's extension.

The whole file is rewritten atomically (temporary file, then rename: `atomic_write_bytes`)
at every flush, so a reader never sees a half file and an interrupted sweep leaves every
row flushed so far. Rows are keyed by ``point_id``; `ResultStore` reads an existing file so
that a rerun skips the points already there.

Columns: ``point_id`` (content hash of the design and the task settings), ``index`` (the
point's position in the spec), ``task``, ``error`` (empty for a good point, else one
line), ``elapsed_s`` (s, the task's wall time on the worker), ``worker`` (host:pid), the
swept design keys (``notches.depth``...), then the task's outputs (``out.*``).
"""

from __future__ import annotations

import io
import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq
from notchtube.solvers.design import DesignError, atomic_write_bytes

META_COLUMNS = ("point_id", "index", "task", "error", "elapsed_s", "worker")
TEXT_COLUMNS = ("point_id", "task", "error", "worker")
FORMATS = {".parquet": "parquet", ".pq": "parquet", ".csv": "csv"}


def output_format(path: str | os.PathLike[str], key: str = "--out") -> str:
    """ "parquet" or "csv" from the extension; raises `DesignError(key, ...)` otherwise."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise DesignError(key, f"{str(path)!r} must end in .parquet, .pq or .csv")
    return FORMATS[suffix]


def _column(values: list[Any]) -> pa.Array:
    """An Arrow column; a column of mixed types falls back to text (JSON for lists)."""
    try:
        return pa.array(values)
    except (pa.ArrowInvalid, pa.ArrowTypeError, TypeError, ValueError, OverflowError):
        return pa.array(
            [
                None if v is None else (v if isinstance(v, str) else json.dumps(v, default=str))
                for v in values
            ],
            type=pa.string(),
        )


def rows_table(rows: Sequence[dict[str, Any]], first: Sequence[str] = ()) -> pa.Table:
    """An Arrow table of `rows`: the meta columns, then `first`, then every other column
    in first-seen order; a missing value is null."""
    names: dict[str, None] = dict.fromkeys([*META_COLUMNS, *first])
    for row in rows:
        names.update(dict.fromkeys(row))
    columns = {name: _column([row.get(name) for row in rows]) for name in names}
    for name in TEXT_COLUMNS:
        if columns[name].type == pa.null():
            columns[name] = pa.array([None] * len(rows), type=pa.string())
    return pa.table(columns)


def encode(table: pa.Table, fmt: str) -> bytes:
    """The file bytes of `table` as "parquet" or "csv"."""
    sink = io.BytesIO()
    if fmt == "parquet":
        pq.write_table(table, sink)
    else:
        pacsv.write_csv(table, sink)
    return sink.getvalue()


def write_rows(
    path: str | os.PathLike[str], rows: Sequence[dict[str, Any]], first: Sequence[str] = ()
) -> None:
    """Write `rows` to `path` atomically (format by extension)."""
    atomic_write_bytes(path, encode(rows_table(rows, first), output_format(path)))


def read_table(path: str | os.PathLike[str]) -> pa.Table:
    """A results file as an Arrow table (CSV: the text columns read as text)."""
    fmt = output_format(path)
    try:
        if fmt == "parquet":
            return pq.read_table(path)
        types = {name: pa.string() for name in TEXT_COLUMNS}
        options = pacsv.ConvertOptions(
            column_types=types, strings_can_be_null=True, quoted_strings_can_be_null=False
        )  # an unquoted empty cell is null, a quoted "" is the empty text
        return pacsv.read_csv(path, convert_options=options)
    except (OSError, pa.ArrowException) as exc:
        raise DesignError("--out", f"cannot read the existing {str(path)!r}: {exc}") from None


def read_rows(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The rows of a results file (``error`` "" for a good point)."""
    rows = read_table(path).to_pylist()
    for row in rows:
        if row.get("error") is None:
            row["error"] = ""
    return rows


class ResultStore:
    """The rows of one output file, by ``point_id``, flushed atomically."""

    def __init__(self, path: str | os.PathLike[str], first: Sequence[str] = ()) -> None:
        self.path = Path(path)
        self.format = output_format(path)
        self.first = tuple(first)
        self.rows: dict[str, dict[str, Any]] = {}
        self.dirty = False
        if self.path.exists():
            for row in read_rows(self.path):
                key = row.get("point_id")
                if key and key not in self.rows:
                    self.rows[str(key)] = row

    def __contains__(self, key: object) -> bool:
        return key in self.rows

    def __len__(self) -> int:
        return len(self.rows)

    def add(self, row: dict[str, Any]) -> bool:
        """Record a row; False (and ignored) when its point_id is already there."""
        key = str(row["point_id"])
        if key in self.rows:
            return False
        self.rows[key] = row
        self.dirty = True
        return True

    def forget(self, keys: Iterable[str]) -> int:
        """Drop rows (to evaluate them again); returns how many were dropped."""
        dropped = 0
        for key in keys:
            if self.rows.pop(key, None) is not None:
                dropped += 1
                self.dirty = True
        return dropped

    def flush(self) -> None:
        """Rewrite the file atomically with every row, ordered by ``index``."""
        rows = sorted(
            self.rows.values(),
            key=lambda r: (r.get("index") is None, r.get("index") or 0),
        )
        write_rows(self.path, rows, self.first)
        self.dirty = False
