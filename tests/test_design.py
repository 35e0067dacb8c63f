"""Design files: defaults, validation messages, overrides, TOML/JSON round trips."""

from __future__ import annotations

import errno
import json
import math
import os
import stat
import tomllib

import pytest
from notchtube.solvers import Design, DesignError
from notchtube.solvers.design import (
    PRESET_DIR,
    FileWriteError,
    atomic_write_files,
    atomic_write_text,
    check_output_paths,
    parse_design_text,
    preset_names,
    read_bounded,
)


def test_default_is_reference_design_d1() -> None:
    d = Design.default()
    assert d.tube.outer_diameter == 3.0 and d.tube.inner_diameter == 2.5
    assert d.notches.count == 12 and d.notches.pattern == "bilateral"
    assert d.notches.depths == (1.3954,) * 12
    assert d.notches.segment_length == pytest.approx(2.0 + 12 * 0.25 + 11 * 0.75 + 1.0)
    assert d.material.youngs_modulus == 50000.0
    assert d.load.transverse_tip_force == 1.0


def test_default_preset_lists_every_key() -> None:
    raw = tomllib.loads((PRESET_DIR / "default.toml").read_text())
    assert raw == json.loads(json.dumps(Design.default().to_dict()))


def test_all_presets_load() -> None:
    names = preset_names()
    assert "default" in names and len(names) >= 3
    patterns = {Design.preset(name).notches.pattern for name in names}
    assert patterns == {"bilateral", "unilateral"}


def test_partial_file_takes_defaults(tmp_path) -> None:
    path = tmp_path / "d.toml"
    path.write_text("[notches]\ncount = 20\ndepth = 1.2\n")
    d = Design.load(path)
    assert d.notches.count == 20 and d.notches.depth == 1.2
    assert d.tube == Design.default().tube


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_save_load_round_trip(tmp_path, suffix: str) -> None:
    d = Design.default().with_values(
        {
            "notches.depth": [1.2 + 0.01 * j for j in range(12)],
            "name": "round trip",
            "cables.friction": 0.1,
        }
    )
    path = tmp_path / f"design{suffix}"
    d.save(path)
    assert Design.load(path) == d
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temp file left behind


def test_save_is_atomic_on_failure(tmp_path, monkeypatch) -> None:
    path = tmp_path / "d.toml"
    Design.default().save(path)
    before = path.read_bytes()

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(FileWriteError, match=r"cannot write .*d.toml': disk full"):
        Design.default().with_values({"notches.count": 5}).save(path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["d.toml"]


def test_per_notch_lists_and_broadcast() -> None:
    d = Design.default().with_values({"notches.count": 3, "notches.spacing": [0.5, 0.7]})
    assert d.notches.spacings == (0.5, 0.7)
    assert d.notches.notch_starts == pytest.approx((2.0, 2.75, 3.7))
    assert d.notches.widths == (0.25, 0.25, 0.25)


@pytest.mark.parametrize(
    ("values", "key", "fragment"),
    [
        ({"notches.depth": 1.6}, "notches.depth", "< outer radius 1.5"),
        ({"notches.depth": 1.45}, "notches.depth", "min_beam_width"),
        ({"tube.inner_diameter": 3.0}, "tube.inner_diameter", "< outer_diameter 3"),
        ({"notches.width": [0.2] * 3}, "notches.width", "needs 12"),
        ({"notches.spacing": [0.5] * 12}, "notches.spacing", "needs 11"),
        ({"cables.bending_tension": -1}, "cables.bending_tension", "[0, 1000]"),
        ({"notches.count": "x"}, "notches.count", "whole number"),
        ({"notches.count": 2.5}, "notches.count", "whole number"),
        ({"notches.pattern": "zigzag"}, "notches.pattern", "'bilateral' or 'unilateral'"),
        ({"notches.cuont": 3}, "notches.cuont", "unknown key"),
        ({"notches.spacing": 0.0}, "notches.spacing", "may not overlap"),
        ({"notches.width": 0.02}, "notches.width", "kerf"),
        ({"material.plateau_modulus": 60000}, "material.plateau_modulus", "youngs_modulus"),
        ({"notches.pattern": "unilateral", "notches.depth": 0.2}, "notches.depth", "> wall"),
        ({"cables.bending_cable_offset": 1.2}, "cables.bending_cable_offset", "inner radius minus"),
        ({"gripper.jaw_angle": 90}, "gripper.jaw_angle", "max_jaw_angle"),
        ({"tube.outer_diameter": True}, "tube.outer_diameter", "not a number"),
        ({"notches.depth": [1.3] * 11 + [1.6]}, "notches.depth[12]", "outer radius"),
    ],
)
def test_validation_names_key_value_and_limit(values, key, fragment) -> None:
    with pytest.raises(DesignError) as info:
        Design.default().with_values(values)
    assert info.value.key == key
    message = str(info.value)
    assert message.startswith(f"{key}: ")
    assert fragment in message
    assert "\n" not in message


def test_unknown_table_and_syntax_errors() -> None:
    with pytest.raises(DesignError, match="unknown table"):
        Design.from_dict({"tubes": {"outer_diameter": 3}})
    with pytest.raises(DesignError) as info:
        parse_design_text(b"[tube\nouter = ", json_format=False)
    assert info.value.key == "file" and "not valid TOML" in str(info.value)
    with pytest.raises(DesignError, match="not valid JSON"):
        parse_design_text(b"{", json_format=True)
    with pytest.raises(DesignError, match="cannot read"):
        Design.load("/nonexistent/design.toml")


def test_preset_unknown_lists_known() -> None:
    with pytest.raises(DesignError, match=r"known: .*default"):
        Design.preset("nope")


def test_load_section_and_classmethod_coexist(tmp_path) -> None:
    d = Design.default()
    assert d.load.transverse_tip_force == 1.0
    path = tmp_path / "x.toml"
    d.save(path)
    assert Design.load(path).load == d.load


def test_geometry_key_ignores_tensions() -> None:
    d = Design.default()
    assert d.geometry_key() == d.with_values({"cables.bending_tension": 3.0}).geometry_key()
    assert d.geometry_key() != d.with_values({"notches.count": 13}).geometry_key()


# -- files: bounded reading, limits, atomic writing ---------------------------------------


def test_a_utf8_bom_is_accepted(tmp_path) -> None:
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf[notches]\ncount = 8\n")
    assert Design.load(path).notches.count == 8
    assert parse_design_text(b'\xef\xbb\xbf{"name": "x"}', json_format=True) == {"name": "x"}


@pytest.mark.parametrize(
    ("raw", "json_format", "key", "fragment"),
    [
        ("[" * 1000 + "]" * 1000, True, "file", "nesting is deeper than the limit of 8"),
        ('{"a": ' * 1000 + "1" + "}" * 1000, True, "file", "nesting is deeper"),
        ("a = " + "[" * 1000 + "]" * 1000, False, "file", "nesting is deeper"),
        ("a = " + "[" * 9 + "]" * 9, False, "file", "nesting is deeper"),
        ('{"notches": {"count": ' + "9" * 5000 + "}}", True, "file", "more than 309 digits"),
        ("[notches]\ncount = " + "9" * 400, False, "notches.count", "beyond the float range"),
        ("[notches]\ncount = " + "9" * 5000, False, "file", "not valid TOML"),
    ],
)
def test_data_limits_are_one_line_errors(
    raw: str, json_format: bool, key: str, fragment: str
) -> None:
    with pytest.raises(DesignError) as info:
        parse_design_text(raw.encode(), json_format=json_format, source="d")
    assert info.value.key == key and fragment in str(info.value)
    assert "\n" not in str(info.value) and len(str(info.value)) < 300


def test_an_endless_file_is_read_only_up_to_the_limit() -> None:
    if not os.path.exists("/dev/zero"):
        pytest.skip("no /dev/zero")
    with pytest.raises(DesignError, match="larger than the limit of 1048576 bytes"):
        Design.load("/dev/zero")


def test_a_directory_is_not_a_design(tmp_path) -> None:
    with pytest.raises(DesignError, match="cannot read"):
        read_bounded(tmp_path, 100)


@pytest.fixture
def umask_022():  # type: ignore[no-untyped-def]
    old = os.umask(0o022)
    yield
    os.umask(old)


def test_new_files_honour_the_umask(tmp_path, umask_022) -> None:
    path = tmp_path / "d.toml"
    Design.default().save(path)
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o644
    os.umask(0o077)
    atomic_write_text(tmp_path / "p.txt", "x")
    assert stat.S_IMODE(os.stat(tmp_path / "p.txt").st_mode) == 0o600


def test_a_replaced_file_keeps_its_mode(tmp_path, umask_022) -> None:
    path = tmp_path / "d.toml"
    path.write_text("old")
    os.chmod(path, 0o640)
    atomic_write_text(path, "new")
    assert path.read_text() == "new" and stat.S_IMODE(os.stat(path).st_mode) == 0o640


def test_a_symlink_is_written_through(tmp_path) -> None:
    real = tmp_path / "real" / "d.toml"
    real.parent.mkdir()
    real.write_text("old")
    link = tmp_path / "link.toml"
    link.symlink_to(real)
    atomic_write_text(link, "new")
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_text() == "new"
    assert sorted(p.name for p in real.parent.iterdir()) == ["d.toml"]  # no temporary left


@pytest.mark.parametrize(
    ("make", "fragment"),
    [
        (lambda d: d / "missing" / "x.toml", "the folder"),
        (lambda d: (d / "sub").mkdir() or d / "sub", "it is a directory"),
    ],
)
def test_write_errors_name_the_path_not_a_temporary(tmp_path, make, fragment: str) -> None:
    target = make(tmp_path)
    with pytest.raises(FileWriteError) as info:
        atomic_write_text(target, "x")
    message = str(info.value)
    assert message.startswith(f"file: cannot write {str(target)!r}: ") and fragment in message
    assert ".tmp" not in message


def test_a_full_disk_writes_nothing(tmp_path, monkeypatch) -> None:
    real_write = os.write

    def full(fd: int, data) -> int:  # type: ignore[no-untyped-def]
        if len(data) > 3:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_write(fd, data)

    monkeypatch.setattr(os, "write", full)
    (tmp_path / "b.txt").write_text("keep")
    with pytest.raises(FileWriteError) as info:
        atomic_write_files([(tmp_path / "a.txt", b"ok"), (tmp_path / "b.txt", b"too long")])
    assert "No space left on device; none of the 2 files was written" in str(info.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.txt"]
    assert (tmp_path / "b.txt").read_text() == "keep"


def test_a_failed_rename_says_which_files_were_written(tmp_path, monkeypatch) -> None:
    real_replace = os.replace

    def replace(src: str, dst: str) -> None:
        if str(dst).endswith("b.txt"):
            raise OSError(errno.EIO, "Input/output error")
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(FileWriteError) as info:
        atomic_write_files([(tmp_path / "a.txt", b"1"), (tmp_path / "b.txt", b"2")])
    assert str(info.value).endswith(
        f"Input/output error; already written: {str(tmp_path / 'a.txt')!r}"
    )
    assert info.value.written == (str(tmp_path / "a.txt"),)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]


def test_output_paths_are_compared_resolved(tmp_path) -> None:
    (tmp_path / "sub").mkdir()
    design = tmp_path / "d.toml"
    design.write_text("")
    (tmp_path / "link.toml").symlink_to(design)
    for same in (tmp_path / "sub" / ".." / "d.toml", tmp_path / "link.toml"):
        with pytest.raises(DesignError) as info:
            check_output_paths([("--out", same)], [("design", design)])
        assert info.value.key == "--out" and "is the same file as design" in str(info.value)
    with pytest.raises(DesignError, match="--stl"):
        check_output_paths([("--stl", tmp_path / "a"), ("--3mf", tmp_path / "a")])
    check_output_paths([("--out", tmp_path / "e.toml"), ("--x", None)], [("design", design)])
    check_output_paths([("--out", tmp_path / "e.toml")], [("design", design), ("data", design)])


def test_notch_closing_through_turns_is_rejected() -> None:
    """A 20 mm notch on the 3 mm tube would close through 764 deg (h / r_t): rejected."""
    with pytest.raises(DesignError, match=r"763\.9 deg.*limit is 90 deg") as err:
        Design.default().with_values({"notches.width": 20.0})
    assert err.value.key == "notches.width"
    # Per-notch lists name the notch.
    with pytest.raises(DesignError) as err:
        Design.default().with_values({"notches.width": [0.25] * 11 + [3.0]})
    assert err.value.key == "notches.width[12]"
    # A stop gap sets the closure instead: the same wide notch with a small gap is fine.
    d = Design.default().with_values({"notches.width": 5.0, "notches.stop_gap": 0.2})
    assert d.notches.widths[0] == 5.0


def test_segment_closing_beyond_a_full_turn_is_rejected() -> None:
    # D1 notches close 9.55 deg each: 37 fit in 360 deg, 38 do not.
    assert Design.default().with_values({"notches.count": 37}).notches.count == 37
    with pytest.raises(DesignError, match="360 deg") as err:
        Design.default().with_values({"notches.count": 38})
    assert err.value.key == "notches.count"


def test_rest_angle_beyond_closure_is_rejected() -> None:
    closure = math.degrees(0.25 / 1.5)
    assert Design.default().with_values({"notches.rest_angle": -closure}).notches
    with pytest.raises(DesignError, match=r"closure angle 9\.549 deg") as err:
        Design.default().with_values({"notches.rest_angle": [0.0] * 11 + [closure + 0.1]})
    assert err.value.key == "notches.rest_angle[12]"


def test_limits_are_shown_exactly_when_rounding_would_hide_the_violation() -> None:
    with pytest.raises(DesignError, match=r"0\.0010000000000000002 is out of range"):
        Design.default().with_values({"model.tolerance": 0.0010000000000000002})
