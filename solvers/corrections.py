"""FEA corrections of the analytic notch model (docs/model.md §13): the one place where the
FE notch-cell campaign (static/corrections.json, built by scripts/build_corrections.py)
enters the live model. Pure numpy/scipy; the tables are read once per process (cached).

What each correction multiplies (per notch j, position base / interior / tip):

- actuation bending: θ = θ_rest + h κ(M) + M k b / (E₁ I_y): the Euler-Bernoulli notch of
  length h plus the elastic rotation of its beam roots into the rings (effective length
  h + k b, b the section depth in the bending plane); k from the cells;
- torsion: 1 / k_t,FE = f_t / k_t (k_t the guided-beam or open-arc stiffness of §7);
- torsion coupling: the rings between notches warp and distort with the beams on both
  sides, so a notch twists with its neighbours' torques too: θ_j = c_j T_j + Σ_k g_jk (T_k
  - T_j) over the notches up to two apart, g_jk = γ_jk min(c_p,j, c_p,k) with c_p = f_t,p /
  k_t the interior cell's twist compliance and γ measured on whole FE chains under a unit
  torque carried by one notch at a time (`twist_couplings`, table "twist_coupling";
  `stress.notch_twist`). A uniform torque gives c T, the chain's; torques that change
  along the chain (the tip load's lever shrinks towards the tip) move twist between
  neighbours;
- whole chain: f_t of each notch times m, its twist in the whole FE chain over its cell's
  under a uniform torque (`chain_factors`: the ring next to an end twists with the end
  notch; 2-, 3- and 5-notch FE chains, table "chain");
- transverse bending: M_x h_eff,x / (E₁ I_x) with h_eff,x = h + k_x b;
- lateral shear: the transverse force F_y moves the notch's far ring sideways by s F_y
  with no rotation (the beams bending about their own weak axis between elastic rings, the
  rings' ovalisation, shear); s = S / (E₁ r_o), S from the cells, adds F Σ s to the tip
  deflection (the paper's and the Euler-Bernoulli chain's s = 0);
- corner stress: on the traction-free corner edge the stress is uniaxial, σ = |σ_z| (no
  corner shear). `stress_model` "chains" (§13.4): σ_z at corner p of notch j = Σ_k
  E[j, p, k] · W_k, the wrenches W_k = (F_y, M_x, T) of every notch k (its own at the face,
  the others' at their middles) times the whole FE chains' corner stress per unit wrench
  of notch k (`corner_influence`, tables over the analytic scales s_F = s_M h, s_M, s_T of
  `stress.corner_scales`): the neighbours' wrenches reach a notch's corners through the
  rings; the check's knock-down is the held-out error. "tables": σ_z = r_T σ_T + r_M σ_M,
  r_T and r_M the FE / analytic ratios of the refinement-2 cells' corner stress per unit
  torque and per unit transverse moment at that face; "bound": r_T = r_M = 1 and the
  check's knock-down is the FE-measured bound of FE / analytic σ_z over the held-out
  multi-notch FEA.

`model.correction = "none"` gives the paper's model: k = k_x = 0, f_t = r = 1, the corner
shear of §7.3 kept and rings rigid.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from notchtube.solvers.cache import BuildCache
from notchtube.solvers.design import STATIC_DIR
from notchtube.solvers.sections import NotchSection

if TYPE_CHECKING:
    from notchtube.solvers.design import Design

CORRECTIONS_FILE = Path(STATIC_DIR) / "corrections.json"
"""The shipped tables (rebuilt by `python scripts/build_corrections.py`)."""
MODELS = ("fea", "none")
"""Values of `model.correction`."""
STRESS_MODELS = ("chains", "tables", "bound")
"""How the FEA-corrected model treats the corner stress (JSON "stress_model"): "chains"
(the whole FE chains' corner stresses per unit wrench of every notch, `corner_influence`),
"tables" (the cells' ratios r_T, r_M) or "bound" (the analytic σ_z times an FE bound)."""
STRESS_DOMAIN_MODELS = ("bound", "chains")
"""Stress models validated on the held-out FEA only inside a stress domain (JSON
"domain.<family>.stress": the shortest notch h/b and ring u/r_o drawn there)."""
CORNER_FACES = ("p", "d")
"""Faces of a corner-stress quantity: proximal, distal."""
CORNER_EDGES = ("A", "C")
"""Corners of a corner-stress quantity: A (outer, x > 0) and C (inner, x > 0) of the +y
beam. B, D and the -y beam are their mirror images (x -> -x: the force and M_x alike,
the torque's opposite; y -> -y: every load's opposite), exact to 1e-10 in the FE."""
CORNER_LOADS = ("F", "M", "T")
"""Loads of a corner-stress quantity: F_y, M_x and M_z (= T) about the notch's middle
(FE signs: `verify`'s wrench), each over the analytic scale of `stress.corner_scales`."""


def corner_name(j: int, k: int, face: int, edge: int, load: int) -> str:
    """The corner-stress quantity of notch j (0-based) per wrench of notch k: "e1_2_pA_T"."""
    return f"e{j + 1}_{k + 1}_{CORNER_FACES[face]}{CORNER_EDGES[edge]}_{CORNER_LOADS[load]}"


def corner_names(count: int) -> tuple[str, ...]:
    """Every corner-stress quantity of a `count`-notch chain table."""
    return tuple(
        corner_name(j, k, f, e, q)
        for j in range(count)
        for k in range(count)
        for f in range(len(CORNER_FACES))
        for e in range(len(CORNER_EDGES))
        for q in range(len(CORNER_LOADS))
    )


COUPLING_REACH = 2
"""Notch pairs up to this many notches apart whose twists the FE chains couple (the
3-notch chains measure pairs one and two apart; further apart was not measured)."""


def coupling_name(j: int, k: int) -> str:
    """The twist-coupling quantity of notches j < k (0-based) of a chain table."""
    return f"coupling_{j + 1}_{k + 1}"


def coupling_pairs(count: int) -> tuple[tuple[int, int], ...]:
    """The notch pairs (j, k), j < k, of a `count`-notch chain table up to `COUPLING_REACH`
    apart, nearest first."""
    return tuple(
        (j, j + d) for d in range(1, min(COUPLING_REACH, count - 1) + 1) for j in range(count - d)
    )


def coupling_names(count: int) -> tuple[str, ...]:
    """Every twist-coupling quantity of a `count`-notch chain table (`coupling_pairs`)."""
    return tuple(coupling_name(j, k) for j, k in coupling_pairs(count))


POSITIONS = ("base", "periodic", "tip")
"""Cell positions: notch 1 (next to the base), interior notches, the last notch."""
QUANTITIES = (
    "k_bend",
    "k_transverse",
    "log_torsion",
    "log_shear",
    "stress_torsion_proximal",
    "stress_torsion_distal",
    "stress_bending_proximal",
    "stress_bending_distal",
)
"""Tabulated quantities: k, k_x (-), ln f_t, ln S (S = s E₁ r_o), r_T and r_M at each face
(-)."""
AXES = ("wall", "cut", "width", "ring")
"""Table axes: t / r_o, the cut (beam half-angle α in degrees, bilateral; depth g / OD,
unilateral), h / r_o and u / r_o (the last two interpolated in their logarithm)."""
AXIS_TEXT = {
    "wall": "t/r_o",
    "cut": "α (deg)",
    "width": "h/r_o",
    "ring": "u/r_o",
}
AXIS_TEXT_UNILATERAL = {**AXIS_TEXT, "cut": "g/OD"}


def section_depth(section: NotchSection) -> float:
    """b, mm: extent of the section in the bending plane (x): 2 r_o sin α for a bilateral
    radial notch, the spine depth for a unilateral one (from the corners to -r_o)."""
    x = section.corners[:, 0]
    if section.pattern == "bilateral":
        return float(x.max() - x.min())
    return float(x.max() + section.outer_radius)


def cut_parameter(section: NotchSection) -> float:
    """The table's cut axis: beam half-angle α in degrees (bilateral) or g / OD (unilateral)."""
    if section.pattern == "bilateral":
        return math.degrees(section.half_angle)
    return section.depth / (2.0 * section.outer_radius)


def family(cut: NotchSection | Any) -> str:
    """ "bilateral-radial", "unilateral-parallel", ...: the campaign family of a section (or
    of anything with a `pattern` and `walls`, a design's notches)."""
    return f"{cut.pattern}-{cut.walls}"


AXIS_NODES = {"wall": 2, "cut": 2, "width": 4, "ring": 4}
"""Interpolation stencil per axis: 2 nodes (linear) in t/r_o and the cut; 4 (a local cubic
through the two nodes either side, Lagrange, in ln h / r_o and ln u / r_o). ln f_t and ln S
are convex in ln h: linear interpolation over-predicts them between the nodes at 93 % of
the leave-one-out points (+7 % median), the local cubic is unbiased (docs/model.md §13.3).
The ring axis has four nodes, so there it is the one cubic through all of them: where a
table is monotone in u it can wave between the nodes (by up to 0.07 in ln f_t, base and
tip tables); against the held-out FEA it is still the better one (per-notch twist 2.4 %
median, tip deflection 9.6 % worst, against 3.7 % and 11.6 % with linear rings)."""


CHAIN_NODES = {"wall": 2, "cut": 2, "width": 2, "ring": 2}
"""The chain factors' interpolation: linear on every axis. Their grid has four widths and
four rings over the whole range, where a cubic would be one polynomial through ln m that
changes by a factor 10 between u/r_o 0.1 and 0.6 (and overshoots beyond)."""


CORNER_NODES = dict(AXIS_NODES)
"""The corner-stress tables' interpolation (`corner_influence`)."""


COUPLING_NODES = dict(AXIS_NODES)
"""The twist-coupling tables' interpolation (`twist_couplings`): γ changes sign along the
ring axis (the rings distort backwards on short rings of a thin wall); against the whole FE
chains of 50 held-out designs the local cubic took the per-notch twist under the mid-notch
torques to 11.5 % worst, the linear one to 13.4 % (the FE's own coupling at each design:
11.5 %, the rest is the chain factors)."""


INTERPOLATION = {
    "tables": AXIS_NODES,
    "chain": CHAIN_NODES,
    "corners": CORNER_NODES,
    "coupling": COUPLING_NODES,
}
"""The interpolation a corrections file must have been built for (JSON "interpolation")."""


_OFF_DIAGONAL = {m: ~np.eye(m, dtype=bool) for m in range(1, 9)}


def stencil(coords: np.ndarray, x: np.ndarray, nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """(index, weight), each (K, m): the m = min(`nodes`, len(coords)) grid nodes around each
    x (clamped to the axis) and their Lagrange weights (sum 1; linear for m = 2). The
    stencil is the node interval holding x and (m - 2) / 2 nodes either side, shifted
    inward at the axis' ends: continuous across nodes (every stencil holds the node)."""
    c = np.asarray(coords, dtype=float)
    x = np.clip(np.asarray(x, dtype=float), c[0], c[-1])
    m = max(min(nodes, len(c)), 1)
    if m == 1:
        return np.zeros((len(x), 1), dtype=int), np.ones((len(x), 1))
    i = np.minimum(np.maximum(np.searchsorted(c, x, side="right") - 1, 0), len(c) - 2)
    if m == 2:  # linear: the interval's two nodes
        t = (x - c[i]) / (c[i + 1] - c[i])
        return np.column_stack([i, i + 1]), np.column_stack([1.0 - t, t])
    start = np.minimum(np.maximum(i - (m - 2) // 2, 0), len(c) - m)
    index = start[:, None] + np.arange(m)[None, :]
    at = c[index]  # (K, m)
    other = _OFF_DIAGONAL[m]  # Π over b != a
    num = np.where(other, (x[:, None] - at)[:, None, :], 1.0).prod(axis=2)
    den = np.where(other, at[:, :, None] - at[:, None, :], 1.0).prod(axis=2)
    return index, num / den


@dataclass(frozen=True)
class Weights:
    """Where a table is read and with what weights, for K groups: (K, P) flat grid indices
    and weights (P = the product of the axes' stencil sizes). Tables on the same grid share
    them (`Table.weights` once, `Table.apply` per table)."""

    index: np.ndarray
    weight: np.ndarray

    def rows(self, rows: np.ndarray) -> Weights:
        """The weights of some of the groups."""
        return Weights(self.index[rows], self.weight[rows])


@dataclass(frozen=True)
class Table:
    """One family and position: axes and gridded quantities (NaN-free)."""

    axes: dict[str, np.ndarray]
    """Axis values (natural units: t/r_o, α deg or g/OD, h/r_o, u/r_o)."""
    values: dict[str, np.ndarray]
    """Quantity -> array of shape (len(axes[a]) for a in AXES)."""
    nodes: dict[str, int] = dataclasses.field(default_factory=lambda: dict(AXIS_NODES))
    """Stencil size per axis (`AXIS_NODES`; the chain factors' coarse grid is linear)."""

    @functools.cached_property
    def _grid(self) -> tuple[tuple[np.ndarray, ...], np.ndarray, tuple[int, ...]]:
        """Coordinates per axis (t/r_o, cut, ln h/r_o, ln u/r_o), the values stacked on a
        last axis (in the order of `values`) and flattened over the grid, and its shape."""
        coords = tuple(
            np.log(self.axes[a]) if a in ("width", "ring") else np.asarray(self.axes[a])
            for a in AXES
        )
        stacked = np.stack(list(self.values.values()), axis=-1)
        return coords, stacked.reshape(-1, stacked.shape[-1]), stacked.shape[:-1]

    def same_grid(self, other: Table) -> bool:
        """Whether `other` has the same axes and stencils (then `Weights` carry over)."""
        return self.nodes == other.nodes and all(
            np.array_equal(self.axes[a], other.axes[a]) for a in AXES
        )

    def weights(self, groups: np.ndarray) -> Weights:
        """The stencil of (K, 4) groups [t/r_o, cut, h/r_o, u/r_o], clamped to the table: a
        tensor product of each axis' `stencil` (linear in t/r_o and the cut, local cubic in
        ln h/r_o and ln u/r_o)."""
        coords, _, shape = self._grid
        g = np.array(groups, dtype=float, ndmin=2)
        g[:, 2:] = np.log(g[:, 2:])
        k = len(g)
        flat, weight = np.zeros((k, 1), dtype=int), np.ones((k, 1))
        for axis, (a, c) in enumerate(zip(AXES, coords, strict=True)):
            i, w = stencil(c, g[:, axis], self.nodes[a])
            # outer product with the stencils so far: (K, P) x (K, m) -> (K, P m), C order
            flat = (flat[:, :, None] * shape[axis] + i[:, None, :]).reshape(k, -1)
            weight = (weight[:, :, None] * w[:, None, :]).reshape(k, -1)
        return Weights(flat, weight)

    def apply(self, weights: Weights) -> dict[str, np.ndarray]:
        """Every quantity at the groups `weights` were made for (on this table's grid)."""
        out = self.stacked(weights)
        return {q: out[:, n] for n, q in enumerate(self.values)}

    def stacked(self, weights: Weights) -> np.ndarray:
        """(K, Q) every quantity (in the order of `values`) at the groups of `weights`."""
        _, flat, _ = self._grid
        return np.einsum("kc,kcq->kq", weights.weight, flat[weights.index])

    def lookup(self, groups: np.ndarray) -> dict[str, np.ndarray]:
        """Quantities at (K, 4) groups [t/r_o, cut, h/r_o, u/r_o] (`weights`, `apply`)."""
        return self.apply(self.weights(groups))


@dataclass(frozen=True)
class Corrections:
    """The parsed static/corrections.json."""

    version: str
    """Corrections version (date of the campaign and the fit)."""
    tables: dict[str, dict[str, Table]]
    """family -> position -> Table."""
    fallback: dict[str, str]
    """family without base/tip cells -> family whose position effect it borrows."""
    band: dict[str, float]
    """Validation error band (fractions): "stress", "deflection", "rotation"."""
    domain: dict[str, Any]
    """Validated range per family (JSON "domain")."""
    raw: dict[str, Any]
    stress_model: str = "tables"
    """"tables" (r_T, r_M from the cells) or "bound" (analytic σ_z, band = FE bound)."""
    chains: dict[str, dict[int, Table]] = dataclasses.field(default_factory=dict)
    """family -> notch count K of the FE chain (2, 3, 5) -> table of ln m_j, "notch_<j>"
    (j = 1..K): the twist of notch j of a whole K-notch chain over its cell's
    (`chain_factors`)."""
    analytic_bound: float = 0.0
    """The largest FE / analytic σ_z - 1 of the held-out FEA (JSON
    "validation.stress.paper_bound"): the stress band of a design the "chains" model has no
    FE chains for (another family, one notch), whose corners are the analytic σ_z."""
    corners: dict[str, dict[int, Table]] = dataclasses.field(default_factory=dict)
    """family -> notch count K -> table of the corner stresses of the whole K-notch FE
    chain, `corner_names(K)` (`corner_influence`; JSON "corner_stress")."""
    couplings: dict[str, dict[int, Table]] = dataclasses.field(default_factory=dict)
    """family -> notch count K -> table of the twist coupling γ of the whole K-notch FE
    chain's notch pairs, `coupling_names(K)` (`twist_couplings`; JSON "twist_coupling")."""

    def table(self, fam: str, position: str) -> Table | None:
        """The table of a family at a position (None when the campaign has none)."""
        return self.tables.get(fam, {}).get(position)


@functools.lru_cache(maxsize=4)
def load_corrections(path: str | None = None) -> Corrections:
    """Read and parse the corrections file once per process (cached on its path)."""
    file = Path(path) if path is not None else CORRECTIONS_FILE
    data = json.loads(file.read_text(encoding="utf-8"))
    built = data.get("interpolation")
    if built != INTERPOLATION:
        raise ValueError(
            f"{file}: interpolation {built!r} is not this program's {INTERPOLATION} (nodes "
            "per axis); its bands were measured with another interpolation: rebuild it with "
            "python scripts/build_corrections.py"
        )
    tables: dict[str, dict[str, Table]] = {}
    for fam, positions in data["tables"].items():
        tables[fam] = {
            position: _table(file, f"table {fam}/{position}", body, QUANTITIES, AXIS_NODES)
            for position, body in positions.items()
        }
    chains = _count_tables(
        file, data, "chain", lambda k: tuple(f"notch_{j + 1}" for j in range(k)), CHAIN_NODES
    )
    corners = _count_tables(file, data, "corner_stress", corner_names, CORNER_NODES)
    couplings = _count_tables(file, data, "twist_coupling", coupling_names, COUPLING_NODES)
    model = _stress_model(data)
    if model == "chains" and not corners:
        raise ValueError(
            f"{file}: stress_model 'chains' without corner-stress tables; rebuild it with "
            "python scripts/build_corrections.py"
        )
    return Corrections(
        version=str(data["version"]),
        tables=tables,
        chains=chains,
        corners=corners,
        couplings=couplings,
        fallback=dict(data.get("fallback", {})),
        band={k: float(v) for k, v in data["band"].items()},
        domain=data["domain"],
        raw=data,
        stress_model=model,
        analytic_bound=float(
            data.get("validation", {}).get("stress", {}).get("paper_bound", data["band"]["stress"])
        ),
    )


def _count_tables(
    file: Path,
    data: dict[str, Any],
    key: str,
    names: Callable[[int], tuple[str, ...]],
    nodes: dict[str, int],
) -> dict[str, dict[int, Table]]:
    """The per-notch-count tables of JSON `key` ("chain", "corner_stress"): family -> K ->
    table of the quantities `names(K)`."""
    return {
        fam: {
            int(count): _table(file, f"{key} table {fam}/{count}", body, names(int(count)), nodes)
            for count, body in counts.items()
        }
        for fam, counts in data.get(key, {}).items()
    }


def _table(
    file: Path, where: str, body: dict[str, Any], names: tuple[str, ...], nodes: dict[str, int]
) -> Table:
    """One JSON table: its axes and the quantities `names` (one line naming a missing one)."""
    missing = [q for q in names if q not in body]
    if missing:
        raise ValueError(
            f"{file}: {where} has no {', '.join(missing)}; rebuild it with "
            "python scripts/build_corrections.py"
        )
    axes = {a: np.array(body["axes"][a], dtype=float) for a in AXES}
    values = {q: np.array(body[q], dtype=float) for q in names}
    return Table(axes, values, dict(nodes))


def _stress_model(data: dict[str, Any]) -> str:
    model = str(data.get("stress_model", "tables"))
    if model not in STRESS_MODELS:
        raise ValueError(f"stress_model: {model!r} must be one of {', '.join(STRESS_MODELS)}")
    return model


@dataclass(frozen=True, eq=False)
class NotchCorrection:
    """Per-notch factors of the live model (arrays (N,), base first; (N, 2) per face)."""

    correction: str
    """"fea" or "none"."""
    version: str
    """Corrections version ("" for "none")."""
    bend_k: np.ndarray
    """k (-): the beam roots add k b to the notch length h in actuation bending."""
    bend_root: np.ndarray
    """rad/(N·mm): k b / (E₁ I_y), the root rotation per unit bending moment."""
    transverse_length: np.ndarray
    """mm: h_eff,x = h + k_x b, the length of the notch in transverse bending."""
    torsion_factor: np.ndarray
    """f_t (-): twist per torque = f_t / k_t (the chain factor in it)."""
    chain_factor: np.ndarray
    """m (-): the whole chain's FE twist of each notch over its cell's (`chain_factors`;
    1 for the paper model), a factor of `torsion_factor`."""
    shear_compliance: np.ndarray
    """s, mm/N: lateral motion of the notch's far ring per unit transverse force at fixed
    rotation (0 for the paper model)."""
    twist_coupling: np.ndarray
    """(N, N) γ (-), symmetric, 0 on the diagonal: how much a torque carried by notch k
    twists notch j through the rings between them, over the interior cell's twist
    compliance (`twist_couplings`; 0 for the paper model or without FE chains)."""
    periodic_torsion: np.ndarray
    """f_t (-) of the interior (periodic) cell at each notch's groups, without the chain
    factor and without the f_t >= 1 clip of `torsion_factor` (the FE cell's own twist, over
    which the build measured γ): the scale of the twist coupling (1 for the paper model)."""
    stress_torsion: np.ndarray
    """(N, 2) r_T at the proximal and distal face."""
    stress_bending: np.ndarray
    """(N, 2) r_M at the proximal and distal face."""
    corner_shear: bool
    """False with the FEA correction: corners are on the traction-free edge (σ_z only)."""
    corner_stress: np.ndarray | None
    """(N, N, 2, 2, 3) ê of `corner_influence` with the "chains" stress model (the corner
    σ_z of notch j per unit wrench of notch k, over the analytic scales); None otherwise."""
    rings_elastic: bool
    """True with the FEA correction: the uncut tube pieces' compliance is in the tip
    deflection (the FEA has elastic rings)."""
    valid: bool
    """Every notch inside the validated range of the corrections."""
    messages: tuple[str, ...]
    """One line per notch outside the validated range."""
    groups: np.ndarray
    """(N, 4) [t/r_o, cut, h/r_o, u/r_o] of each notch."""
    slenderness: np.ndarray
    """(N,) h / b."""
    domain_margin: np.ndarray
    """(N,) each notch's distance inside the validated range, in units of each range's
    span (>= 0 inside, < 0 outside; what the optimiser constrains)."""
    band: dict[str, float]
    """Validation error band of the corrections (empty for "none")."""
    stress_model: str = "tables"
    """"tables": r_T, r_M from the cells; "bound": r = 1, the band is the FE-measured
    bound of the analytic corner σ_z; "" for the paper model."""

    @property
    def knock_downs(self) -> tuple[float, float]:
        """(stress, deflection) factors the verdict applies to the model's utilisation and
        tip deflection: 1 + the validation band (1, 1 for the paper model)."""
        return 1.0 + self.band.get("stress", 0.0), 1.0 + self.band.get("deflection", 0.0)

    @property
    def validity_margin(self) -> float:
        """The smallest `domain_margin` over the notches; +1 for the paper model, which
        claims no validated range of its own (its error is what the corrections fix)."""
        if self.correction == "none":
            return 1.0
        return float(self.domain_margin.min()) if len(self.domain_margin) else -1.0

    def to_dict(self) -> dict[str, Any]:
        """The `model` key of `solve --json` / `check --json`."""
        return {
            "correction": self.correction,
            "corrections_version": self.version or None,
            "valid": bool(self.valid),
            "band": dict(self.band),
            "stress_model": self.stress_model or None,
            "messages": list(self.messages),
        }

    def label(self) -> str:
        """One line for text output."""
        if self.correction == "none":
            return "model: paper (uncorrected analytic model, model.correction = none)"
        state = "inside" if self.valid else "OUTSIDE"
        if self.stress_model == "bound":
            stress = (
                "; corner stress: analytic σ_z on the traction-free corner edge (no corner "
                f"shear) x the FE-measured bound {1.0 + self.band.get('stress', 0.0):.3g}"
            )
        elif self.corner_stress is not None:
            stress = (
                "; corner σ_z from FE whole chains (every notch's wrench), knock-down "
                f"{1.0 + self.band.get('stress', 0.0):.3g}"
            )
        else:
            stress = "; corner stress from the FE cells' ratios"
        chain = (
            ", each notch's share from FE whole chains" if np.any(self.chain_factor != 1.0) else ""
        )
        return (
            f"model: FEA-corrected (corrections {self.version}; bending, torsion with the "
            f"rings' coupling{chain}, transverse compliance and lateral shear from FE notch "
            f"cells{stress}), design {state} the validated range"
        )


def _position(j: int, count: int) -> str:
    if j == 0:
        return "base"
    return "tip" if j == count - 1 else "periodic"


def _ring(spacings: tuple[float, ...], j: int, count: int) -> float:
    """mm, ring length of notch j's cell: the mean of its neighbouring spacings (the one
    ring of the first and last notch)."""
    if count == 1:
        return math.inf
    before = spacings[j - 1] if j > 0 else spacings[0]
    after = spacings[j] if j < count - 1 else spacings[-1]
    if j == 0:
        return after
    if j == count - 1:
        return before
    return 0.5 * (before + after)


def _span_margin(value: float, lo: float, hi: float) -> float:
    """Distance of `value` inside [lo, hi] in units of the span (< 0 outside)."""
    span = hi - lo if hi > lo else max(abs(lo), 1.0)
    return min(value - lo, hi - value) / span


def _domain(
    corr: Corrections, fam: str, groups: np.ndarray, slender: np.ndarray, count: int
) -> tuple[list[str], np.ndarray]:
    """(messages, margins): one line per notch outside the validated range, and each
    notch's smallest distance inside it (every axis of the tables, h/b and, with the
    "bound" stress model, the range where the stress bound was measured), in units of
    each range's span (< 0 outside; -1 when the family has no tables). One pass, so the
    check's messages and the optimiser's constraint describe the same domain."""
    dom = corr.domain.get(fam)
    if dom is None:
        return [f"no FEA corrections for {fam} notches; verify with FEA"], -np.ones(count)
    text = AXIS_TEXT_UNILATERAL if fam.startswith("unilateral") else AXIS_TEXT
    out = []
    margins = np.full(count, -1.0 if count < 2 else np.inf)
    if count < 2:
        out.append("a single notch has no ring for the cell model; verify with FEA")
    measured = corr.stress_model in STRESS_DOMAIN_MODELS
    what_stress = (
        "the FE-measured stress bound"
        if corr.stress_model == "bound"
        else "the FE chains' corner stresses"
    )
    if measured and "stress" not in dom:
        out.append(
            f"corner stress: {what_stress} cover bilateral radial notches, "
            f"not {fam} ones; verify the stress with FEA"
        )
        margins[:] = -1.0
    elif corr.stress_model == "chains" and count == 2 and 2 not in corr.corners.get(fam, {}):
        out.append(
            "corner stress: two notches take a longer FE chain's end rows (no 2-notch "
            "chain was measured); verify the stress with FEA"
        )
        margins[:] = -1.0
    for j, row in enumerate(groups):
        bad = []
        for i, a in enumerate(AXES):
            lo, hi = dom[a]
            margins[j] = min(margins[j], _span_margin(float(row[i]), lo, hi))
            if not lo * (1 - 1e-6) <= row[i] <= hi * (1 + 1e-6):  # axes rounded to 9 digits
                bad.append(f"{text[a]} = {row[i]:.3g}, validated {lo:.3g}–{hi:.3g}")
        hb = dom["slenderness"]
        margins[j] = min(margins[j], _span_margin(float(slender[j]), hb[0], hb[1]))
        if not hb[0] * (1 - 1e-6) <= slender[j] <= hb[1] * (1 + 1e-6):
            bad.append(f"h/b = {slender[j]:.3g}, validated {hb[0]:.3g}–{hb[1]:.3g}")
        stress = dom.get("stress") if measured else None
        r_lo = _stress_ring(corr, dom)
        if stress is not None and r_lo is not None:  # where the stress bound was measured
            s_lo = stress["slenderness"][0]
            margins[j] = min(
                margins[j],
                _span_margin(float(slender[j]), s_lo, hb[1]),
                _span_margin(float(row[3]), r_lo, dom["ring"][1]),
            )
        if bad:
            what = "rings too short for the cell model" if row[3] < dom["ring"][0] else ""
            out.append(
                f"notch {j + 1}: outside the validated range of the FEA corrections "
                f"({what + '; ' if what else ''}{'; '.join(bad)}); verify with FEA"
            )
            continue
        if stress is not None:
            short = []
            if slender[j] < stress["slenderness"][0] * (1 - 1e-9):
                short.append(f"h/b = {slender[j]:.3g} < {stress['slenderness'][0]:.3g}")
            if row[3] < stress["ring"][0] * (1 - 1e-9):
                short.append(f"u/r_o = {row[3]:.3g} < {stress['ring'][0]:.3g}")
            if short:
                out.append(
                    f"notch {j + 1}: outside the range of {what_stress} "
                    f"({'; '.join(short)}: short notches or rings load the corners several "
                    "times the analytic stress); verify with FEA"
                )
    margins[~np.isfinite(margins)] = -1.0  # a non-finite group (an infinite ring)
    return out, margins


def _stress_ring(corr: Corrections, dom: dict[str, Any]) -> float | None:
    """u/r_o: the shortest ring where the corner stress was validated (None unless the
    stress model is one of `STRESS_DOMAIN_MODELS` and the family has a stress domain):
    part of the validated range."""
    stress = dom.get("stress") if corr.stress_model in STRESS_DOMAIN_MODELS else None
    return None if stress is None else float(stress["ring"][0])


def ring_range(design: Design) -> tuple[float, float]:
    """mm, (u_lo, u_hi): the ring lengths (notch spacings) inside the validated range of the
    design's corrections, the tables' ring axis and the stress bound's shortest ring
    (`_domain`); (0, inf) for the paper model or a family without tables. What the
    optimiser takes as bounds on the spacing."""
    corr = load_corrections()
    dom = corr.domain.get(family(design.notches))
    if design.model.correction == "none" or dom is None:
        return 0.0, math.inf
    lo, hi = dom["ring"]
    lo = max(lo, _stress_ring(corr, dom) or 0.0)
    r_o = design.tube.outer_radius
    return lo * r_o, hi * r_o


@dataclass(frozen=True)
class _At:
    """Groups to read tables at, with the `Weights` of one grid (reused by every table on
    that grid: a family's positions share their axes)."""

    groups: np.ndarray
    grid: Table
    weights: Weights

    @classmethod
    def of(cls, table: Table, groups: np.ndarray) -> _At:
        return cls(groups, table, table.weights(groups))

    def rows(self, rows: np.ndarray) -> _At:
        return _At(self.groups[rows], self.grid, self.weights.rows(rows))

    def read(self, table: Table) -> dict[str, np.ndarray]:
        if table is self.grid or table.same_grid(self.grid):
            return table.apply(self.weights)
        return table.lookup(self.groups)


def _lookup(corr: Corrections, fam: str, position: str, at: _At) -> dict[str, Any]:
    table = corr.table(fam, position)
    if table is not None:
        return at.read(table)
    periodic = corr.table(fam, "periodic")
    ref = corr.fallback.get(fam)
    if periodic is None:
        raise KeyError(fam)
    out = at.read(periodic)
    borrowed = None if ref is None else corr.table(ref, position)
    reference = None if ref is None else corr.table(ref, "periodic")
    if borrowed is None or reference is None:
        return out
    # borrow the position effect of the reference family (same groups, clamped)
    here, there = at.read(borrowed), at.read(reference)
    for q in QUANTITIES:
        if q.startswith("stress"):
            out[q] = out[q] * here[q] / np.where(there[q] == 0.0, 1.0, there[q])
        else:
            out[q] = out[q] + here[q] - there[q]
    return out


CHAIN_EFFECTS = ((0, 1, 1.0), (1, 2, 1.0), (2, 3, 0.5), (-1, 5, 1.0), (-2, 4, 1.0), (-3, 3, 0.5))
"""(notch index from an end: 0, 1, 2 from the base, -1, -2, -3 from the tip; notch of the
5-notch chain; share of its ln m): how a chain without an FE chain of its own length takes
the 5-notch chain's factors. Each end's effect is taken to reach two notches in, so the
base's first two notches take the 5-chain's m_1, m_2 and the tip's last two m_5, m_4;
notch 3 of the 5-chain has an effect from each end, half of its ln m_3 each, taken by the
third notch from either end. Where both ends reach a notch (N < 6) the effects multiply:
a 3-notch interior notch takes m_2 m_4 (held-out OD 3.36, t/r_o 0.13, α 13.5°, u/r_o 0.55:
0.737 from the 5-chain, 0.735 from its own 3-notch FE chain; its 7-notch chain's third
and fourth notches are at 0.97 and 0.99). On short rings (u/r_o 0.1) the effect reaches
further than that (notch 3 of 5 down to 0.06), which longer chains' notches four and more
in do not get: not measured (§13.1)."""


def chain_factors(corr: Corrections, fam: str, groups: np.ndarray) -> np.ndarray:
    """(N,) m_j: the FE twist of notch j in the whole chain over the cells' chain (the base,
    interior and tip cells, uniform torque). The cells hold an end cell's ring mid-plane
    in place; in the chain the ring between an end notch and its neighbour warps and
    distorts with both, and its twist is the end notch's more and its neighbour's less
    (held-out OD 3.36, t/r_o 0.13, α 13.5°: 1.25, 0.87, 0.97 from either end of 5 and 7
    notches; the sum within 3 %). On short rings the effect is large and reaches further
    (u/r_o 0.1: the interior notches of a 5-notch chain twist down to 0.06 of their periodic
    cell, its ends up to 2.6x). A chain whose length has an FE chain table (2, 3 and 5
    notches) takes it; the other lengths `CHAIN_EFFECTS` of the 5-notch chain (2 notches
    without a table: their cells). Each notch's factor is read at its own groups; 1 where
    the family has no chain tables."""
    count = len(groups)
    tables = corr.chains.get(fam, {})
    if count < 2 or not np.isfinite(groups).all():
        return np.ones(count)
    if count in tables:
        got = tables[count].lookup(groups)
        return np.exp([got[f"notch_{j + 1}"][j] for j in range(count)])
    chain = tables.get(5)
    if chain is None or count < 3:
        # two notches without a table of their own: both end cells, their ring between
        # them; the 5-chain's effects do not superpose there (the 2-chains: m 0.81-1.37,
        # 0.83 / 1.29 where superposing gives 0.73 / 0.84), so the cells stand
        return np.ones(count)
    effects = [
        (j, notch, share)
        for end, notch, share in CHAIN_EFFECTS
        if 0 <= (j := end if end >= 0 else count + end) < count
    ]
    rows = sorted({j for j, _, _ in effects})
    got = chain.lookup(groups[rows])
    log_m = np.zeros(count)
    for j, notch, share in effects:
        log_m[j] += share * got[f"notch_{notch}"][rows.index(j)]
    return np.exp(log_m)


def twist_couplings(corr: Corrections, fam: str, groups: np.ndarray) -> np.ndarray:
    """(N, N) γ, symmetric, 0 on the diagonal: the whole FE chains' twist coupling of every
    notch pair j, k up to `COUPLING_REACH` apart. In the chain notch j twists C_jk per unit
    torque carried by notch k alone (`solvers.fea.cell.chain_turns`); γ_jk = (C_jk + C_kj)
    / 2 over the interior cell's twist compliance c_p at the chain's groups, and the model
    takes g_jk = γ_jk min(c_p,j, c_p,k) (`stress.notch_twist`). A pair is read at both
    notches' groups (their mean). A chain whose length has a table takes its pairs; another
    the pairs as far apart of the shortest longer table (else the longest): a pair next to
    the base its first, next to the tip its last, one touching both ends (two notches) the
    mean of the two, an interior pair the mean of the table's interior pairs (of all when
    it has none). Zero where the family has no coupling tables."""
    count = len(groups)
    out = np.zeros((count, count))
    tables = corr.couplings.get(fam, {})
    if count < 2 or not tables or not np.isfinite(groups).all():
        return out
    longer = [k for k in tables if k >= count]
    source = min(longer) if longer else max(tables)
    got = tables[source].lookup(groups)  # quantity -> (N,) read at each notch's groups
    for d in range(1, min(COUPLING_REACH, count - 1, source - 1) + 1):
        pairs = [(i, i + d) for i in range(source - d)]
        inner = [(i, k) for i, k in pairs if i > 0 and k < source - 1] or pairs
        for j in range(count - d):
            k = j + d
            if source == count:
                use = [(j, k)]
            elif j == 0 and k == count - 1:
                use = [pairs[0], pairs[-1]]
            elif j == 0:
                use = [pairs[0]]
            elif k == count - 1:
                use = [pairs[-1]]
            else:
                use = inner
            value = np.mean([got[coupling_name(a, b)][[j, k]] for a, b in use])
            out[j, k] = out[k, j] = value
    return out


CORNER_REACH = 2
"""Notches either side whose wrenches a notch's corner stress takes from a chain table of
another length. Two notches away, in the 3-notch chains inside the stress domain (u/r_o
0.6 and 1.5 nodes), a unit wrench loads a notch's corners 0.1 % median, 2.3 % p90 and
13.6 % at most of its own unit wrench (on the shortest rings, u/r_o 0.1, up to 2.8x);
further away it was not measured (no longer chain with corner stresses yet)."""


def _corner_rows(count: int, source: int) -> list[tuple[int, int]]:
    """(row of the `source`-notch chain, its column offset) for each notch of a `count`-notch
    chain without a table of its own: notch j takes the source's row j when it is among the
    source's first source // 2 notches, the source's row as far from the tip when it is
    nearer the tip than that (the nearer end first), else the middle row; row j's column
    j + d is the source row's column r + d."""
    middle = source // 2
    rows = []
    for j in range(count):
        from_tip = count - 1 - j
        if from_tip < j and from_tip < source - 1 - middle:
            rows.append((source - 1 - from_tip, j))
        elif j < middle:
            rows.append((j, j))
        elif from_tip < source - 1 - middle:
            rows.append((source - 1 - from_tip, j))
        else:
            rows.append((middle, j))
    return [(r, r - j) for r, j in rows]


def corner_influence(corr: Corrections, fam: str, groups: np.ndarray) -> np.ndarray | None:
    """(N, N, 2, 2, 3) ê[j, k, face, edge, load]: the whole FE chain's corner stress of notch
    j per unit wrench carried by notch k (faces proximal/distal, edges `CORNER_EDGES`, loads
    `CORNER_LOADS`, each over its analytic scale), every notch read at its own groups. A
    chain whose length has a table takes it; the others the rows of the shortest longer
    chain, else the longest (5 notches: two take the 3-notch chain's end rows, four and
    more the 5-notch chain's, `_corner_rows`), within `CORNER_REACH` notches. None without
    tables (or a single notch)."""
    tables = corr.corners.get(fam, {})
    count = len(groups)
    if count < 2 or not tables or not np.isfinite(groups).all():
        return None
    longer = [k for k in tables if k >= count]  # the shortest chain as long, else the longest
    source = min(longer) if longer else max(tables)
    table = tables[source]
    # (N groups, source rows, source columns, face, edge, load), row j read at notch j's groups
    got = table.stacked(table.weights(groups)).reshape(count, source, source, 2, 2, 3)
    if source == count:
        return got[np.arange(count), np.arange(count)]
    out = np.zeros((count, count, 2, 2, 3))
    for j, (row, shift) in enumerate(_corner_rows(count, source)):
        k = np.arange(max(0, j - CORNER_REACH), min(count, j + CORNER_REACH + 1))
        k = k[(k + shift >= 0) & (k + shift < source)]
        out[j, k] = got[j, row, k + shift]
    return out


_CACHE: BuildCache[NotchCorrection] = BuildCache(256)


def notch_correction(design: Design, sections: tuple[NotchSection, ...]) -> NotchCorrection:
    """The corrections of every notch of a design (cached on `Design.mechanics_key`)."""
    return _CACHE.get(design.mechanics_key(), lambda: _build(design, sections))


def _build(design: Design, sections: tuple[NotchSection, ...]) -> NotchCorrection:
    n = design.notches
    count = n.count
    widths = np.array(n.widths, dtype=float)
    youngs = design.material.youngs_modulus
    r_o = design.tube.outer_radius
    depth = np.array([section_depth(s) for s in sections])
    groups = np.array(
        [
            [
                (s.outer_radius - s.inner_radius) / s.outer_radius,
                cut_parameter(s),
                h / r_o,
                _ring(n.spacings, j, count) / r_o,
            ]
            for j, (s, h) in enumerate(zip(sections, widths, strict=True))
        ]
    )
    slender = widths / depth
    mode = design.model.correction
    corr = load_corrections()
    fam = family(sections[0])
    messages, margins = _domain(corr, fam, groups, slender, count)
    ones = np.ones(count)
    periodic = corr.table(fam, "periodic")
    if mode == "none" or periodic is None:
        return NotchCorrection(
            correction=mode,
            version="" if mode == "none" else corr.version,
            bend_k=np.zeros(count),
            bend_root=np.zeros(count),
            transverse_length=widths.copy(),
            torsion_factor=ones,
            chain_factor=ones,
            shear_compliance=np.zeros(count),
            twist_coupling=np.zeros((count, count)),
            periodic_torsion=ones,
            stress_torsion=np.ones((count, 2)),
            stress_bending=np.ones((count, 2)),
            corner_shear=True,
            corner_stress=None,
            rings_elastic=False,
            valid=not messages,
            messages=tuple(messages),
            groups=groups,
            slenderness=slender,
            domain_margin=margins,
            band={},
            stress_model="",
        )
    k = np.zeros(count)
    k_x = np.zeros(count)
    f_t = np.ones(count)
    shear = np.zeros(count)
    r_t = np.ones((count, 2))
    r_m = np.ones((count, 2))
    at = np.flatnonzero(np.isfinite(groups).all(axis=1))
    # the interior table at every notch: the interior notches' values and the scale of the
    # twist coupling; its stencil serves every table on the same grid
    reads = _At.of(periodic, groups[at]) if len(at) else None
    inner = _lookup(corr, fam, "periodic", reads) if reads is not None else {}
    f_periodic = np.ones(count)
    if reads is not None:
        # unclipped: the FE cell's own compliance, what the build divided γ by
        f_periodic[at] = np.exp(inner["log_torsion"])
    where = np.array([_position(int(j), count) for j in at])
    for position in POSITIONS:
        rows = at[where == position]
        if len(rows) == 0 or reads is None:
            continue
        if position == "periodic":
            got = {q: v[where == position] for q, v in inner.items()}
        else:
            got = _lookup(corr, fam, position, reads.rows(np.flatnonzero(where == position)))
        k[rows] = got["k_bend"]
        k_x[rows] = got["k_transverse"]
        f_t[rows] = np.exp(got["log_torsion"])
        shear[rows] = np.exp(got["log_shear"]) / (youngs * r_o)
        r_t[rows] = np.column_stack([got["stress_torsion_proximal"], got["stress_torsion_distal"]])
        r_m[rows] = np.column_stack([got["stress_bending_proximal"], got["stress_bending_distal"]])
    i_bend = np.array([s.i_bend for s in sections])
    # the compliances may only grow: an FE cell is never stiffer than the rigid-ring beam
    k = np.maximum(k, 0.0)
    k_x = np.maximum(k_x, 0.0)
    f_t = np.maximum(f_t, 1.0)
    # then the whole chain moves twist between neighbours (a factor of the cells' f_t)
    chain = np.ones(count)
    chain[at] = chain_factors(corr, fam, groups[at]) if len(at) == count else 1.0
    f_t = f_t * chain
    coupling = np.zeros((count, count))
    if len(at) == count:
        coupling = twist_couplings(corr, fam, groups)
    corners = None
    if corr.stress_model != "tables":  # the ratio tables did not validate (§13.4)
        r_t, r_m = np.ones((count, 2)), np.ones((count, 2))
    band, stress_model = dict(corr.band), corr.stress_model
    if corr.stress_model == "chains":
        if len(at) == count and sections[0].pattern == "bilateral":
            corners = corner_influence(corr, fam, groups)
        if corners is None:  # no FE chains for it: the analytic σ_z and its FE bound
            band["stress"], stress_model = corr.analytic_bound, "bound"
    return NotchCorrection(
        correction="fea",
        version=corr.version,
        bend_k=k,
        bend_root=k * depth / (youngs * i_bend),
        transverse_length=widths + k_x * depth,
        torsion_factor=f_t,
        chain_factor=chain,
        shear_compliance=shear,
        twist_coupling=coupling,
        periodic_torsion=f_periodic,
        stress_torsion=r_t,
        stress_bending=r_m,
        corner_shear=False,
        corner_stress=corners,
        rings_elastic=True,
        valid=not messages,
        messages=tuple(messages),
        groups=groups,
        slenderness=slender,
        domain_margin=margins,
        band=band,
        stress_model=stress_model,
    )
