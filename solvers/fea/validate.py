"""Validation of the live (FEA-corrected) model against the FEA on held-out designs
(`notchtube validate`, issue 13): designs drawn at random inside the corrections'
validated domain, each verified with `verify`, and the FE / model ratios of notch
rotation, twist and governing corner stress summarised per quantity.

A drawn design is bilateral radial (the family the corrections cover) on a tube of
outer diameter 1-4 mm, with the four table groups drawn uniformly (wall t/r_o, beam
half-angle α) or log-uniformly (h/r_o, u/r_o, which the tables interpolate in their
logarithm) inside the validated ranges, and h/b and u/r_o inside the range where the
FE stress bound was measured, so every compared quantity has a validated model value.
A draw the design validation or the domain test refuses is drawn again.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from notchtube.solvers.bending import segment_model
from notchtube.solvers.corrections import load_corrections
from notchtube.solvers.design import Design, DesignError
from notchtube.solvers.fea.verify import FeaResult, verify

FAMILY = "bilateral-radial"
"""The corrections' family the held-out designs are drawn from."""
OUTER_DIAMETER_MM = (1.0, 4.0)
"""Range of the drawn outer diameters, mm (the stock catalogue's)."""
NOTCH_COUNT = 3
"""Notches of a drawn design: the default FEA models all of them and the tip piece, so
the FE and the model see the same chain (no truncation next to a free ring)."""
TARGETS = {
    "rotation": 0.05,
    "twist": 0.10,
    "twist_total": 0.10,
    "deflection": 0.10,
    "stress": 0.10,
}
"""Largest accepted |FE / model - 1| per quantity (issue 13; "twist_total", the twist of
the modelled notches together, and "deflection", the tip deflection under the transverse
load, take the per-notch twist's target: the twist dominates the deflection)."""
QUANTITIES = ("rotation", "twist", "twist_total", "deflection", "stress")
MAX_DRAWS = 200
"""Draws per requested design before giving up (the domain is not empty: a safeguard)."""

Progress = Callable[[float, str], None]


def _quiet(fraction: float, message: str) -> None:
    pass


def draw_design(base: Design, rng: np.random.Generator) -> Design:
    """One design inside the validated domain (see the module docstring); DesignError
    when MAX_DRAWS draws all fail."""
    dom = load_corrections().domain[FAMILY]
    stress = dom["stress"]
    for _ in range(MAX_DRAWS):
        od = float(rng.uniform(*OUTER_DIAMETER_MM))
        r_o = 0.5 * od
        wall = float(rng.uniform(*dom["wall"]))
        alpha = math.radians(float(rng.uniform(*dom["cut"])))
        b = 2.0 * r_o * math.sin(alpha)
        lo_h = max(dom["width"][0], stress["slenderness"][0] * b / r_o)
        hi_h = min(dom["width"][1], stress["slenderness"][1] * b / r_o)
        lo_u = max(dom["ring"][0], stress["ring"][0])
        if not lo_h < hi_h:
            continue
        h = r_o * math.exp(rng.uniform(math.log(lo_h), math.log(hi_h)))
        u = r_o * math.exp(rng.uniform(math.log(lo_u), math.log(dom["ring"][1])))
        r_i = r_o * (1.0 - wall)
        cable = min(base.cables.cable_diameter, 0.5 * r_i)
        values = {
            "name": f"held-out OD {od:.3f}, t/r_o {wall:.3f}, α {math.degrees(alpha):.2f}°",
            "tube.outer_diameter": round(od, 4),
            "tube.inner_diameter": round(2.0 * r_i, 4),
            "notches.pattern": "bilateral",
            "notches.walls": "radial",
            "notches.count": NOTCH_COUNT,
            "notches.depth": round(r_o * (1.0 - math.sin(alpha)), 5),
            "notches.width": round(h, 5),
            "notches.spacing": round(u, 5),
            "notches.stop_gap": 0.0,
            "cables.cable_diameter": cable,
            "cables.bending_cable_offset": round(r_i - 0.5 * cable, 5),
            "cables.bending_tension": 0.0,
            "cables.gripper_tension": 0.0,
            "model.correction": "fea",
        }
        try:
            design = base.with_values(values)
        except DesignError:
            continue
        if segment_model(design).correction.valid:
            return design
    raise DesignError("validate", f"no valid design inside the domain in {MAX_DRAWS} draws")


def held_out_designs(count: int, seed: int = 0, base: Design | None = None) -> list[Design]:
    """`count` designs drawn with `numpy.random.default_rng(seed)` (same seed, same designs)."""
    if not 1 <= count <= 200:
        raise DesignError("--designs", f"{count} is out of range: must be in [1, 200]")
    rng = np.random.default_rng(seed)
    start = base or Design.default()
    return [draw_design(start, rng) for _ in range(count)]


@dataclass(frozen=True)
class DesignValidation:
    """FE / model ratios of one verified design (per modelled notch)."""

    label: str
    """"held-out 3", "D1", "optimised"."""
    design: Design
    rotation: tuple[float, ...]
    """FE / model notch rotation under the bending cable, per notch."""
    twist: tuple[float, ...]
    """FE / model notch twist under the transverse load, per notch."""
    twist_total: tuple[float, ...]
    """FE / model twist of the modelled notches together (Σ FE twist / Σ model twist): what
    the tip's rotation and deflection see. Per notch, the FE twist also depends on the
    torque the neighbours carry (their beams' end moments warp the shared rings), which a
    cell model of one notch cannot hold; the sum does not (docs/model.md §13.8)."""
    deflection: tuple[float, ...]
    """FE / model tip deflection under the transverse load (one value; none when the FEA
    does not reach the tip, as for D1's 3 of 12 notches)."""
    stress: tuple[float, ...]
    """FE / model governing corner stress (σ_z on the corner edge), per notch."""
    stress_bound: tuple[float, ...]
    """FE / the check's bound (model x knock-down): <= 1 is conservative."""
    seconds: float
    dofs: int

    def to_dict(self) -> dict[str, Any]:
        n, t = self.design.notches, self.design.tube
        return {
            "label": self.label,
            "name": self.design.name,
            "tube.outer_diameter": t.outer_diameter,
            "tube.inner_diameter": t.inner_diameter,
            "notches.depth": n.depth,
            "notches.width": n.width,
            "notches.spacing": n.spacing,
            "rotation_ratio": list(self.rotation),
            "twist_ratio": list(self.twist),
            "twist_total_ratio": self.twist_total[0],
            "tip_deflection_ratio": self.deflection[0] if self.deflection else None,
            "stress_ratio": list(self.stress),
            "stress_ratio_check_bound": list(self.stress_bound),
            "seconds": self.seconds,
            "dofs": self.dofs,
        }


def _ratios(result: FeaResult) -> dict[str, tuple[float, ...]]:
    rows = result.comparisons
    fea, model = result.tip_deflection_fea, result.tip_deflection_model
    return {
        "deflection": () if fea is None or not model else (fea / model,),
        "rotation": tuple(c.rotation_fea / c.rotation_model for c in rows),
        "twist": tuple(c.twist_fea / c.twist_model for c in rows),
        "twist_total": (sum(c.twist_fea for c in rows) / sum(c.twist_model for c in rows),),
        "stress": tuple(c.governing.fea / c.governing.analytic for c in rows),
        "stress_bound": tuple(c.governing.fea / c.governing.bound for c in rows),
    }


@dataclass(frozen=True)
class Summary:
    """One quantity over a set of designs: median and worst |FE / model - 1|."""

    quantity: str
    median: float
    worst: float
    worst_label: str
    target: float

    @property
    def met(self) -> bool:
        return self.worst <= self.target

    def to_dict(self) -> dict[str, Any]:
        return {
            "quantity": self.quantity,
            "median_error": self.median,
            "worst_error": self.worst,
            "worst_design": self.worst_label,
            "target": self.target,
            "met": self.met,
        }


def summarise(rows: Sequence[DesignValidation]) -> tuple[Summary, ...]:
    """Median and worst |FE / model - 1| of each quantity over every notch of `rows`."""
    out = []
    for q in QUANTITIES:
        errors = [(abs(r - 1.0), row.label) for row in rows for r in getattr(row, q)]
        if not errors:  # no design reaches the tip (deflection)
            continue
        values = np.array([e for e, _ in errors])
        worst = max(errors)
        out.append(Summary(q, float(np.median(values)), worst[0], worst[1], TARGETS[q]))
    return tuple(out)


@dataclass(frozen=True)
class ValidationReport:
    """`notchtube validate`: the held-out designs, D1 and the optimised preset."""

    held_out: tuple[DesignValidation, ...]
    references: tuple[DesignValidation, ...]
    """D1 and the `optimised` preset, listed separately (not in the summary)."""
    notches: int
    refinement: int
    seed: int
    seconds: float

    @property
    def summary(self) -> tuple[Summary, ...]:
        return summarise(self.held_out)

    def to_dict(self) -> dict[str, Any]:
        return {
            "notches_modelled": self.notches,
            "refinement": self.refinement,
            "seed": self.seed,
            "targets": dict(TARGETS),
            "summary": [s.to_dict() for s in self.summary],
            "all_met": all(s.met for s in self.summary),
            "held_out": [r.to_dict() for r in self.held_out],
            "references": [r.to_dict() for r in self.references],
            "corrections_version": load_corrections().version,
            "seconds": self.seconds,
        }


def _validate_one(label: str, design: Design, notches: int, refinement: int) -> DesignValidation:
    start = time.perf_counter()
    result = verify(design, notches, refinement)
    ratios = _ratios(result)
    return DesignValidation(
        label=label,
        design=design,
        rotation=ratios["rotation"],
        twist=ratios["twist"],
        twist_total=ratios["twist_total"],
        deflection=ratios["deflection"],
        stress=ratios["stress"],
        stress_bound=ratios["stress_bound"],
        seconds=time.perf_counter() - start,
        dofs=result.dofs,
    )


def validate(
    count: int = 20,
    seed: int = 0,
    notches: int = 3,
    refinement: int = 2,
    progress: Progress | None = None,
    references: bool = True,
) -> ValidationReport:
    """Verify `count` held-out designs (and D1 and the `optimised` preset when
    `references`) with `notches` modelled notches at `refinement`; FE / model ratios and
    their summary. Minutes at the default refinement (about 15 s per design here)."""
    if not 1 <= notches <= NOTCH_COUNT:
        raise DesignError("--notches", f"{notches} is out of range: must be in [1, {NOTCH_COUNT}]")
    report = progress or _quiet
    start = time.perf_counter()
    designs = [(f"held-out {i + 1}", d) for i, d in enumerate(held_out_designs(count, seed))]
    if references:
        designs += [("D1", Design.default()), ("optimised", Design.preset("optimised"))]
    rows = []
    for i, (label, design) in enumerate(designs):
        report(i / len(designs), f"{label}: FEA of {notches} notches")
        rows.append(_validate_one(label, design, notches, refinement))
    report(1.0, "done")
    return ValidationReport(
        held_out=tuple(rows[:count]),
        references=tuple(rows[count:]),
        notches=notches,
        refinement=refinement,
        seed=seed,
        seconds=time.perf_counter() - start,
    )
