"""Handlers of the mechanics commands: solve, check, gripper, compensate, calibrate,
optimise. Each loads the design, calls solvers/, and prints the result's JSON or its
text from `notchtube.app.present`."""

from __future__ import annotations

import argparse
import math

from notchtube.app.cli._inputs import check_outputs, load_design, writing
from notchtube.app.cli._output import emit, progress_bar
from notchtube.app.present import (
    calibrate_text,
    check_text,
    compensate_text,
    gripper_text,
    optimise_text,
    solve_text,
)
from notchtube.solvers.design import read_bounded


def cmd_solve(args: argparse.Namespace) -> int:
    from notchtube.solvers.bending import solve

    design = load_design(args)
    state = solve(design, args.bending_tension, args.gripper_tension, unloading=args.unloading)
    emit(args, state.to_dict(), lambda: solve_text(state))
    return 0


EXIT_FAILS = 1
"""Exit status of `notchtube check` for a design that fails (0 passes, 2 bad input), so
the command can gate a script."""


def cmd_check(args: argparse.Namespace) -> int:
    from notchtube.solvers.stress import check

    design = load_design(args)
    result = check(design, args.bending_tension, args.gripper_tension)
    emit(args, result.to_dict(), lambda: check_text(result))
    return 0 if result.passes else EXIT_FAILS


def cmd_gripper(args: argparse.Namespace) -> int:
    from notchtube.solvers.gripper import gripper_report

    design = load_design(args)
    report = gripper_report(design.gripper, args.input_force, args.jaw_angle)
    emit(args, report.to_dict(), lambda: gripper_text(report))
    return 0


def cmd_compensate(args: argparse.Namespace) -> int:
    import numpy as np
    from notchtube.solvers.compensation import compensate, compensation_table, reachable_angle

    check_outputs(args, [("--table", args.table)])
    design = load_design(args)
    result = compensate(design, args.target_angle, args.gripper_tension, unloading=args.unloading)
    data = result.to_dict()
    if args.table:
        top = 0.95 * math.degrees(reachable_angle(design))
        angles = np.arange(5.0, top, 5.0) if top > 5.0 else np.array([0.5 * top])
        grips = np.linspace(0.0, max(2.0 * args.gripper_tension, 1.0), 6)
        table = compensation_table(design, angles, grips, unloading=args.unloading)
        with writing("--table"):
            table.save(args.table)
        data["table"] = {"path": args.table, "rows": int(table.bending_tensions_n.size)}
    emit(args, data, lambda: compensate_text(result, args.table))
    return 0


def cmd_calibrate(args: argparse.Namespace) -> int:
    from notchtube.solvers.calibrate import MAX_CSV_BYTES, calibrate, parse_measurements

    check_outputs(args, [("--out", args.out)], ("data", args.data))
    design = load_design(args)
    data = parse_measurements(read_bounded(args.data, MAX_CSV_BYTES, "csv"), design.notches.count)
    names = [n.strip() for n in args.fit.split(",") if n.strip()]
    result = calibrate(design, data, names)
    out = result.to_dict()
    if args.out:
        with writing("--out"):
            result.design.save(args.out)
        out["out"] = args.out
    emit(args, out, lambda: calibrate_text(result, args.out))
    return 0


def cmd_optimise(args: argparse.Namespace) -> int:
    from notchtube.solvers.optimise import optimise

    stock = None if args.stock in (None, "default") else args.stock
    check_outputs(args, [("--out", args.out)], ("--stock", stock))
    design = load_design(args)
    result = optimise(design, args.stock, progress=progress_bar())
    data = result.to_dict()
    if args.out:
        with writing("--out"):
            result.design.save(args.out)
        data["out"] = args.out
    emit(args, data, lambda: optimise_text(result, args.out))
    return 0
