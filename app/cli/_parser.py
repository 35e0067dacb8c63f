"""The argument parser of every `notchtube` subcommand: one line per error (no usage
dump), the design keys in the help epilog. The handlers are looked up in their modules
when the parser is built."""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Callable
from typing import NoReturn

from notchtube.app.cli import _batch, _export, _fea, _mechanics, _report, _serve
from notchtube.app.cli._inputs import UsageError

DESCRIPTION = "The `notchtube` command line: one subcommand per job, JSON or human output."


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, no usage dump
        match = re.match(r"argument ([^:]+): (.*)", message)
        if match:
            raise UsageError(f"{match.group(1).split('/')[0]}: {match.group(2)}")
        raise UsageError(f"arguments: {message}")


def common(parser: argparse.ArgumentParser, design: bool = True) -> None:
    if design:
        parser.add_argument("design", nargs="?", help="design file (TOML/JSON) or preset name")
    parser.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a design key, e.g. notches.count=20 (repeatable)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def number(name: str) -> Callable[[str], float]:
    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
        return value

    return convert


def version() -> str:
    """The installed distribution's version (pyproject.toml)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("notchtube")
    except PackageNotFoundError:
        return "unknown (not installed)"


def keys_help() -> str:
    """The design keys for --set, with unit and range, from the design-key table."""
    from notchtube.solvers.design import key_rows

    rows = [f"  {key:<36} {unit:<4} {rng}" for key, unit, rng, _ in key_rows()]
    return "design keys (--set KEY=VALUE; README.md explains each):\n" + "\n".join(rows)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    parser = _Parser(
        prog="notchtube",
        description=DESCRIPTION,
        epilog=keys_help(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"notchtube {version()}")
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
    p.set_defaults(func=_serve.cmd_serve)

    p = sub.add_parser("solve", help="quasi-static shape for cable tensions")
    common(p)
    p.add_argument("--bending-tension", type=number("--bending-tension"), metavar="N")
    p.add_argument("--gripper-tension", type=number("--gripper-tension"), metavar="N")
    p.add_argument("--unloading", action="store_true", help="unloading branch (friction reversed)")
    p.set_defaults(func=_mechanics.cmd_solve)

    p = sub.add_parser("compensate", help="bending tension that holds the angle while gripping")
    common(p)
    p.add_argument("--target-angle", type=number("--target-angle"), required=True, metavar="DEG")
    p.add_argument(
        "--gripper-tension", type=number("--gripper-tension"), required=True, metavar="N"
    )
    p.add_argument("--unloading", action="store_true")
    p.add_argument("--table", metavar="CSV", help="also write the look-up table F_b*(angle, F_g)")
    p.set_defaults(func=_mechanics.cmd_compensate)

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
    p.set_defaults(func=_mechanics.cmd_calibrate)

    p = sub.add_parser("gripper", help="jaw force and needle seating")
    common(p)
    p.add_argument("--input-force", type=number("--input-force"), metavar="N")
    p.add_argument("--jaw-angle", type=number("--jaw-angle"), metavar="DEG")
    p.set_defaults(func=_mechanics.cmd_gripper)

    p = sub.add_parser(
        "check",
        help="stress check over the whole bending range (exit 0 passes, 1 fails, 2 bad input)",
    )
    common(p)
    p.add_argument(
        "--bending-tension",
        type=number("--bending-tension"),
        metavar="N",
        help="current pose (default: the design's cables.bending_tension)",
    )
    p.add_argument("--gripper-tension", type=number("--gripper-tension"), metavar="N")
    p.set_defaults(func=_mechanics.cmd_check)

    p = sub.add_parser("optimise", help="structural optimisation of the notch pattern")
    common(p)
    p.add_argument(
        "--stock",
        metavar="FILE",
        help="stock-tube catalogue (TOML); 'default' = the shipped catalogue; "
        "without it, the design's own tube",
    )
    p.add_argument("--out", metavar="FILE", help="write the best design")
    p.set_defaults(func=_mechanics.cmd_optimise)

    from notchtube.solvers.fea.cell import ENDS as CELL_ENDS
    from notchtube.solvers.fea.mesh import DEFAULT_REFINEMENT

    p = sub.add_parser("fea", help="finite-element verification of the proximal notches")
    common(p)
    p.add_argument(
        "--notches", type=int, default=3, metavar="K", help="proximal notches to model (default 3)"
    )
    p.add_argument(
        "--refinement",
        type=int,
        default=DEFAULT_REFINEMENT,
        metavar="R",
        help="refinement of the hexahedral model (rotations, twist, hot-spot stresses) and, "
        "with --as-cut, the finest level of the as-cut study; 1 ... 3, default "
        f"{DEFAULT_REFINEMENT}",
    )
    p.add_argument(
        "--as-cut",
        action="store_true",
        help="also run the as-cut refinement study (gmsh tetrahedra with the corner fillets, "
        "levels 1..R): the governing corner stress per level, 'converged' when the last two "
        "agree within 5 %% (R = 1 never converges); minutes per level on 2 cores",
    )
    p.add_argument(
        "--solver",
        choices=("auto", "direct", "iterative"),
        default="auto",
        help="linear solver: sparse LU, CG with an AMG preconditioner, or by size (default)",
    )
    p.add_argument(
        "--bending-tension",
        type=number("--bending-tension"),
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
    p.set_defaults(func=_fea.cmd_fea)

    p = sub.add_parser(
        "validate",
        help="the live (FEA-corrected) model against the FEA on held-out designs",
        description="Draw designs at random inside the FEA corrections' validated domain, "
        "verify each with the FEA (all its notches and the tip piece) and report FE / model "
        "for notch rotation, twist and the governing corner stress: median and worst, "
        "against the targets 5 / 10 / 10 %%; D1 and the optimised preset are listed "
        "separately. Exits 0 when every target is met, 1 when not, 2 on bad input. About "
        "15 s per design at refinement 2 here.",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "--designs", type=int, default=20, metavar="N", help="held-out designs (default 20)"
    )
    p.add_argument("--seed", type=int, default=0, metavar="S", help="draw seed (default 0)")
    p.add_argument(
        "--refinement",
        type=int,
        default=DEFAULT_REFINEMENT,
        metavar="R",
        help=f"FEA refinement 1 ... 3 (default {DEFAULT_REFINEMENT})",
    )
    p.add_argument("--no-references", action="store_true", help="skip D1 and the optimised preset")
    p.add_argument("--out", metavar="FILE", help="also write the JSON report to FILE")
    p.set_defaults(func=_fea.cmd_validate)

    p = sub.add_parser("export", help="manufacturing and review files")
    common(p)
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
        type=number("--bending-tension"),
        metavar="N",
        help="pose of --deformed (default: the design's cables.bending_tension)",
    )
    p.add_argument("--gripper-tension", type=number("--gripper-tension"), metavar="N")
    p.add_argument(
        "--colour",
        choices=("governing", "utilisation", "strain", "sections"),
        help="vertex colours of the tube (governing: the worse of stress and strain per notch "
        "band, as the dashboard's default; default: utilisation when --deformed, else sections)",
    )
    p.add_argument(
        "--kerf",
        choices=("nominal", "compensated"),
        default="nominal",
        help="DXF/SVG cut paths: nominal = the part's outline, for a laser that applies the "
        "kerf itself (default); compensated = the beam's centre line, offset half of "
        "manufacturing.kerf into every window. The DXF header, the SVG and the sidecar say "
        "which. (STL/3MF are in mm; the GLB is in metres, glTF's unit.)",
    )
    p.set_defaults(func=_export.cmd_export)

    p = sub.add_parser("report", help="design-review report: self-contained HTML and/or PDF")
    common(p)
    p.add_argument("--html", metavar="FILE", help="self-contained HTML report (opens offline)")
    p.add_argument("--pdf", metavar="FILE", help="PDF report (WeasyPrint)")
    p.add_argument(
        "--bending-tension",
        type=number("--bending-tension"),
        metavar="N",
        help="pose shown (default: the design's cables.bending_tension)",
    )
    p.add_argument("--gripper-tension", type=number("--gripper-tension"), metavar="N")
    p.add_argument("--unloading", action="store_true", help="pose on the unloading branch")
    p.add_argument(
        "--colour",
        metavar="MODE",
        help="colours of the rendered tube, a colour mode of the dashboard's View folder "
        "(governing, utilisation, strain, sections; default: the dashboard's default)",
    )
    p.add_argument(
        "--baseline", metavar="DESIGN", help="compare with this design (file or preset name)"
    )
    p.add_argument(
        "--fea",
        metavar="R|FILE",
        help="FEA comparison: run one at refinement R (1, 2 or 3; minutes), or a saved "
        "`notchtube fea --out FILE` report",
    )
    p.add_argument(
        "--fea-notches", type=int, metavar="K", help="with --fea R: proximal notches (default 3)"
    )
    p.set_defaults(func=_report.cmd_report)

    p = sub.add_parser("sweep", help="a task over a grid or Latin hypercube of designs (dask)")
    p.add_argument("spec", help="sweep spec (TOML; see README.md, examples/sweep-*.toml)")
    p.add_argument("--out", required=True, metavar="FILE", help="results, .parquet or .csv")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="use this dask cluster")
    p.add_argument(
        "--workers", type=int, metavar="N", help="local cluster processes (default: the cores)"
    )
    p.add_argument("--retry-errors", action="store_true", help="evaluate failed points again")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=_batch.cmd_sweep)

    p = sub.add_parser("bench", help="performance benchmark")
    p.add_argument("--json", action="store_true")
    p.add_argument("--quick", action="store_true", help="fewer repetitions")
    p.set_defaults(func=_batch.cmd_bench)
    return parser
