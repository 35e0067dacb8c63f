"""Handlers of the batch commands: `notchtube sweep` (a task over many designs on dask)
and `notchtube bench` (the benchmark of a source checkout)."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import re
import sys
from pathlib import Path
from types import ModuleType

from notchtube.app.cli._inputs import UsageError, writing
from notchtube.app.cli._output import emit
from notchtube.solvers.design import DesignError, check_output_paths, excerpt

NEEDS_CHECKOUT = (
    "bench: `notchtube bench` needs a source checkout (the repository's benchmarks/ "
    "folder); this is an installed package without it"
)


def benchmarks_folder() -> Path | None:
    """The repository's `benchmarks/` folder beside the package's `app/` (an editable
    install of a source checkout), or None (a wheel install has none)."""
    import notchtube.app

    root = Path(notchtube.app.__file__).resolve().parent.parent
    folder = root / "benchmarks"
    return folder if (folder / "__init__.py").is_file() else None


def benchmarks_package() -> ModuleType:
    """The checkout's `benchmarks` package (the repository root goes on sys.path, also
    for its `tests.support` helpers); UsageError (exit 2) without a checkout."""
    folder = benchmarks_folder()
    if folder is None:
        raise UsageError(NEEDS_CHECKOUT)
    root = str(folder.parent)
    if root not in sys.path:
        sys.path.insert(0, root)
    return importlib.import_module("benchmarks")


def cmd_sweep(args: argparse.Namespace) -> int:
    """`notchtube sweep SPEC.toml --out FILE`: a task over design points on dask (the spec
    is validated, and --out checked, before any cluster starts)."""
    from notchtube.app.sweep import ProgressBar, SweepAborted, load_spec, run_sweep
    from notchtube.app.sweep.store import output_format

    output_format(args.out)
    if args.workers is not None:
        if args.scheduler:
            raise DesignError("--workers", "sizes the local cluster; not with --scheduler")
        if not 1 <= args.workers <= 256:
            raise DesignError("--workers", f"{args.workers} is out of range: must be in [1, 256]")
    if args.scheduler is not None and not re.fullmatch(r"(tcp|tls)://[^\s/]+:\d+", args.scheduler):
        raise DesignError(
            "--scheduler", f"{excerpt(args.scheduler)} must look like tcp://HOST:PORT"
        )
    spec = load_spec(args.spec)
    check_output_paths([("--out", args.out)], spec.input_files)
    try:
        with writing("--out"):
            summary = run_sweep(
                spec,
                args.out,
                scheduler=args.scheduler,
                workers=args.workers,
                progress=ProgressBar(sys.stderr),
                retry_errors=args.retry_errors,
            )
    except SweepAborted as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 1
    data = summary.to_dict()

    def text() -> str:
        lines = [
            f"{summary.total} points: {summary.evaluated} evaluated ({summary.failed} failed), "
            f"{summary.skipped} already done; {summary.rows} rows in {summary.out}",
        ]
        if summary.evaluated:
            lines.append(
                f"{summary.points_per_s:.1f} points/s on {summary.workers} workers "
                f"({summary.elapsed_s:.1f} s in all)"
            )
        lines += [f"- {n} x {message}" for message, n in summary.errors.items()]
        return "\n".join(lines)

    emit(args, data, text)
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    run_benchmarks = benchmarks_package().run_benchmarks

    # viser prints its banner on stdout for every server it starts; keep stdout for the
    # one JSON object (or the table) of this command.
    with contextlib.redirect_stdout(sys.stderr):
        data = run_benchmarks(quick=args.quick)

    def text() -> str:
        lines = ["operation                                   median_ms   p95_ms  target_ms"]
        for name, row in data.items():
            target = row.get("target_ms")
            lines.append(
                f"{name:42s} {row['median_ms']:10.3f} {row['p95_ms']:8.3f}  {'' if target is None else f'{target:g}'}"
            )
        return "\n".join(lines)

    emit(args, data, text)
    return 0
