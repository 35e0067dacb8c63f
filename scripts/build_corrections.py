"""Build static/corrections.json: the FEA corrections of the analytic notch model.

One command (docs/model.md §13)::

    python scripts/build_corrections.py            # sweep (dask, `notchtube sweep`) + fit
    python scripts/build_corrections.py --fit-only # refit from the cell results already run

The campaign writes one sweep spec per (notch family, cell position) into
static/corrections/specs/, runs `notchtube sweep SPEC --out build/corrections/NAME.csv` on
the FE notch-cell task (`fea-cell`, refinement 1), then fits the closed forms of
`notchtube.solvers.corrections` to the cells and writes the JSON with its provenance
(FEA settings, program version, date, domain, fit residuals). Linear elasticity is
scale-free, so every cell is cut in an OD 3 mm tube and the results are kept as
non-dimensional groups; the domain is stated in those groups.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SPECS = ROOT / "static" / "corrections" / "specs"
TABLE = ROOT / "static" / "corrections" / "cells.csv"
OUT = ROOT / "static" / "corrections.json"
BUILD = ROOT / "build" / "corrections"
REFINEMENT = 1
MIN_SLENDERNESS = 0.5
"""Shortest validated beam, h / b: stubbier notches carry the torque by ring shear (the
guided-beam stress changes sign), outside what the corrections claim."""
OD = 3.0
R_O = 0.5 * OD
POSITIONS = (("periodic", 1), ("base", 0), ("tip", 2))
"""Cell position -> (ends, notch index) in the 3-notch campaign design."""


def _alpha_depth(alpha_deg: float) -> float:
    return round(R_O * (1.0 - math.sin(math.radians(alpha_deg))), 6)


def _ids(*wall_ratios: float) -> list[float]:
    return [round(OD - 2.0 * w * R_O, 6) for w in wall_ratios]


FAMILIES: dict[str, dict[str, Any]] = {
    # name: fixed keys, axes (explicit grid values)
    "bilateral-radial": {
        "set": {"notches.pattern": "bilateral", "notches.walls": "radial"},
        "axes": {
            "tube.inner_diameter": _ids(0.08, 0.16, 0.30),
            "notches.depth": [_alpha_depth(a) for a in (3.0, 6.0, 10.0, 15.0)],
            "notches.width": [0.075, 0.1, 0.2, 0.4, 0.8, 1.6, 2.3],
            "notches.spacing": [0.15, 0.375, 0.9, 2.25],
        },
        # base and tip cells: a coarser grid of the same axes (the position factor is smooth)
        "ends_axes": {
            "notches.depth": [_alpha_depth(a) for a in (3.0, 6.0, 15.0)],
            "notches.width": [0.075, 0.1, 0.4, 1.6],
            "notches.spacing": [0.15, 0.375, 2.25],
        },
    },
    "unilateral-parallel": {
        "set": {"notches.pattern": "unilateral", "notches.walls": "parallel"},
        "axes": {
            "tube.inner_diameter": _ids(0.08, 0.16, 0.30),
            "notches.depth": [round(f * OD, 6) for f in (0.5, 0.65, 0.8, 0.9, 0.95)],
            "notches.width": [0.1, 0.4, 1.6],
            "notches.spacing": [0.15, 0.9],
        },
        "ends_axes": {
            "tube.inner_diameter": _ids(0.08, 0.30),
            "notches.depth": [round(f * OD, 6) for f in (0.5, 0.8, 0.95)],
            "notches.width": [0.1, 0.4, 1.6],
            "notches.spacing": [0.15],
        },
    },
    "bilateral-parallel": {
        "set": {"notches.pattern": "bilateral", "notches.walls": "parallel"},
        "axes": {
            "tube.inner_diameter": _ids(0.08, 0.30),
            "notches.depth": [_alpha_depth(a) for a in (4.0, 8.0, 15.0)],
            "notches.width": [0.1, 0.4, 1.6],
            "notches.spacing": [0.15, 0.9],
        },
        "positions": ("periodic",),
    },
    "unilateral-radial": {
        "set": {"notches.pattern": "unilateral", "notches.walls": "radial"},
        "axes": {
            "tube.inner_diameter": _ids(0.08, 0.30),
            "notches.depth": [round(f * OD, 6) for f in (0.5, 0.7, 0.9)],
            "notches.width": [0.1, 0.4, 1.6],
            "notches.spacing": [0.15, 0.9],
        },
        "positions": ("periodic",),
    },
}
COMMON = {
    "tube.outer_diameter": OD,
    "notches.count": 3,
    "notches.base_length": 2.0,
    "notches.tip_length": 1.0,
    "notches.stop_gap": 0.0,
    "notches.rest_angle": 0.0,
    "cables.bending_cable_offset": 0.8,
}


def _toml_value(value: Any) -> str:
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(value)


def write_specs() -> list[tuple[str, str, Path]]:
    """Write one sweep spec per (family, position); returns (family, ends, spec path)."""
    SPECS.mkdir(parents=True, exist_ok=True)
    out = []
    for name, family in FAMILIES.items():
        for ends, notch in POSITIONS:
            if ends not in family.get("positions", ("periodic", "base", "tip")):
                continue
            axes = dict(family["axes"])
            if ends != "periodic":
                axes.update(family.get("ends_axes", {}))
            lines = [
                f"# FE notch-cell campaign: {name}, {ends} cell (scripts/build_corrections.py)",
                "[sweep]",
                'base = "default"',
                'task = "fea-cell"',
                'sampling = "grid"',
                "",
                "[set]",
                *(f"{k} = {_toml_value(v)}" for k, v in {**COMMON, **family["set"]}.items()),
                "",
                "[task]",
                f"notch = {notch}",
                f"refinement = {REFINEMENT}",
                f'ends = "{ends}"',
            ]
            for key, values in axes.items():
                lines += ["", f"[axes.{key}]", f"values = {_toml_value(values)}"]
            path = SPECS / f"{name}-{ends}.toml"
            path.write_text("\n".join(lines) + "\n")
            out.append((name, ends, path))
    return out


STRESS_REFINEMENT = 2
"""Corner stresses need two wall layers and four cells along the notch: at refinement 1
the hot-spot extrapolation over two axial cells overstates the root stress (D1's base
cell: FE/analytic 2.1 at level 1, 1.21 at level 2, 1.19 in the 3-notch FEA)."""
STRESS_AXES = {
    "tube.inner_diameter": _ids(0.08, 0.30),
    "notches.depth": [_alpha_depth(a) for a in (3.0, 6.0, 15.0)],
    "notches.width": [0.1, 0.2, 0.4, 0.8, 1.6],
    "notches.spacing": [0.15, 0.9],
}
"""The refinement-2 stress grid of the base and interior cells (bilateral radial): t/r_o
0.08-0.30, α 3-15°, h/r_o 0.067-1.07, u/r_o 0.1-0.6 at 2, 3, 5, 2 levels (60 cells each).
The width needs the finer steps: r_T grows steeply towards short notches (h/b < 0.5 at
h/r_o 0.067, α 6-15°), and a factor-4 step in h carried that into D1's base cell (+63 %)."""
STRESS_TIP_AXES = {
    "tube.inner_diameter": _ids(0.08, 0.30),
    "notches.depth": [_alpha_depth(a) for a in (3.0, 15.0)],
    "notches.width": [0.1, 0.2, 0.4, 1.6],
    "notches.spacing": [0.15, 0.9],
}
"""The coarser tip-cell stress grid (32 cells, run last): the tip notch carries the smallest
load effects. Without it the tip borrows the interior table times the refinement-1 tip /
interior ratio (`fit`)."""


def write_stress_specs() -> list[tuple[str, str, Path]]:
    """The refinement-2 corner-stress specs (bilateral radial, every position)."""
    out = []
    for ends, notch in (("base", 0), ("periodic", 1), ("tip", 2)):  # governing first
        lines = [
            f"# FE notch-cell corner stresses: bilateral-radial, {ends} cell, refinement 2",
            "[sweep]",
            'base = "default"',
            'task = "fea-cell"',
            'sampling = "grid"',
            "",
            "[set]",
            *(
                f"{k} = {_toml_value(v)}"
                for k, v in {**COMMON, **FAMILIES["bilateral-radial"]["set"]}.items()
            ),
            "",
            "[task]",
            f"notch = {notch}",
            f"refinement = {STRESS_REFINEMENT}",
            f'ends = "{ends}"',
        ]
        axes = STRESS_TIP_AXES if ends == "tip" else STRESS_AXES
        for key, values in axes.items():
            lines += ["", f"[axes.{key}]", f"values = {_toml_value(values)}"]
        path = SPECS / f"stress-bilateral-radial-{ends}.toml"
        path.write_text("\n".join(lines) + "\n")
        out.append(("stress-bilateral-radial", ends, path))
    return out


def run_campaign(specs: list[tuple[str, str, Path]], workers: int) -> float:
    """`notchtube sweep` every spec (results in build/corrections/); returns wall s."""
    from notchtube.app.sweep import load_spec, open_client, run_sweep

    BUILD.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    # One dask cluster for every spec (what `notchtube sweep SPEC --out FILE` runs per spec).
    with open_client(None, workers, dashboard_address=None) as client:
        for name, ends, spec in specs:
            out = BUILD / f"{name}-{ends}.csv"
            summary = run_sweep(load_spec(spec), out, client=client, dashboard_address=None)
            sys.stderr.write(f"{name}-{ends}: {summary}\n")
    return time.perf_counter() - start


# ----------------------------------------------------------------------------------------
# Fit: cell results -> tables of the corrections (notchtube.solvers.corrections)
# ----------------------------------------------------------------------------------------


def _design(fam: str, row: dict[str, str]) -> Any:
    from notchtube.solvers.design import Design

    pattern, walls = fam.split("-")
    values = {**COMMON, "notches.pattern": pattern, "notches.walls": walls}
    for key in ("tube.inner_diameter", "notches.depth", "notches.width", "notches.spacing"):
        values[key] = float(row[key])
    return Design.preset("default").with_values(values)


def cell_quantities(fam: str, ends: str, row: dict[str, str]) -> dict[str, float]:
    """Groups and corrections of one cell row (the notch alone: the cell's uncut ring
    pieces, straight tube beams, are subtracted)."""
    from notchtube.solvers.corrections import cut_parameter, section_depth
    from notchtube.solvers.fea.cell import ring_halves
    from notchtube.solvers.sections import section_for
    from notchtube.solvers.stress._torsion import stress_coefficients, torsion_model

    d = _design(fam, row)
    notch = dict(POSITIONS)[ends]
    s = section_for(d, d.notches.depths[0])
    h, u = d.notches.widths[0], d.notches.spacings[0]
    m = d.material
    e, g = m.youngs_modulus, m.shear_modulus
    ring = sum(ring_halves(d, notch, ends))
    i_tube = d.tube.second_moment
    c = np.array([[float(row[f"out.compliance_{i}{j}"]) for j in range(1, 7)] for i in range(1, 7)])
    bend = c[4, 4] - ring / (e * i_tube)
    transverse = c[3, 3] - ring / (e * i_tube)
    twist = c[5, 5] - ring / (g * 2.0 * i_tube)
    b = section_depth(s)
    tors = torsion_model(s, h, e, g)
    corners = json.loads(row["out.corners"])
    labels = [k["label"] for k in corners]
    points = np.array([k["point_mm"][:2] for k in corners])
    along = np.array([-1.0 if "proximal" in label else 1.0 for label in labels])
    coef = stress_coefficients(s, h, tors, points, along)
    fe = np.array([k["sigma_zz_per_load_mpa"] for k in corners])
    out = {
        "wall": (s.outer_radius - s.inner_radius) / s.outer_radius,
        "cut": cut_parameter(s),
        "width": h / s.outer_radius,
        "ring": u / s.outer_radius,
        "slenderness": h / b,
        "k_bend": (bend * e * s.i_bend - h) / b,
        "k_transverse": (transverse * e * s.i_transverse - h) / b,
        "log_torsion": math.log(max(twist * tors.stiffness, 1e-9)),
        "rotation_ratio": bend * e * s.i_bend / h,
        "transverse_ratio": transverse * e * s.i_transverse / h,
    }
    for face in ("proximal", "distal"):
        on = np.array([face in label for label in labels])
        idx = np.flatnonzero(on)
        i = idx[int(np.argmax(np.abs(coef.warp[idx])))]
        k = idx[int(np.argmax(np.abs(coef.bend[idx])))]
        out[f"stress_torsion_{face}"] = fe[i, 5] / coef.warp[i]
        # the check's M_x = r_z F_t is the cell's -M_x (F_t along +y at r_z along +z)
        out[f"stress_bending_{face}"] = -fe[k, 3] / coef.bend[k]
    return out


def _fill(values: np.ndarray) -> np.ndarray:
    """Fill NaN cells (designs the validation rejects) with the nearest valid value
    along the cut axis, then along the others (they lie outside the reachable designs)."""
    out = values.copy()
    for axis in (1, 0, 2, 3):
        for _ in range(out.shape[axis]):
            if not np.isnan(out).any():
                return out
            for step in (1, -1):
                shifted = np.roll(out, step, axis=axis)
                edge = [slice(None)] * out.ndim
                edge[axis] = 0 if step == 1 else -1
                shifted[tuple(edge)] = np.nan
                hole = np.isnan(out) & ~np.isnan(shifted)
                out[hole] = shifted[hole]
    return out


def build_table(rows: list[dict[str, float]]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Grid the cells of one family and position: (JSON table, grid of every quantity)."""
    from notchtube.solvers.corrections import AXES, QUANTITIES

    axes = {a: sorted({round(r[a], 9) for r in rows}) for a in AXES}
    shape = tuple(len(axes[a]) for a in AXES)
    names = [*QUANTITIES, "rotation_ratio", "transverse_ratio", "slenderness"]
    grids = {q: np.full(shape, np.nan) for q in names}
    for r in rows:
        at = tuple(axes[a].index(round(r[a], 9)) for a in AXES)
        for q in names:
            grids[q][at] = r[q]
    table: dict[str, Any] = {"axes": axes}
    for q in QUANTITIES:
        table[q] = np.round(_fill(grids[q]), 6).tolist()
    return table, grids


def loo_residuals(
    grids: dict[str, np.ndarray], axes: dict[str, list[float]], stress_axes: dict[str, list[float]]
) -> dict[str, Any]:
    """Leave-one-out along the width axis: every interior h predicted from its two
    neighbours (linear in ln h), as the table interpolates; errors of the physical
    quantities: notch rotation (h + k b), twist (f_t), transverse rotation, corner stress."""
    h = np.log(np.array(axes["width"]))
    if len(h) < 3:
        return {}
    w = (h[1:-1] - h[:-2]) / (h[2:] - h[:-2])

    def predict(v: np.ndarray) -> np.ndarray:
        lo, hi = v[:, :, :-2], v[:, :, 2:]
        return lo + w[None, None, :, None] * (hi - lo)

    mid = (slice(None), slice(None), slice(1, -1))
    hb = grids["slenderness"][mid]
    k, kp = grids["k_bend"][mid], predict(grids["k_bend"])
    rot = (hb + kp) / (hb + k) - 1.0
    kx, kxp = grids["k_transverse"][mid], predict(grids["k_transverse"])
    tra = (hb + kxp) / (hb + kx) - 1.0
    tw = np.exp(predict(grids["log_torsion"]) - grids["log_torsion"][mid]) - 1.0
    hs = np.log(np.array(stress_axes["width"]))
    ws = (hs[1:-1] - hs[:-2]) / (hs[2:] - hs[:-2])
    st = []
    for q in ("stress_torsion_proximal", "stress_torsion_distal"):
        v = grids[q]
        pred = v[:, :, :-2] + ws[None, None, :, None] * (v[:, :, 2:] - v[:, :, :-2])
        st.append(pred / v[mid] - 1.0)
    hbs = grids.get("stress_slenderness", grids["slenderness"])[mid]
    errs = {"rotation": rot, "twist": tw, "transverse": tra, "stress_torsion": np.array(st)}
    out = {}
    for name, e in errs.items():
        short = hbs if name == "stress_torsion" else hb
        keep = np.broadcast_to(short >= MIN_SLENDERNESS, e.shape) & np.isfinite(e)
        a = np.abs(e[keep])
        if a.size:
            out[name] = {
                "median": float(np.median(a)),
                "p90": float(np.percentile(a, 90)),
                "worst": float(a.max()),
                "points": int(a.size),
            }
    return out


def fit_bending_closed_form(rows: list[dict[str, float]]) -> dict[str, Any]:
    """k = (k0 + k1 t/r_o) (1 - exp(-u / (λ b))) on the interior bilateral radial cells,
    least squares on the notch rotation; residuals of the rotation."""
    from scipy.optimize import least_squares

    hb = np.array([r["slenderness"] for r in rows])
    wall = np.array([r["wall"] for r in rows])
    ub = np.array([r["ring"] / r["width"] * r["slenderness"] for r in rows])
    ratio = np.array([r["rotation_ratio"] for r in rows])

    def model(p: np.ndarray) -> np.ndarray:
        k = (p[0] + p[1] * wall) * (1.0 - np.exp(-ub / p[2]))
        return 1.0 + k / hb

    res = least_squares(lambda p: np.log(model(p) / ratio), [0.7, -0.5, 0.9])
    err = np.abs(model(res.x) / ratio - 1.0)
    return {
        "formula": "k = (k0 + k1 t/r_o) (1 - exp(-u / (lambda b)))",
        "k0": float(res.x[0]),
        "k1": float(res.x[1]),
        "lambda": float(res.x[2]),
        "rotation_residual": {"median": float(np.median(err)), "worst": float(err.max())},
        "points": len(rows),
    }


_MESH_D1 = {"note": "not rerun (--no-mesh)"}


def mesh_study() -> dict[str, Any]:
    """D1's cells at refinement 1 and 2 (one factorisation each): the discretisation
    share of the error band (FE converges from the stiff side)."""
    from notchtube.solvers.design import Design
    from notchtube.solvers.fea.cell import characterise_cell

    d = Design.preset("default")
    out: dict[str, Any] = {}
    for ends, notch in (("base", 0), ("periodic", 5), ("tip", d.notches.count - 1)):
        r1, r2 = (characteristic(characterise_cell(d, notch, level, ends)) for level in (1, 2))
        out[ends] = {k: r2[k] / r1[k] for k in r1}
    return out


def characteristic(cell: Any) -> dict[str, float]:
    """Bending, twist, transverse compliance and the governing torsion corner stress."""
    c = cell.compliance
    return {
        "rotation": float(c[4, 4]),
        "twist": float(c[5, 5]),
        "transverse": float(c[3, 3]),
        "stress_torsion": float(np.max(np.abs(cell.corner_normal[:, 5]))),
    }


STRESS_QUANTITIES = (
    "stress_torsion_proximal",
    "stress_torsion_distal",
    "stress_bending_proximal",
    "stress_bending_distal",
)


def _stress_rows(name: str, ends: str) -> list[dict[str, float]] | None:
    """The refinement-2 cells of one position, None unless its grid is complete."""
    path = BUILD / f"stress-{name}-{ends}.csv"
    if not path.exists():
        return None
    with path.open(newline="") as handle:
        raw = [r for r in csv.DictReader(handle) if not r["error"]]
    axes = STRESS_TIP_AXES if ends == "tip" else STRESS_AXES
    if len(raw) < math.prod(len(v) for v in axes.values()):
        return None
    return [cell_quantities(name, ends, r) for r in raw]


def _stress_seconds() -> float:
    """s, summed cell time of the refinement-2 stress campaign."""
    total = 0.0
    for path in BUILD.glob("stress-*.csv"):
        with path.open(newline="") as handle:
            total += sum(float(r["elapsed_s"] or 0.0) for r in csv.DictReader(handle))
    return total


def attach_stress_tables(
    name: str, positions: dict[str, dict[str, Any]]
) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, str]]:
    """Corner-stress ratios r_T, r_M of every position from refinement-2 cells (the
    refinement-1 values overstate the hot spot, `STRESS_REFINEMENT`): a position without a
    complete refinement-2 grid borrows the interior refinement-2 table times its
    refinement-1 position / interior ratio at the same points. Replaces the refinement-1
    stress values of `positions` (JSON tables) by a "stress" sub-table; returns the stress
    grids (with "slenderness") and the source of each position's table."""
    from notchtube.solvers.corrections import AXES, Table

    grids: dict[str, dict[str, np.ndarray]] = {}
    source: dict[str, str] = {}
    for ends, table in positions.items():
        rows = _stress_rows(name, ends)
        if rows is None:
            continue
        stable, sgrids = build_table(rows)
        table["stress"] = {"axes": stable["axes"], **{q: stable[q] for q in STRESS_QUANTITIES}}
        grids[ends] = sgrids
        source[ends] = f"refinement-{STRESS_REFINEMENT} cells ({len(rows)})"
    if "periodic" not in grids:
        raise SystemExit("no complete refinement-2 interior stress grid: run --stress-only")

    def r1_table(table: dict[str, Any]) -> Table:
        axes = {a: np.array(table["axes"][a], dtype=float) for a in AXES}
        return Table(axes, {q: np.array(table[q], dtype=float) for q in STRESS_QUANTITIES})

    inner = positions["periodic"]["stress"]
    mesh = np.meshgrid(*(np.array(inner["axes"][a]) for a in AXES), indexing="ij")
    points = np.column_stack([m.ravel() for m in mesh])
    inner_r1 = r1_table(positions["periodic"]).lookup(points)
    for ends, table in positions.items():
        if ends in grids:
            continue
        here = r1_table(table).lookup(points)
        borrowed = {"axes": inner["axes"]}
        grids[ends] = {"slenderness": grids["periodic"]["slenderness"]}
        for q in STRESS_QUANTITIES:
            ratio = (here[q] / inner_r1[q]).reshape(mesh[0].shape)
            value = np.array(inner[q]) * ratio
            borrowed[q] = np.round(value, 6).tolist()
            grids[ends][q] = value
        table["stress"] = borrowed
        source[ends] = (
            f"interior refinement-{STRESS_REFINEMENT} table x refinement-1 {ends}/interior ratio"
        )
    for table in positions.values():
        for q in STRESS_QUANTITIES:
            table.pop(q, None)
    return grids, source


def fit(wall_s: float | None) -> dict[str, Any]:
    """Read build/corrections/*.csv, grid, fit and write static/corrections.json."""
    from importlib.metadata import version

    program_version = version("notchtube")

    tables: dict[str, dict[str, Any]] = {}
    residuals: dict[str, dict[str, Any]] = {}
    domain: dict[str, dict[str, list[float]]] = {}
    cells: list[dict[str, Any]] = []
    closed: dict[str, Any] = {}
    r1_grids: dict[str, dict[str, np.ndarray]] = {}
    stress_source: dict[str, str] = {}
    seconds = 0.0
    count = 0
    for name, family in FAMILIES.items():
        for ends, _ in POSITIONS:
            if ends not in family.get("positions", ("periodic", "base", "tip")):
                continue
            path = BUILD / f"{name}-{ends}.csv"
            if not path.exists():
                continue
            with path.open(newline="") as handle:
                raw = [r for r in csv.DictReader(handle)]
            seconds += sum(float(r["elapsed_s"] or 0.0) for r in raw)
            count += len(raw)
            rows = [cell_quantities(name, ends, r) for r in raw if not r["error"]]
            if not rows:
                continue
            if name != "bilateral-radial":
                continue  # only the bilateral radial campaign is complete (docs/model.md §13)
            table, grids = build_table(rows)
            tables.setdefault(name, {})[ends] = table
            r1_grids[ends] = grids
            cells += [{"family": name, "position": ends, **r} for r in rows]
            if ends == "periodic":
                dom = {a: [min(table["axes"][a]), max(table["axes"][a])] for a in table["axes"]}
                hb = [r["slenderness"] for r in rows]
                dom["slenderness"] = [MIN_SLENDERNESS, max(hb)]
                domain[name] = dom
                closed["bending"] = fit_bending_closed_form(rows)
        if name == "bilateral-radial":
            stress_grids, stress_source = attach_stress_tables(name, tables[name])
            for ends, table in tables[name].items():
                stress_only = {
                    q: v for q, v in stress_grids[ends].items() if q.startswith("stress")
                }
                grids = {**r1_grids[ends], **stress_only}
                grids["stress_slenderness"] = stress_grids[ends]["slenderness"]
                residuals.setdefault(name, {})[ends] = loo_residuals(
                    grids, table["axes"], table["stress"]["axes"]
                )
    mesh = mesh_study() if "--no-mesh" not in sys.argv else _MESH_D1
    if "--no-mesh" in sys.argv and OUT.exists():  # keep the last mesh study
        mesh = json.loads(OUT.read_text()).get("mesh_refinement_2_over_1", mesh)

    def p90(what: str) -> float:
        values = [
            fam["periodic"][what]["p90"]
            for fam in residuals.values()
            if what in fam.get("periodic", {})
        ]
        return max(values) if values else 0.0

    def mesh_share(what: str) -> float:
        return max((abs(v[what] - 1.0) for v in mesh.values() if isinstance(v, dict)), default=0.0)

    band = {
        "rotation": round(p90("rotation") + mesh_share("rotation"), 3),
        "deflection": round(p90("twist") + mesh_share("twist"), 3),
        # replaced by the held-out validation (--validate, `apply_validation`)
        "stress": round(p90("stress_torsion"), 3),
    }
    today = datetime.date.today().isoformat()
    data = {
        "version": f"{today}-r{REFINEMENT}s{STRESS_REFINEMENT}",
        "program_version": str(program_version),
        "date": today,
        "command": "python scripts/build_corrections.py",
        "fea": {
            "task": "fea-cell (notchtube.solvers.fea.cell.characterise_cell)",
            "refinement": REFINEMENT,
            "material": "linear elastic, E1 and nu of the default preset (nu = 0.33)",
            "cells": "periodic (interior), base (whole clamped base 2 mm), tip (whole tip "
            "1 mm tied rigidly: the gripper)",
            "tube": f"OD {OD} mm (linear elasticity is scale-free: groups only)",
            "stress": "structural corner-edge sigma_zz (hot spot, h/4 and h/2 extrapolated)",
            "stress_refinement": STRESS_REFINEMENT,
            "stress_tables": stress_source,
            "stress_cells_run": sum(
                int(v.split("(")[1][:-1]) for v in stress_source.values() if "(" in v
            ),
            "stress_cell_seconds": round(_stress_seconds(), 1),
            "stress_specs": "static/corrections/specs/stress-*.toml",
            "cells_run": count,
            "cell_seconds": round(seconds, 1),
            "campaign_wall_seconds": None if wall_s is None else round(wall_s, 1),
            "specs": "static/corrections/specs/*.toml",
        },
        "formulas": {
            "bending": "theta = theta_rest + h kappa(M) + M k b / (E1 I_y); b = section depth "
            "in the bending plane (2 r_o sin alpha bilateral)",
            "torsion": "twist / torque = f_t / k_t (k_t: guided beams / open arc, model.md §7.2, "
            "§7.4); table of ln f_t",
            "transverse": "theta_x / M_x = (h + k_x b) / (E1 I_x)",
            "stress": "corner edge sigma = |r_T sigma_T + r_M sigma_M| (uniaxial, no corner "
            "shear); r per face",
            "groups": "t/r_o, cut (alpha deg | g/OD), h/r_o, u/r_o; linear in t/r_o and cut, "
            "in ln h/r_o and ln u/r_o; clamped at the table's edges",
            "ring": "u: the cell's ring (interior: mean of both spacings; base: first spacing; "
            "tip: last spacing); cells subtract their uncut ring pieces as tube beams",
        },
        "domain": domain,
        "residuals": residuals,
        "mesh_refinement_2_over_1": mesh,
        "band": band,
        "band_rule": BAND_RULE,
        "closed_form": closed,
        "fallback": {
            "bilateral-parallel": "bilateral-radial",
            "unilateral-radial": "unilateral-parallel",
        },
        "tables": tables,
    }
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    keys = ["family", "position", "wall", "cut", "width", "ring", "slenderness",
            "rotation_ratio", "transverse_ratio", "log_torsion", "stress_torsion_proximal",
            "stress_torsion_distal", "stress_bending_proximal", "stress_bending_distal"]  # fmt: skip
    TABLE.parent.mkdir(parents=True, exist_ok=True)
    with TABLE.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(keys)
        for c in cells:
            writer.writerow([c[k] if isinstance(c[k], str) else f"{c[k]:.6g}" for k in keys])
    return data


HELD_OUT: dict[str, dict[str, Any]] = {
    "d1": {},
    "stock-2.0": {
        "tube.outer_diameter": 2.0,
        "tube.inner_diameter": 1.7,
        "notches.depth": round(1.0 * (1.0 - math.sin(math.radians(8.0))), 4),
        "notches.width": 0.3,
        "notches.spacing": 0.5,
        "cables.bending_cable_offset": 0.7,
    },
    "optimised": {"preset": "paper-optimised"},  # the paper model's optimum
}
"""Designs off every campaign grid point (D1: t/r_o 0.167, alpha 4 deg, h/r_o 0.167,
u/r_o 0.5; a stock OD 2.0 / ID 1.7 tube: 0.15, 8 deg, 0.3, 0.5; the optimised preset: 0.167,
asin 0.06 = 3.4 deg, 0.067, 0.133) whose multi-notch FEA validates the corner stress."""
VALIDATION_NOTCHES = 3
VALIDATION_REFINEMENT = 2
BAND_NOTCHES = 2
"""The band is taken over notches 1 (base) and 2 (interior) of each held-out FEA: notch 3
is the FE model's last, whose distal ring carries the load of the unmodelled notches."""


def held_out_design(name: str) -> Any:
    """A held-out validation design (FEA-corrected model)."""
    from notchtube.solvers.design import Design

    values = dict(HELD_OUT[name])
    preset = values.pop("preset", "default")
    return Design.preset(preset).with_values(values)


def validate_stress(refinement: int = VALIDATION_REFINEMENT) -> dict[str, Any]:
    """Corner stress of the corrected model against the multi-notch FEA (`solvers.fea.verify`,
    `notchtube fea`) of the held-out designs at the stress check's governing pose: at each
    modelled notch's governing corner, FE structural hot-spot |σ_zz| against the corrected
    |σ_z| (same wrench: the FEA carries the corrected model's loads) and against the paper's
    σ_z at the same pose (like-with-like: no corner shear). Run in a fresh process after the
    JSON is written (the corrections are cached per process)."""
    from notchtube.solvers.fea.verify import _governing_state, verify
    from notchtube.solvers.stress import check, load_response

    out: dict[str, Any] = {}
    for name in HELD_OUT:
        design = held_out_design(name)
        start = time.perf_counter()
        result = verify(design, VALIDATION_NOTCHES, refinement)
        paper = design.with_values({"model.correction": "none"})
        pose = _governing_state(design, check(design).governing)
        paper_normal = load_response(paper, pose.angles).normal_stress
        rows = []
        for c in result.comparisons:
            k = c.governing
            i = c.corners.index(k)
            count = len(c.corners) // 2
            sigma_paper = float(paper_normal[c.notch - 1, i // count, i % count])
            rows.append(
                {
                    "notch": c.notch,
                    "corner": f"{k.corner} {k.beam} {k.face}",
                    "fea_mpa": round(k.fea, 2),
                    "corrected_mpa": round(abs(k.analytic_normal), 2),
                    "paper_sigma_z_mpa": round(abs(sigma_paper), 2),
                    "error": round(k.fea / abs(k.analytic_normal) - 1.0, 4),
                    "paper_error": round(k.fea / abs(sigma_paper) - 1.0, 4),
                }
            )
        out[name] = {
            "groups": [round(float(v), 4) for v in _groups(design)],
            "governing_pose_deg": round(math.degrees(result.governing.bending_angle), 2),
            "notches": rows,
            "seconds": round(time.perf_counter() - start, 1),
        }
        sys.stderr.write(f"validation {name}: {json.dumps(rows)}\n")
    worst = max(
        abs(r["error"]) for v in out.values() for r in v["notches"] if r["notch"] <= BAND_NOTCHES
    )
    return {
        "held_out": out,
        "refinement": refinement,
        "notches_modelled": VALIDATION_NOTCHES,
        "band_notches": BAND_NOTCHES,
        "worst": round(worst, 4),
    }


def _groups(design: Any) -> list[float]:
    from notchtube.solvers.bending import segment_model

    return segment_model(design).correction.groups[0].tolist()


STRESS_TOLERANCE = 0.10
"""The cell ratio tables ("tables") are used only when their held-out error is at most this;
otherwise the check falls back to the analytic σ_z times the FE-measured bound ("bound")."""


STRESS_DOMAIN = {"slenderness": 1.0, "ring": 1.0 / 3.0}
"""Smallest h/b and u/r_o where the stress bound is claimed: the bound is measured on
held-out designs at h/b 1.08-1.2 and u/r_o 0.5; the optimised preset (h/b 0.56, u/r_o
0.13, short notches on short rings) is 5.5x the analytic σ_z in the FEA, outside it."""


def apply_validation(reuse: bool = False) -> dict[str, Any]:
    """`--validate`: run `validate_stress` (or, `reuse`, take the JSON's last one), write it
    into the JSON, choose the stress model and set the stress band (the check's
    knock-down): the tables' worst held-out error when it is within `STRESS_TOLERANCE`,
    else the bound of FE / analytic σ_z (like-with-like, no corner shear) over every
    modelled notch of the held-out designs inside `STRESS_DOMAIN`."""
    data = json.loads(OUT.read_text())
    if reuse and "stress" in data.get("validation", {}):
        validation = data["validation"]["stress"]
    else:
        data["stress_model"] = "tables"  # the tables are what `validate_stress` tests
        OUT.write_text(json.dumps(data, indent=1) + "\n")
        validation = validate_stress()
    for name, held in validation["held_out"].items():
        slender = _slenderness(held_out_design(name))
        held["slenderness"] = round(slender, 4)
        held["inside_stress_domain"] = bool(
            slender >= STRESS_DOMAIN["slenderness"] and held["groups"][3] >= STRESS_DOMAIN["ring"]
        )
    inside = [v for v in validation["held_out"].values() if v["inside_stress_domain"]]
    bound = max(r["paper_error"] for v in inside for r in v["notches"])
    validation["paper_bound"] = round(max(bound, 0.0), 4)
    validation["tolerance"] = STRESS_TOLERANCE
    if validation["worst"] <= STRESS_TOLERANCE:
        data["stress_model"], data["band"]["stress"] = "tables", validation["worst"]
    else:
        data["stress_model"], data["band"]["stress"] = "bound", validation["paper_bound"]
        data["stress_note"] = (
            "the refinement-2 cell ratios r_T, r_M (tables.*.*.stress) failed the held-out "
            f"validation (worst {100 * validation['worst']:.0f} % > "
            f"{100 * STRESS_TOLERANCE:.0f} %): the check uses the analytic sigma_z at the "
            "corner edge (no corner shear) and band.stress = the FE-measured bound "
            "validation.stress.paper_bound (docs/model.md §13.4)"
        )
        for dom in data["domain"].values():
            dom["stress"] = {
                "slenderness": [STRESS_DOMAIN["slenderness"], dom["slenderness"][1]],
                "ring": [round(STRESS_DOMAIN["ring"], 6), dom["ring"][1]],
            }
    data["validation"] = {"stress": validation}
    data["band_rule"] = BAND_RULE
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    return validation


def apply_held_out_report(path: str) -> dict[str, Any]:
    """`--band-from-validate FILE`: add the held-out designs of a `notchtube validate --out
    FILE` report (drawn at random inside the validated domain, so inside the stress
    domain by construction) to the stress validation and, with the "bound" stress model,
    raise the stress band to the largest FE / model σ_z - 1 over every notch of every
    held-out design (the band rule, now over more designs); and raise the deflection band
    to the largest FE / model tip deflection - 1 (the FE reaches the tip: every notch is
    modelled) when that is larger. A later report replaces an earlier one (the bands are
    what the current FEA measures). The version gains a "+v<N>-<date>" suffix (N held-out
    designs, the day of this update), so every result names the bands it was judged
    with."""
    report = json.loads(Path(path).read_text())
    data = json.loads(OUT.read_text())
    validation = data["validation"]["stress"]
    rows = report["held_out"]
    worst = max(r - 1.0 for row in rows for r in row["stress_ratio"])
    where = max(rows, key=lambda row: max(row["stress_ratio"]))
    validation["held_out_random"] = {
        "command": f"notchtube validate --designs {len(rows)} --seed {report['seed']} "
        f"--refinement {report['refinement']}",
        "corrections_version": report["corrections_version"],
        "notches_modelled": report["notches_modelled"],
        "designs": rows,
        "worst_paper_error": round(worst, 4),
        "worst_design": where["name"],
    }
    # the bound of the campaign's own held-out designs, then the largest with this report
    # (a later report, e.g. from a corrected FEA, replaces an earlier one: the band is
    # what the current FEA measures)
    campaign = validation.get("paper_bound_before_random", validation["paper_bound"])
    validation["paper_bound_before_random"] = campaign
    if data["stress_model"] == "bound":
        validation["paper_bound"] = round(max(campaign, worst), 4)
        data["band"]["stress"] = validation["paper_bound"]
    _deflection_band(data, report)
    base = data["version"].split("+")[0]
    data["version"] = f"{base}+v{len(rows)}-{datetime.date.today().isoformat()}"
    data["band_rule"] = BAND_RULE
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    return {"band": data["band"], "version": data["version"], "worst": worst}


def _deflection_band(data: dict[str, Any], report: dict[str, Any]) -> None:
    """The held-out tip deflections of a validate report into `data` (JSON
    "validation.deflection"); the deflection band = the larger of the band rule's own value
    and their largest FE / model - 1 (a report without tip deflections, from before the FE
    modelled the gripper, changes nothing)."""
    rows = [r for r in report["held_out"] if r.get("tip_deflection_ratio") is not None]
    if not rows:
        return
    where = max(rows, key=lambda r: r["tip_deflection_ratio"])
    worst = where["tip_deflection_ratio"] - 1.0
    entry: dict[str, Any] = {
        "held_out_random": {
            "ratios": [round(r["tip_deflection_ratio"], 4) for r in rows],
            "worst_error": round(worst, 4),
            "worst_design": where["name"],
        }
    }
    band = data["band"]
    rule = data["validation"].get("deflection", {}).get("band_before_random", band["deflection"])
    entry["band_before_random"] = rule
    band["deflection"] = round(max(rule, worst), 4)
    data["validation"]["deflection"] = entry


def _slenderness(design: Any) -> float:
    from notchtube.solvers.bending import segment_model

    return float(segment_model(design).correction.slenderness.min())


BAND_RULE = (
    "stress: with stress_model 'tables' the largest |FE / corrected - 1| of the governing "
    "corner stress of notches 1-2 in the 3-notch refinement-2 FEA of the held-out designs "
    "(validation.stress.worst, used only when <= validation.stress.tolerance); otherwise "
    "('bound') the largest FE / analytic sigma_z - 1 (same corner, same pose, no corner "
    "shear) over every modelled notch of the held-out designs inside the stress domain "
    "(domain.*.stress: h/b >= 1, u/r_o >= 1/3; validation.stress.paper_bound), including "
    "the random held-out designs of `notchtube validate` (validation.stress.held_out_random, "
    "added by --band-from-validate); "
    "rotation and deflection: p90 of the leave-one-out (width axis, h/b >= 0.5) error of "
    "the interior (periodic) tables plus the largest refinement-2/refinement-1 change of "
    "D1's cells (leave-one-out interpolates over twice the table's spacing: conservative); "
    "deflection, when larger: the largest FE / model tip deflection - 1 of the random "
    "held-out designs (validation.deflection, added by --band-from-validate)"
)
"""How each band entry is measured (JSON "band_rule")."""


def main() -> None:
    """Command line: campaigns (unless --fit-only), fit, then the held-out validation (a
    fresh process: it must read the new tables) that sets the stress band."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fit-only", action="store_true", help="refit the existing cells")
    parser.add_argument(
        "--stress-only", action="store_true", help="run the refinement-2 stress campaign only"
    )
    parser.add_argument(
        "--validate", action="store_true", help="only validate the shipped tables (FEA)"
    )
    parser.add_argument("--no-validate", action="store_true", help="fit without validating")
    parser.add_argument(
        "--reuse", action="store_true", help="with --validate: reuse the JSON's last FEA results"
    )
    parser.add_argument("--no-mesh", action="store_true", help="skip D1's mesh study")
    parser.add_argument(
        "--band-from-validate",
        metavar="FILE",
        help="add a `notchtube validate --out FILE` report's held-out designs to the stress "
        "validation and raise the stress band to cover them",
    )
    parser.add_argument("--workers", type=int, default=2, help="dask worker processes")
    args = parser.parse_args()
    if args.stress_only:
        run_campaign(write_stress_specs(), args.workers)
        return
    if args.band_from_validate:
        sys.stdout.write(json.dumps(apply_held_out_report(args.band_from_validate)) + "\n")
        return
    if args.validate:
        reuse = "--reuse" in sys.argv
        sys.stdout.write(json.dumps(apply_validation(reuse), indent=1) + "\n")
        return
    wall = None
    if not args.fit_only:
        wall = run_campaign(write_specs(), args.workers)
        wall += run_campaign(write_stress_specs(), args.workers)
    data = fit(wall)
    if not args.no_validate:
        subprocess.run([sys.executable, __file__, "--validate"], check=True)
        data = json.loads(OUT.read_text())
    sys.stdout.write(json.dumps({"band": data["band"], "residuals": data["residuals"]}, indent=1))
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
