"""Design sweeps (app/sweep/): sampling, spec errors, a 2-worker dask cluster with a worker
killed mid-sweep, resume after an interruption, CSV/Parquet round trips, the CLI."""

from __future__ import annotations

import json
import logging
import os
import sys
import time
from pathlib import Path
from typing import Any

import cloudpickle
import numpy as np
import pytest
from notchtube.app.cli import main
from notchtube.app.sweep import (
    TASKS,
    Axis,
    Task,
    build_points,
    grid_points,
    lhs_points,
    load_spec,
    parse_spec,
    read_rows,
    register,
    run_sweep,
    write_rows,
)
from notchtube.app.sweep.store import rows_table
from notchtube.solvers.design import Design

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "sweep-d1-depth-width.toml"
DEPTHS = [round(1.0 + 0.03 * i, 2) for i in range(12)]

# Test tasks run on spawned worker processes, which cannot import this file by name.
cloudpickle.register_pickle_by_value(sys.modules[__name__])


def _log_execution(design: Design) -> None:
    """Append one line per execution to the file named by the design's name (the name is
    not part of the point key, so a rerun can log to another file)."""
    if design.name.endswith(".log"):
        with open(design.name, "a") as handle:
            handle.write(f"{os.getpid()} {design.notches.depth}\n")


def _count_run(design: Design, settings: Any) -> dict[str, float]:
    _log_execution(design)
    time.sleep(0.02)
    return {"depth2": 2.0 * float(design.notches.depth)}


def _kill_once_run(design: Design, settings: Any) -> dict[str, float]:
    """Kills its own worker process the first time it sees depth 1.15 (marker file)."""
    _log_execution(design)
    marker = Path(design.name).with_suffix(".killed")
    if float(design.notches.depth) == 1.15 and not marker.exists():
        marker.write_text(str(os.getpid()))
        os._exit(1)
    time.sleep(0.05)
    return {"depth2": 2.0 * float(design.notches.depth)}


register(Task("test-count", _count_run, seconds_per_point=1.0))
register(Task("test-kill-once", _kill_once_run, seconds_per_point=1.0))


@pytest.fixture(scope="module")
def client():
    """One 2-process LocalCluster for the module (a start costs seconds)."""
    from distributed import Client, LocalCluster

    cluster = LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.CRITICAL,
    )
    with Client(cluster) as c:
        yield c
    cluster.close()


def _spec(task: str, name: str, depths: list[float] = DEPTHS, chunk: int = 1) -> Any:
    """One point per depth, one point per dask task; `name` (a log path) is the design's."""
    return parse_spec(
        {
            "sweep": {"task": task, "chunk": chunk},
            "set": {"name": name},
            "axes": {"notches": {"depth": {"values": depths}}},
        }
    )


# -- sampling ------------------------------------------------------------------------------


def test_grid_is_every_combination_last_axis_fastest() -> None:
    axes = [
        Axis("notches.depth", low=0.9, high=1.3, count=5),
        Axis("notches.count", low=8, high=12, count=3),
        Axis("notches.pattern", values=("bilateral", "unilateral")),
    ]
    points = grid_points(axes)
    assert len(points) == 5 * 3 * 2
    assert [p["notches.depth"] for p in points[::6]] == [0.9, 1.0, 1.1, 1.2, 1.3]
    assert [p["notches.count"] for p in points[:6:2]] == [8, 10, 12]
    assert all(isinstance(p["notches.count"], int) for p in points)
    assert [p["notches.pattern"] for p in points[:2]] == ["bilateral", "unilateral"]


def test_lhs_is_seeded_stratified_and_in_range() -> None:
    axes = [
        Axis("notches.depth", low=0.9, high=1.3),
        Axis("notches.width", low=0.2, high=0.4),
        Axis("notches.count", low=4, high=7),
    ]
    points = lhs_points(axes, 20, seed=3)
    assert points == lhs_points(axes, 20, seed=3)
    assert points != lhs_points(axes, 20, seed=4)
    depth = np.array([p["notches.depth"] for p in points])
    assert depth.min() >= 0.9 and depth.max() <= 1.3
    # Latin hypercube: exactly one point in each of the 20 equal strata of every axis.
    strata = np.floor((depth - 0.9) / 0.4 * 20).astype(int)
    assert sorted(strata) == list(range(20))
    counts = [p["notches.count"] for p in points]
    assert set(counts) == {4, 5, 6, 7} and all(counts.count(c) == 5 for c in (4, 5, 6, 7))


def test_example_spec_loads_and_points_are_valid() -> None:
    spec = load_spec(EXAMPLE)
    points, duplicates = build_points(spec)
    assert spec.task.name == "check" and len(points) == 25 and duplicates == 0
    assert all(p.error == "" for p in points)
    assert len({p.point_id for p in points}) == 25


def test_point_key_ignores_the_name_but_not_settings() -> None:
    a = parse_spec({"sweep": {"task": "check"}, "axes": {"notches": {"depth": {"values": [1.1]}}}})
    b = parse_spec(
        {
            "sweep": {"task": "check"},
            "set": {"name": "other"},
            "axes": {"notches": {"depth": {"values": [1.1]}}},
        }
    )
    c = parse_spec(
        {
            "sweep": {"task": "check"},
            "task": {"bending_tension": 0.5},
            "axes": {"notches": {"depth": {"values": [1.1]}}},
        }
    )
    ka, kb, kc = (build_points(s)[0][0].point_id for s in (a, b, c))
    assert ka == kb != kc


def test_invalid_point_is_a_row_with_its_error() -> None:
    """40 notches of 0.25 mm close beyond 360 deg (a coupled limit: 0.1 mm would do), so
    the spec passes and that one point carries its error."""
    spec = parse_spec(
        {
            "sweep": {"task": "check"},
            "axes": {"notches": {"count": {"values": [12, 40]}, "width": {"values": [0.1, 0.25]}}},
        }
    )
    points, _ = build_points(spec)
    bad = [p for p in points if p.error]
    assert len(bad) == 1 and bad[0].values == {"notches.count": 40, "notches.width": 0.25}
    assert bad[0].error.startswith("notches.count: 40 notches close through")


# -- bad specs: one line, exit 2, before any cluster ----------------------------------------

BAD_SPECS = [
    (
        '[sweep]\ntask = "check"\n[axes.notches.depht]\nmin = 1\nmax = 1.2\ncount = 2\n',
        "error: axes.notches.depht: 'notches.depht' is not a design key; notches has:",
    ),
    (
        '[sweep]\ntask = "check"\n[axes.notches.depth]\nmin = 1.0\nmax = 1.6\ncount = 3\n',
        "error: axes.notches.depth.max: 1.6 is out of range: must be > 0 and < outer radius",
    ),
    (
        '[sweep]\ntask = "check"\n[axes.notches.depth]\nvalues = [1.0, 1.45]\n',
        "error: axes.notches.depth.value: 1.45 leaves a",
    ),
    (
        '[sweep]\ntask = "chek"\n[axes.notches.depth]\nmin = 1\nmax = 1.2\ncount = 2\n',
        "error: sweep.task: 'chek' is not a task; known: check, fea, fea-cell, fea-chain, solve",
    ),
    (
        '[sweep]\ntask = "check"\n[axes.notches.depth]\nmin = 1\nmax = 1.2\ncount = 0\n',
        "error: axes.notches.depth.count: 0 is out of range: must be in [1, 100000]",
    ),
    (
        '[sweep]\ntask = "check"\nsampling = "lhs"\nsamples = -3\n'
        "[axes.notches.depth]\nmin = 1\nmax = 1.2\n",
        "error: sweep.samples: -3 is out of range: must be in [1, 1000000]",
    ),
    (
        '[sweep]\ntask = "check"\n[task]\nbending_tension = 5000\n'
        "[axes.notches.depth]\nmin = 1\nmax = 1.2\ncount = 2\n",
        "error: task.bending_tension: 5000 is out of range: must be in [0, 1000] N",
    ),
    ('[sweep\ntask = "check"\n', "error: spec: "),
]


@pytest.mark.parametrize(("text", "prefix"), BAD_SPECS)
def test_bad_spec_is_one_line_exit_2_before_any_cluster(
    tmp_path, capsys, monkeypatch, text: str, prefix: str
) -> None:
    import notchtube.app.sweep.engine as engine

    def no_cluster(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("a cluster was started for a bad spec")

    monkeypatch.setattr(engine, "open_client", no_cluster)
    spec = tmp_path / "bad.toml"
    spec.write_text(text)
    code = main(["sweep", str(spec), "--out", str(tmp_path / "out.csv")])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.startswith(prefix), err
    assert err.count("\n") == 1
    assert not (tmp_path / "out.csv").exists()


def test_bad_out_extension_is_refused(tmp_path, capsys) -> None:
    code = main(["sweep", str(EXAMPLE), "--out", str(tmp_path / "out.txt")])
    assert code == 2
    assert capsys.readouterr().err.startswith("error: --out: ")


# -- files ---------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_results_round_trip(tmp_path, suffix: str) -> None:
    rows = [
        {
            "point_id": "0123456789012345",  # all digits: must stay text
            "index": 0,
            "task": "check",
            "error": "",
            "elapsed_s": 0.0123456789012345,
            "worker": "host:1",
            "notches.depth": 1.1,
            "notches.pattern": "bilateral",
            "out.passes": True,
            "out.utilisation": 0.1 + 0.2,
            "out.notch_utilisation": "[0.5,0.25]",
            "out.closing_tension_n": None,
        },
        {
            "point_id": "1e10000000000000",  # looks like a float
            "index": 1,
            "task": "check",
            "error": "notches.count: 40 notches close through 382 deg in total",
            "elapsed_s": None,
            "worker": None,
            "notches.depth": 1.25,
            "notches.pattern": "unilateral",
        },
    ]
    path = tmp_path / f"rows{suffix}"
    write_rows(path, rows, ["notches.depth"])
    back = read_rows(path)
    assert [r["point_id"] for r in back] == ["0123456789012345", "1e10000000000000"]
    for want, got in zip(rows, back, strict=True):
        for key, value in want.items():
            assert got[key] == value, key
        assert got.get("out.passes") in (None, True)
    assert rows_table(rows).column_names[:7] == [
        "point_id",
        "index",
        "task",
        "error",
        "elapsed_s",
        "worker",
        "notches.depth",
    ]


# -- on the cluster ------------------------------------------------------------------------


def test_check_sweep_csv_and_parquet(client, tmp_path, capsys) -> None:
    spec = parse_spec(
        {
            "sweep": {"task": "check"},
            "task": {"bending_tension": 1.0},
            "axes": {
                "notches": {
                    "depth": {"min": 1.0, "max": 1.3, "count": 2},
                    "width": {"values": [0.25, 0.3]},
                }
            },
        }
    )
    tables = {}
    for suffix in (".csv", ".parquet"):
        out = tmp_path / f"check{suffix}"
        summary = run_sweep(spec, out, client=client)
        assert summary.evaluated == 4 and summary.failed == 0 and summary.rows == 4
        tables[suffix] = read_rows(out)
    csv_rows, pq_rows = tables[".csv"], tables[".parquet"]
    assert [r["point_id"] for r in csv_rows] == [r["point_id"] for r in pq_rows]
    assert [r["notches.depth"] for r in pq_rows] == [1.0, 1.0, 1.3, 1.3]
    for row in pq_rows:
        assert row["error"] == "" and 0.0 < row["out.utilisation"] < 10.0
        assert isinstance(row["out.passes"], bool) and row["out.notch_utilisation"].startswith("[")
        assert "out.curves.loading.bending_angle_deg" not in row
    assert [r["out.utilisation"] for r in csv_rows] == [r["out.utilisation"] for r in pq_rows]
    # The CLI on the finished file: every point done, so no cluster starts.
    spec_file = tmp_path / "spec.toml"
    spec_file.write_text(
        '[sweep]\ntask = "check"\n[task]\nbending_tension = 1.0\n'
        "[axes.notches.depth]\nmin = 1.0\nmax = 1.3\ncount = 2\n"
        "[axes.notches.width]\nvalues = [0.25, 0.3]\n"
    )
    code = main(["sweep", str(spec_file), "--out", str(tmp_path / "check.parquet")])
    out, _ = capsys.readouterr()
    assert code == 0 and out.startswith("4 points: 0 evaluated (0 failed), 4 already done")


def test_worker_killed_mid_sweep_every_point_once(client, tmp_path) -> None:
    log = tmp_path / "kill.log"
    spec = _spec("test-kill-once", str(log))
    out = tmp_path / "kill.parquet"
    summary = run_sweep(spec, out, client=client, flush_seconds=0.0)
    assert (tmp_path / "kill.killed").exists(), "no worker was killed"
    rows = read_rows(out)
    assert len(rows) == len(DEPTHS) == summary.rows
    assert len({r["point_id"] for r in rows}) == len(DEPTHS)
    assert all(r["error"] == "" for r in rows), [r["error"] for r in rows]
    assert sorted(r["notches.depth"] for r in rows) == DEPTHS
    assert all(r["out.depth2"] == pytest.approx(2 * r["notches.depth"]) for r in rows)
    killed_pid = (tmp_path / "kill.killed").read_text()
    (rerun,) = [r for r in rows if r["notches.depth"] == 1.15]
    assert rerun["worker"].rpartition(":")[2] != killed_pid  # done by the restarted worker
    executions = log.read_text().splitlines()
    assert sum(1 for line in executions if line.endswith(" 1.15")) == 2  # killed, then rerun


class _Stop(Exception):
    pass


def test_resume_after_interruption_skips_written_rows(client, tmp_path) -> None:
    out = tmp_path / "resume.csv"
    first = _spec("test-count", str(tmp_path / "first.log"))

    def stop_after_five(state: Any) -> None:
        if state.done >= 5:
            raise _Stop

    with pytest.raises(_Stop):
        run_sweep(first, out, client=client, progress=stop_after_five, flush_seconds=1e9)
    written = read_rows(out)  # a whole file, flushed on the way out
    assert 5 <= len(written) < len(DEPTHS)
    time.sleep(0.3)  # let cancelled in-flight tasks of the first run end

    second = _spec("test-count", str(tmp_path / "second.log"))
    summary = run_sweep(second, out, client=client)
    executions = (tmp_path / "second.log").read_text().splitlines()
    assert summary.skipped == len(written)
    assert len(executions) == summary.evaluated == len(DEPTHS) - len(written)
    done = {float(line.split()[1]) for line in executions}
    assert done.isdisjoint(r["notches.depth"] for r in written)
    rows = read_rows(out)
    assert sorted(r["notches.depth"] for r in rows) == DEPTHS
    assert len({r["point_id"] for r in rows}) == len(DEPTHS)


def test_fea_cell_task_flattens_the_compliance() -> None:
    """Run in this process (a second or so): 36 compliance columns, the rest scalars/JSON."""
    task = TASKS["fea-cell"]
    settings = {"notch": 0, "refinement": 1, "ends": "periodic"}
    from notchtube.solvers.fea.cell import characterise_cell

    row = task.evaluate(Design.default(), settings)
    matrix = characterise_cell(Design.default(), notch=0, refinement=1).compliance
    assert row["out.compliance_55"] == pytest.approx(matrix[4, 4])
    assert row["out.compliance_12"] == pytest.approx(matrix[0, 1])
    assert sum(1 for k in row if k.startswith("out.compliance_")) == 36
    assert "out.compliance" not in row
    assert all(v is None or isinstance(v, (bool, int, float, str)) for v in row.values())


def test_fea_chain_task_writes_each_cells_rotation_as_the_cells_chain_has_it() -> None:
    """`fea-chain` on D1 cut to 3 notches at refinement 1: one rotation per cell under each
    unit moment; in bending each cell is its FE notch cell (chain_check: 1.000 in all,
    per cell within 2 %), in torsion the chain's sum is the cells' (per cell the whole
    chain moves twist between neighbours: the chain factors)."""
    from notchtube.solvers.fea.cell import chain_check

    design = Design.default().with_values({"notches.count": 3})
    row = TASKS["fea-chain"].evaluate(design, {"refinement": 1})
    twist = np.array(json.loads(str(row["out.twist_rad_per_nmm"])))
    bend = np.array(json.loads(str(row["out.bend_rad_per_nmm"])))
    assert len(twist) == len(bend) == len(json.loads(str(row["out.planes_mm"]))) - 1 == 3
    cells = chain_check(design, 3, 1).cell
    np.testing.assert_allclose(bend, cells[:, 0], rtol=0.02)
    assert twist.sum() == pytest.approx(cells[:, 1].sum(), rel=0.03)
