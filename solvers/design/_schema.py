"""The frozen design dataclasses, one per design-file table, with each key's `Limit`.

Defaults come from the default preset file (static/presets/default.toml), never from
here. Every field carries its unit, valid range, slider hints and help (`_limits.key`).
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from notchtube.solvers.design._limits import key

STATIC_DIR = Path(__file__).resolve().parent.parent.parent / "static"
PRESET_DIR = STATIC_DIR / "presets"
DEFAULT_PRESET = "default"
MAX_TENSION_N = 1000.0
"""N, the largest cable tension a design or a solve accepts."""
MAX_NOTCH_CLOSURE_DEG = 90.0
"""deg, the largest angle one notch may close through (width or stop gap / r_t). The rings
either side of a closed notch meet at 180 deg; 90 deg keeps the constant-curvature notch
model (docs/model.md §5) and the meshes meaningful."""
MAX_TOTAL_CLOSURE_DEG = 360.0
"""deg, the largest total bending angle at closure: beyond one full turn the planar
segment runs into itself."""
CLOSURE_SLACK = 1.0 - 1e-12
"""Factor keeping a slider's computed closure bound strictly inside the limit."""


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
# Design-dependent bounds (the callables of the key table)
# ----------------------------------------------------------------------------------------


def _depth_bounds(d: Design) -> tuple[float, float]:
    """The open interval a depth must lie in before the minimum-beam rule (docs/model.md §2.4)."""
    r_o, r_i = d.tube.outer_radius, d.tube.inner_radius
    if d.notches.pattern == "bilateral":
        return 0.0, r_o
    return r_o - r_i, 2.0 * r_o


def _depth_rule(d: Design) -> str:
    r_o, r_i = d.tube.outer_radius, d.tube.inner_radius
    if d.notches.pattern == "bilateral":
        return f"must be > 0 and < outer radius {r_o:g} mm"
    return f"must be > wall {r_o - r_i:g} mm (the cut must open the bore) and < OD {2.0 * r_o:g} mm"


def _depth_reach(d: Design) -> tuple[float, float]:
    """Depths up to the minimum-beam limit (solvers/sections.py `depth_range`)."""
    from notchtube.solvers.sections import depth_range

    t, n = d.tube, d.notches
    deepest = depth_range(
        t.outer_radius, t.inner_radius, n.pattern, n.walls, d.manufacturing.min_beam_width
    )[1]
    return -math.inf, deepest


def _closure_per_width(d: Design) -> list[float]:
    """1 / r_t of every notch (rad of closure per mm of plain-notch width)."""
    from notchtube.solvers.sections import contact_radius

    t, n = d.tube, d.notches
    return [
        1.0 / contact_radius(t.outer_radius, t.inner_radius, depth, n.pattern, n.walls)
        for depth in n.depths
    ]


def _width_reach(d: Design) -> tuple[float, float]:
    """One width for every notch that keeps the closure limits (plain notches: each notch
    closes through h / r_t <= 90 deg, all of them through <= 360 deg) and the stop gap."""
    n = d.notches
    if n.stop_gap > 0.0:
        return n.stop_gap, math.inf
    per = _closure_per_width(d)
    one = math.radians(MAX_NOTCH_CLOSURE_DEG) / max(per)
    total = math.radians(MAX_TOTAL_CLOSURE_DEG) / sum(per)
    return -math.inf, min(one, total) * CLOSURE_SLACK


def _count_reach(d: Design) -> tuple[float, float]:
    """Notch counts whose total closure stays within `MAX_TOTAL_CLOSURE_DEG` (the design's
    notches repeated)."""
    from notchtube.solvers.sections import contact_radius

    t, n = d.tube, d.notches
    r_t = contact_radius(t.outer_radius, t.inner_radius, n.depths[0], n.pattern, n.walls)
    gap = n.stop_gap if n.stop_gap > 0.0 else max(n.widths)
    return 1.0, math.floor(MAX_TOTAL_CLOSURE_DEG / math.degrees(gap / r_t) * CLOSURE_SLACK)


def _cable_offset_limit(d: Design) -> float:
    """mm, inner radius minus cable radius."""
    return d.tube.inner_radius - 0.5 * d.cables.cable_diameter


# ----------------------------------------------------------------------------------------
# Tables of the design file
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Tube:
    outer_diameter: float = key(
        unit="mm",
        help="Outer diameter OD",
        lo=0.0,
        hi=50.0,
        lo_open=True,
        reach=lambda d: (d.tube.inner_diameter + 0.01, math.inf),  # ID < OD, from OD's side
        typical=(0.5, 10.0),
        step=0.01,
    )
    inner_diameter: float = key(
        unit="mm",
        help="Inner diameter ID",
        lo=0.0,
        hi=lambda d: d.tube.outer_diameter,
        lo_open=True,
        hi_open=True,
        doc="(0, tube.outer_diameter)",
        rule=lambda d: f"must be > 0 and < outer_diameter {d.tube.outer_diameter:g} mm",
        typical=(0.2, 9.8),
        step=0.01,
    )

    @property
    def outer_radius(self) -> float:
        """r_o, mm."""
        return 0.5 * self.outer_diameter

    @property
    def inner_radius(self) -> float:
        """r_i, mm."""
        return 0.5 * self.inner_diameter

    @property
    def second_moment(self) -> float:
        """I of the uncut tube, mm^4 (solvers/sections.py `tube_second_moment`)."""
        from notchtube.solvers.sections import tube_second_moment

        return tube_second_moment(self.outer_radius, self.inner_radius)


@dataclass(frozen=True)
class Material:
    youngs_modulus: float = key(
        unit="MPa",
        name="Young's modulus E1",
        help="E1, austenite (first-domain) modulus",
        lo=1000.0,
        hi=1.0e6,
        typical=(10000.0, 100000.0),
        step=500.0,
    )
    first_yield_stress: float = key(
        unit="MPa",
        name="First yield stress",
        help="σ_y, onset of the stress-induced martensite plateau",
        lo=0.0,
        hi=1.0e7,
        lo_open=True,
        typical=(100.0, 1200.0),
        step=5.0,
    )
    plateau_modulus: float = key(
        unit="MPa",
        name="Plateau modulus E2",
        help="E2, slope of the second linear domain (E2 = E1: linear material)",
        lo=0.0,
        hi=lambda d: d.material.youngs_modulus,
        doc="[0, material.youngs_modulus]",
        rule=lambda d: f"must be in [0, youngs_modulus {d.material.youngs_modulus:g}] MPa",
        typical=(0.0, 20000.0),
        step=100.0,
    )
    recoverable_strain: float = key(
        help="Superelastic strain limit",
        lo=0.0,
        hi=0.2,
        lo_open=True,
        typical=(0.01, 0.1),
        step=0.001,
    )
    poisson_ratio: float = key(
        help="ν", lo=0.0, hi=0.5, hi_open=True, typical=(0.2, 0.49), step=0.01
    )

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
    pattern: str = key(
        help="bilateral: two cuts from ±x, beams on ±y; unilateral: one cut from +x",
        choices=("bilateral", "unilateral"),
    )
    walls: str = key(
        help="radial: laser perpendicular to the surface; parallel: fixed-direction cut",
        choices=("radial", "parallel"),
    )
    count: int = key(
        help="Number of notches N",
        lo=1,
        hi=200,
        integer=True,
        reach=_count_reach,
        typical=(1.0, 60.0),
        step=1.0,
    )
    depth: float | tuple[float, ...] = key(
        unit="mm",
        help="Bilateral: per side from the cut side; unilateral: from the +x "
        "surface across the diameter",
        lo=lambda d: _depth_bounds(d)[0],
        hi=lambda d: _depth_bounds(d)[1],
        lo_open=True,
        hi_open=True,
        rule=_depth_rule,
        doc="bilateral (0, r_o), unilateral (r_o − r_i, 2 r_o); leaves "
        "manufacturing.min_beam_width at the ID",
        reach=_depth_reach,
        typical=(0.05, math.inf),
        step=0.0001,
        per_notch=0,
    )
    width: float | tuple[float, ...] = key(
        unit="mm",
        help="h, along the axis (length of the thin beams)",
        lo=lambda d: d.manufacturing.kerf,
        hi=20.0,
        lo_open=True,
        rule=lambda d: f"must be > manufacturing.kerf {d.manufacturing.kerf:g} mm and <= 20 mm",
        doc="(manufacturing.kerf, 20]; closes through ≤ 90° per notch, ≤ 360° in total",
        reach=_width_reach,
        typical=(0.03, 2.0),
        step=0.005,
        per_notch=0,
    )
    spacing: float | tuple[float, ...] = key(
        unit="mm",
        help="u, uncut ring between consecutive notches",
        lo=0.0,
        hi=50.0,
        lo_open=True,
        rule=lambda d: "must be > 0 mm (notches may not overlap) and <= 50 mm",
        typical=(0.05, 3.0),
        step=0.005,
        per_notch=-1,
    )
    base_length: float = key(
        unit="mm",
        help="Uncut tube before the first notch",
        lo=0.0,
        hi=200.0,
        lo_open=True,
        typical=(0.1, 20.0),
        step=0.1,
    )
    tip_length: float = key(
        unit="mm",
        help="Uncut tube after the last notch",
        lo=0.0,
        hi=200.0,
        lo_open=True,
        typical=(0.1, 20.0),
        step=0.1,
    )
    stop_gap: float = key(
        unit="mm",
        help="Contact gap of a stop; 0 = plain notch closing at its width",
        lo=0.0,
        hi=lambda d: min(d.notches.widths),
        doc="0, or (manufacturing.kerf, narrowest notches.width]; a tooth h − s is 0 or "
        "≥ manufacturing.laser_resolution",
        rule=lambda d: (
            f"must be 0 (plain notch) or in (0, narrowest width {min(d.notches.widths):g}] mm"
        ),
        step=0.005,
    )
    stop_width: float = key(
        unit="mm",
        help="Width of the stop tooth along the outer circumference (with a stop gap)",
        lo=0.0,
        hi=20.0,
        lo_open=True,
        doc="(0, 20]; with a stop gap ≥ manufacturing.min_beam_width, leaving slots wider than "
        "manufacturing.kerf beside it",
        typical=(0.05, 3.0),
        step=0.005,
    )
    rest_angle: float | tuple[float, ...] = key(
        unit="deg",
        name="Rest angle",
        help="Unloaded notch angle (0 = straight initial state; calibratable)",
        lo=-45.0,
        hi=45.0,
        doc="[-45, 45] and within the notch's closure angle",
        step=0.1,
        per_notch=0,
    )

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
    bending_tension: float = key(
        unit="N",
        help="F_b at the actuator",
        lo=0.0,
        hi=MAX_TENSION_N,
        typical=(0.0, 20.0),
        step=0.05,
    )
    gripper_tension: float = key(
        unit="N",
        help="F_g at the actuator",
        lo=0.0,
        hi=MAX_TENSION_N,
        typical=(0.0, 20.0),
        step=0.05,
    )
    friction: float = key(
        name="Friction coefficient μ",
        help="μ, Capstan coefficient of both cables on the wall",
        lo=0.0,
        hi=2.0,
        typical=(0.0, 1.0),
        step=0.01,
    )
    bending_cable_offset: float = key(
        unit="mm",
        help="d_c, tube axis to the bending-cable centreline (on +x)",
        lo=0.0,
        hi=_cable_offset_limit,
        slack=1e-12,
        doc="[0, tube inner radius − cable radius]",
        rule=lambda d: (
            f"must be in [0, {_cable_offset_limit(d):g}] mm (inner radius minus cable radius)"
        ),
        typical=(0.0, 5.0),
        step=0.01,
    )
    cable_diameter: float = key(
        unit="mm",
        help="Both cables",
        lo=0.0,
        hi=lambda d: d.tube.inner_radius,
        lo_open=True,
        hi_open=True,
        doc="(0, tube inner radius)",
        rule=lambda d: f"must be > 0 and < inner radius {d.tube.inner_radius:g} mm",
        # d_c <= r_i - cable radius, from the cable's side
        reach=lambda d: (-math.inf, 2.0 * (d.tube.inner_radius - d.cables.bending_cable_offset)),
        typical=(0.05, 1.0),
        step=0.01,
    )
    gripper_anchor_offset: float = key(
        unit="mm",
        help="e_A, gripper-cable anchor on the axis beyond the segment tip",
        lo=0.0,
        hi=100.0,
        step=0.1,
    )
    gripper_actuator_distance: float = key(
        unit="mm",
        help="L_B, centred gripper actuator on the axis below the base",
        lo=0.0,
        hi=2000.0,
        lo_open=True,
        step=1.0,
    )


@dataclass(frozen=True)
class Gripper:
    length: float = key(
        unit="mm",
        help="Segment tip to the jaw contact point",
        lo=0.0,
        hi=100.0,
        lo_open=True,
        step=0.1,
    )
    jaw_angle: float = key(
        unit="deg",
        help="ψ, opening of the moving jaw",
        lo=0.0,
        hi=lambda d: d.gripper.max_jaw_angle,
        doc="[0, gripper.max_jaw_angle]",
        rule=lambda d: f"must be in [0, max_jaw_angle {d.gripper.max_jaw_angle:g}] deg",
        typical=(0.0, 60.0),
        step=0.5,
    )
    max_jaw_angle: float = key(
        unit="deg",
        help="Fully open jaw",
        lo=0.0,
        hi=120.0,
        lo_open=True,
        doc="(0, 120], lever_angle + max_jaw_angle < 180",
        step=0.5,
    )
    jaw_length: float = key(
        unit="mm",
        help="L_j, pivot O to the jaw contact point",
        lo=0.0,
        hi=lambda d: d.gripper.length,
        lo_open=True,
        doc="(0, gripper.length]",
        rule=lambda d: f"must be > 0 and <= gripper.length {d.gripper.length:g} mm",
        step=0.05,
    )
    lever_arm: float = key(
        unit="mm",
        help="a, pivot O to the tail pin C",
        lo=0.0,
        hi=20.0,
        lo_open=True,
        step=0.05,
    )
    coupler_length: float = key(
        unit="mm",
        help="b, coupler B–C",
        lo=0.0,
        hi=20.0,
        lo_open=True,
        doc="(0, 20], > lever_arm · sin γ over the jaw range",
        step=0.05,
    )
    lever_angle: float = key(
        unit="deg",
        help="γ0, between O–C and the pull-rod axis at closed jaw",
        lo=0.0,
        hi=180.0,
        lo_open=True,
        hi_open=True,
        step=0.5,
    )
    groove_position: float = key(
        unit="mm",
        help="L_n, pivot O to the needle groove",
        lo=0.0,
        hi=lambda d: d.gripper.jaw_length,
        lo_open=True,
        doc="(0, gripper.jaw_length]",
        rule=lambda d: f"must be > 0 and <= jaw_length {d.gripper.jaw_length:g} mm",
        step=0.05,
    )
    groove_half_angle: float = key(
        unit="deg", help="φ, half-angle of the V groove", lo=5.0, hi=85.0, step=0.5
    )
    needle_diameters: tuple[float, ...] = key(
        unit="mm",
        help="Needles the groove must seat (1 to 10)",
        lo=0.0,
        hi=5.0,
        lo_open=True,
        listed=True,
        doc="1 to 10 values in (0, 5]",
    )
    input_force: float = key(
        unit="N",
        help="Pull-rod force of the gripper report",
        lo=0.0,
        hi=1000.0,
        typical=(0.0, 50.0),
        step=0.1,
    )


@dataclass(frozen=True)
class Load:
    transverse_tip_force: float = key(
        unit="N",
        help="F_t, along y at the jaw contact point",
        lo=0.0,
        hi=100.0,
        typical=(0.0, 10.0),
        step=0.05,
    )
    safety_factor: float = key(
        help="Allowable stress = first_yield_stress / safety_factor",
        lo=1.0,
        hi=20.0,
        typical=(1.0, 5.0),
        step=0.05,
    )


@dataclass(frozen=True)
class Manufacturing:
    kerf: float = key(
        unit="mm",
        help="Narrowest cut the laser makes",
        lo=0.0,
        hi=1.0,
        lo_open=True,
        step=0.005,
    )
    min_beam_width: float = key(
        unit="mm",
        help="Narrowest beam (or spine) at the inner diameter",
        lo=0.0,
        hi=1.0,
        lo_open=True,
        step=0.005,
    )
    laser_resolution: float = key(
        unit="mm",
        help="Cut dimensions are rounded to this",
        lo=0.0,
        hi=1.0,
        lo_open=True,
        step=0.001,
    )
    fillet_radius: float = key(
        unit="mm",
        help="Corner fillet radius of the cut windows",
        lo=0.0,
        hi=1.0,
        step=0.005,
    )


@dataclass(frozen=True)
class Optimisation:
    notched_length: float = key(
        unit="mm",
        help="Required notched length N h + (N − 1) u",
        lo=0.0,
        hi=500.0,
        lo_open=True,
        step=0.05,
    )
    max_tip_deflection: float = key(
        unit="mm",
        help="Allowed tip deflection under the transverse load",
        lo=0.0,
        hi=100.0,
        lo_open=True,
        step=0.01,
    )
    max_bending_tension: float = key(
        unit="N",
        help="Allowed bending-cable force to reach full closure",
        lo=0.0,
        hi=1000.0,
        lo_open=True,
        step=0.5,
    )
    min_spacing: float = key(
        unit="mm",
        help="Narrowest ring between notches",
        lo=0.0,
        hi=50.0,
        lo_open=True,
        step=0.005,
    )
    max_width: float = key(
        unit="mm", help="Widest notch considered", lo=0.0, hi=20.0, lo_open=True, step=0.005
    )


@dataclass(frozen=True)
class Model:
    max_iterations: int = key(
        help="Cap of the fixed-point iteration", lo=1, hi=100000, integer=True, step=1.0
    )
    tolerance: float = key(
        unit="rad",
        help="Largest notch-angle change that counts as converged",
        lo=0.0,
        hi=1e-3,
        lo_open=True,
        step=1e-10,
    )
    relaxation: float = key(
        help="Initial relaxation factor ω of the fixed point",
        lo=0.0,
        hi=1.0,
        lo_open=True,
        step=0.05,
    )
    correction: str = key(
        help="fea: the analytic model corrected by the FE notch-cell campaign "
        "(static/corrections.json, model.md §13); none: the paper's uncorrected model",
        choices=("fea", "none"),
    )


TABLES: dict[str, type] = {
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
"""The tables of the design file ([tube], [notches], ...) and their dataclasses."""
SECTIONS = TABLES
"""Old name of `TABLES` (kept for importers)."""


def _kinds(what: str) -> Any:
    limits = {f.name: f.metadata["limit"] for cls in TABLES.values() for f in fields(cls)}
    if what == "per_notch":
        return {k: v.per_notch for k, v in limits.items() if v.per_notch is not None}
    if what == "listed":
        return {k for k, v in limits.items() if v.listed}
    if what == "choices":
        return {k: v.choices for k, v in limits.items() if v.choices}
    return {k for k, v in limits.items() if v.integer}


# Key kinds by the last part of the dotted key, derived from the table.
PER_NOTCH: dict[str, int] = dict(sorted(_kinds("per_notch").items(), key=lambda kv: -kv[1]))
"""Keys whose value may be one number or a list: name -> list length offset from count."""
LIST_KEYS: set[str] = _kinds("listed")
STRING_KEYS: dict[str, tuple[str, ...]] = _kinds("choices")
INT_KEYS: set[str] = _kinds("integer")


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
        from notchtube.solvers.design._validate import validate

        validate(self)

    # -- construction -------------------------------------------------------------------
    @classmethod
    def default(cls) -> Design:
        """The built-in default preset (reference design D1)."""
        return cls.preset(DEFAULT_PRESET)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Design:
        """Build from nested tables; missing keys take the default preset's values."""
        from notchtube.solvers.design._parse import build, default_dict, merge

        return build(merge(default_dict(), data))

    @classmethod
    def preset(cls, name: str) -> Design:
        """Load a shipped preset by name (see `preset_names`)."""
        from notchtube.solvers.design._files import read_design_dict
        from notchtube.solvers.design._parse import build, default_dict

        path = PRESET_DIR / f"{name}.toml"
        if not path.is_file():
            known = ", ".join(preset_names())
            raise DesignError("preset", f"{name!r} is not a preset; known: {known}")
        if name == DEFAULT_PRESET:
            return build(default_dict())
        return cls.from_dict(read_design_dict(path))

    def with_values(self, values: dict[str, Any]) -> Design:
        """A copy with dotted keys replaced, e.g. ``{"notches.count": 20}``."""
        from notchtube.solvers.design._parse import build, default_dict, merge

        data = self.to_dict()
        for dotted, value in values.items():
            table, _, key = dotted.partition(".")
            if not key:
                if dotted != "name":
                    raise DesignError(dotted, "is not a design key (use table.key)")
                data["name"] = value
                continue
            if table not in TABLES:
                raise DesignError(dotted, f"unknown table {table!r}")
            data[table][key] = value
        return build(merge(default_dict(), data))

    # -- output -------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Nested tables and every key of the file format (defaults included)."""
        out: dict[str, Any] = {"name": self.name}
        for table in TABLES:
            obj = getattr(self, table)
            out[table] = {
                f.name: list(v) if isinstance(v := getattr(obj, f.name), tuple) else v
                for f in fields(obj)
            }
        return out

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write TOML (or JSON for a .json suffix) atomically: temp file, then rename."""
        import json

        from notchtube.solvers.design._files import atomic_write_text, to_toml

        path = Path(path)
        text = (
            json.dumps(self.to_dict(), indent=2) + "\n"
            if path.suffix.lower() == ".json"
            else to_toml(self.to_dict())
        )
        atomic_write_text(path, text)

    @property
    def allowable_stress(self) -> float:
        """MPa, first_yield_stress / safety_factor: the stress at utilisation 1."""
        return self.material.first_yield_stress / self.load.safety_factor

    def mechanics_key(self) -> tuple[Any, ...]:
        """Hashable key of the design without its cable tensions (and name): what the
        segment model (solvers/bending.py), the stress segment (solvers/stress) and any
        per-pose result depend on. Designs that differ only in bending/gripper tension
        share it."""
        cables = dataclasses.replace(self.cables, bending_tension=0.0, gripper_tension=0.0)
        return (
            self.tube,
            self.material,
            self.notches,
            cables,
            self.gripper,
            self.load,
            self.manufacturing,
            self.optimisation,
            self.model,
        )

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
            n.stop_width,
            self.manufacturing.fillet_radius,
        )


class _ClassOrField:
    """`Design.load(path)` on the class; the `load` table on an instance.

    The design file has a ``[load]`` table and the API has ``Design.load(path)``; a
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
    from notchtube.solvers.design._files import read_design_dict

    return cls.from_dict(read_design_dict(path))


Design.load = _ClassOrField(_load_file)  # type: ignore[assignment]


def preset_names() -> list[str]:
    """Names of the shipped presets (files in static/presets)."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))
