"""Command-line inputs: `--set` values, the design of a command, output-path checks and
the one-line errors (`UsageError`; a `DesignError` names the key)."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tomllib
from collections.abc import Iterator, Sequence
from typing import Any

from notchtube.solvers.design import (
    Design,
    DesignError,
    FileWriteError,
    check_data,
    check_output_paths,
    excerpt,
)

EXIT_USAGE = 2
MAX_SET_CHARS = 100_000
"""Characters of the longest --set value (a per-notch list of 200 numbers is ~4000)."""


class UsageError(Exception):
    """A command-line problem; str() is the one-line message (key: what is wrong)."""


def parse_value(text: str, key: str = "--set") -> Any:
    """A --set value: TOML syntax (numbers, lists, true/false, quoted strings) or a bare
    word taken as a string; held to the design-file limits (nesting, integer size)."""
    if len(text) > MAX_SET_CHARS:
        raise DesignError(key, f"value of {len(text)} characters; the limit is {MAX_SET_CHARS}")
    try:
        value = tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text
    except RecursionError:
        raise DesignError(key, f"{excerpt(text)} is nested too deeply") from None
    except ValueError:  # an integer longer than Python converts
        limit = sys.get_int_max_str_digits()
        raise DesignError(
            key, f"{excerpt(text)} holds an integer of more than {limit} digits"
        ) from None
    check_data({key: value}, "--set", key)
    return value


def parse_sets(items: Sequence[str] | None) -> dict[str, Any]:
    """`KEY=VALUE` strings to a dotted-key dict."""
    out: dict[str, Any] = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise DesignError("--set", f"{item!r} must look like table.key=value")
        out[key.strip()] = parse_value(value.strip(), key.strip())
    return out


def design_file(args: argparse.Namespace) -> str | None:
    """The design file a command reads, or None for the default or a preset name."""
    source = getattr(args, "design", None)
    if source is not None and (os.path.exists(source) or source.endswith((".toml", ".json"))):
        return str(source)
    return None


def load_design(args: argparse.Namespace) -> Design:
    """The design of a command: file (or preset name) or the default, then --set."""
    source = getattr(args, "design", None)
    if source is None:
        design = Design.default()
    elif design_file(args) is not None:
        design = Design.load(source)
    else:
        design = Design.preset(source)
    values = parse_sets(getattr(args, "set", None))
    return design.with_values(values) if values else design


def check_outputs(
    args: argparse.Namespace,
    outputs: Sequence[tuple[str, str | None]],
    *more_inputs: tuple[str, str | None],
) -> None:
    """Refuse (exit 2) an output option naming the design file, another input or another
    output, before any work is done."""
    check_output_paths(outputs, [("design", design_file(args)), *more_inputs])


@contextlib.contextmanager
def writing(flag: str) -> Iterator[None]:
    """Report a failed write of the file of option `flag` as `flag: cannot write ...`."""
    try:
        yield
    except FileWriteError as exc:
        raise DesignError(flag, exc.message) from None
