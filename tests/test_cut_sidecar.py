"""The cut-pattern sidecar says a stop gap is drawn only when a stop tooth is drawn."""

from __future__ import annotations

import json

import ezdxf
import pytest
from notchtube.app.cli import main
from notchtube.geometry.cutpattern import cut_pattern, sidecar_bytes
from notchtube.solvers import Design

D1 = Design.default()


def _cut_vertex_counts(path) -> list[int]:
    """Vertices of each closed cut path on the DXF's CUT layer (one path per window)."""
    doc = ezdxf.readfile(path)
    return [len(e) for e in doc.modelspace().query('LWPOLYLINE[layer=="CUT"]')]


@pytest.mark.parametrize("fmt", ["dxf", "svg"])
def test_a_plain_notch_export_says_no_stop_is_drawn(tmp_path, capsys, fmt: str) -> None:
    assert D1.notches.stop_gap == 0.0  # the default design has plain notches
    out = tmp_path / f"p.{fmt}"
    assert main(["export", f"--{fmt}", str(out)]) == 0
    capsys.readouterr()
    side = json.loads((tmp_path / "p.json").read_text())["cut_pattern"]
    assert side["stop_gap_drawn"] is False
    assert side["stop_teeth"] == 0 and side["stop_gap_mm"] == 0.0
    assert all(w["tooth"] is None for w in side["windows"])


def test_a_stop_tooth_export_says_the_stop_is_drawn(tmp_path, capsys) -> None:
    plain, stop = tmp_path / "plain.dxf", tmp_path / "stop.dxf"
    assert main(["export", "--dxf", str(plain)]) == 0
    assert main(["export", "--set", "notches.stop_gap=0.1", "--dxf", str(stop)]) == 0
    capsys.readouterr()
    side = json.loads((tmp_path / "stop.json").read_text())["cut_pattern"]
    assert side["stop_gap_drawn"] is True
    assert side["stop_teeth"] == D1.notches.count
    toothed = {w["notch"] for w in side["windows"] if w["tooth"] is not None}
    assert toothed == {w["notch"] for w in side["windows"]}  # one tooth in every notch
    # what the sidecar says is what the DXF draws: exactly stop_teeth outlines gain a tooth
    plain_counts, stop_counts = _cut_vertex_counts(plain), _cut_vertex_counts(stop)
    assert len(plain_counts) == len(stop_counts) == len(side["windows"])
    changed = sum(a != b for a, b in zip(plain_counts, stop_counts, strict=True))
    assert changed == side["stop_teeth"]


def test_a_stop_gap_as_wide_as_the_notch_draws_no_tooth_and_says_so() -> None:
    # s = h > 0 leaves a tooth of length 0: a plain notch, although stop_gap is set
    d = D1.with_values({"notches.stop_gap": D1.notches.widths[0]})
    side = json.loads(sidecar_bytes(d, cut_pattern(d)))["cut_pattern"]
    assert side["stop_gap_mm"] > 0.0
    assert side["stop_gap_drawn"] is False and side["stop_teeth"] == 0


def test_teeth_in_some_notches_only_say_drawn() -> None:
    # graded widths 0.2..0.4 with s = 0.2 (the narrowest): notch 1 plain (s = h), 2-3 toothed
    d = D1.with_values(
        {
            "notches.count": 3,
            "notches.width": [0.2, 0.3, 0.4],
            "notches.spacing": [0.5, 1.0],
            "notches.stop_width": 0.8,
        }
    )
    d = d.with_values({"notches.stop_gap": 0.2})
    side = json.loads(sidecar_bytes(d, cut_pattern(d)))["cut_pattern"]
    toothed = sorted({w["notch"] for w in side["windows"] if w["tooth"] is not None})
    assert toothed == [2, 3]
    assert side["stop_gap_drawn"] is True and side["stop_teeth"] == 2
