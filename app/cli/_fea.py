"""Handler of `notchtube fea`: finite-element verification of the proximal notches, or
(`--cell`) the characterisation of one notch cell."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, Any

from notchtube.app.cli._inputs import check_outputs, load_design, writing
from notchtube.app.cli._output import emit, progress_bar, to_json
from notchtube.app.present import fea_text
from notchtube.solvers.design import Design, DesignError, atomic_write_text

if TYPE_CHECKING:
    from notchtube.solvers.fea import CellResult, FeaResult


def cmd_fea(args: argparse.Namespace) -> int:
    from notchtube.solvers.fea import verify
    from notchtube.solvers.fea.elastic import SolverError

    check_outputs(args, [("--out", args.out)])
    design = load_design(args)
    if getattr(args, "cell", False):
        return _fea_cell(args, design)
    if not 1 <= args.notches <= design.notches.count:
        raise DesignError(
            "--notches",
            f"{args.notches} is out of range: must be in [1, notches.count = {design.notches.count}]",
        )
    _check_refinement(args.refinement)
    try:
        result = verify(
            design,
            args.notches,
            args.refinement,
            bending_tension=args.bending_tension,
            progress=progress_bar(),
            study_levels=tuple(range(1, args.refinement + 1)) if args.as_cut else None,
            method=getattr(args, "solver", "auto"),
        )
    except SolverError as exc:  # the design is fine; the linear solver gave up
        sys.stderr.write(f"error: fea: {exc}\n")
        return 1
    return _report(args, result)


def _fea_cell(args: argparse.Namespace, design: Design) -> int:
    """`notchtube fea --cell`: compliance and stress influence of one notch cell."""
    from notchtube.solvers.fea.cell import characterise_cell

    notch = 1 if args.notch is None else args.notch
    if not 1 <= notch <= design.notches.count:
        raise DesignError(
            "--notch",
            f"{notch} is out of range: must be in [1, notches.count = {design.notches.count}]",
        )
    _check_refinement(args.refinement)
    if args.cell_ends == "base" and notch != 1:
        raise DesignError("--notch", f"{notch}: a base cell is notch 1 (the one on the base)")
    result = characterise_cell(design, notch - 1, args.refinement, args.cell_ends)
    return _report(args, result)


def cmd_validate(args: argparse.Namespace) -> int:
    """`notchtube validate`: held-out designs against the FEA; exit 1 when a target is
    missed."""
    from notchtube.app.present import validate_text
    from notchtube.solvers.fea.elastic import SolverError
    from notchtube.solvers.fea.validate import validate

    check_outputs(args, [("--out", args.out)])
    _check_refinement(args.refinement)
    try:
        report = validate(
            args.designs,
            args.seed,
            refinement=args.refinement,
            progress=progress_bar(),
            references=not args.no_references,
        )
    except SolverError as exc:
        sys.stderr.write(f"error: validate: {exc}\n")
        return 1
    data = _write_out(args, report.to_dict())
    emit(args, data, lambda: validate_text(report))
    return 0 if data["all_met"] else 1


def _check_refinement(refinement: int) -> None:
    """--refinement is a mesh level 1 ... 3 (3: 265k unknowns on D1, solved by CG + AMG)."""
    if not 1 <= refinement <= 3:
        raise DesignError("--refinement", f"{refinement} is out of range: must be in [1, 3]")


def _report(args: argparse.Namespace, result: FeaResult | CellResult) -> int:
    """Write the JSON report to --out (if given), then print JSON or the table."""
    data = _write_out(args, result.to_dict())
    emit(args, data, lambda: fea_text(result))
    return 0


def _write_out(args: argparse.Namespace, data: dict[str, Any]) -> dict[str, Any]:
    """Write `data` as the JSON report to --out, atomically (if given); `data` with the
    path added under "out"."""
    if args.out:
        with writing("--out"):
            atomic_write_text(args.out, to_json(data, indent=2) + "\n")
        data["out"] = args.out
    return data
