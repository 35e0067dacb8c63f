"""Handler of `notchtube report`: the design-review report as self-contained HTML and/or
PDF (`notchtube.app.report`), written atomically (nothing is written unless every file
was made)."""

from __future__ import annotations

import argparse
import json
from typing import Any

from notchtube.app.cli._inputs import UsageError, check_outputs, design_file, load_design
from notchtube.app.cli._output import emit, progress_bar
from notchtube.solvers.design import (
    MAX_DESIGN_BYTES,
    Design,
    DesignError,
    FileWriteError,
    atomic_write_files,
    excerpt,
    read_bounded,
)

FEA_REFINEMENTS = ("1", "2", "3")
"""`--fea` values that run an FEA at that refinement (anything else is a saved report)."""
MAX_FEA_JSON_BYTES = 16 * MAX_DESIGN_BYTES
"""Largest saved FEA report read by `--fea FILE`, bytes."""


def _baseline_args(args: argparse.Namespace) -> argparse.Namespace:
    """The baseline as a command's design argument (a file or a preset name, no --set)."""
    return argparse.Namespace(design=args.baseline, set=None)


def _pose(args: argparse.Namespace, design: Design) -> Design:
    """The design with the pose options as its cables' tensions (what the check and the
    views show)."""
    values: dict[str, Any] = {}
    if args.bending_tension is not None:
        values["cables.bending_tension"] = args.bending_tension
    if args.gripper_tension is not None:
        values["cables.gripper_tension"] = args.gripper_tension
    return design.with_values(values) if values else design


def _fea(args: argparse.Namespace, design: Design) -> tuple[dict[str, Any] | None, str]:
    """(FEA report dict, where it came from) of `--fea`, or (None, "")."""
    if args.fea_notches is not None and args.fea not in FEA_REFINEMENTS:
        raise DesignError("--fea-notches", "goes with --fea R (a refinement 1, 2 or 3)")
    if args.fea is None:
        return None, ""
    if args.fea in FEA_REFINEMENTS:
        from notchtube.solvers.fea import verify

        notches = args.fea_notches if args.fea_notches is not None else min(3, design.notches.count)
        if not 1 <= notches <= design.notches.count:
            raise DesignError(
                "--fea-notches",
                f"{notches} is out of range: must be in [1, notches.count = {design.notches.count}]",
            )
        result = verify(design, notches, int(args.fea), progress=progress_bar())
        return result.to_dict(), f"run for this report: {notches} notches, refinement {args.fea}"
    raw = read_bounded(args.fea, MAX_FEA_JSON_BYTES, "--fea")
    try:
        data = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DesignError(
            "--fea", f"{excerpt(args.fea)} is not JSON ({exc}); give 1, 2 or 3 or a saved report"
        ) from None
    return _checked_fea(data, args.fea), f"saved FEA report {args.fea}"


def _checked_fea(data: Any, path: str) -> dict[str, Any]:
    """A saved `notchtube fea --json` report, or a one-line error naming what is missing."""
    from notchtube.app.report._html import fea_html

    if not isinstance(data, dict):
        raise DesignError("--fea", f"{excerpt(path)} is not a `notchtube fea --json` report")
    try:
        fea_html(data)
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        what = f"missing key {exc.args[0]!r}" if isinstance(exc, KeyError) else str(exc)
        raise DesignError(
            "--fea", f"{excerpt(path)} is not a `notchtube fea --json` report: {what[:100]}"
        ) from None
    return data


def cmd_report(args: argparse.Namespace) -> int:
    from notchtube.app.report import ReportRequest, build_report
    from notchtube.app.report._collect import check_colour_mode

    outputs = [("--html", args.html), ("--pdf", args.pdf)]
    if not args.html and not args.pdf:
        raise UsageError("report: name at least one file: --html FILE or --pdf FILE")
    fea_file = None if args.fea is None or args.fea in FEA_REFINEMENTS else args.fea
    baseline_file = None if args.baseline is None else design_file(_baseline_args(args))
    check_outputs(args, outputs, ("--baseline", baseline_file), ("--fea", fea_file))
    if args.colour is not None:
        check_colour_mode(args.colour)
    design = _pose(args, load_design(args))
    baseline = None
    if args.baseline is not None:
        try:
            baseline = _pose(args, load_design(_baseline_args(args)))
        except DesignError as exc:
            raise DesignError("--baseline", str(exc)) from None
    fea, fea_source = _fea(args, design)
    request = ReportRequest(
        design=design,
        unloading=args.unloading,
        **({} if args.colour is None else {"colour_mode": args.colour}),
        source=args.design or "built-in default design",
        baseline=baseline,
        baseline_source="" if args.baseline is None else args.baseline,
        fea=fea,
        fea_source=fea_source,
    )
    report = build_report(request, pdf=bool(args.pdf))
    jobs: list[tuple[str, bytes]] = []
    if args.html:
        jobs.append((args.html, report.html.encode("utf-8")))
    if args.pdf:
        assert report.pdf is not None
        jobs.append((args.pdf, report.pdf))
    try:
        atomic_write_files(jobs)
    except FileWriteError as exc:
        flag = next((f for f, p in outputs if p == exc.path), "--html")
        raise DesignError(flag, exc.message) from None
    check = report.data.results.check
    data = {
        "files": {path: len(content) for path, content in jobs},
        "passes": None if check is None else check.passes,
        "design": design.name,
        "sections": [ident for ident, _ in _sections()],
        "timings_ms": report.data.timings_ms,
    }

    def text() -> str:
        verdict = "no verdict" if check is None else ("PASSES" if check.passes else "FAILS")
        lines = [f"report of {design.name!r} ({verdict})"]
        lines += [f"wrote {path} ({size} bytes)" for path, size in data["files"].items()]
        return "\n".join(lines)

    emit(args, data, text)
    return 0


def _sections() -> tuple[tuple[str, str], ...]:
    from notchtube.app.report import SECTIONS

    return SECTIONS
