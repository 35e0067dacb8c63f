"""Build static/corrections.json: the FEA corrections of the analytic notch model.

One command (docs/model.md §13)::

    python scripts/build_corrections.py            # sweep (dask, `notchtube sweep`) + fit
    python scripts/build_corrections.py --fit-only # refit from the cell results already run

The campaign writes one sweep spec per (notch family, cell position) into
static/corrections/specs/, runs `notchtube sweep SPEC --out build/corrections/NAME.csv` on
the FE notch-cell task (`fea-cell`, refinement 2), then fits the closed forms of
`notchtube.solvers.corrections` to the cells and writes the JSON with its provenance
(FEA settings, program version, date, domain, fit residuals). Linear elasticity is
scale-free, so every cell is cut in an OD 3 mm tube and the results are kept as
non-dimensional groups; the domain is stated in those groups.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import hashlib
import io
import json
import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from notchtube.solvers.design import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]
SPECS = ROOT / "static" / "corrections" / "specs"
TABLE = ROOT / "static" / "corrections" / "cells.csv"
OUT = ROOT / "static" / "corrections.json"
BUILD = ROOT / "build" / "corrections"
REFINEMENT = 2
"""Refinement of the campaign's cells: two wall layers and four cells along the notch, as
the default `notchtube fea` (its FE is what `notchtube validate` compares with). Refinement
1 was 3 % stiff in bending and 6-12 % in torsion against refinement 2, which is within
1-1.5 % of refinement 3 (`mesh_study`); at 2 the corner stresses need no separate finer
campaign (refinement 1's hot-spot extrapolation over two axial cells overstated the root
stress: D1's base cell FE/analytic 2.1 at level 1, 1.21 at level 2)."""
INTERPOLATION_TAG = "cubic"
"""Version suffix naming the tables' interpolation (`corrections.AXIS_NODES`, written to the
JSON's "interpolation"): the bands hold for the interpolation they were measured with."""
FITTED = ("bilateral-radial", "unilateral-parallel")
"""Families whose cells are run and fitted; the others' specs (refinement 1) are kept for
the campaign that will fit them (docs/model.md §13)."""
MIN_SLENDERNESS = 0.5
"""Shortest validated bilateral beam, h / b: stubbier notches carry the torque by ring
shear (the guided-beam stress changes sign), outside what the corrections claim. A
unilateral spine has no such limit: its range is the table's."""
OD = 3.0
R_O = 0.5 * OD
POSITIONS = (("periodic", 1), ("base", 0), ("tip", 2), ("rigid", 1))
"""Cell position -> (ends, notch index) in the 3-notch campaign design. "rigid" is the
interior cell with its ring mid-planes held rigid (no warping, no distortion): its twist
against the periodic cell's is the share of the twist that the rings' warping adds. A
diagnostic (docs/model.md §13.1): the twist coupling between notches comes from the whole
FE chains (`chain_tables`, "twist_coupling"), not from it."""
END_POSITIONS = ("base", "tip")
"""Positions whose grid is the family's `ends_axes` (coarser on some axes)."""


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
        # base and tip cells on the interior grid: a coarser one (4 widths up to h/r_o
        # 1.07, 3 rings) left the base and tip twist 45 % high at h/r_o 1.45, u/r_o 0.58
        "positions": ("periodic", "base", "tip", "rigid"),
    },
    "unilateral-parallel": {
        "set": {"notches.pattern": "unilateral", "notches.walls": "parallel"},
        "axes": {
            "tube.inner_diameter": _ids(0.08, 0.16, 0.30),
            "notches.depth": [round(f * OD, 6) for f in (0.5, 0.65, 0.8, 0.9, 0.95)],
            "notches.width": [0.1, 0.2, 0.4, 0.8, 1.6],
            "notches.spacing": [0.15, 0.45, 1.5],
        },
        "ends_axes": {
            "notches.depth": [round(f * OD, 6) for f in (0.5, 0.8, 0.95)],
            "notches.width": [0.1, 0.4, 1.6],
            "notches.spacing": [0.15, 1.5],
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
CHAIN_FAMILY = "bilateral-radial"
CHAIN_COUNTS = (2, 3, 5)
"""Whole chains run at every point of `CHAIN_AXES` (task `fea-chain`): 2 and 3 notches
(every notch next to an end) and 5 (each end's effect apart: notch 3 is the first whose
neighbours are both interior notches)."""
CHAIN_AXES = {
    "tube.inner_diameter": _ids(0.08, 0.16, 0.30),
    "notches.depth": [_alpha_depth(a) for a in (3.0, 6.0, 10.0, 15.0)],
    "notches.width": [0.075, 0.2, 0.8, 2.3],
    "notches.spacing": [0.15, 0.375, 0.9, 2.25],
}
"""A sub-grid of the cells' (so every chain's cells are in the cell tables): every wall,
angle and ring, every other width of the interior grid (h/r_o 0.05-1.53, u/r_o 0.1-1.5).
The factors change steeply between u/r_o 0.1 (interior notches of a 5-notch chain down to
0.06 of their periodic cell's twist, ends up to 2.6x) and 0.6 (within 15 %)."""
CHAIN_WIDTHS = {3: FAMILIES[CHAIN_FAMILY]["axes"]["notches.width"]}
"""Chains on every width of the cells' grid (h/r_o 0.05-1.53, seven widths) instead of
`CHAIN_AXES`' four: the 3-notch chains, whose corner stresses and twist factors the
held-out validation (3-notch designs) measures between the nodes."""


def chain_axes(count: int) -> dict[str, list[float]]:
    """The grid of the `count`-notch chain campaign (`CHAIN_AXES`, `CHAIN_WIDTHS`)."""
    return {
        **CHAIN_AXES,
        **({"notches.width": CHAIN_WIDTHS[count]} if count in CHAIN_WIDTHS else {}),
    }


CHAIN_STOP_GAP = 0.075
"""mm: a stop gap (not meshed by the FEA) keeps 5 wide notches within the 360° closure
limit; the FE of the cut is the same."""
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
        if name not in FITTED:
            continue
        for ends, notch in POSITIONS:
            if ends not in family.get("positions", ("periodic", "base", "tip")):
                continue
            axes = dict(family["axes"])
            if ends in END_POSITIONS:
                axes.update(family.get("ends_axes", {}))
            path = SPECS / f"{name}-{ends}.toml"
            _write_spec(
                path,
                f"FE notch-cell campaign: {name}, {ends} cell",
                "fea-cell",
                {**COMMON, **family["set"]},
                {"notch": notch, "refinement": REFINEMENT, "ends": ends},
                axes,
            )
            out.append((name, ends, path))
    for count in CHAIN_COUNTS:
        fixed = {
            **COMMON,
            **FAMILIES[CHAIN_FAMILY]["set"],
            "notches.count": count,
            "notches.stop_gap": CHAIN_STOP_GAP,
        }
        path = SPECS / f"{CHAIN_FAMILY}-chain{count}.toml"
        _write_spec(
            path,
            f"FE whole-chain campaign: {CHAIN_FAMILY}, {count} notches",
            "fea-chain",
            fixed,
            {"refinement": REFINEMENT},
            chain_axes(count),
        )
        out.append((CHAIN_FAMILY, f"chain{count}", path))
    return out


def _write_spec(
    path: Path,
    title: str,
    task: str,
    fixed: dict[str, Any],
    settings: dict[str, Any],
    axes: dict[str, list[Any]],
) -> None:
    """One `notchtube sweep` grid spec on the default preset."""
    lines = [
        f"# {title} (scripts/build_corrections.py)",
        "[sweep]",
        'base = "default"',
        f'task = "{task}"',
        'sampling = "grid"',
        "",
        "[set]",
        *(f"{k} = {_toml_value(v)}" for k, v in fixed.items()),
        "",
        "[task]",
        *(f"{k} = {_toml_value(v)}" for k, v in settings.items()),
    ]
    for key, values in axes.items():
        lines += ["", f"[axes.{key}]", f"values = {_toml_value(values)}"]
    atomic_write_text(path, "\n".join(lines) + "\n")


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


_RAW_KEYS = ("tube.inner_diameter", "notches.depth", "notches.width", "notches.spacing")
"""The swept keys of every campaign (a cell's or a chain's point in a CSV row)."""


def _design(fam: str, row: dict[str, str]) -> Any:
    from notchtube.solvers.design import Design

    pattern, walls = fam.split("-")
    values = {**COMMON, "notches.pattern": pattern, "notches.walls": walls}
    for key in _RAW_KEYS:
        values[key] = float(row[key])
    return Design.preset("default").with_values(values)


def _log_floor(value: float, floor: float = 1e-6) -> float:
    """ln max(value, floor); a non-finite value (a degenerate cell) raises."""
    if not math.isfinite(value):
        raise ValueError(f"cell quantity {value!r} is not finite")
    return math.log(max(value, floor))


def cell_quantities(fam: str, ends: str, row: dict[str, str]) -> dict[str, float]:
    """Groups and corrections of one cell row (the notch alone: the cell's uncut ring
    pieces, straight tube beams, are subtracted)."""
    from notchtube.solvers.corrections import cut_parameter, section_depth
    from notchtube.solvers.fea.cell import lateral_shear, ring_halves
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
        "log_shear": _log_floor(
            lateral_shear(c, ring_halves(d, notch, ends), h, e * i_tube) * e * s.outer_radius
        ),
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


def _periodic_values(periodic: dict[str, Any], table: dict[str, Any], q: str) -> list[Any]:
    """Quantity `q` of the `periodic` JSON table at the grid points of `table` (a sub-grid)."""
    from notchtube.solvers.corrections import AXES

    values = np.array(periodic[q])
    index = [[periodic["axes"][a].index(v) for v in table["axes"][a]] for a in AXES]
    return values[np.ix_(*index)].tolist()


def loo_residuals(grids: dict[str, np.ndarray], axes: dict[str, list[float]]) -> dict[str, Any]:
    """Leave-one-out along the width axis: every interior h predicted from the other widths
    by the table's own interpolation along ln h (`corrections.stencil`: the local cubic
    through the nearest two nodes either side, at a node left out, i.e. over twice the
    table's spacing: conservative); errors of the physical quantities: notch rotation
    (h + k b), twist (f_t), transverse rotation, lateral shear compliance (s), corner
    stress."""
    from notchtube.solvers.corrections import AXIS_NODES, stencil

    h = np.log(np.array(axes["width"]))
    if len(h) < 3:
        return {}
    rows = []  # per interior width: (index, weight) on the grid without it
    for i in range(1, len(h) - 1):
        rest = np.delete(np.arange(len(h)), i)
        index, weight = stencil(h[rest], h[i : i + 1], AXIS_NODES["width"])
        rows.append((rest[index[0]], weight[0]))

    def predict(v: np.ndarray) -> np.ndarray:
        return np.stack([np.tensordot(v[:, :, at], w, axes=([2], [0])) for at, w in rows], 2)

    mid = (slice(None), slice(None), slice(1, -1))
    hb = grids["slenderness"][mid]
    k, kp = grids["k_bend"][mid], predict(grids["k_bend"])
    rot = (hb + kp) / (hb + k) - 1.0
    kx, kxp = grids["k_transverse"][mid], predict(grids["k_transverse"])
    tra = (hb + kxp) / (hb + kx) - 1.0
    tw = np.exp(predict(grids["log_torsion"]) - grids["log_torsion"][mid]) - 1.0
    sh = np.exp(predict(grids["log_shear"]) - grids["log_shear"][mid]) - 1.0
    st = [
        predict(grids[q]) / grids[q][mid] - 1.0
        for q in ("stress_torsion_proximal", "stress_torsion_distal")
    ]
    errs = {
        "rotation": rot,
        "twist": tw,
        "transverse": tra,
        "shear": sh,
        "stress_torsion": np.array(st),
    }
    out = {}
    for name, e in errs.items():
        keep = np.broadcast_to(hb >= MIN_SLENDERNESS, e.shape) & np.isfinite(e)
        a = np.abs(e[keep])
        if a.size:
            out[name] = {
                "median": float(np.median(a)),
                "p90": float(np.percentile(a, 90)),
                "worst": float(a.max()),
                "points": int(a.size),
            }
    return out


def _raw_key(row: dict[str, str]) -> tuple[float, ...]:
    return tuple(round(float(row[k]), 6) for k in _RAW_KEYS)


COUPLING_COLUMN = "out.twist_coupling_rad_per_nmm"
"""The chain CSVs' twist coupling (`solvers.fea.cell.ChainTurns.twist_coupling`)."""


def chain_tables() -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """The chain factors (`corrections.chain_factors`) from build/corrections/<family>-
    chain<K>.csv and the family's cell CSVs: per chain point and notch j, m_j = (FE twist
    of the cell between its boundary planes in the whole K-notch chain - its uncut ring
    pieces) / (the cell's own C[5, 5] - the same pieces), as `cell_quantities` takes the
    notch alone. Where the CSV has the twist coupling C (K, K), also γ_jk = (C_jk + C_kj) /
    2 / c_p of the pairs `corrections.coupling_names`, c_p the periodic cell's C[5, 5] less
    its ring pieces (`corrections.twist_couplings`). Returns ({K: JSON table of ln m_j
    "notch_<j>"}, {K: JSON table of γ}, provenance)."""
    from notchtube.solvers.corrections import coupling_name, coupling_names, coupling_pairs
    from notchtube.solvers.fea.cell import chain_cells, ring_halves, ring_pieces_twist

    fam = CHAIN_FAMILY
    cells: dict[str, dict[tuple[float, ...], dict[str, str]]] = {}
    for ends in ("base", "periodic", "tip"):
        path = BUILD / f"{fam}-{ends}.csv"
        with path.open(newline="") as handle:
            cells[ends] = {_raw_key(r): r for r in csv.DictReader(handle) if not r["error"]}
    tables: dict[str, Any] = {}
    couplings: dict[str, Any] = {}
    provenance: dict[str, Any] = {"task": "fea-chain (solvers.fea.cell.whole_chain)"}
    for count in CHAIN_COUNTS:
        path = BUILD / f"{fam}-chain{count}.csv"
        if not path.exists():
            continue
        with path.open(newline="") as handle:
            raw = list(csv.DictReader(handle))
        rows, coupled = [], []
        for r in raw:
            key = _raw_key(r)
            if r["error"] or any(key not in cells[e] for e in cells):
                continue
            d = _design(fam, r).with_values(
                {"notches.count": count, "notches.stop_gap": CHAIN_STOP_GAP}
            )
            kinds = chain_cells(d, count)
            fe = json.loads(r["out.twist_rad_per_nmm"])
            out: dict[str, float] = cell_groups(d)
            for j, (kind, pieces) in enumerate(
                zip(kinds, ring_pieces_twist(d, kinds), strict=True)
            ):
                own = float(cells[kind][key]["out.compliance_66"]) - pieces
                ratio = (fe[j] - pieces) / own
                if not ratio > 0.0:
                    raise ValueError(
                        f"{path}: point {r['point_id']} notch {j + 1}: FE twist "
                        f"{fe[j]:.4g} rad/(N·mm) is not above its ring pieces'"
                    )
                out[f"notch_{j + 1}"] = math.log(ratio)
            rows.append(out)
            if r.get(COUPLING_COLUMN):
                c = np.array(json.loads(r[COUPLING_COLUMN]))
                tube = d.material.shear_modulus * 2.0 * d.tube.second_moment
                interior = sum(ring_halves(d, 1, "periodic")) / tube  # its interior notch's
                cell = float(cells["periodic"][key]["out.compliance_66"]) - interior
                pair = dict(cell_groups(d))
                for j, k in coupling_pairs(count):
                    pair[coupling_name(j, k)] = 0.5 * (c[j, k] + c[k, j]) / cell
                coupled.append(pair)
        if len(rows) < math.prod(len(v) for v in chain_axes(count).values()):
            provenance[f"chain{count}"] = f"{len(rows)} of the grid's points: no table"
            continue  # an unfinished campaign: `_fill` would invent the rest
        table = _chain_table(rows, [f"notch_{j + 1}" for j in range(count)], 6)
        if len(coupled) == len(rows):
            couplings[str(count)] = _chain_table(coupled, list(coupling_names(count)), 6)
            gamma = np.array([[p[q] for q in coupling_names(count)] for p in coupled])
            provenance[f"coupling{count}"] = {
                name: [round(float(gamma[:, i].min()), 4), round(float(gamma[:, i].max()), 4)]
                for i, name in enumerate(coupling_names(count))
            }
        factors = np.exp([[r[f"notch_{j + 1}"] for j in range(count)] for r in rows])
        tables[str(count)] = table
        provenance[f"chain{count}"] = {
            "points_run": len(raw),
            "points_valid": len(rows),
            "cell_seconds": round(sum(float(r["elapsed_s"] or 0.0) for r in raw), 1),
            "factor_range_per_notch": [
                [round(float(factors[:, j].min()), 3), round(float(factors[:, j].max()), 3)]
                for j in range(count)
            ],
        }
    return tables, couplings, provenance


def _chain_table(rows: list[dict[str, float]], names: list[str], digits: int) -> dict[str, Any]:
    """One JSON table of the chain campaigns: the axes (the rows' groups) and each quantity
    `names` gridded over them (rounded to `digits` decimals)."""
    from notchtube.solvers.corrections import AXES

    axes = {a: sorted({round(r[a], 9) for r in rows}) for a in AXES}
    shape = tuple(len(axes[a]) for a in AXES)
    at = [tuple(axes[a].index(round(r[a], 9)) for a in AXES) for r in rows]
    table: dict[str, Any] = {"axes": axes}
    for q in names:
        grid = np.full(shape, np.nan)
        for r, index in zip(rows, at, strict=True):
            grid[index] = r[q]
        table[q] = np.round(_fill(grid), digits).tolist()
    return table


def cell_groups(design: Any) -> dict[str, float]:
    """The table axes' groups of a uniform design's first notch (t/r_o, cut, h/r_o, u/r_o:
    `corrections`' own, so a table row sits where the model reads it)."""
    from notchtube.solvers.corrections import cut_parameter
    from notchtube.solvers.sections import section_for

    s = section_for(design, design.notches.depths[0])
    r_o = s.outer_radius
    return {
        "wall": (r_o - s.inner_radius) / r_o,
        "cut": cut_parameter(s),
        "width": design.notches.widths[0] / r_o,
        "ring": design.notches.spacings[0] / r_o,
    }


CORNER_COLUMN = "out.corner_stress_mpa_per_load"
"""The chain CSVs' corner stresses (`solvers.fea.cell.ChainTurns.corner_stress`)."""


def corner_tables() -> tuple[dict[str, Any], dict[str, Any]]:
    """The corner-stress tables (`corrections.corner_influence`) from build/corrections/
    <family>-chain<K>.csv: per chain point, the FE σ_z of each notch j's corners A and C (+y
    beam; B, D and the -y beam are mirror images) per unit wrench [F_y, M_x, M_z] of each
    notch k about its middle, over the analytic scales of the chain's notch
    (`stress.corner_scales`: s_F, s_M, s_T). Only complete grids become tables. Returns
    ({K: JSON table of `corrections.corner_names(K)`}, provenance)."""
    from notchtube.solvers.corrections import (
        CORNER_EDGES,
        CORNER_FACES,
        CORNER_LOADS,
        corner_names,
    )
    from notchtube.solvers.fea.cell import CHAIN_STRESS_LOADS
    from notchtube.solvers.sections import section_for
    from notchtube.solvers.stress._segment import notch_corner_scales

    assert CHAIN_STRESS_LOADS == ("F_y", "M_x", "M_z") and CORNER_LOADS == ("F", "M", "T")
    fam = CHAIN_FAMILY
    edges = [{"A": 0, "C": 2}[e] for e in CORNER_EDGES]  # the +y beam's A..D, then -y's
    tables: dict[str, Any] = {}
    provenance: dict[str, Any] = {
        "task": "fea-chain (solvers.fea.cell.whole_chain: corner_stress)",
        "quantity": "FE corner sigma_zz of notch j per unit wrench of notch k (about its "
        "middle) over the analytic scale of the load (s_F = s_M h, s_M, s_T)",
    }
    for count in CHAIN_COUNTS:
        path = BUILD / f"{fam}-chain{count}.csv"
        if not path.exists():
            continue
        with path.open(newline="") as handle:
            raw = [r for r in csv.DictReader(handle) if CORNER_COLUMN in r]
        rows = []
        for r in raw:
            if r["error"] or not r[CORNER_COLUMN]:
                continue
            d = _design(fam, r).with_values(
                {"notches.count": count, "notches.stop_gap": CHAIN_STOP_GAP}
            )
            m = d.material
            section = section_for(d, d.notches.depths[0])
            scale = notch_corner_scales(
                section, d.notches.widths[0], m.youngs_modulus, m.shear_modulus
            )
            stress = np.array(json.loads(r[CORNER_COLUMN]))  # (K, P, K, 3)
            per_face = stress.shape[1] // len(CORNER_FACES)
            unit = np.stack(
                [stress[:, f * per_face + np.array(edges)] for f in range(len(CORNER_FACES))],
                axis=1,
            )  # (j, face, edge, k, load)
            unit = np.moveaxis(unit, 3, 1) / scale  # (j, k, face, edge, load)
            out = dict(cell_groups(d))
            out.update(zip(corner_names(count), unit.ravel().tolist(), strict=True))
            rows.append(out)
        if len(rows) < math.prod(len(v) for v in chain_axes(count).values()):
            provenance[f"chain{count}"] = f"{len(rows)} of the grid's points: no table"
            continue
        tables[str(count)] = _chain_table(rows, list(corner_names(count)), 5)
        provenance[f"chain{count}"] = {
            "points_valid": len(rows),
            "cell_seconds": round(sum(float(r["elapsed_s"] or 0.0) for r in raw), 1),
        }
    return tables, provenance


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


MESH_KEY = f"mesh_refinement_{REFINEMENT + 1}_over_{REFINEMENT}"
"""JSON key of `mesh_study`'s ratios."""


def mesh_study() -> dict[str, Any]:
    """D1's cells at the campaign's refinement and the next (one factorisation each): the
    discretisation share of the error band (FE converges from the stiff side)."""
    from notchtube.solvers.design import Design
    from notchtube.solvers.fea.cell import characterise_cell

    d = Design.preset("default")
    out: dict[str, Any] = {}
    for ends, notch in (("base", 0), ("periodic", 5), ("tip", d.notches.count - 1)):
        coarse, fine = (
            characteristic(characterise_cell(d, notch, level, ends))
            for level in (REFINEMENT, REFINEMENT + 1)
        )
        out[ends] = {k: fine[k] / coarse[k] for k in coarse}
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


def fit(wall_s: float | None) -> dict[str, Any]:
    """Read build/corrections/*.csv, grid, fit and write static/corrections.json."""
    from importlib.metadata import version

    from notchtube.solvers.corrections import INTERPOLATION

    program_version = version("notchtube")

    tables: dict[str, dict[str, Any]] = {}
    residuals: dict[str, dict[str, Any]] = {}
    domain: dict[str, dict[str, list[float]]] = {}
    cells: list[dict[str, Any]] = []
    closed: dict[str, Any] = {}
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
            if name not in FITTED:
                continue  # docs/model.md §13: only the fitted campaigns enter the tables
            table, grids = build_table(rows)
            tables.setdefault(name, {})[ends] = table
            residuals.setdefault(name, {})[ends] = loo_residuals(grids, table["axes"])
            if ends in END_POSITIONS:
                # base and tip notches take the interior cells' lateral shear: their C_yy,
                # C_yθ come from the two differently held load parts of a mirror-plane
                # cell (not reciprocal), and the Schur complement of a quarter of the
                # bilateral tip cells (short rings) and a tenth of the unilateral ones fell
                # below the model chain's, which a notch's beams cannot do
                table["log_shear"] = _periodic_values(tables[name]["periodic"], table, "log_shear")
                residuals[name][ends]["shear"] = "the interior table's (base and tip)"
            cells += [{"family": name, "position": ends, **r} for r in rows]
            if ends == "periodic":
                dom = {a: [min(table["axes"][a]), max(table["axes"][a])] for a in table["axes"]}
                hb = [r["slenderness"] for r in rows]
                short = MIN_SLENDERNESS if name.startswith("bilateral") else min(hb)
                dom["slenderness"] = [short, max(hb)]
                domain[name] = dom
                if name == STRESS_FAMILY:
                    closed["bending"] = fit_bending_closed_form(rows)
    mesh = mesh_study() if "--no-mesh" not in sys.argv else _MESH_D1
    if "--no-mesh" in sys.argv and OUT.exists():  # keep the last mesh study
        mesh = json.loads(OUT.read_text()).get(MESH_KEY, mesh)

    def p90(what: str) -> float:  # of the family the band is validated on (STRESS_FAMILY)
        return float(
            residuals.get(STRESS_FAMILY, {}).get("periodic", {}).get(what, {}).get("p90", 0.0)
        )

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
        "version": f"{today}-r{REFINEMENT}-{INTERPOLATION_TAG}",
        "interpolation": INTERPOLATION,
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
            "stress_tables": "the corner stresses of the same cells",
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
            "local cubic (Lagrange, the two nodes either side) in ln h/r_o and ln u/r_o; "
            "clamped at the table's edges",
            "ring": "u: the cell's ring (interior: mean of both spacings; base: first spacing; "
            "tip: last spacing); cells subtract their uncut ring pieces as tube beams",
        },
        "domain": domain,
        "residuals": residuals,
        MESH_KEY: mesh,
        "band": band,
        "band_rule": BAND_RULE,
        "closed_form": closed,
        "fallback": {
            "bilateral-parallel": "bilateral-radial",
            "unilateral-radial": "unilateral-parallel",
        },
        "tables": tables,
    }
    chain, coupling, chain_provenance = chain_tables()
    corners, corner_provenance = corner_tables()
    # the version names the tables it carries: same day, refinement and interpolation but
    # other cells or chains (a campaign completed later in the day) is another version
    carried: dict[str, Any] = {"tables": tables, "chain": chain}
    if corners:
        carried["corner_stress"] = corners
    if coupling:
        carried["twist_coupling"] = coupling
    digest = hashlib.sha256(json.dumps(carried, sort_keys=True).encode()).hexdigest()[:6]
    data["version"] = f"{data['version']}-{digest}"
    if chain:
        data["chain"] = {CHAIN_FAMILY: chain}
        data["fea"]["chains"] = chain_provenance
        data["formulas"]["chain"] = (
            "f_t = m_j x the cell's: m_j = (FE twist of cell j in the whole K-notch chain, "
            "uniform torque, - its uncut ring pieces) / (the cell's own - the same); tables "
            "per K (chain.<family>.<K>.notch_<j>, ln m_j), linear in every axis; a chain "
            "without a table of its length takes the 5-chain's (corrections.CHAIN_EFFECTS; "
            "2 notches without a table: their cells)"
        )
    if coupling:
        data["twist_coupling"] = {CHAIN_FAMILY: coupling}
        data["formulas"]["twist_coupling"] = (
            "twist of notch j = T_j / k_j + sum over notches k up to 2 apart of g_jk (T_k - "
            "T_j), g_jk = gamma_jk min(c_p,j, c_p,k), c_p = f_t,periodic / k_t; gamma_jk = "
            "(C_jk + C_kj) / 2 / c_p from whole FE chains (C_jk: the twist of cell j per "
            "unit torque carried by notch k alone, ring loads; c_p: the periodic cell's "
            "twist, its ring pieces removed); tables per K (twist_coupling.<family>.<K>), "
            "interpolated as the cells' tables (interpolation.coupling); other lengths take "
            "the end pairs at the ends and their mean inside (corrections.twist_couplings)"
        )
    if corners:
        data["corner_stress"] = {CHAIN_FAMILY: corners}
        data["fea"]["corner_stress"] = corner_provenance
        data["formulas"]["corner_stress"] = (
            "stress_model 'chains': corner sigma_z of notch j = sum over notches k of "
            "e[j, k] . W_k x the analytic scales (s_F = s_M h, s_M = max |bend|, s_T = max "
            "|warp| over the corners), W_k = (F_y, M_x, M_z) of notch k (its own at the "
            "face, the others' at their middles); e from whole FE chains (ring loads: notch "
            "k's share = ring k - ring k-1); tables per K (corner_stress.<family>.<K>), "
            "interpolated as the cells' tables (interpolation.corners); other lengths take "
            "the rows of the shortest longer chain, else the longest, within 2 notches "
            "(corrections.corner_influence, _corner_rows)"
        )
    _write_json(data)
    keys = ["family", "position", "wall", "cut", "width", "ring", "slenderness",
            "rotation_ratio", "transverse_ratio", "log_torsion", "log_shear",
            "stress_torsion_proximal",
            "stress_torsion_distal", "stress_bending_proximal", "stress_bending_distal"]  # fmt: skip
    TABLE.parent.mkdir(parents=True, exist_ok=True)
    table = io.StringIO(newline="")
    writer = csv.writer(table)
    writer.writerow(keys)
    for c in cells:
        writer.writerow([c[k] if isinstance(c[k], str) else f"{c[k]:.6g}" for k in keys])
    atomic_write_text(TABLE, table.getvalue())
    return data


def _write_json(data: dict[str, Any]) -> None:
    """static/corrections.json, whole or not at all (temporary file, then rename): an
    interrupted build never leaves the app a half-written table file."""
    atomic_write_text(OUT, json.dumps(data, indent=1) + "\n")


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


CHAINS_TOLERANCE = 0.25
"""The FE chains' corner stresses ("chains") are used when their worst held-out error
(notches 1-2 of the campaign's held-out designs inside the stress domain) is at most this;
their knock-down is then the largest FE / model - 1 (with the random held-out designs of
`--band-from-validate`, every notch)."""


STRESS_FAMILY = "bilateral-radial"
"""The family the stress bound and the held-out designs are measured on: other families'
domains carry no "stress" range, so their corner stress is "verify with FEA"."""
STRESS_DOMAIN = {"slenderness": 1.0, "ring": 1.0 / 3.0}
"""Smallest h/b and u/r_o where the stress bound is claimed: the bound is measured on
held-out designs at h/b 1.08-1.2 and u/r_o 0.5; the optimised preset (h/b 0.56, u/r_o
0.13, short notches on short rings) is 5.5x the analytic σ_z in the FEA, outside it."""


def apply_validation(reuse: bool = False) -> dict[str, Any]:
    """`--validate`: run `validate_stress` (or, `reuse`, take the JSON's last one), write it
    into the JSON, choose the stress model and set the stress band (the check's
    knock-down). With corner-stress tables ("chains") the largest FE / model - 1 (>= 0) of
    notches 1-2 of the held-out designs inside `STRESS_DOMAIN` (and, `reuse`, of the random
    held-out designs already added) when their largest |error| is within
    `CHAINS_TOLERANCE`; else, with the cell ratio tables ("tables"), their worst held-out
    error when within `STRESS_TOLERANCE`; else ("bound") the bound of FE / analytic σ_z
    (like-with-like, no corner shear) over every modelled notch of the held-out designs
    inside `STRESS_DOMAIN`."""
    data = json.loads(OUT.read_text())
    # the FE chains' corner stresses when the JSON has them, else the cells' ratio tables:
    # what `validate_stress` tests
    tested = "chains" if data.get("corner_stress") else "tables"
    if reuse and "stress" in data.get("validation", {}):
        validation = data["validation"]["stress"]
        tested = validation.get("stress_model", "tables")
        if tested == "chains" and not data.get("corner_stress"):
            tested = "tables"  # what the stored run validated is gone: its ratio tables
    else:
        data["stress_model"] = tested
        _write_json(data)
        validation = validate_stress()
    validation["stress_model"] = tested
    for name, held in validation["held_out"].items():
        slender = _slenderness(held_out_design(name))
        held["slenderness"] = round(slender, 4)
        held["inside_stress_domain"] = bool(
            slender >= STRESS_DOMAIN["slenderness"] and held["groups"][3] >= STRESS_DOMAIN["ring"]
        )
    inside = [v for v in validation["held_out"].values() if v["inside_stress_domain"]]
    bound = max(r["paper_error"] for v in inside for r in v["notches"])
    validation["paper_bound"] = round(max(bound, 0.0), 4)
    band_rows = [r for v in inside for r in v["notches"] if r["notch"] <= BAND_NOTCHES]
    validation["worst_inside"] = round(max(abs(r["error"]) for r in band_rows), 4)
    validation["above_inside"] = round(max(max(r["error"] for r in band_rows), 0.0), 4)
    validation["tolerance"] = CHAINS_TOLERANCE if tested == "chains" else STRESS_TOLERANCE
    if tested == "chains" and validation["worst_inside"] <= CHAINS_TOLERANCE:
        # with the random held-out designs of an earlier --band-from-validate (--reuse)
        random = validation.get("held_out_random", {}).get("worst_error", 0.0)
        band = max(validation["above_inside"], random if reuse else 0.0)
        data["stress_model"], data["band"]["stress"] = "chains", round(band, 4)
        data.pop("stress_note", None)
        _stress_domain(data)
    elif tested == "tables" and validation["worst"] <= STRESS_TOLERANCE:
        data["stress_model"], data["band"]["stress"] = "tables", validation["worst"]
    else:
        data["stress_model"], data["band"]["stress"] = "bound", validation["paper_bound"]
        failed = (
            f"the FE chains' corner stresses (corner_stress.*) failed the held-out validation "
            f"(worst {100 * validation['worst_inside']:.0f} % > {100 * CHAINS_TOLERANCE:.0f} %)"
            if tested == "chains"
            else "the refinement-2 cell ratios r_T, r_M (tables.*.*.stress) failed the "
            f"held-out validation (worst {100 * validation['worst']:.0f} % > "
            f"{100 * STRESS_TOLERANCE:.0f} %)"
        )
        data["stress_note"] = (
            f"{failed}: the check uses the analytic sigma_z at the corner edge (no corner "
            "shear) and band.stress = the FE-measured bound validation.stress.paper_bound "
            "(docs/model.md §13.4)"
        )
        _stress_domain(data)
    data["validation"] = {"stress": validation}
    data["band_rule"] = BAND_RULE
    _write_json(data)
    return validation


def _stress_domain(data: dict[str, Any]) -> None:
    """JSON "domain.<family>.stress": where the corner stress was validated (`STRESS_DOMAIN`,
    bilateral radial notches only)."""
    for fam, dom in data["domain"].items():
        if fam != STRESS_FAMILY:  # measured on bilateral radial notches
            dom.pop("stress", None)
            continue
        dom["stress"] = {
            "slenderness": [STRESS_DOMAIN["slenderness"], dom["slenderness"][1]],
            "ring": [round(STRESS_DOMAIN["ring"], 6), dom["ring"][1]],
        }


def apply_held_out_report(path: str) -> dict[str, Any]:
    """`--band-from-validate FILE`: add the held-out designs of a `notchtube validate --out
    FILE` report (drawn at random inside the validated domain, so inside the stress
    domain by construction) to the stress validation and raise the stress band to the
    largest FE / model σ_z - 1 over every notch of every held-out design (the band rule,
    now over more designs; "bound": FE / analytic σ_z, "chains": FE / the chains' σ_z, with
    the campaign's own held-out designs' as the floor); and raise the deflection band
    to the largest FE / model tip deflection - 1 (the FE reaches the tip: every notch is
    modelled) when that is larger. A later report replaces an earlier one (the bands are
    what the current FEA measures). The version gains a "+v<N>-<date>" suffix (N held-out
    designs, the day of this update, a digest of the bands), so every result names the
    bands it was judged with."""
    report = json.loads(Path(path).read_text())
    data = json.loads(OUT.read_text())
    ours, theirs = data["version"].split("+")[0], str(report.get("corrections_version"))
    if theirs.split("+")[0] != ours:
        raise SystemExit(
            f"error: --band-from-validate: {path} measured corrections {theirs}, not "
            f"{ours}; run notchtube validate again with these tables"
        )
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
        "worst_error": round(worst, 4),
        "stress_model": data["stress_model"],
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
    elif data["stress_model"] == "chains":  # FE / corrected over every notch (FE to the tip)
        own = validation.get("above_before_random", validation["above_inside"])
        validation["above_before_random"] = own
        data["band"]["stress"] = round(max(own, worst, 0.0), 4)
    _deflection_band(data, report)
    base = data["version"].split("+")[0]
    # the bands it sets are in the name: a later report on the same day is another version
    bands = hashlib.sha256(json.dumps(data["band"], sort_keys=True).encode()).hexdigest()[:4]
    data["version"] = f"{base}+v{len(rows)}-{datetime.date.today().isoformat()}-{bands}"
    data["band_rule"] = BAND_RULE
    _write_json(data)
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
    "stress: with stress_model 'chains' the largest FE / corrected - 1 (>= 0) of the "
    "governing corner stress of notches 1-2 of the campaign's held-out designs inside the "
    "stress domain (validation.stress.above_inside; used only when their largest |error| "
    "<= validation.stress.tolerance) and of every notch of the random held-out designs of "
    "`notchtube validate` (added by --band-from-validate); "
    "with stress_model 'tables' the largest |FE / corrected - 1| of the governing "
    "corner stress of notches 1-2 in the 3-notch refinement-2 FEA of the held-out designs "
    "(validation.stress.worst, used only when <= validation.stress.tolerance); otherwise "
    "('bound') the largest FE / analytic sigma_z - 1 (same corner, same pose, no corner "
    "shear) over every modelled notch of the held-out designs inside the stress domain "
    "(domain.*.stress: h/b >= 1, u/r_o >= 1/3; validation.stress.paper_bound), including "
    "the random held-out designs of `notchtube validate` (validation.stress.held_out_random, "
    "added by --band-from-validate); "
    "rotation and deflection: p90 of the leave-one-out (width axis, h/b >= 0.5) error of "
    "the bilateral radial interior (periodic) tables plus the largest refinement-3/"
    "refinement-2 change of "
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
    data = fit(wall)
    if not args.no_validate:
        subprocess.run([sys.executable, __file__, "--validate"], check=True)
        data = json.loads(OUT.read_text())
    sys.stdout.write(json.dumps({"band": data["band"], "residuals": data["residuals"]}, indent=1))
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
