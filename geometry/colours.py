"""Colours of the tube on fixed, documented scales, and their legend (text + PNG): the one
place that turns results into colours, for the dashboard's scene and the review GLB.

- scales: stress utilisation, |bending strain| and the governing criterion (the worse of
  the knocked-down stress utilisation and the strain utilisation, per notch);
- bands: each notch with the halves of its neighbouring rings (the bending region
  coloured continuously; base and tip stay neutral);
- `legend`: a PNG colour bar with labelled ticks.

Colour tables as numpy arrays (viridis from trimesh's shipped table, no matplotlib), a PIL
legend image; must not move vertices or write files.
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.tube import TubeMesh
from notchtube.solvers.design import Design
from notchtube.solvers.material import TwoDomainLaw
from trimesh.resources import get_json

VIRIDIS = 255.0 * np.asarray(get_json("color_map.json.gzip")["viridis"], dtype=float)
"""(256, 3) sRGB of matplotlib's viridis (the table trimesh ships), 0 -> 1: the elastic band."""
PLATEAU = np.array([[253, 174, 97], [244, 109, 67], [215, 48, 39], [165, 0, 38]], dtype=float)
"""sRGB stops of the warm band (ColorBrewer RdYlBu's warm half): the superelastic plateau."""
OVERSTRAIN = np.array([255, 0, 255], dtype=np.uint8)
"""Magenta: beyond the recoverable strain."""
UNKNOWN = np.array([128, 128, 128], dtype=np.uint8)
"""Grey: no value (NaN)."""
NEUTRAL = np.array([205, 205, 212], dtype=np.uint8)
"""Light grey of the rigid base and tip (and of the rings outside the bands)."""
RING_COLOURS = np.array([[200, 200, 200], [150, 150, 150]], dtype=np.uint8)
"""Sections mode: base, rings and tip alternate these greys."""
NOTCH_COLOURS = np.array([[31, 119, 180], [255, 127, 14]], dtype=np.uint8)
"""Sections mode: notches alternate blue and orange."""


@dataclass(frozen=True)
class ColourScale:
    """A fixed scale for one scalar field (of |value|).

    From 0 to `elastic_limit` a viridis sequence (dark blue -> yellow); from there to
    `recoverable_limit` a warm band (orange -> dark red: the superelastic plateau); beyond
    it flat magenta (a warning: the strain is no longer recovered). NaN shows grey.
    """

    quantity: str
    """What is coloured, e.g. "utilisation" or "strain"."""
    elastic_limit: float
    """End of the viridis band (utilisation 1, or the first-yield strain)."""
    recoverable_limit: float
    """End of the warm band (the recoverable-strain equivalent); >= elastic_limit."""
    label: str
    """Human-readable name with its definition."""
    percent: bool = False
    """Show values as percent in the legend (strains)."""

    def describe(self) -> str:
        """One paragraph saying what each colour means."""
        e, r = self.format_value(self.elastic_limit), self.format_value(self.recoverable_limit)
        if self.recoverable_limit <= self.elastic_limit:  # one limit: pass below, fail above
            return (
                f"{self.label}: 0 to {e} passes (viridis, dark blue to yellow); above {e} "
                "fails (magenta)."
            )
        return (
            f"{self.label}: 0 to {e} elastic (viridis, dark blue to yellow); {e} to {r} "
            f"superelastic plateau (orange to dark red); above {r} beyond the recoverable "
            "strain (magenta). Rings are rigid and show 0."
        )

    def format_value(self, value: float) -> str:
        """A value as the legend prints it."""
        return f"{100 * value:.3g} %" if self.percent else f"{value:.3g}"


@dataclass(frozen=True)
class Legend:
    """A legend for the review mesh."""

    text: str
    """What the colours mean."""
    png: bytes
    """A small PNG image of the colour bar with labels."""


def strain_scale(design: Design) -> ColourScale:
    """|Axial strain|: elastic to first yield sigma_y / E1, plateau to the recoverable strain."""
    m = design.material
    return ColourScale(
        quantity="strain",
        elastic_limit=m.yield_strain,
        recoverable_limit=max(m.recoverable_strain, m.yield_strain),
        label="|bending strain|",
        percent=True,
    )


def utilisation_scale(design: Design) -> ColourScale:
    """Utilisation sigma / (sigma_y / SF): elastic band to 1, plateau band to the utilisation
    of the stress at the recoverable strain on the two-domain law, SF sigma(eps_r) / sigma_y."""
    m = design.material
    stress = float(TwoDomainLaw.from_material(m).stress(np.array(m.recoverable_strain)))
    limit = stress / design.allowable_stress
    return ColourScale(
        quantity="utilisation",
        elastic_limit=1.0,
        recoverable_limit=max(limit, 1.0),
        label="utilisation (stress / allowable, allowable = first yield / safety factor)",
    )


def governing_scale(design: Design) -> ColourScale:
    """Governing utilisation in %: viridis from 0 to 100 % (passes), flat magenta above
    (fails). 100 % is the stress limit (allowable after the model knock-down) or the
    recoverable strain, whichever a notch reaches first."""
    knock = stress_knock_down(design)
    eps_r = 100.0 * design.material.recoverable_strain
    stress = (
        f"stress x {knock:.3g} knock-down / allowable" if knock != 1.0 else "stress / allowable"
    )
    return ColourScale(
        quantity="governing",
        elastic_limit=1.0,
        recoverable_limit=1.0,
        label=f"governing utilisation (worse of {stress} and strain / {eps_r:.3g} % recoverable)",
        percent=True,
    )


def stress_knock_down(design: Design) -> float:
    """Factor the check applies to the model's stress utilisation before its verdict (the
    FEA-corrected model's validation band, `NotchCorrection.knock_downs`; 1 for the paper
    model)."""
    from notchtube.solvers.bending import segment_model

    return float(segment_model(design).correction.knock_downs[0])


@dataclass(frozen=True, eq=False)
class GoverningField:
    """Per-notch utilisation of both criteria at one pose and which one governs (base
    first; fractions, 1 = at the limit)."""

    stress: np.ndarray
    """(N,) stress utilisation x knock-down: sigma_vm K / (sigma_y / SF) under the
    transverse tip load, as the check judges it."""
    strain: np.ndarray
    """(N,) |bending strain| / recoverable strain (closure strain once a notch closes)."""
    knock_down: float
    """K applied to the stress utilisation."""

    @property
    def value(self) -> np.ndarray:
        """(N,) the worse of the two."""
        return np.maximum(self.stress, self.strain)

    @property
    def strain_governs(self) -> np.ndarray:
        """(N,) bool, the strain criterion is the worse one."""
        return self.strain > self.stress

    def caption(self) -> str:
        """Which criterion governs where, e.g. "notches 1-4: stress; 5-12: strain"."""
        names = np.where(self.strain_governs, "strain", "stress")
        runs: list[tuple[int, int, str]] = []
        for j, name in enumerate(names):
            if runs and runs[-1][2] == name:
                runs[-1] = (runs[-1][0], j, name)
            else:
                runs.append((j, j, str(name)))
        if len(runs) == 1:
            return f"all notches: {runs[0][2]} governs"
        parts = []
        for first, last, name in runs:
            span = f"{first + 1}" if first == last else f"{first + 1}–{last + 1}"
            parts.append(f"{'notch' if first == last else 'notches'} {span}: {name}")
        return "; ".join(parts)


def governing_field(
    design: Design, stress_utilisation: np.ndarray, strains: np.ndarray
) -> GoverningField:
    """The governing criterion per notch from the pose's stress utilisation (N,) (model
    value, before the knock-down) and bending strains (N,) (fractions)."""
    knock = stress_knock_down(design)
    stress = knock * np.abs(np.asarray(stress_utilisation, dtype=float))
    strain = np.abs(np.asarray(strains, dtype=float)) / design.material.recoverable_strain
    if stress.shape != strain.shape:
        raise GeometryError(f"colours: {stress.size} stress values for {strain.size} notch strains")
    return GoverningField(stress=stress, strain=strain, knock_down=knock)


RING_SNAP_FRACTION = 0.2
"""A ring's band boundary moves to a mesh vertex level this close to the ring's middle
(fraction of the ring length), so the rings need not be re-cut."""


def band_edges(
    piece_starts: np.ndarray, piece_lengths: np.ndarray, levels: np.ndarray | None = None
) -> np.ndarray:
    """(N+1,) mm, straight z of the band boundaries: band j (0-based) runs from the middle
    of the ring before notch j to the middle of the ring after it; the first band starts at
    notch 1's proximal face and the last ends at notch N's distal face (base and tip are
    rigid and outside every band). With `levels` (the z of a mesh's vertex loops, mm),
    each ring's boundary is the level nearest its middle when one lies within
    RING_SNAP_FRACTION of the ring length."""
    starts = np.asarray(piece_starts, dtype=float)
    lengths = np.asarray(piece_lengths, dtype=float)
    notch_start, notch_end = starts[1::2], starts[1::2] + lengths[1::2]
    middles = starts[2:-1:2] + 0.5 * lengths[2:-1:2]
    if levels is not None and len(levels) and len(middles):
        grid = np.unique(np.asarray(levels, dtype=float))
        at = np.clip(np.searchsorted(grid, middles), 1, len(grid) - 1)
        near = np.where(middles - grid[at - 1] <= grid[at] - middles, grid[at - 1], grid[at])
        close = np.abs(near - middles) <= RING_SNAP_FRACTION * lengths[2:-1:2] + 1e-12
        middles = np.where(close, near, middles)
    return np.concatenate([notch_start[:1], middles, notch_end[-1:]])


def mesh_band_edges(mesh: TubeMesh) -> np.ndarray:
    """`band_edges` of a tube mesh, ring boundaries on its vertex levels (the scene and the
    review GLB band a mesh the same way)."""
    return band_edges(mesh.piece_starts, mesh.piece_lengths, mesh.vertices[:, 2])


def band_of(z: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(n,) int, the band (0-based notch) holding each straight z (mm), -1 on the base or
    the tip; a z exactly on a ring's middle belongs to the distal band."""
    k = np.searchsorted(edges, np.asarray(z, dtype=float), side="right") - 1
    inside = (k >= 0) & (k < len(edges) - 1)
    return np.where(inside, k, -1)


def band_colours(values: np.ndarray, scale: ColourScale) -> np.ndarray:
    """(N+1, 3) uint8: the colour of each band's value (N,) on `scale`, then NEUTRAL for
    the rigid base and tip (the layout of the dashboard's band parts)."""
    rgb = scalar_colours(np.asarray(values, dtype=float), scale)[:, :3]
    return np.vstack([rgb, NEUTRAL[None]])


def scalar_colours(values: np.ndarray, scale: ColourScale) -> np.ndarray:
    """(n, 4) uint8 RGBA of |values| on `scale` (NaN -> grey)."""
    raw = np.abs(np.asarray(values, dtype=float)).ravel()
    v = np.nan_to_num(raw, nan=0.0)
    e, r = scale.elastic_limit, scale.recoverable_limit
    out = np.empty((v.size, 4), dtype=np.uint8)
    out[:, 3] = 255
    out[:, :3] = _ramp(VIRIDIS, np.clip(v / e, 0.0, 1.0))
    warm = v > e
    if r > e:
        out[warm, :3] = _ramp(PLATEAU, np.clip((v[warm] - e) / (r - e), 0.0, 1.0))
    out[v > r, :3] = OVERSTRAIN
    out[np.isnan(raw), :3] = UNKNOWN
    return out


def piece_colours(piece_index: np.ndarray) -> np.ndarray:
    """(n, 4) uint8 RGBA: rings alternate two greys, notches alternate blue and orange."""
    k = np.asarray(piece_index)
    out = np.empty((k.size, 4), dtype=np.uint8)
    out[:, 3] = 255
    notch = k % 2 == 1
    out[notch, :3] = NOTCH_COLOURS[((k[notch] - 1) // 2) % 2]
    out[~notch, :3] = RING_COLOURS[(k[~notch] // 2) % 2]
    return out


def notch_field(mesh: TubeMesh, per_notch: np.ndarray, ring_value: float = 0.0) -> np.ndarray:
    """Per-vertex values from one value per notch (base first); ring vertices get
    `ring_value`. Vertices on a notch end belong to the ring, so colours fade there."""
    values = np.asarray(per_notch, dtype=float)
    if values.shape != (mesh.notch_count,):
        raise GeometryError(f"colours: need {mesh.notch_count} notch values, got {values.size}")
    table = np.full(len(mesh.piece_starts), float(ring_value))
    table[1::2] = values
    return table[mesh.piece_index]


def legend_ticks(scale: ColourScale) -> tuple[float, ...]:
    """Values labelled under the colour bar: 0, the band limits, and halfway to the first
    limit when the bar has only one (the governing scale)."""
    e, r = scale.elastic_limit, scale.recoverable_limit
    if r <= e:
        return (0.0, 0.5 * e, e)
    return (0.0, e, r)


def legend(scale: ColourScale | None) -> Legend:
    """Text and a 320 x 64 PNG legend of `scale` (None: the sections palette)."""
    from PIL import Image, ImageDraw

    width, bar = 320, 24
    image = Image.new("RGB", (width, 64), (255, 255, 255))
    draw = ImageDraw.Draw(image)
    if scale is None:
        text = (
            "sections: base, rings and tip in alternating greys; notches alternately blue "
            "and orange"
        )
        swatches = [RING_COLOURS[0], NOTCH_COLOURS[0], RING_COLOURS[1], NOTCH_COLOURS[1]]
        names = ["ring", "notch", "ring", "notch"]
        step = width // len(swatches)
        for i, (colour, name) in enumerate(zip(swatches, names, strict=True)):
            draw.rectangle([i * step, 4, (i + 1) * step - 4, 4 + bar], fill=tuple(colour))
            draw.text((i * step + 2, 34), name, fill=(0, 0, 0))
    else:
        text = scale.describe()
        e, r = scale.elastic_limit, scale.recoverable_limit
        top = r * 1.25 if r > 0 else 1.0
        values = np.linspace(0.0, top, width)
        strip = scalar_colours(values, scale)[:, :3]
        image.paste(Image.fromarray(np.repeat(strip[None], bar, axis=0)), (0, 4))
        for value in legend_ticks(scale):
            x = round(value / top * (width - 1))
            draw.line([x, 4 + bar, x, 32], fill=(0, 0, 0))
            label = scale.format_value(value)
            draw.text((min(max(x - 10, 0), width - 40), 34), label, fill=(0, 0, 0))
        if r <= e:  # one limit: say what lies beyond it
            x = round(e / top * (width - 1)) + 6
            draw.text((x, 10), "FAIL", fill=(255, 255, 255))
            draw.text((2, 10), "pass", fill=(255, 255, 255))
        draw.text((2, 48), scale.quantity, fill=(0, 0, 0))
    buffer = io.BytesIO()
    image.save(buffer, format="PNG")
    return Legend(text=text, png=buffer.getvalue())


def _ramp(stops: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Piecewise-linear interpolation of evenly spaced sRGB stops at t in [0, 1]."""
    x = np.linspace(0.0, 1.0, len(stops))
    return np.stack([np.interp(t, x, stops[:, c]) for c in range(3)], axis=-1).round()
