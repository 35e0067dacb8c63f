"""The `notchtube` command line: one subcommand per job, JSON or human output.

Parses arguments, loads the design, calls solvers/geometry, prints. User errors exit 2
with one line `error: <key>: <what is wrong>`; never a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import json
import math
import os
import re
import socket
import sys
import tomllib
import warnings
from collections.abc import Callable, Iterator, Sequence
from typing import Any, NoReturn

from notchtube.solvers.design import (
    Design,
    DesignError,
    FileWriteError,
    atomic_write_text,
    check_data,
    check_output_paths,
    excerpt,
    read_bounded,
)

EXIT_USAGE = 2
MAX_SET_CHARS = 100_000
"""Characters of the longest --set value (a per-notch list of 200 numbers is ~4000)."""


class UsageError(Exception):
    """A command-line problem; str() is the one-line message (key: what is wrong)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, no usage dump
        match = re.match(r"argument ([^:]+): (.*)", message)
        if match:
            raise UsageError(f"{match.group(1).split('/')[0]}: {match.group(2)}")
        raise UsageError(f"arguments: {message}")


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


def _design_file(args: argparse.Namespace) -> str | None:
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
    elif _design_file(args) is not None:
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
    check_output_paths(outputs, [("design", _design_file(args)), *more_inputs])


@contextlib.contextmanager
def writing(flag: str) -> Iterator[None]:
    """Report a failed write of the file of option `flag` as `flag: cannot write ...`."""
    try:
        yield
    except FileWriteError as exc:
        raise DesignError(flag, exc.message) from None


def to_json(data: Any, indent: int | None = None) -> str:
    """Strict JSON text of command output. Non-finite numbers (NaN, +-Infinity) have no
    JSON form: they are written as null, so the output always parses."""
    return json.dumps(_finite(data), indent=indent, allow_nan=False, default=_jsonable)


def emit(args: argparse.Namespace, data: dict[str, Any], text: Callable[[], str]) -> None:
    """Print JSON (one object, nothing else; non-finite numbers as null) or the human
    summary."""
    if getattr(args, "json", False):
        sys.stdout.write(to_json(data) + "\n")
    else:
        sys.stdout.write(text().rstrip() + "\n")


def _finite(value: Any) -> Any:
    if hasattr(value, "tolist") and not isinstance(value, (int, float)):
        value = value.tolist()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def _jsonable(value: Any) -> Any:
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def _common(parser: argparse.ArgumentParser, design: bool = True) -> None:
    if design:
        parser.add_argument("design", nargs="?", help="design file (TOML/JSON) or preset name")
    parser.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a design key, e.g. notches.count=20 (repeatable)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _number(name: str) -> Callable[[str], float]:
    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
        return value

    return convert


# ----------------------------------------------------------------------------------------
# Commands
# ----------------------------------------------------------------------------------------


def cmd_solve(args: argparse.Namespace) -> int:
    from notchtube.solvers.bending import solve

    design = load_design(args)
    state = solve(design, args.bending_tension, args.gripper_tension, unloading=args.unloading)
    data = state.to_dict()

    def text() -> str:
        lines = [
            f"design            {design.name}",
            f"tensions          bending {state.bending_tension:g} N, gripper {state.gripper_tension:g} N ({data['branch']})",
            f"bending angle     {data['bending_angle_deg']:.3f} deg",
            f"gripper influence {data['gripper_influence_deg']:.3f} deg",
            f"tip position      x {data['tip_position_mm'][0]:.3f}, y {data['tip_position_mm'][1]:.3f}, z {data['tip_position_mm'][2]:.3f} mm",
            f"max strain        {100 * data['max_strain']:.2f} % (first yield {100 * design.material.yield_strain:.2f} %, recoverable {100 * design.material.recoverable_strain:.1f} %)",
            f"converged         {data['converged']} in {data['iterations']} iterations (residual {data['residual_rad']:.1e} rad, {data['solve_ms']:.2f} ms)",
            "notch  angle_deg  closed  moment_Nmm  tension_in_N",
        ]
        for j, (a, c, m, t) in enumerate(
            zip(
                data["notch_angles_deg"],
                data["notch_closed"],
                data["notch_moments_nmm"],
                data["cable_tension_in_n"],
                strict=True,
            )
        ):
            lines.append(f"{j + 1:5d}  {a:9.4f}  {'yes' if c else 'no':>6}  {m:10.4f}  {t:12.4f}")
        return "\n".join(lines)

    emit(args, data, text)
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

    def text() -> str:
        lines = [
            f"target angle        {data['target_angle_deg']:.3f} deg with gripper tension {args.gripper_tension:g} N",
            f"without compensation: bending tension {data['uncompensated_bending_tension_n']:.4f} N -> {data['uncompensated_angle_deg']:.3f} deg (drift {data['gripper_influence_deg']:+.3f} deg)",
            f"compensated:          bending tension {data['bending_tension_n']:.4f} N -> {data['compensated_angle_deg']:.3f} deg",
        ]
        if args.table:
            lines.append(f"look-up table written to {args.table}")
        return "\n".join(lines)

    emit(args, data, text)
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

    def text() -> str:
        lines = [
            f"calibrated on {result.points} points: RMSE {result.rmse_deg:.4f} deg, "
            f"model error {100 * result.model_error:.2f} % ({'converged' if result.success else result.message})"
        ]
        for name, value in result.fitted.items():
            start = result.initial[name]
            if isinstance(value, list):
                lines.append(f"  {name}: " + ", ".join(f"{v:.3f}" for v in value))
            else:
                lines.append(f"  {name}: {value:.6g} (was {start:.6g})")
        if args.out:
            lines.append(f"calibrated design written to {args.out}")
        return "\n".join(lines)

    emit(args, out, text)
    return 0


def cmd_gripper(args: argparse.Namespace) -> int:
    from notchtube.solvers.gripper import gripper_report

    design = load_design(args)
    report = gripper_report(design.gripper, args.input_force, args.jaw_angle)
    data = report.to_dict()

    def text() -> str:
        lines = [
            f"jaw force   {data['jaw_force_n']:.4f} N for {data['input_force_n']:g} N input at {data['jaw_angle_deg']:g} deg (ratio {data['force_ratio']:.4f})",
            f"cable stroke open -> closed {data['stroke_mm']:.4f} mm",
            "needle_mm  seated  contact_jaw_angle_deg",
        ]
        for needle in data["needles"]:
            lines.append(
                f"{needle['diameter_mm']:9.3f}  {'yes' if needle['seated'] else 'no':>6}  {needle['contact_jaw_angle_deg']:21.3f}"
            )
        return "\n".join(lines)

    emit(args, data, text)
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from notchtube.app.bench import run_benchmarks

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


def cmd_check(args: argparse.Namespace) -> int:
    from notchtube.solvers.stress import check

    design = load_design(args)
    result = check(design, args.bending_tension, args.gripper_tension)
    data = result.to_dict()

    def text() -> str:
        gov = data["governing"]
        lines = [
            f"{'PASSES' if data['passes'] else 'FAILS'}: utilisation {100 * data['utilisation']:.1f} % "
            f"(max von Mises {data['max_von_mises_mpa']:.1f} MPa, allowable {data['allowable_stress_mpa']:.1f} MPa)",
            f"governing: notch {gov['notch']}, corner {gov['corner']} at bending angle {gov['bending_angle_deg']:.1f} deg ({gov['branch']})",
            f"bending range {data['bending_angle_max_deg']:.1f} deg; closure strain {100 * data['closure_strain']:.2f} %; "
            f"tip deflection {data['tip_deflection_mm']:.4f} mm",
        ]
        lines += [f"- {m}" for m in data["messages"]]
        return "\n".join(lines)

    emit(args, data, text)
    return 0


def _progress_bar() -> Callable[[float, str], None] | None:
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


def cmd_optimise(args: argparse.Namespace) -> int:
    from notchtube.solvers.optimise import optimise

    stock = None if args.stock in (None, "default") else args.stock
    check_outputs(args, [("--out", args.out)], ("--stock", stock))
    design = load_design(args)
    result = optimise(design, args.stock, progress=_progress_bar())
    data = result.to_dict()
    if args.out:
        with writing("--out"):
            result.design.save(args.out)
        data["out"] = args.out

    def text() -> str:
        lines = [f"best: {data['name']}: bending range {data['bending_angle_max_deg']:.2f} deg"]
        lines += [f"  {k} = {v}" for k, v in data["best"].items()]
        for run in data["solvers"]:
            lines.append(
                f"  solver {run.get('method')}: {run.get('bending_angle_max_deg', float('nan')):.3f} deg, converged {run.get('converged')}"
            )
        lines += [f"- {m}" for m in data["messages"]]
        if args.out:
            lines.append(f"design written to {args.out}")
        return "\n".join(lines)

    emit(args, data, text)
    return 0


def cmd_fea(args: argparse.Namespace) -> int:
    from notchtube.solvers.fea import verify

    check_outputs(args, [("--out", args.out)])
    design = load_design(args)
    if getattr(args, "cell", False):
        return _fea_cell(args, design)
    if not 1 <= args.notches <= design.notches.count:
        raise DesignError(
            "--notches",
            f"{args.notches} is out of range: must be in [1, notches.count = {design.notches.count}]",
        )
    if not 1 <= args.refinement <= 3:
        raise DesignError(
            "--refinement", f"{args.refinement} is out of range: must be in [1, 3] (3 needs ~8 GB)"
        )
    result = verify(
        design,
        args.notches,
        args.refinement,
        bending_tension=args.bending_tension,
        progress=_progress_bar(),
    )
    data = result.to_dict()
    if args.out:
        with writing("--out"):
            atomic_write_text(args.out, to_json(data, indent=2) + "\n")
        data["out"] = args.out
    emit(args, data, result.table)
    return 0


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


def _fea_cell(args: argparse.Namespace, design: Design) -> int:
    """`notchtube fea --cell`: compliance and stress influence of one notch cell."""
    from notchtube.solvers.fea.cell import characterise_cell

    notch = 1 if args.notch is None else args.notch
    if not 1 <= notch <= design.notches.count:
        raise DesignError(
            "--notch",
            f"{notch} is out of range: must be in [1, notches.count = {design.notches.count}]",
        )
    if not 1 <= args.refinement <= 3:
        raise DesignError(
            "--refinement", f"{args.refinement} is out of range: must be in [1, 3] (3 needs ~8 GB)"
        )
    if args.cell_ends == "base" and notch != 1:
        raise DesignError("--notch", f"{notch}: a base cell is notch 1 (the one on the base)")
    result = characterise_cell(design, notch - 1, args.refinement, args.cell_ends)
    data = result.to_dict()
    if args.out:
        with writing("--out"):
            atomic_write_text(args.out, to_json(data, indent=2) + "\n")
        data["out"] = args.out
    emit(args, data, result.table)
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    from notchtube.geometry.errors import GeometryError
    from notchtube.geometry.export import export_files
    from notchtube.geometry.review import vertex_colours
    from notchtube.geometry.tube import tube_mesh
    from notchtube.solvers.bending import solve

    design = load_design(args)
    targets = {
        "stl": args.stl,
        "threemf": args.threemf,
        "glb": args.glb,
        "dxf": args.dxf,
        "svg": args.svg,
    }
    if not any(targets.values()):
        raise UsageError("export: name at least one file: --stl, --3mf, --glb, --dxf or --svg")
    chain = colours = None
    mode = args.colour or ("utilisation" if args.deformed else "sections")
    try:
        if args.deformed or mode != "sections":
            state = solve(design, args.bending_tension, args.gripper_tension, with_influence=False)
            chain = state.chain if args.deformed else None
            colours = vertex_colours(tube_mesh(design), state, mode)
        result = export_files(
            design,
            deformed=args.deformed,
            chain=chain,
            colours=colours,
            inputs=[("design", _design_file(args))],
            **targets,
        )
    except GeometryError as exc:
        raise DesignError("export", str(exc).removeprefix("export: ")) from None
    data = {"files": result.files, "deformed": bool(args.deformed)}

    def text() -> str:
        return "\n".join(f"wrote {path} ({size} bytes)" for path, size in result.files.items())

    emit(args, data, text)
    return 0


def cmd_serve(args: argparse.Namespace) -> int:
    from notchtube.app.guard import normalise_origins
    from notchtube.app.server import serve

    if not 1 <= args.port <= 65535:
        raise DesignError("--port", f"{args.port} is out of range: must be in [1, 65535]")
    if not args.host.strip():
        raise DesignError("--host", "must name an interface, e.g. 127.0.0.1")
    design = load_design(args)
    normalise_origins(args.allow_origin)  # a malformed --allow-origin fails before binding
    check_bindable(args.host, args.port)
    serve(design, host=args.host, port=args.port, allowed_origins=args.allow_origin)
    return 0


def check_bindable(host: str, port: int) -> None:
    """Refuse (exit 2) a --host that is no address of this machine (viser would wait
    forever): bind a socket to it once. A port already in use is left to the server."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise DesignError("--host", f"{excerpt(host)} is not a known address: {reason}") from None
    failure: OSError | None = None
    for family, kind, proto, _, address in infos:
        try:
            with socket.socket(family, kind, proto) as sock:
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                sock.bind(address)
            return
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                return
            failure = exc
    if failure is not None and failure.errno == errno.EACCES:
        raise DesignError("--port", f"{port} needs privileges to listen on: {failure.strerror}")
    reason = failure.strerror if failure is not None else "no address found"
    raise DesignError(
        "--host", f"cannot listen on {excerpt(host)}: {reason} (not an address of this machine)"
    )


def _version() -> str:
    """The installed distribution's version (pyproject.toml)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("notchtube")
    except PackageNotFoundError:
        return "unknown (not installed)"


def _keys_help() -> str:
    """The design keys for --set, with unit and range, from the design-key table."""
    from notchtube.solvers.design import key_rows

    rows = [f"  {key:<36} {unit:<4} {rng}" for key, unit, rng, _ in key_rows()]
    return "design keys (--set KEY=VALUE; README.md explains each):\n" + "\n".join(rows)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    parser = _Parser(
        prog="notchtube",
        description=__doc__.splitlines()[0],
        epilog=_keys_help(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"notchtube {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("serve", help="the live design dashboard (viser web app)")
    p.add_argument("design", nargs="?", help="design file (TOML/JSON) or preset name")
    p.add_argument("--set", action="append", metavar="KEY=VALUE")
    p.add_argument("--host", default="127.0.0.1", help="interface to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8080, help="port (default 8080)")
    p.add_argument(
        "--allow-origin",
        action="append",
        default=[],
        metavar="ORIGIN",
        help="also accept browser pages of ORIGIN, e.g. http://mybox.lan:8080 (repeatable; "
        "by default only the dashboard's own address)",
    )
    p.set_defaults(func=cmd_serve)

    p = sub.add_parser("solve", help="quasi-static shape for cable tensions")
    _common(p)
    p.add_argument("--bending-tension", type=_number("--bending-tension"), metavar="N")
    p.add_argument("--gripper-tension", type=_number("--gripper-tension"), metavar="N")
    p.add_argument("--unloading", action="store_true", help="unloading branch (friction reversed)")
    p.set_defaults(func=cmd_solve)

    p = sub.add_parser("compensate", help="bending tension that holds the angle while gripping")
    _common(p)
    p.add_argument("--target-angle", type=_number("--target-angle"), required=True, metavar="DEG")
    p.add_argument(
        "--gripper-tension", type=_number("--gripper-tension"), required=True, metavar="N"
    )
    p.add_argument("--unloading", action="store_true")
    p.add_argument("--table", metavar="CSV", help="also write the look-up table F_b*(angle, F_g)")
    p.set_defaults(func=cmd_compensate)

    p = sub.add_parser("calibrate", help="fit material/friction to measured data")
    p.add_argument("design", help="design file (TOML/JSON) or preset name")
    p.add_argument("data", help="measured CSV (tension_n, total_deg or notchK_deg)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE")
    p.add_argument("--json", action="store_true")
    p.add_argument(
        "--fit",
        default="youngs_modulus,friction",
        metavar="NAMES",
        help="comma-separated: youngs_modulus, friction, first_yield_stress, plateau_modulus, rest_angle",
    )
    p.add_argument("--out", metavar="FILE", help="write the calibrated design")
    p.set_defaults(func=cmd_calibrate)

    p = sub.add_parser("gripper", help="jaw force and needle seating")
    _common(p)
    p.add_argument("--input-force", type=_number("--input-force"), metavar="N")
    p.add_argument("--jaw-angle", type=_number("--jaw-angle"), metavar="DEG")
    p.set_defaults(func=cmd_gripper)

    p = sub.add_parser("check", help="stress check over the whole bending range")
    _common(p)
    p.add_argument(
        "--bending-tension",
        type=_number("--bending-tension"),
        metavar="N",
        help="current pose (default: the design's cables.bending_tension)",
    )
    p.add_argument("--gripper-tension", type=_number("--gripper-tension"), metavar="N")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("optimise", help="structural optimisation of the notch pattern")
    _common(p)
    p.add_argument(
        "--stock",
        metavar="FILE",
        help="stock-tube catalogue (TOML); 'default' = the shipped catalogue; "
        "without it, the design's own tube",
    )
    p.add_argument("--out", metavar="FILE", help="write the best design")
    p.set_defaults(func=cmd_optimise)

    from notchtube.solvers.fea.cell import ENDS as CELL_ENDS
    from notchtube.solvers.fea.mesh import DEFAULT_REFINEMENT

    p = sub.add_parser("fea", help="finite-element verification of the proximal notches")
    _common(p)
    p.add_argument(
        "--notches", type=int, default=3, metavar="K", help="proximal notches to model (default 3)"
    )
    p.add_argument(
        "--refinement",
        type=int,
        default=DEFAULT_REFINEMENT,
        metavar="R",
        help=f"mesh refinement 1 (coarse, ~3 s) ... 3 (~1 min, ~8 GB); default {DEFAULT_REFINEMENT}",
    )
    p.add_argument(
        "--bending-tension",
        type=_number("--bending-tension"),
        metavar="N",
        help="case (a) tension (default: the design's, or the first-yield reference when 0)",
    )
    p.add_argument(
        "--cell",
        action="store_true",
        help="characterise one notch cell (6x6 compliance, stress per unit load) instead",
    )
    p.add_argument(
        "--notch", type=int, metavar="J", help="with --cell: the notch, 1 = proximal (default 1)"
    )
    p.add_argument(
        "--cell-ends",
        choices=CELL_ENDS,
        default="periodic",
        help="with --cell: end conditions (default periodic: a cell inside a chain; base: "
        "notch 1 on the clamped base; tip: the last notch under the rigid tip; rigid: both "
        "faces rigid)",
    )
    p.add_argument("--out", metavar="FILE", help="also write the JSON report to FILE")
    p.set_defaults(func=cmd_fea)

    p = sub.add_parser("export", help="manufacturing and review files")
    _common(p)
    p.add_argument("--stl", metavar="PATH", help="binary STL")
    p.add_argument("--3mf", dest="threemf", metavar="PATH", help="3MF")
    p.add_argument("--glb", metavar="PATH", help="coloured GLB (review)")
    p.add_argument(
        "--dxf", metavar="PATH", help="laser cut pattern, DXF (mm), with a .json sidecar"
    )
    p.add_argument(
        "--svg", metavar="PATH", help="laser cut pattern, SVG (mm), with a .json sidecar"
    )
    p.add_argument(
        "--deformed",
        action="store_true",
        help="the bent review assembly (tube + gripper) instead of the straight as-cut tube",
    )
    p.add_argument(
        "--bending-tension",
        type=_number("--bending-tension"),
        metavar="N",
        help="pose of --deformed (default: the design's cables.bending_tension)",
    )
    p.add_argument("--gripper-tension", type=_number("--gripper-tension"), metavar="N")
    p.add_argument(
        "--colour",
        choices=("utilisation", "strain", "sections"),
        help="vertex colours of the tube (default: utilisation when --deformed, else sections)",
    )
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("sweep", help="a task over a grid or Latin hypercube of designs (dask)")
    p.add_argument("spec", help="sweep spec (TOML; see README.md, examples/sweep-*.toml)")
    p.add_argument("--out", required=True, metavar="FILE", help="results, .parquet or .csv")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="use this dask cluster")
    p.add_argument(
        "--workers", type=int, metavar="N", help="local cluster processes (default: the cores)"
    )
    p.add_argument("--retry-errors", action="store_true", help="evaluate failed points again")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("bench", help="performance benchmark")
    p.add_argument("--json", action="store_true")
    p.add_argument("--quick", action="store_true", help="fewer repetitions")
    p.set_defaults(func=cmd_bench)
    return parser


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


if __name__ == "__main__":
    sys.exit(main())
