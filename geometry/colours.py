"""Vertex colours of the review mesh on fixed, documented scales, and their legend (text + PNG).

Colour tables as numpy arrays (viridis from trimesh's shipped table, no matplotlib), a PIL legend image; must not move vertices or write files.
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
        for value in (0.0, e, r):
            x = round(value / top * (width - 1))
            draw.line([x, 4 + bar, x, 32], fill=(0, 0, 0))
            label = scale.format_value(value)
            draw.text((min(max(x - 10, 0), width - 40), 34), label, fill=(0, 0, 0))
        draw.text((2, 48), scale.quantity, fill=(0, 0, 0))
    buffer = io.BytesIO()
    image.save(buffer, format="PNG")
    return Legend(text=text, png=buffer.getvalue())


def _ramp(stops: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Piecewise-linear interpolation of evenly spaced sRGB stops at t in [0, 1]."""
    x = np.linspace(0.0, 1.0, len(stops))
    return np.stack([np.interp(t, x, stops[:, c]) for c in range(3)], axis=-1).round()
