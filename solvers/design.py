"""Design files: the frozen, validated description of a notched segment and its gripper.

Loads/saves TOML and JSON, applies dotted-key overrides, and rejects bad input with a
`DesignError` naming the key, the value and the limit. No mechanics, no mesh, no UI here.
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
import os
import secrets
import stat
import sys
import tomllib
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import tomli_w

STATIC_DIR = Path(__file__).resolve().parent.parent / "static"
PRESET_DIR = STATIC_DIR / "presets"
DEFAULT_PRESET = "default"
MAX_TENSION_N = 1000.0
"""N, the largest cable tension a design or a solve accepts."""
MAX_NOTCH_CLOSURE_DEG = 90.0
"""deg, the largest angle one notch may close through (width or stop gap / r_t). The rings
either side of a closed notch meet at 180 deg; 90 deg keeps the constant-curvature notch
model (model.md §5) and the meshes meaningful."""
MAX_TOTAL_CLOSURE_DEG = 360.0
"""deg, the largest total bending angle at closure: beyond one full turn the planar
segment runs into itself."""


class DesignError(ValueError):
    """A design value is missing, of the wrong type, out of range or inconsistent.

    `key` is the dotted design key (e.g. ``notches.depth``); ``str(error)`` is the one-line
    message ``"<key>: <what is wrong>"``.
    """

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        self.message = message
        super().__init__(f"{key}: {message}")


# ----------------------------------------------------------------------------------------
# Sections of the design. Field docstrings carry units; defaults come from the default
# preset file (static/presets/default.toml), never from here.
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Tube:
    outer_diameter: float
    """Outer diameter OD, mm."""
    inner_diameter: float
    """Inner diameter ID, mm."""

    @property
    def outer_radius(self) -> float:
        """r_o, mm."""
        return 0.5 * self.outer_diameter

    @property
    def inner_radius(self) -> float:
        """r_i, mm."""
        return 0.5 * self.inner_diameter


@dataclass(frozen=True)
class Material:
    youngs_modulus: float
    """E1, MPa: austenite modulus."""
    first_yield_stress: float
    """sigma_y, MPa: onset of the stress-induced martensite plateau."""
    plateau_modulus: float
    """E2, MPa: slope of the second linear domain (E2 = E1 gives a linear material)."""
    recoverable_strain: float
    """Superelastic strain limit (dimensionless)."""
    poisson_ratio: float
    """nu (dimensionless)."""

    @property
    def shear_modulus(self) -> float:
        """G = E1 / (2 (1 + nu)), MPa."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def yield_strain(self) -> float:
        """eps_y = sigma_y / E1."""
        return self.first_yield_stress / self.youngs_modulus


@dataclass(frozen=True)
class Notches:
    pattern: str
    """"bilateral" (two cuts from +-x, beams on +-y) or "unilateral" (one cut from +x)."""
    walls: str
    """"radial" (laser perpendicular to the surface) or "parallel" (fixed-direction cut)."""
    count: int
    """Number of notches N."""
    depth: float | tuple[float, ...]
    """mm; bilateral: per side from the cut side; unilateral: from the +x surface."""
    width: float | tuple[float, ...]
    """h, mm along the axis (length of the thin beams)."""
    spacing: float | tuple[float, ...]
    """u, mm uncut ring between consecutive notches (count - 1 values)."""
    base_length: float
    """mm of uncut tube before the first notch."""
    tip_length: float
    """mm of uncut tube after the last notch."""
    stop_gap: float
    """mm contact gap of a stop; 0 means a plain notch that closes at its width."""
    rest_angle: float | tuple[float, ...]
    """deg, unloaded notch angle (0 = straight initial state)."""

    @property
    def depths(self) -> tuple[float, ...]:
        """Depth of every notch, base first, mm."""
        return _expand(self.depth, self.count)

    @property
    def widths(self) -> tuple[float, ...]:
        """Width h of every notch, base first, mm."""
        return _expand(self.width, self.count)

    @property
    def spacings(self) -> tuple[float, ...]:
        """Ring length between notch j and j+1, mm (count - 1 values)."""
        return _expand(self.spacing, self.count - 1)

    @property
    def rest_angles_deg(self) -> tuple[float, ...]:
        """Unloaded angle of every notch, deg."""
        return _expand(self.rest_angle, self.count)

    @property
    def segment_length(self) -> float:
        """Straight length base + N h + (N-1) u + tip, mm."""
        return self.base_length + sum(self.widths) + sum(self.spacings) + self.tip_length

    @property
    def notch_starts(self) -> tuple[float, ...]:
        """Axial position z of the proximal face of every notch, mm from the segment base."""
        starts = []
        z = self.base_length
        widths, spacings = self.widths, self.spacings
        for j in range(self.count):
            starts.append(z)
            z += widths[j] + (spacings[j] if j < self.count - 1 else 0.0)
        return tuple(starts)


@dataclass(frozen=True)
class Cables:
    bending_tension: float
    """F_b, N at the actuator."""
    gripper_tension: float
    """F_g, N at the actuator."""
    friction: float
    """mu, Capstan coefficient of both cables on the wall."""
    bending_cable_offset: float
    """d_c, mm from the tube axis to the bending-cable centreline (on +x)."""
    cable_diameter: float
    """mm, both cables."""
    gripper_anchor_offset: float
    """e_A, mm from the segment tip (along the tip tangent) to the gripper-cable anchor."""
    gripper_actuator_distance: float
    """L_B, mm below the segment base to the centred gripper actuator."""


@dataclass(frozen=True)
class Gripper:
    length: float
    """mm from the segment tip to the jaw contact point."""
    jaw_angle: float
    """psi, deg opening of the moving jaw."""
    max_jaw_angle: float
    """deg, fully open."""
    jaw_length: float
    """L_j, mm from the pivot O to the jaw contact point."""
    lever_arm: float
    """a, mm from the pivot O to the tail pin C."""
    coupler_length: float
    """b, mm coupler B-C."""
    lever_angle: float
    """gamma0, deg between O-C and the pull-rod axis at closed jaw."""
    groove_position: float
    """L_n, mm from the pivot to the needle groove."""
    groove_half_angle: float
    """phi, deg half-angle of the V groove."""
    needle_diameters: tuple[float, ...]
    """mm, needles the groove must seat."""
    input_force: float
    """N, pull-rod force used for the gripper report."""


@dataclass(frozen=True)
class Load:
    transverse_tip_force: float
    """F_t, N along y at the jaw contact point."""
    safety_factor: float
    """Allowable stress = first_yield_stress / safety_factor."""


@dataclass(frozen=True)
class Manufacturing:
    kerf: float
    """mm, narrowest cut the laser makes."""
    min_beam_width: float
    """mm, narrowest beam (or spine) at the inner diameter."""
    laser_resolution: float
    """mm, cut dimensions are rounded to this."""
    fillet_radius: float
    """mm, corner fillet radius of the cut windows."""


@dataclass(frozen=True)
class Optimisation:
    notched_length: float
    """mm, required notched length N h + (N-1) u."""
    max_tip_deflection: float
    """mm, allowed tip deflection under the transverse load."""
    max_bending_tension: float
    """N, allowed bending-cable force to reach full closure."""
    min_spacing: float
    """mm, narrowest ring between notches."""
    max_width: float
    """mm, widest notch considered."""


@dataclass(frozen=True)
class Model:
    max_iterations: int
    """Cap of the fixed-point iteration."""
    tolerance: float
    """rad, max notch-angle change that counts as converged."""
    relaxation: float
    """Initial relaxation factor omega in (0, 1]."""


SECTIONS: dict[str, type] = {
    "tube": Tube,
    "material": Material,
    "notches": Notches,
    "cables": Cables,
    "gripper": Gripper,
    "load": Load,
    "manufacturing": Manufacturing,
    "optimisation": Optimisation,
    "model": Model,
}

# Keys whose value may be one number or a list: name -> "count" or "count-1" length.
PER_NOTCH = {"depth": 0, "width": 0, "rest_angle": 0, "spacing": -1}
LIST_KEYS = {"needle_diameters"}
STRING_KEYS = {"pattern": ("bilateral", "unilateral"), "walls": ("radial", "parallel")}
INT_KEYS = {"count", "max_iterations"}


def _expand(value: float | tuple[float, ...], n: int) -> tuple[float, ...]:
    if isinstance(value, tuple):
        return value
    return (float(value),) * n


@dataclass(frozen=True)
class Design:
    """A complete, validated design. Build with `from_dict`, `load`, `default` or `preset`."""

    name: str
    tube: Tube
    material: Material
    notches: Notches
    cables: Cables
    gripper: Gripper
    load: Load
    manufacturing: Manufacturing
    optimisation: Optimisation
    model: Model

    def __post_init__(self) -> None:
        _validate(self)

    # -- construction -------------------------------------------------------------------
    @classmethod
    def default(cls) -> Design:
        """The built-in default preset (reference design D1)."""
        return cls.preset(DEFAULT_PRESET)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Design:
        """Build from nested sections; missing keys take the default preset's values."""
        base = _default_dict()
        merged = _merge(base, data)
        return _build(merged)

    @classmethod
    def preset(cls, name: str) -> Design:
        """Load a shipped preset by name (see `preset_names`)."""
        path = PRESET_DIR / f"{name}.toml"
        if not path.is_file():
            known = ", ".join(preset_names())
            raise DesignError("preset", f"{name!r} is not a preset; known: {known}")
        if name == DEFAULT_PRESET:
            return _build(_default_dict())
        return cls.from_dict(read_design_dict(path))

    def with_values(self, values: dict[str, Any]) -> Design:
        """A copy with dotted keys replaced, e.g. ``{"notches.count": 20}``."""
        data = self.to_dict()
        for dotted, value in values.items():
            section, _, key = dotted.partition(".")
            if not key:
                if dotted != "name":
                    raise DesignError(dotted, "is not a design key (use section.key)")
                data["name"] = value
                continue
            if section not in SECTIONS:
                raise DesignError(dotted, f"unknown section {section!r}")
            data[section][key] = value
        return _build(_merge(_default_dict(), data))

    # -- output -------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Nested sections and every key of the file format (defaults included)."""
        out: dict[str, Any] = {"name": self.name}
        for section in SECTIONS:
            obj = getattr(self, section)
            out[section] = {
                f.name: list(v) if isinstance(v := getattr(obj, f.name), tuple) else v
                for f in fields(obj)
            }
        return out

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write TOML (or JSON for a .json suffix) atomically: temp file, then rename."""
        path = Path(path)
        text = (
            json.dumps(self.to_dict(), indent=2) + "\n"
            if path.suffix.lower() == ".json"
            else to_toml(self.to_dict())
        )
        atomic_write_text(path, text)

    def geometry_key(self) -> tuple[Any, ...]:
        """Hashable key of everything that changes the as-cut geometry (mesh cache key)."""
        n = self.notches
        return (
            self.tube,
            n.pattern,
            n.walls,
            n.depths,
            n.widths,
            n.spacings,
            n.base_length,
            n.tip_length,
            n.stop_gap,
            self.manufacturing.fillet_radius,
        )


class _ClassOrField:
    """`Design.load(path)` on the class; the `load` section on an instance.

    The design file has a ``[load]`` section and the API has ``Design.load(path)``; a
    non-data descriptor lets both exist (instance attributes shadow it).
    """

    def __init__(self, func: Any) -> None:
        self.func = func
        self.__doc__ = func.__doc__

    def __get__(self, obj: Any, owner: type) -> Any:
        if obj is None:
            return self.func.__get__(owner, owner)
        return obj.__dict__["load"]


def _load_file(cls: type[Design], path: str | os.PathLike[str]) -> Design:
    """Read a TOML or JSON design file (JSON when the suffix is .json)."""
    return cls.from_dict(read_design_dict(path))


Design.load = _ClassOrField(_load_file)  # type: ignore[assignment,method-assign]


def preset_names() -> list[str]:
    """Names of the shipped presets (files in static/presets)."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


# ----------------------------------------------------------------------------------------
# Files
# ----------------------------------------------------------------------------------------


MAX_DESIGN_BYTES = 1024 * 1024
"""bytes, the largest design file (or upload) read; designs are a few kB."""
MAX_NESTING = 8
"""Deepest nesting of tables/arrays a data file may have (a design needs 3)."""
MAX_INT_DIGITS = 309
"""Digits of the longest integer a data file may hold (beyond it, no float can hold it)."""
_EXCERPT = 40
"""Characters of a bad value quoted in a message."""

PathLike = str | os.PathLike[str]


class FileWriteError(DesignError):
    """A file could not be written. The message names the user's path (never a temporary
    file) and, for a multi-file write, which files were written before the failure."""

    def __init__(
        self, path: PathLike, reason: str, written: Sequence[str] = (), *, of: int = 1
    ) -> None:
        self.path = str(path)
        self.reason = reason
        self.written = tuple(written)
        if self.written:
            tail = f"; already written: {', '.join(repr(w) for w in self.written)}"
        elif of > 1:
            tail = f"; none of the {of} files was written"
        else:
            tail = ""
        super().__init__("file", f"cannot write {self.path!r}: {reason}{tail}")


def excerpt(text: str, limit: int = _EXCERPT) -> str:
    """`repr` of at most `limit` characters of `text` (with "..." when cut)."""
    return repr(text) if len(text) <= limit else repr(text[:limit]) + "..."


def read_bounded(path: PathLike, limit: int, key: str = "file") -> bytes:
    """The bytes of a user file, refusing one larger than `limit` bytes.

    Reads at most `limit` + 1 bytes, so an endless device (/dev/zero) or a huge file costs
    no more than the limit. Raises `DesignError(key, ...)` naming the path and the limit.
    """
    try:
        with open(path, "rb") as handle:
            data = handle.read(limit + 1)
    except OSError as exc:
        raise DesignError(key, f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise DesignError(key, f"{str(path)!r} is larger than the limit of {limit} bytes")
    return data


def read_design_dict(path: PathLike) -> dict[str, Any]:
    """Parse a design file into a plain dict (no validation beyond the syntax and the
    limits MAX_DESIGN_BYTES, MAX_NESTING and MAX_INT_DIGITS)."""
    raw = read_bounded(path, MAX_DESIGN_BYTES)
    suffix = Path(path).suffix.lower()
    return parse_design_text(raw, json_format=suffix == ".json", source=str(path))


def _json_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise _TooManyDigits(text)
    return int(text)


class _TooManyDigits(ValueError):
    pass


def parse_design_text(
    raw: bytes | str, *, json_format: bool, source: str = "design", key: str = "file"
) -> dict[str, Any]:
    """Parse TOML or JSON data text (a design, an upload, a stock catalogue) into a dict;
    data only, no eval. A leading UTF-8 BOM is accepted. Refuses (with `DesignError(key,
    ...)`) text over MAX_DESIGN_BYTES, nesting deeper than MAX_NESTING and integers of more
    than MAX_INT_DIGITS digits."""
    if len(raw) > MAX_DESIGN_BYTES:
        raise DesignError(key, f"{source} is larger than the limit of {MAX_DESIGN_BYTES} bytes")
    if isinstance(raw, bytes):
        try:
            raw = raw.decode("utf-8-sig")
        except UnicodeDecodeError:
            raise DesignError(key, f"{source} is not UTF-8 text") from None
    raw = raw.removeprefix("\ufeff")
    kind = "JSON" if json_format else "TOML"
    try:
        data = json.loads(raw, parse_int=_json_int) if json_format else tomllib.loads(raw)
    except _TooManyDigits as exc:
        raise DesignError(
            key,
            f"{source}: integer {excerpt(str(exc))} has more than {MAX_INT_DIGITS} digits",
        ) from None
    except RecursionError:
        raise DesignError(
            key, f"{source}: nesting is deeper than the limit of {MAX_NESTING} levels"
        ) from None
    except (json.JSONDecodeError, tomllib.TOMLDecodeError, ValueError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else "syntax error"
        raise DesignError(key, f"{source} is not valid {kind}: {first[:200]}") from None
    if not isinstance(data, dict):
        raise DesignError(key, f"{source} must hold a table of sections")
    check_data(data, source, key)
    return data


def check_data(data: dict[str, Any], source: str, key: str) -> None:
    """Refuse nesting deeper than MAX_NESTING and integers no float can hold (iterative,
    so it cannot itself recurse too deeply)."""
    stack: list[tuple[Any, str, int]] = [(data, "", 1)]
    while stack:
        value, where, depth = stack.pop()
        if isinstance(value, (dict, list)):
            if depth > MAX_NESTING:
                raise DesignError(
                    key, f"{source}: nesting is deeper than the limit of {MAX_NESTING} levels"
                )
            items = value.items() if isinstance(value, dict) else enumerate(value, start=1)
            for sub, item in items:
                name = f"{where}.{sub}" if isinstance(value, dict) else f"{where}[{sub}]"
                stack.append((item, name.lstrip("."), depth + 1))
        elif (
            isinstance(value, int)
            and not isinstance(value, bool)
            and abs(value) > sys.float_info.max
        ):
            digits = len(str(abs(value)))
            raise DesignError(
                where or key,
                f"an integer of {digits} digits is beyond the float range "
                f"(about {sys.float_info.max:.3g})",
            )


MAX_CSV_FIELD_CHARS = 256
"""characters, the longest CSV cell (numbers and short labels) a reader accepts."""


def csv_rows(
    text: str,
    *,
    key: str,
    max_rows: int,
    max_columns: int,
    max_field: int = MAX_CSV_FIELD_CHARS,
) -> list[tuple[int, list[str]]]:
    """The rows of CSV text as (1-based line number, stripped cells), header first.

    LF, CRLF and CR-only line endings all end a row; blank lines and `#` comments are
    skipped; a quoted cell may not span lines. Refuses (`DesignError(key, ...)`, before
    parsing further) more than `max_rows` rows after the header, a row of more than
    `max_columns` cells and a cell of more than `max_field` characters.
    """
    rows: list[tuple[int, list[str]]] = []
    longest = max_columns * (max_field + 3)
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    for number, raw in enumerate(lines, start=1):
        stripped = raw.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if len(rows) > max_rows:
            raise DesignError(key, f"more than {max_rows} data rows; the limit is {max_rows}")
        if stripped.count(",") >= max_columns:
            raise DesignError(
                key, f"line {number}: more than {max_columns} columns; the limit is {max_columns}"
            )
        if len(stripped) > longest:
            raise DesignError(
                key,
                f"line {number}: {len(stripped)} characters ({excerpt(stripped)}); the limit "
                f"is {longest} ({max_columns} cells of {max_field} characters)",
            )
        try:
            cells = next(csv.reader([stripped], strict=True))
        except csv.Error as exc:
            raise DesignError(key, f"line {number}: {exc}") from None
        for cell in cells:
            if len(cell) > max_field:
                raise DesignError(
                    key,
                    f"line {number}: a cell of {len(cell)} characters ({excerpt(cell)}); "
                    f"the limit is {max_field}",
                )
        rows.append((number, [c.strip() for c in cells]))
    return rows


def check_output_paths(
    outputs: Sequence[tuple[str, PathLike | None]],
    inputs: Sequence[tuple[str, PathLike | None]] = (),
) -> None:
    """Refuse an output that is the same file as an input or as another output.

    Entries are (what the user typed, e.g. "--out" or "design", path); None paths are
    skipped. Paths are compared resolved (symlinks, "..", case on case-insensitive
    systems) and, when both exist, by device and inode (hard links). Raises
    `DesignError(output key, ...)`.
    """
    seen: list[tuple[str, str, str]] = []
    for index, (name, path) in enumerate([*inputs, *outputs]):
        if path is None or str(path) == "":
            continue
        real = os.path.normcase(os.path.realpath(path))
        for other_name, other_path, other_real in seen:
            same = real == other_real
            if not same:
                with contextlib.suppress(OSError):
                    same = os.path.samefile(real, other_real)
            if same:
                if index < len(inputs):
                    break  # two inputs may be the same file
                raise DesignError(
                    name,
                    f"{str(path)!r} is the same file as {other_name} {other_path!r}; "
                    "choose another path",
                )
        seen.append((name, str(path), real))


def atomic_write_text(path: PathLike, text: str) -> None:
    """Write UTF-8 text to `path` atomically (see `atomic_write_files`)."""
    atomic_write_files([(path, text.encode("utf-8"))])


def atomic_write_bytes(path: PathLike, data: bytes) -> None:
    """Write bytes to `path` atomically (see `atomic_write_files`)."""
    atomic_write_files([(path, data)])


def atomic_write_files(jobs: Sequence[tuple[PathLike, bytes]]) -> list[str]:
    """Write every (path, bytes) job; returns the paths written, in order.

    Each file goes to a temporary file beside its target (flushed to disk), then is
    renamed over it, so no reader ever sees a half-written file. All temporary files are
    written before the first rename: a failure while writing them (full disk, read-only
    file system, missing folder, a directory in the way) writes none of the files. A
    failure of a rename itself (rare) raises `FileWriteError` naming the files already
    written. A symlink is written through: its target is replaced and the link kept. A
    replaced file keeps its mode; a new file gets 0o666 minus the umask.
    """
    staged: list[tuple[str, Path, str]] = []
    try:
        for path, data in jobs:
            try:
                staged.append((str(path), *_stage(path, data)))
            except FileWriteError as exc:
                raise FileWriteError(exc.path, exc.reason, of=len(jobs)) from None
        written: list[str] = []
        for shown, target, tmp in staged:
            try:
                os.replace(tmp, target)
            except OSError as exc:
                reason = str(exc.strerror or exc)
                raise FileWriteError(shown, reason, written, of=len(jobs)) from None
            written.append(shown)
    finally:
        for _, _, tmp in staged:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
    return written


def _stage(path: PathLike, data: bytes) -> tuple[Path, str]:
    """Write `data` to a new temporary file beside the (symlink-resolved) target of
    `path`; returns (target, temporary path)."""
    target = Path(os.path.realpath(path))
    folder = target.parent
    if not folder.is_dir():
        raise FileWriteError(path, f"the folder {str(folder)!r} does not exist")
    try:
        info = os.stat(target)
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise FileWriteError(path, str(exc.strerror or exc)) from None
    else:
        if stat.S_ISDIR(info.st_mode):
            raise FileWriteError(path, "it is a directory")
        if not stat.S_ISREG(info.st_mode):
            raise FileWriteError(path, "it is not a regular file")
        mode = stat.S_IMODE(info.st_mode)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    tmp = ""
    try:
        for _ in range(100):
            tmp = str(folder / f".{target.name}.{secrets.token_hex(4)}.tmp")
            try:
                fd = os.open(tmp, flags, 0o666)  # the kernel applies the umask
                break
            except FileExistsError:
                continue
        else:
            raise FileExistsError(17, "no free temporary name")
        try:
            if mode is not None:
                os.fchmod(fd, mode)
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view) :]
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as exc:
        with contextlib.suppress(OSError):
            if tmp:
                os.unlink(tmp)
        raise FileWriteError(path, str(exc.strerror or exc)) from None
    return target, tmp


def to_toml(data: dict[str, Any]) -> str:
    """Serialise a design dict as TOML (tomli-w: top-level scalars, then one table per
    section; floats written with repr, so `tomllib` reads back exactly the same values)."""
    return tomli_w.dumps(data)


# ----------------------------------------------------------------------------------------
# Parsing and validation
# ----------------------------------------------------------------------------------------

_DEFAULT_CACHE: dict[str, Any] = {}


def _default_dict() -> dict[str, Any]:
    if not _DEFAULT_CACHE:
        _DEFAULT_CACHE.update(read_design_dict(PRESET_DIR / f"{DEFAULT_PRESET}.toml"))
    return json.loads(json.dumps(_DEFAULT_CACHE))  # deep copy


def _merge(base: dict[str, Any], data: dict[str, Any]) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise DesignError("file", "a design must be a table of sections")
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    for key, value in data.items():
        if key == "name":
            out["name"] = value
            continue
        if key not in SECTIONS:
            known = ", ".join(["name", *SECTIONS])
            raise DesignError(str(key), f"unknown section or key; known: {known}")
        if not isinstance(value, dict):
            raise DesignError(str(key), f"must be a table of keys, got {_show(value)}")
        allowed = {f.name for f in fields(SECTIONS[key])}
        for sub, subvalue in value.items():
            if sub not in allowed:
                raise DesignError(
                    f"{key}.{sub}", f"unknown key; known keys: {', '.join(sorted(allowed))}"
                )
            out[key][sub] = subvalue
    return out


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DesignError(key, f"{_show(value)} is not a number")
    value = float(value)
    if not math.isfinite(value):
        raise DesignError(key, f"{value} is not a finite number")
    return value


def _coerce(section: str, key: str, value: Any) -> Any:
    dotted = f"{section}.{key}"
    if key in STRING_KEYS:
        if value not in STRING_KEYS[key]:
            allowed = " or ".join(repr(v) for v in STRING_KEYS[key])
            raise DesignError(dotted, f"{_show(value)} must be {allowed}")
        return value
    if key in INT_KEYS:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise DesignError(dotted, f"{_show(value)} is not a whole number")
        return value
    if key in PER_NOTCH or key in LIST_KEYS:
        if isinstance(value, (list, tuple)):
            return tuple(_number(f"{dotted}[{i + 1}]", v) for i, v in enumerate(value))
        if key in LIST_KEYS:
            return (_number(dotted, value),)
        return _number(dotted, value)
    return _number(dotted, value)


def _validate_name(name: str) -> None:
    """Reject what no file format can carry: lone surrogates (not Unicode text: UTF-8, TOML
    and XML cannot encode them) and control characters, tab and newline included, and
    U+FFFE/U+FFFF (not XML 1.0 characters: the 3MF and SVG titles would be malformed)."""
    for position, char in enumerate(name, start=1):
        code = ord(char)
        if 0xD800 <= code <= 0xDFFF:
            raise DesignError(
                "name",
                f"holds a lone surrogate U+{code:04X} at character {position}; it is not "
                "valid Unicode text",
            )
        if unicodedata.category(char) == "Cc" or code in (0xFFFE, 0xFFFF):
            raise DesignError(
                "name",
                f"holds the control character U+{code:04X} at character {position}; names "
                "may not contain control characters (one line of printable text)",
            )


def _build(data: dict[str, Any]) -> Design:
    name = data.get("name", "")
    if not isinstance(name, str):
        raise DesignError("name", f"{_show(name)} is not a string")
    if len(name) > 200:
        raise DesignError("name", f"is {len(name)} characters long; the limit is 200")
    _validate_name(name)
    parts = {}
    for section, cls in SECTIONS.items():
        values = data[section]
        kwargs = {f.name: _coerce(section, f.name, values[f.name]) for f in fields(cls)}
        parts[section] = cls(**kwargs)
    return Design(name=name, **parts)


def _shown(value: float) -> str:
    """`value` with :g, or exactly (repr) when :g would round it onto a limit."""
    short = f"{value:g}"
    return short if float(short) == value else repr(float(value))


def _require(key: str, value: float, ok: bool, limit: str) -> None:
    if not ok:
        raise DesignError(key, f"{_shown(value)} is out of range: {limit}")


def _range(
    key: str,
    value: float,
    lo: float,
    hi: float,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> None:
    lo_ok = value > lo if lo_open else value >= lo
    hi_ok = value < hi if hi_open else value <= hi
    if not (lo_ok and hi_ok):
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        raise DesignError(
            key,
            f"{_shown(value)} is out of range: must be in {left}{lo:g}, {hi:g}{right}{unit}",
        )


def _validate_lists(n: Notches) -> None:
    for key, offset in PER_NOTCH.items():
        value = getattr(n, key)
        if isinstance(value, tuple):
            want = n.count + offset
            if len(value) != want:
                what = "count" if offset == 0 else "count - 1"
                raise DesignError(
                    f"notches.{key}",
                    f"list has {len(value)} values; it needs {want} (one per notch: {what} = {want})",
                )


def _per_notch_key(n: Notches, key: str, j: int) -> str:
    """Dotted key of notch j (0-based): ``notches.key`` for one value, ``notches.key[j+1]``
    for a per-notch list."""
    return f"notches.{key}[{j + 1}]" if isinstance(getattr(n, key), tuple) else f"notches.{key}"


def _validate_depths(n: Notches, r_o: float, r_i: float, min_beam_width: float) -> None:
    """Depths against the cut's range (solvers/sections.py `depth_range`, model.md §2.4)."""
    from notchtube.solvers.sections import beam_width_at_id, depth_range

    lowest, deepest = depth_range(r_o, r_i, n.pattern, n.walls, min_beam_width)
    member = "beam" if n.pattern == "bilateral" else "spine"
    for j, depth in enumerate(n.depths):
        key = _per_notch_key(n, "depth", j)
        if n.pattern == "bilateral":
            _require(key, depth, 0.0 < depth < r_o, f"must be > 0 and < outer radius {r_o:g} mm")
        else:
            _require(
                key,
                depth,
                r_o - r_i < depth < 2.0 * r_o,
                f"must be > wall {r_o - r_i:g} mm (the cut must open the bore) and < OD "
                f"{2.0 * r_o:g} mm",
            )
        if depth > deepest:
            width = beam_width_at_id(r_o, r_i, depth, n.pattern, n.walls)
            limit = (
                f"the deepest cut that leaves one is {deepest:.4g} mm"
                if deepest > lowest
                else f"no {n.walls}-wall {n.pattern} depth leaves one in this tube"
            )
            raise DesignError(
                key,
                f"{depth:g} leaves a {width:.4g} mm {member} at the ID; the limit is "
                f"manufacturing.min_beam_width {min_beam_width:g} mm ({limit})",
            )


def _validate_closure(n: Notches, r_o: float, r_i: float) -> None:
    """Closure angle of every notch (<= `MAX_NOTCH_CLOSURE_DEG`), of the segment (<=
    `MAX_TOTAL_CLOSURE_DEG`) and rest angles within closure (model.md §4)."""
    from notchtube.solvers.sections import contact_radius, notch_closure_angle

    total = 0.0
    gap_key = "notches.stop_gap" if n.stop_gap > 0.0 else None
    for j, (depth, width, rest) in enumerate(
        zip(n.depths, n.widths, n.rest_angles_deg, strict=True)
    ):
        r_t = contact_radius(r_o, r_i, depth, n.pattern, n.walls)
        closure = math.degrees(notch_closure_angle(width, n.stop_gap, r_t))
        total += closure
        if closure > MAX_NOTCH_CLOSURE_DEG:
            key = gap_key or _per_notch_key(n, "width", j)
            what = f"stop gap {n.stop_gap:g}" if gap_key else f"width {width:g}"
            raise DesignError(
                key,
                f"{what} mm closes notch {j + 1} through {closure:.4g} deg (gap / r_t, r_t = "
                f"{r_t:.4g} mm); the limit is {MAX_NOTCH_CLOSURE_DEG:g} deg per notch "
                "(use a narrower notch or a stop gap)",
            )
        if abs(rest) > closure * (1.0 + 1e-12):
            raise DesignError(
                _per_notch_key(n, "rest_angle", j),
                f"{rest:g} deg is beyond notch {j + 1}'s closure angle {closure:.4g} deg (the "
                f"notch would start closed); must be within ±{closure:.4g} deg",
            )
    if total > MAX_TOTAL_CLOSURE_DEG:
        raise DesignError(
            "notches.count",
            f"{n.count} notches close through {total:.4g} deg in total; the limit is "
            f"{MAX_TOTAL_CLOSURE_DEG:g} deg (beyond one full turn the segment runs into "
            "itself): use fewer or narrower notches, or a stop gap",
        )


def _validate(d: Design) -> None:
    t, m, n, c, g, ld, mf, op, md = (
        d.tube,
        d.material,
        d.notches,
        d.cables,
        d.gripper,
        d.load,
        d.manufacturing,
        d.optimisation,
        d.model,
    )
    _range("tube.outer_diameter", t.outer_diameter, 0.0, 50.0, lo_open=True, unit=" mm")
    _require(
        "tube.inner_diameter",
        t.inner_diameter,
        0.0 < t.inner_diameter < t.outer_diameter,
        f"must be > 0 and < outer_diameter {t.outer_diameter:g} mm",
    )

    _range("material.youngs_modulus", m.youngs_modulus, 1000.0, 1.0e6, unit=" MPa")
    _range(
        "material.first_yield_stress", m.first_yield_stress, 0.0, 1.0e7, lo_open=True, unit=" MPa"
    )
    _require(
        "material.plateau_modulus",
        m.plateau_modulus,
        0.0 <= m.plateau_modulus <= m.youngs_modulus,
        f"must be in [0, youngs_modulus {m.youngs_modulus:g}] MPa",
    )
    _range("material.recoverable_strain", m.recoverable_strain, 0.0, 0.2, lo_open=True)
    _range("material.poisson_ratio", m.poisson_ratio, 0.0, 0.5, hi_open=True)

    for key, value in (
        ("manufacturing.kerf", mf.kerf),
        ("manufacturing.min_beam_width", mf.min_beam_width),
        ("manufacturing.laser_resolution", mf.laser_resolution),
    ):
        _range(key, value, 0.0, 1.0, lo_open=True, unit=" mm")
    _range("manufacturing.fillet_radius", mf.fillet_radius, 0.0, 1.0, unit=" mm")

    _range("notches.count", n.count, 1, 200)
    _validate_lists(n)
    r_o, r_i = t.outer_radius, t.inner_radius
    _validate_depths(n, r_o, r_i, mf.min_beam_width)
    for j, width in enumerate(n.widths):
        key = "notches.width" if not isinstance(n.width, tuple) else f"notches.width[{j + 1}]"
        _require(
            key,
            width,
            mf.kerf < width <= 20.0,
            f"must be > manufacturing.kerf {mf.kerf:g} mm and <= 20 mm",
        )
    for j, spacing in enumerate(n.spacings):
        key = "notches.spacing" if not isinstance(n.spacing, tuple) else f"notches.spacing[{j + 1}]"
        _require(
            key,
            spacing,
            0.0 < spacing <= 50.0,
            "must be > 0 mm (notches may not overlap) and <= 50 mm",
        )
    _range("notches.base_length", n.base_length, 0.0, 200.0, lo_open=True, unit=" mm")
    _range("notches.tip_length", n.tip_length, 0.0, 200.0, lo_open=True, unit=" mm")
    _require(
        "notches.stop_gap",
        n.stop_gap,
        0.0 <= n.stop_gap <= min(n.widths),
        f"must be 0 (plain notch) or in (0, narrowest width {min(n.widths):g}] mm",
    )
    for j, rest in enumerate(n.rest_angles_deg):
        key = (
            "notches.rest_angle"
            if not isinstance(n.rest_angle, tuple)
            else f"notches.rest_angle[{j + 1}]"
        )
        _range(key, rest, -45.0, 45.0, unit=" deg")
    _validate_closure(n, r_o, r_i)

    _range("cables.bending_tension", c.bending_tension, 0.0, MAX_TENSION_N, unit=" N")
    _range("cables.gripper_tension", c.gripper_tension, 0.0, MAX_TENSION_N, unit=" N")
    _range("cables.friction", c.friction, 0.0, 2.0)
    _require(
        "cables.cable_diameter",
        c.cable_diameter,
        0.0 < c.cable_diameter < r_i,
        f"must be > 0 and < inner radius {r_i:g} mm",
    )
    limit = r_i - 0.5 * c.cable_diameter
    _require(
        "cables.bending_cable_offset",
        c.bending_cable_offset,
        0.0 <= c.bending_cable_offset <= limit + 1e-12,
        f"must be in [0, {limit:g}] mm (inner radius minus cable radius)",
    )
    _range("cables.gripper_anchor_offset", c.gripper_anchor_offset, 0.0, 100.0, unit=" mm")
    _range(
        "cables.gripper_actuator_distance",
        c.gripper_actuator_distance,
        0.0,
        2000.0,
        lo_open=True,
        unit=" mm",
    )

    _range("gripper.length", g.length, 0.0, 100.0, lo_open=True, unit=" mm")
    _range("gripper.max_jaw_angle", g.max_jaw_angle, 0.0, 120.0, lo_open=True, unit=" deg")
    _require(
        "gripper.jaw_angle",
        g.jaw_angle,
        0.0 <= g.jaw_angle <= g.max_jaw_angle,
        f"must be in [0, max_jaw_angle {g.max_jaw_angle:g}] deg",
    )
    _require(
        "gripper.jaw_length",
        g.jaw_length,
        0.0 < g.jaw_length <= g.length,
        f"must be > 0 and <= gripper.length {g.length:g} mm",
    )
    _range("gripper.lever_arm", g.lever_arm, 0.0, 20.0, lo_open=True, unit=" mm")
    _range("gripper.coupler_length", g.coupler_length, 0.0, 20.0, lo_open=True, unit=" mm")
    _range(
        "gripper.lever_angle", g.lever_angle, 0.0, 180.0, lo_open=True, hi_open=True, unit=" deg"
    )
    top = g.lever_angle + g.max_jaw_angle
    _require(
        "gripper.max_jaw_angle",
        g.max_jaw_angle,
        top < 180.0,
        f"lever_angle + max_jaw_angle = {top:g} deg must stay below 180 deg",
    )
    # Loop closure a sin(gamma) = b sin(beta) needs a sin(gamma) < b over the jaw range.
    gam = [math.radians(g.lever_angle), math.radians(top)]
    if g.lever_angle < 90.0 < top:
        gam.append(math.pi / 2)
    reach = g.lever_arm * max(math.sin(x) for x in gam)
    _require(
        "gripper.coupler_length",
        g.coupler_length,
        g.coupler_length > reach,
        f"must exceed lever_arm * sin(gamma) = {reach:.4g} mm over the jaw range "
        "(otherwise the linkage locks)",
    )
    _require(
        "gripper.groove_position",
        g.groove_position,
        0.0 < g.groove_position <= g.jaw_length,
        f"must be > 0 and <= jaw_length {g.jaw_length:g} mm",
    )
    _range("gripper.groove_half_angle", g.groove_half_angle, 5.0, 85.0, unit=" deg")
    if not 1 <= len(g.needle_diameters) <= 10:
        raise DesignError(
            "gripper.needle_diameters", f"has {len(g.needle_diameters)} values; 1 to 10 allowed"
        )
    for j, dia in enumerate(g.needle_diameters):
        _range(f"gripper.needle_diameters[{j + 1}]", dia, 0.0, 5.0, lo_open=True, unit=" mm")
    _range("gripper.input_force", g.input_force, 0.0, 1000.0, unit=" N")
    from notchtube.solvers.gripper import check_gripper

    check_gripper(g, r_o)  # the gripper report's own checks: one copy (solvers/gripper.py)

    _range("load.transverse_tip_force", ld.transverse_tip_force, 0.0, 100.0, unit=" N")
    _range("load.safety_factor", ld.safety_factor, 1.0, 20.0)

    _range("optimisation.notched_length", op.notched_length, 0.0, 500.0, lo_open=True, unit=" mm")
    _range(
        "optimisation.max_tip_deflection",
        op.max_tip_deflection,
        0.0,
        100.0,
        lo_open=True,
        unit=" mm",
    )
    _range(
        "optimisation.max_bending_tension",
        op.max_bending_tension,
        0.0,
        1000.0,
        lo_open=True,
        unit=" N",
    )
    _range("optimisation.min_spacing", op.min_spacing, 0.0, 50.0, lo_open=True, unit=" mm")
    _range("optimisation.max_width", op.max_width, 0.0, 20.0, lo_open=True, unit=" mm")

    _range("model.max_iterations", md.max_iterations, 1, 100000)
    _range("model.tolerance", md.tolerance, 0.0, 1e-3, lo_open=True, unit=" rad")
    _range("model.relaxation", md.relaxation, 0.0, 1.0, lo_open=True)
