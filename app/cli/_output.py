"""Command output: one strict JSON object (`--json`) or the human summary on stdout, and
the progress bar on stderr."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from typing import Any

from notchtube.app.present._json import finite


def to_json(data: Any, indent: int | None = None) -> str:
    """Strict JSON text of command output. Non-finite numbers (NaN, +-Infinity) have no
    JSON form: they are written as null, so the output always parses."""
    return json.dumps(finite(data), indent=indent, allow_nan=False, default=_jsonable)


def emit(args: argparse.Namespace, data: dict[str, Any], text: Callable[[], str]) -> None:
    """Print JSON (one object, nothing else; non-finite numbers as null) or the human
    summary."""
    if getattr(args, "json", False):
        sys.stdout.write(to_json(data) + "\n")
    else:
        sys.stdout.write(text().rstrip() + "\n")


def _jsonable(value: Any) -> Any:
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def progress_bar() -> Callable[[float, str], None] | None:
    """A one-line progress bar on stderr when it is a terminal, else nothing."""
    if not sys.stderr.isatty():
        return None

    def show(fraction: float, message: str) -> None:
        filled = int(30 * min(max(fraction, 0.0), 1.0))
        sys.stderr.write(
            f"\r[{'#' * filled}{'.' * (30 - filled)}] {100 * fraction:5.1f} % {message[:40]:40s}"
        )
        if fraction >= 1.0:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return show
