"""The `notchtube` command line: JSON outputs, --set, error format (exit 2, one line)."""

from __future__ import annotations

import errno
import json
import math
import os
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest
from notchtube.app.cli import main, parse_value, to_json
from notchtube.solvers import Design
from notchtube.solvers.bending import segment_model
from notchtube.solvers.stress import check

from tests.support.interface_keys import CHECK_KEYS, SOLVE_KEYS


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_solve_json_keys_and_values(capsys) -> None:
    code, out, err = run(
        capsys, "solve", "--bending-tension", "1.0", "--gripper-tension", "0.3", "--json"
    )
    assert code == 0 and err == ""
    data = json.loads(out)
    assert set(SOLVE_KEYS) <= set(data)
    assert data["converged"] is True and data["gripper_influence_deg"] > 0
    assert out.count("\n") == 1


def test_set_overrides_and_design_file(tmp_path, capsys) -> None:
    path = tmp_path / "d.toml"
    Design.default().with_values({"notches.count": 7}).save(path)
    code, out, _ = run(
        capsys,
        "solve",
        str(path),
        "--set",
        "notches.count=9",
        "--set",
        "cables.bending_tension=0.5",
        "--json",
    )
    data = json.loads(out)
    assert code == 0 and len(data["notch_angles_deg"]) == 9 and data["bending_angle_deg"] > 0


def test_preset_by_name(capsys) -> None:
    code, out, _ = run(capsys, "solve", "unilateral-wrist", "--bending-tension", "1", "--json")
    assert code == 0 and len(json.loads(out)["notch_angles_deg"]) == 5


@pytest.mark.parametrize(
    ("argv", "prefix"),
    [
        (["solve", "--set", "notches.depth=1.6"], "error: notches.depth: 1.6 is out of range"),
        (["solve", "--set", "notches.count"], "error: --set: 'notches.count' must look like"),
        (["solve", "--bending-tension", "abc"], "error: --bending-tension: 'abc' is not a number"),
        (["solve", "--bending-tension", "-2"], "error: cables.bending_tension: -2 is out of range"),
        (["solve", "/no/such/file.toml"], "error: file: cannot read"),
        (["compensate", "--target-angle", "500", "--gripper-tension", "1"], "error: target_angle:"),
        (
            ["compensate", "--gripper-tension", "1"],
            "error: arguments: the following arguments are required",
        ),
        (["frobnicate"], "error: command: invalid choice"),
    ],
)
def test_errors_are_one_line_exit_2(capsys, argv, prefix: str) -> None:
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.startswith(prefix), err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_no_traceback_in_a_real_process(tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[notches]\ndepth = [1.0, 2.0]\n")
    proc = subprocess.run(
        [sys.executable, "-m", "notchtube.app.cli", "solve", str(bad)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert (
        proc.stderr
        == "error: notches.depth: list has 2 values; it needs 12 (one per notch: count = 12)\n"
    )


def test_compensate_json_and_table(tmp_path, capsys) -> None:
    table = tmp_path / "lut.csv"
    code, out, _ = run(
        capsys,
        "compensate",
        "--target-angle",
        "25",
        "--gripper-tension",
        "0.5",
        "--json",
        "--table",
        str(table),
    )
    data = json.loads(out)
    assert code == 0
    assert data["compensated_angle_deg"] == pytest.approx(25.0, abs=0.05)
    assert data["uncompensated_angle_deg"] > 25.0 and data["bending_tension_n"] > 0
    assert table.read_text().startswith("target_angle_deg,gripper_tension_n,bending_tension_n\n")


def test_calibrate_writes_design(tmp_path, capsys) -> None:
    csv_path = tmp_path / "m.csv"
    csv_path.write_text("tension_n,total_deg\n0.2,2.5\n0.5,6.4\n0.8,10.3\n1.0,13.0\n")
    out_path = tmp_path / "cal.toml"
    code, out, _ = run(
        capsys,
        "calibrate",
        "default",
        str(csv_path),
        "--fit",
        "youngs_modulus",
        "--out",
        str(out_path),
        "--json",
    )
    data = json.loads(out)
    assert code == 0 and data["points"] == 4 and "youngs_modulus" in data["fitted"]
    assert Design.load(out_path).material.youngs_modulus == pytest.approx(
        data["fitted"]["youngs_modulus"]
    )


def test_calibrate_bad_csv_line(tmp_path, capsys) -> None:
    csv_path = tmp_path / "m.csv"
    csv_path.write_text("tension_n,total_deg\n0.2,2.5\n0.5,x\n")
    code, _, err = run(capsys, "calibrate", "default", str(csv_path))
    assert code == 2 and err == "error: csv: line 3: total_deg = 'x' is not a number\n"


def test_gripper_json(capsys) -> None:
    code, out, _ = run(capsys, "gripper", "--input-force", "4", "--jaw-angle", "10", "--json")
    data = json.loads(out)
    assert code == 0 and data["jaw_force_n"] == pytest.approx(4 * data["force_ratio"])
    assert [n["diameter_mm"] for n in data["needles"]] == [0.4, 0.8]


def test_parse_value() -> None:
    assert parse_value("20") == 20 and parse_value("0.5") == 0.5
    assert parse_value("[1.2, 1.3]") == [1.2, 1.3]
    assert parse_value("unilateral") == "unilateral" and parse_value('"x y"') == "x y"


def test_export_writes_valid_files(tmp_path, capsys) -> None:
    import ezdxf
    import trimesh

    paths = {
        flag: tmp_path / f"seg.{ext}"
        for flag, ext in (("--stl", "stl"), ("--dxf", "dxf"), ("--svg", "svg"))
    }
    argv = ["export", "--json", "--set", "notches.count=6"]
    for flag, path in paths.items():
        argv += [flag, str(path)]
    code, out, _ = run(capsys, *argv)
    assert code == 0
    written = json.loads(out)["files"]
    assert set(written) == {str(p) for p in paths.values()} | {str(tmp_path / "seg.json")}
    mesh = trimesh.load(paths["--stl"])
    assert mesh.is_watertight and mesh.volume > 0
    doc = ezdxf.readfile(paths["--dxf"])
    assert len(doc.modelspace().query("LWPOLYLINE[layer=='CUT']")) == 12  # 6 bilateral notches
    sidecar = json.loads((tmp_path / "seg.json").read_text())
    assert sidecar["design"]["notches"]["count"] == 6


def test_export_deformed_tip_moves(tmp_path, capsys) -> None:
    import trimesh

    straight, bent = tmp_path / "s.stl", tmp_path / "b.stl"
    assert run(capsys, "export", "--stl", str(straight))[0] == 0
    assert (
        run(capsys, "export", "--stl", str(bent), "--deformed", "--bending-tension", "1.0")[0] == 0
    )
    a, b = trimesh.load(straight), trimesh.load(bent)
    assert b.bounds[1][0] > a.bounds[1][0] + 1.0  # the bent assembly reaches towards +x


def test_export_needs_a_target(capsys) -> None:
    code, _, err = run(capsys, "export")
    assert code == 2 and err.startswith("error: export: name at least one file")


def test_check_json_keys_and_d1_fails(capsys) -> None:
    code, out, _ = run(capsys, "check", "d1-earlier", "--json")
    data = json.loads(out)
    assert code == 1  # a failing design exits 1 (0 passes, 2 bad input): a script can gate on it
    assert set(CHECK_KEYS) <= set(data)
    assert data["passes"] is False and data["utilisation"] > 1.0
    assert data["governing"]["notch"] == 1 and data["governing"]["corner"] in "ABCD"
    assert any("notch 1" in m for m in data["messages"])


def test_optimise_writes_a_design_that_passes(tmp_path, capsys) -> None:
    out_path = tmp_path / "best.toml"
    paper = tmp_path / "d1-paper.json"  # the paper model's problem (docs/model.md §10, §13.7)
    paper.write_text(
        json.dumps(Design.default().with_values({"model.correction": "none"}).to_dict())
    )
    code, out, _ = run(capsys, "optimise", str(paper), "--json", "--out", str(out_path))
    data = json.loads(out)
    assert code == 0 and len(data["solvers"]) == 2
    assert all(run_["converged"] for run_ in data["solvers"])
    code, out, _ = run(capsys, "check", str(out_path), "--json")
    assert json.loads(out)["passes"] is True and code == 0
    assert Design.load(out_path).notches.count == data["best"]["notches.count"]


def test_fea_json_keys_coarse(tmp_path, capsys) -> None:
    out_path = tmp_path / "fea.json"
    code, out, _ = run(
        capsys, "fea", "--notches", "1", "--refinement", "1", "--json", "--out", str(out_path)
    )
    data = json.loads(out)
    assert code == 0
    assert (
        abs(data["plain_tube"]["bending_error"]) < 0.02
        and abs(data["plain_tube"]["torsion_error"]) < 0.02
    )
    notch = data["notches"][0]
    for key in (
        "notch",
        "rotation_analytic_deg",
        "rotation_fea_deg",
        "stress_analytic_mpa",
        "stress_fea_mpa",
        "stress_fea_peak_mpa",
    ):
        assert key in notch
    assert data["elements"] > 0 and data["solve_s"] > 0
    assert json.loads(out_path.read_text())["elements"] == data["elements"]


def test_fea_rejects_too_many_notches(capsys) -> None:
    code, _, err = run(capsys, "fea", "--notches", "40")
    assert code == 2 and err.startswith("error: --notches: 40 is out of range")


@pytest.mark.parametrize(
    ("argv", "prefix"),
    [
        (["serve", "--port", "99999"], "error: --port: 99999 is out of range"),
        (["serve", "--port", "x"], "error: --port: invalid int value"),
        (["serve", "--set", "notches.count=0"], "error: notches.count: 0 is out of range"),
    ],
)
def test_serve_rejects_bad_arguments_before_starting(capsys, argv, prefix: str) -> None:
    code, _, err = run(capsys, *argv)
    assert code == 2 and err.startswith(prefix) and err.count("\n") == 1


# -- files: collisions, write failures, limits --------------------------------------------

CSV4 = "tension_n,total_deg\n0.2,2.5\n0.5,6.4\n0.8,10.3\n1.0,13.0\n"


@pytest.mark.parametrize(
    ("argv", "key"),
    [
        (["export", "{d}/part.json", "--dxf", "{d}/part.dxf"], "--dxf sidecar"),
        (["export", "{d}/part.json", "--svg", "{d}/part.svg"], "--svg sidecar"),
        (["export", "--dxf", "{d}/pattern", "--svg", "{d}/pattern.json"], "--dxf sidecar"),
        (["export", "--stl", "{d}/same", "--3mf", "{d}/same"], "--3mf"),
        (["export", "{d}/part.json", "--stl", "{d}/../{b}/part.json"], "--stl"),
        (["optimise", "{d}/part.json", "--out", "{d}/part.json"], "--out"),
        (["calibrate", "{d}/part.json", "{d}/m.csv", "--out", "{d}/part.json"], "--out"),
        (["calibrate", "default", "{d}/m.csv", "--out", "{d}/m.csv"], "--out"),
        (["optimise", "--stock", "{d}/part.json", "--out", "{d}/part.json"], "--out"),
        (["fea", "{d}/part.json", "--out", "{d}/part.json"], "--out"),
        (
            [
                *("compensate", "{d}/part.json", "--target-angle", "5"),
                *("--gripper-tension", "0", "--table", "{d}/part.json"),
            ],
            "--table",
        ),
    ],
)
def test_an_output_may_not_overwrite_an_input_or_another_output(
    tmp_path, capsys, argv: list[str], key: str
) -> None:
    design = tmp_path / "part.json"
    Design.default().save(design)
    (tmp_path / "m.csv").write_text(CSV4)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    code, out, err = run(capsys, *(a.format(d=tmp_path, b=tmp_path.name) for a in argv))
    assert code == 2 and out == ""
    assert err.startswith(f"error: {key}: ") and "is the same file as" in err, err
    assert err.count("\n") == 1
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def _calibrate_out(capsys, tmp_path, out: str) -> tuple[int, str, str]:
    (tmp_path / "m.csv").write_text(CSV4)
    return run(
        capsys, "calibrate", "default", str(tmp_path / "m.csv"), "--fit", "friction", "--out", out
    )


@pytest.mark.parametrize(
    ("target", "fragment"),
    [("missing/cal.toml", "the folder"), ("folder", "it is a directory")],
)
def test_out_write_errors_are_one_line(tmp_path, capsys, target: str, fragment: str) -> None:
    (tmp_path / "folder").mkdir()
    path = tmp_path / target
    code, _, err = _calibrate_out(capsys, tmp_path, str(path))
    assert code == 2 and err.startswith(f"error: --out: cannot write {str(path)!r}: ")
    assert fragment in err and ".tmp" not in err and err.count("\n") == 1


@pytest.mark.parametrize(
    ("number", "reason"),
    [(errno.ENOSPC, "No space left on device"), (errno.EROFS, "Read-only file system")],
)
def test_out_on_a_full_or_read_only_disk(
    tmp_path, capsys, monkeypatch, number: int, reason: str
) -> None:
    real_open = os.open

    def refuse(path, flags, mode=0o777, **kw):  # type: ignore[no-untyped-def]
        if str(path).endswith(".tmp"):
            raise OSError(number, reason, str(path))
        return real_open(path, flags, mode, **kw)

    monkeypatch.setattr(os, "open", refuse)
    path = tmp_path / "cal.toml"
    code, _, err = _calibrate_out(capsys, tmp_path, str(path))
    assert code == 2 and err == f"error: --out: cannot write {str(path)!r}: {reason}\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.csv"]


def test_json_output_has_no_infinity_or_nan(tmp_path, capsys, monkeypatch) -> None:
    import dataclasses

    from notchtube.solvers import calibrate as calibrate_module

    real = calibrate_module.calibrate

    def infinite(*args, **kwargs):  # type: ignore[no-untyped-def]
        return dataclasses.replace(real(*args, **kwargs), rmse_deg=math.inf, model_error=math.nan)

    monkeypatch.setattr(calibrate_module, "calibrate", infinite)
    (tmp_path / "m.csv").write_text(CSV4)
    code, out, err = run(
        capsys, "calibrate", "default", str(tmp_path / "m.csv"), "--fit", "friction", "--json"
    )
    assert code == 0 and err == ""
    data = json.loads(out, parse_constant=lambda token: pytest.fail(f"{token} in JSON"))
    assert data["rmse_deg"] is None and data["model_error"] is None
    assert (
        to_json({"a": [np.inf, -np.inf, np.float64("nan"), 1.5]})
        == '{"a": [null, null, null, 1.5]}'
    )


def test_python_warnings_never_reach_the_user(capsys, monkeypatch) -> None:
    from notchtube.app.cli import _mechanics

    real = _mechanics.cmd_gripper

    def noisy(args):  # type: ignore[no-untyped-def]
        warnings.warn("overflow encountered in dot", RuntimeWarning, stacklevel=1)
        return real(args)

    monkeypatch.setattr(_mechanics, "cmd_gripper", noisy)
    code, out, err = run(capsys, "gripper", "--json")
    assert code == 0 and err == "" and json.loads(out)["jaw_force_n"] > 0


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        ("[" * 1000 + "]" * 1000, "nesting is deeper than the limit"),
        ('{"notches": {"count": ' + "9" * 5000 + "}}", "more than 309 digits"),
        ('{"notches": {"count": ' + "9" * 400 + "}}", "more than 309 digits"),
        ('{"notches": {"width": ' + "9" * 300 + "}}", "notches.width: 1e+300 is out of range"),
        ("\ufeff" + '{"notches": {"count": 1000}}', "notches.count: 1000 is out of range"),
    ],
)
def test_bad_design_files_are_one_line_errors(
    tmp_path, capsys, content: str, fragment: str
) -> None:
    path = tmp_path / "d.json"
    path.write_text(content)
    code, _, err = run(capsys, "solve", str(path))
    assert code == 2 and fragment in err and err.count("\n") == 1 and len(err) < 300, err


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
@pytest.mark.parametrize(
    "argv",
    [
        ["solve", "/dev/zero"],
        ["calibrate", "default", "/dev/zero"],
        ["optimise", "--stock", "/dev/zero"],
    ],
)
def test_endless_files_hit_the_size_limit(capsys, argv: list[str]) -> None:
    code, _, err = run(capsys, *argv)
    assert code == 2 and "'/dev/zero' is larger than the limit of" in err and err.count("\n") == 1


def test_calibrate_csv_with_cr_line_endings(tmp_path, capsys) -> None:
    (tmp_path / "m.csv").write_text(CSV4.replace("\n", "\r"))
    code, out, _ = run(
        capsys, "calibrate", "default", str(tmp_path / "m.csv"), "--fit", "friction", "--json"
    )
    assert code == 0 and json.loads(out)["points"] == 4


def test_calibrate_csv_with_a_huge_cell(tmp_path, capsys) -> None:
    (tmp_path / "m.csv").write_text("tension_n,total_deg\n0.2," + "1" * 200_000 + "\n")
    code, _, err = run(capsys, "calibrate", "default", str(tmp_path / "m.csv"))
    assert code == 2 and err.startswith("error: csv: line 2: ") and len(err) < 300


@pytest.mark.parametrize(
    ("host", "fragment"),
    [
        ("192.0.2.1", "not an address of this machine"),
        ("no-such-host.invalid", "not a known address"),
    ],
)
def test_serve_fails_fast_on_a_foreign_host(capsys, host: str, fragment: str) -> None:
    start = time.perf_counter()
    code, _, err = run(capsys, "serve", "--host", host, "--port", "8099")
    assert code == 2 and err.startswith("error: --host: ") and fragment in err, err
    assert err.count("\n") == 1 and time.perf_counter() - start < 15.0


@pytest.mark.parametrize(
    ("value", "fragment"),
    [
        ("9" * 400, "notches.count: an integer of 400 digits is beyond the float range"),
        ("9" * 5000, "holds an integer of more than 4300 digits"),
        ("[" * 500 + "]" * 500, "is nested too deeply"),
        ("[" * 10 + "1" + "]" * 10, "nesting is deeper than the limit of 8"),
        ("1" * 200_000, "the limit is 100000"),
    ],
)
def test_set_values_have_limits(capsys, value: str, fragment: str) -> None:
    code, _, err = run(capsys, "solve", "--set", f"notches.count={value}")
    assert code == 2 and err.startswith("error: notches.count: ") and fragment in err, err
    assert err.count("\n") == 1 and len(err) < 300


def test_every_solve_and_check_says_which_model_produced_it(capsys) -> None:
    code, out, _ = run(capsys, "solve", "--bending-tension", "1")
    assert code == 0 and "model             FEA-corrected notches" in out
    code, out, _ = run(capsys, "solve", "--set", "model.correction=none")
    assert code == 0 and "model             paper model" in out
    code, out, _ = run(capsys, "check", "--json")
    assert json.loads(out)["model"]["correction"] == "fea"
    code, out, _ = run(capsys, "check")
    assert "- model: FEA-corrected" in out


def test_check_header_shows_the_knock_down_the_verdict_uses(capsys) -> None:
    """Under the corrected model the verdict is on the knocked-down utilisation: the
    first line names the governing criterion as the check judges it, the second the
    model's utilisation with the knock-down; the paper model shows one value."""
    _, out, _ = run(capsys, "check", "--json")
    data = json.loads(out)
    (stress,) = [c for c in data["criteria"] if c["name"] == "stress utilisation"]
    factor = stress["value"] / data["utilisation"]
    assert factor == pytest.approx(1.0 + data["model"]["band"]["stress"])
    _, out, _ = run(capsys, "check")
    first, second = out.splitlines()[:2]
    assert first.startswith("FAILS: ") and "criteria fail" in first
    assert f"x {factor:.3g} model knock-down: {stress['value']:.2f}" in second
    assert "corner σ_z" in second
    _, out, _ = run(capsys, "check", "--set", "model.correction=none")
    first, second = out.splitlines()[:2]
    assert first.startswith("FAILS: stress 142 % of allowable at notch 1")
    assert "knock-down" not in second and "max von Mises" in second


def test_an_unwritable_out_is_refused_before_the_work(capsys, tmp_path) -> None:
    """A missing --out folder or a directory target fails at once (before an FE run)."""
    start = time.perf_counter()
    code, _, err = run(capsys, "fea", "--out", str(tmp_path / "missing" / "r.json"))
    assert code == 2 and "the folder" in err and "does not exist" in err
    code, _, err = run(capsys, "optimise", "--out", str(tmp_path))
    assert code == 2 and "it is a directory" in err
    assert time.perf_counter() - start < 5.0  # neither the FEA nor the optimiser ran


def test_check_messages_quote_the_value_the_verdict_uses(capsys) -> None:
    design = Design.default()
    model = check(design).tip_deflection
    judged = model * segment_model(design).correction.knock_downs[1]
    limit = round(0.5 * (model + judged), 4)  # the model passes it; with the knock-down not
    assert model < limit < judged
    _, out, _ = run(capsys, "check", "--set", f"optimisation.max_tip_deflection={limit}")
    (line,) = [m for m in out.splitlines() if m.startswith("- tip deflection")]
    assert f"model knock-down: {judged:.3f} mm, above the {limit:g} mm limit" in line


def test_serve_warns_when_its_port_is_busy() -> None:
    """viser moves to the next free port when the asked-for one is taken; say so."""
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        proc = subprocess.Popen(
            [sys.executable, "-m", "notchtube.app.cli", "serve", "--port", str(port)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            deadline = time.monotonic() + 60.0
            lines: list[str] = []
            while time.monotonic() < deadline:
                line = proc.stderr.readline()  # type: ignore[union-attr]
                lines.append(line)
                if "busy" in line or not line:
                    break
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    assert any(f"warning: port {port} is busy" in line for line in lines), lines
