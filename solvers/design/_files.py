"""Design and data files: bounded reads, TOML/JSON parsing with limits, CSV rows, output
paths, atomic writes. No mechanics, no validation of design values.
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
import secrets
import stat
import sys
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import tomli_w
from notchtube.solvers.design._schema import DesignError

MAX_DESIGN_BYTES = 1024 * 1024
"""bytes, the largest design file (or upload) read; designs are a few kB."""
MAX_NESTING = 8
"""Deepest nesting of tables/arrays a data file may have (a design needs 3)."""
MAX_INT_DIGITS = 309
"""Digits of the longest integer a data file may hold (beyond it, no float can hold it)."""
EXCERPT_CHARS = 40
"""Characters of a bad value echoed in a message (`excerpt`)."""

PathLike = str | os.PathLike[str]


class FileWriteError(DesignError):
    """A file could not be written. The message names the user's path (never a temporary
    file) and, for a multi-file write, which files were written before the failure."""

    def __init__(
        self, path: PathLike, reason: str, written: Sequence[str] = (), *, of: int = 1
    ) -> None:
        self.path = str(path)
        self.reason = reason
        self.written = tuple(written)
        if self.written:
            tail = f"; already written: {', '.join(repr(w) for w in self.written)}"
        elif of > 1:
            tail = f"; none of the {of} files was written"
        else:
            tail = ""
        super().__init__("file", f"cannot write {self.path!r}: {reason}{tail}")


def excerpt(value: object, limit: int = EXCERPT_CHARS) -> str:
    """A short echoed value for a message (the one helper for it): the `repr` of `value`,
    at most `limit` characters of a string (or of another value's repr), with "..." when
    cut. One line, quotes closed, control characters escaped; not escaped for markdown
    (the dashboard's `text.quoted`/`safe` add that)."""
    if isinstance(value, str):
        return repr(value) if len(value) <= limit else repr(value[:limit]) + "..."
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def read_bounded(path: PathLike, limit: int, key: str = "file") -> bytes:
    """The bytes of a user file, refusing one larger than `limit` bytes.

    Reads at most `limit` + 1 bytes, so an endless device (/dev/zero) or a huge file costs
    no more than the limit. Raises `DesignError(key, ...)` naming the path and the limit.
    """
    try:
        with open(path, "rb") as handle:
            data = handle.read(limit + 1)
    except OSError as exc:
        raise DesignError(key, f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise DesignError(key, f"{str(path)!r} is larger than the limit of {limit} bytes")
    return data


def read_design_dict(path: PathLike) -> dict[str, Any]:
    """Parse a design file into a plain dict (no validation beyond the syntax and the
    limits MAX_DESIGN_BYTES, MAX_NESTING and MAX_INT_DIGITS)."""
    raw = read_bounded(path, MAX_DESIGN_BYTES)
    suffix = Path(path).suffix.lower()
    return parse_design_text(raw, json_format=suffix == ".json", source=str(path))


def _json_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise _TooManyDigits(text)
    return int(text)


class _TooManyDigits(ValueError):
    pass


def parse_design_text(
    raw: bytes | str, *, json_format: bool, source: str = "design", key: str = "file"
) -> dict[str, Any]:
    """Parse TOML or JSON data text (a design, an upload, a stock catalogue) into a dict;
    data only, no eval. A leading UTF-8 BOM is accepted. Refuses (with `DesignError(key,
    ...)`) text over MAX_DESIGN_BYTES, nesting deeper than MAX_NESTING and integers of more
    than MAX_INT_DIGITS digits."""
    if len(raw) > MAX_DESIGN_BYTES:
        raise DesignError(key, f"{source} is larger than the limit of {MAX_DESIGN_BYTES} bytes")
    if isinstance(raw, bytes):
        try:
            raw = raw.decode("utf-8-sig")
        except UnicodeDecodeError:
            raise DesignError(key, f"{source} is not UTF-8 text") from None
    raw = raw.removeprefix("\ufeff")
    kind = "JSON" if json_format else "TOML"
    try:
        data = json.loads(raw, parse_int=_json_int) if json_format else tomllib.loads(raw)
    except _TooManyDigits as exc:
        raise DesignError(
            key,
            f"{source}: integer {excerpt(str(exc))} has more than {MAX_INT_DIGITS} digits",
        ) from None
    except RecursionError:
        raise DesignError(
            key, f"{source}: nesting is deeper than the limit of {MAX_NESTING} levels"
        ) from None
    except (json.JSONDecodeError, tomllib.TOMLDecodeError, ValueError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else "syntax error"
        raise DesignError(key, f"{source} is not valid {kind}: {first[:200]}") from None
    if not isinstance(data, dict):
        raise DesignError(key, f"{source} must hold a table of tables")
    check_data(data, source, key)
    return data


def check_data(data: dict[str, Any], source: str, key: str) -> None:
    """Refuse nesting deeper than MAX_NESTING and integers no float can hold (iterative,
    so it cannot itself recurse too deeply)."""
    stack: list[tuple[Any, str, int]] = [(data, "", 1)]
    while stack:
        value, where, depth = stack.pop()
        if isinstance(value, (dict, list)):
            if depth > MAX_NESTING:
                raise DesignError(
                    key, f"{source}: nesting is deeper than the limit of {MAX_NESTING} levels"
                )
            items = value.items() if isinstance(value, dict) else enumerate(value, start=1)
            for sub, item in items:
                name = f"{where}.{sub}" if isinstance(value, dict) else f"{where}[{sub}]"
                stack.append((item, name.lstrip("."), depth + 1))
        elif (
            isinstance(value, int)
            and not isinstance(value, bool)
            and abs(value) > sys.float_info.max
        ):
            digits = len(str(abs(value)))
            raise DesignError(
                where or key,
                f"an integer of {digits} digits is beyond the float range "
                f"(about {sys.float_info.max:.3g})",
            )


MAX_CSV_FIELD_CHARS = 256
"""characters, the longest CSV cell (numbers and short labels) a reader accepts."""


def csv_rows(
    text: str,
    *,
    key: str,
    max_rows: int,
    max_columns: int,
    max_field: int = MAX_CSV_FIELD_CHARS,
) -> list[tuple[int, list[str]]]:
    """The rows of CSV text as (1-based line number, stripped cells), header first.

    LF, CRLF and CR-only line endings all end a row; blank lines and `#` comments are
    skipped; a quoted cell may not span lines. Refuses (`DesignError(key, ...)`, before
    parsing further) more than `max_rows` rows after the header, a row of more than
    `max_columns` cells and a cell of more than `max_field` characters.
    """
    rows: list[tuple[int, list[str]]] = []
    longest = max_columns * (max_field + 3)
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    for number, raw in enumerate(lines, start=1):
        stripped = raw.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if len(rows) > max_rows:
            raise DesignError(key, f"more than {max_rows} data rows; the limit is {max_rows}")
        if stripped.count(",") >= max_columns:
            raise DesignError(
                key, f"line {number}: more than {max_columns} columns; the limit is {max_columns}"
            )
        if len(stripped) > longest:
            raise DesignError(
                key,
                f"line {number}: {len(stripped)} characters ({excerpt(stripped)}); the limit "
                f"is {longest} ({max_columns} cells of {max_field} characters)",
            )
        try:
            cells = next(csv.reader([stripped], strict=True))
        except csv.Error as exc:
            raise DesignError(key, f"line {number}: {exc}") from None
        for cell in cells:
            if len(cell) > max_field:
                raise DesignError(
                    key,
                    f"line {number}: a cell of {len(cell)} characters ({excerpt(cell)}); "
                    f"the limit is {max_field}",
                )
        rows.append((number, [c.strip() for c in cells]))
    return rows


def check_output_paths(
    outputs: Sequence[tuple[str, PathLike | None]],
    inputs: Sequence[tuple[str, PathLike | None]] = (),
) -> None:
    """Refuse an output that is the same file as an input or as another output.

    Entries are (what the user typed, e.g. "--out" or "design", path); None paths are
    skipped. Paths are compared resolved (symlinks, "..", case on case-insensitive
    systems) and, when both exist, by device and inode (hard links). Raises
    `DesignError(output key, ...)`; also refuses, before any work, an output whose folder
    does not exist or that is a directory.
    """
    seen: list[tuple[str, str, str]] = []
    for index, (name, path) in enumerate([*inputs, *outputs]):
        if path is None or str(path) == "":
            continue
        real = os.path.normcase(os.path.realpath(path))
        for other_name, other_path, other_real in seen:
            same = real == other_real
            if not same:
                with contextlib.suppress(OSError):
                    same = os.path.samefile(real, other_real)
            if same:
                if index < len(inputs):
                    break  # two inputs may be the same file
                raise DesignError(
                    name,
                    f"{str(path)!r} is the same file as {other_name} {other_path!r}; "
                    "choose another path",
                )
        if index >= len(inputs):
            problem = _unwritable(Path(real))
            if problem:  # say so now, not after a minutes-long FE run
                raise DesignError(name, f"cannot write {str(path)!r}: {problem}")
        seen.append((name, str(path), real))


def atomic_write_text(path: PathLike, text: str) -> None:
    """Write UTF-8 text to `path` atomically (see `atomic_write_files`)."""
    atomic_write_files([(path, text.encode("utf-8"))])


def atomic_write_bytes(path: PathLike, data: bytes) -> None:
    """Write bytes to `path` atomically (see `atomic_write_files`)."""
    atomic_write_files([(path, data)])


def atomic_write_files(jobs: Sequence[tuple[PathLike, bytes]]) -> list[str]:
    """Write every (path, bytes) job; returns the paths written, in order.

    Each file goes to a temporary file beside its target (flushed to disk), then is
    renamed over it, so no reader ever sees a half-written file. All temporary files are
    written before the first rename: a failure while writing them (full disk, read-only
    file system, missing folder, a directory in the way) writes none of the files. A
    failure of a rename itself (rare) raises `FileWriteError` naming the files already
    written. A symlink is written through: its target is replaced and the link kept. A
    replaced file keeps its mode; a new file gets 0o666 minus the umask.
    """
    staged: list[tuple[str, Path, str]] = []
    try:
        for path, data in jobs:
            try:
                staged.append((str(path), *_stage(path, data)))
            except FileWriteError as exc:
                raise FileWriteError(exc.path, exc.reason, of=len(jobs)) from None
        written: list[str] = []
        for shown, target, tmp in staged:
            try:
                os.replace(tmp, target)
            except OSError as exc:
                reason = str(exc.strerror or exc)
                raise FileWriteError(shown, reason, written, of=len(jobs)) from None
            written.append(shown)
    finally:
        for _, _, tmp in staged:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
    return written


def _unwritable(target: Path) -> str:
    """Why a file cannot be written at the resolved path `target` before trying ("" when
    nothing is known against it): a missing folder, or a directory in its place."""
    if not target.parent.is_dir():
        return f"the folder {str(target.parent)!r} does not exist"
    if target.is_dir():
        return "it is a directory"
    return ""


def _stage(path: PathLike, data: bytes) -> tuple[Path, str]:
    """Write `data` to a new temporary file beside the (symlink-resolved) target of
    `path`; returns (target, temporary path)."""
    target = Path(os.path.realpath(path))
    problem = _unwritable(target)
    if problem:
        raise FileWriteError(path, problem)
    try:
        info = os.stat(target)
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise FileWriteError(path, str(exc.strerror or exc)) from None
    else:
        if stat.S_ISDIR(info.st_mode):
            raise FileWriteError(path, "it is a directory")
        if not stat.S_ISREG(info.st_mode):
            raise FileWriteError(path, "it is not a regular file")
        mode = stat.S_IMODE(info.st_mode)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    tmp = ""
    try:
        for _ in range(100):
            tmp = str(target.parent / f".{target.name}.{secrets.token_hex(4)}.tmp")
            try:
                fd = os.open(tmp, flags, 0o666)  # the kernel applies the umask
                break
            except FileExistsError:
                continue
        else:
            raise FileExistsError(17, "no free temporary name")
        try:
            if mode is not None:
                os.fchmod(fd, mode)
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view) :]
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as exc:
        with contextlib.suppress(OSError):
            if tmp:
                os.unlink(tmp)
        raise FileWriteError(path, str(exc.strerror or exc)) from None
    return target, tmp


def to_toml(data: dict[str, Any]) -> str:
    """Serialise a design dict as TOML (tomli-w: top-level scalars, then one table per
    section; floats written with repr, so `tomllib` reads back exactly the same values)."""
    return tomli_w.dumps(data)
