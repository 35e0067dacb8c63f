"""The `notchtube` command line: one subcommand per job, JSON or human output.

Parses arguments, loads the design, calls solvers/geometry, prints through
`notchtube.app.present`. User errors exit 2 with one line `error: <key>: <what is wrong>`;
never a traceback.

- `_parser.py`: the argument parser; `_inputs.py`: `--set`, the design, output checks;
- `_output.py`: JSON or text on stdout (`emit`), the progress bar;
- handlers: `_mechanics.py` (solve, check, gripper, compensate, calibrate, optimise),
  `_fea.py` (fea), `_export.py` (export), `_serve.py` (serve), `_batch.py` (sweep, bench).
"""

from __future__ import annotations

import os
import sys
import warnings
from collections.abc import Sequence

from notchtube.app.cli._inputs import EXIT_USAGE, UsageError, parse_sets, parse_value
from notchtube.app.cli._output import emit, to_json
from notchtube.app.cli._parser import build_parser
from notchtube.solvers.design import DesignError

__all__ = [
    "EXIT_USAGE",
    "UsageError",
    "build_parser",
    "emit",
    "main",
    "parse_sets",
    "parse_value",
    "to_json",
]


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `notchtube` console script."""
    try:
        args = build_parser().parse_args(argv)
        with warnings.catch_warnings():
            if not os.environ.get("NOTCHTUBE_DEBUG"):
                # Python warnings come with a source line; users get results or a one-line
                # error, never those (NOTCHTUBE_DEBUG=1 shows them).
                warnings.simplefilter("ignore")
            return int(args.func(args) or 0)
    except (DesignError, UsageError) as exc:
        sys.stderr.write(f"error: {exc}\n")
        return EXIT_USAGE
    except KeyboardInterrupt:
        sys.stderr.write("error: interrupted\n")
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:
        if os.environ.get("NOTCHTUBE_DEBUG"):
            raise
        first = str(exc).splitlines()[0] if str(exc) else ""
        sys.stderr.write(
            f"error: internal: {type(exc).__name__}: {first} (set NOTCHTUBE_DEBUG=1 for details)\n"
        )
        return 1
