"""The `notchtube` command line: JSON outputs, --set, error format (exit 2, one line)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from interface_keys import CHECK_KEYS, SOLVE_KEYS
from notchtube.app.cli import main, parse_value
from notchtube.solvers import Design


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
    assert code == 0
    assert set(CHECK_KEYS) <= set(data)
    assert data["passes"] is False and data["utilisation"] > 1.0
    assert data["governing"]["notch"] == 1 and data["governing"]["corner"] in "ABCD"
    assert any("notch 1" in m for m in data["messages"])


def test_optimise_writes_a_design_that_passes(tmp_path, capsys) -> None:
    out_path = tmp_path / "best.toml"
    code, out, _ = run(capsys, "optimise", "--json", "--out", str(out_path))
    data = json.loads(out)
    assert code == 0 and len(data["solvers"]) == 2
    assert all(run_["converged"] for run_ in data["solvers"])
    code, out, _ = run(capsys, "check", str(out_path), "--json")
    assert json.loads(out)["passes"] is True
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
