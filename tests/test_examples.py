"""The runnable examples in examples/ work and print physically sensible results."""

from __future__ import annotations

import csv
import runpy
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest
import trimesh

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def example(name: str) -> dict[str, Any]:
    """The example's module namespace (its `main` is not run on import)."""
    return runpy.run_path(str(EXAMPLES / f"{name}.py"), run_name="example")


def test_solve_and_plot_writes_the_hysteresis_loop(tmp_path: Path, capsys) -> None:
    result = example("solve_and_plot")["main"](tmp_path)
    assert "converged" in capsys.readouterr().out
    assert 0.0 < result["theta_2n_deg"] < result["theta_4n_deg"]
    rows = list(csv.DictReader((tmp_path / "theta_loop.csv").open(encoding="utf-8")))
    assert len(rows) == 21 and float(rows[0]["loading_deg"]) == 0.0
    loading = [float(r["loading_deg"]) for r in rows]
    assert loading == sorted(loading)  # Θ non-decreasing in F_b
    # friction: the unloading branch lies above the loading branch between the ends
    assert all(float(r["unloading_deg"]) >= float(r["loading_deg"]) - 1e-9 for r in rows)
    svg = ET.parse(tmp_path / "theta_loop.svg").getroot()
    assert len(svg.findall("{http://www.w3.org/2000/svg}polyline")) == 2


@pytest.mark.parametrize(
    ("preset", "correction", "passes"),
    [
        ("default", "none", False),
        ("paper-optimised", "none", True),  # the paper model's optimum passes on that model
        ("default", None, False),
        ("paper-optimised", None, False),  # FEA: short notches on short rings, not validated
        ("optimised", None, True),  # the corrected model's optimum (FEA-confirmed)
    ],
)
def test_check_preset_reports_the_verdict(preset, correction, passes: bool, capsys) -> None:
    result = example("check_preset")["main"](preset, correction)
    assert bool(result["passes"]) is passes
    out = capsys.readouterr().out
    if preset == "default" and correction == "none":  # paper: 142 % of first yield (§7.8)
        assert result["utilisation"] == pytest.approx(1.42, rel=0.03)
    if correction is None:  # the corrected model says which model and its knock-down
        assert "model: FEA-corrected" in out and "corner σ_z from FE whole chains" in out
        assert "knock-down" in out
    assert ("PASS" if passes else "FAIL") in out


def test_export_files_writes_every_format(tmp_path: Path) -> None:
    written = example("export_files")["main"](tmp_path)
    names = {Path(p).name for p in written}
    assert names == {"d1.stl", "d1.3mf", "d1-pattern.dxf", "d1-pattern.svg", "d1-pattern.json",
                     "d1-bent.glb"}  # fmt: skip
    assert trimesh.load(tmp_path / "d1.stl").is_watertight


def test_fea_verify_shows_the_root_rotation(capsys) -> None:
    data = example("fea_verify")["main"](1, 1)
    (row,) = data["notches"]
    # The FEA notch rotates about 1.5x the paper's Euler-Bernoulli value (beam roots in the
    # rings); the live FE-corrected model is within a few per cent.
    assert 1.3 < row["rotation_ratio_paper"] < 1.8
    assert 0.95 < row["rotation_ratio"] < 1.1
    assert "plain tube" in capsys.readouterr().out
