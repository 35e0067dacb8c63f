"""The stop tooth of a notch (`notches.stop_gap`, `notches.stop_width`): its size, where it
closes and whether the laser can cut it.

A notch with a stop gap s > 0 keeps a tooth of material standing in its contact-side
window (the +x window, centred on polar angle 0, where the faces of a notch bending
towards +x touch first; docs/model.md §4). The tooth grows from the proximal face of the
notch along the axis to t = h - s, so the axial gap left between its top and the distal
face is s everywhere across it. Its outer edge at x = r_o lies r_t from the neutral axis,
so rotating the distal face about the neutral-axis line closes the gap at the analysed
closure angle s / r_t (`solvers.sections.notch_closure_angle`). Across the tube the tooth
is bounded like the notch's own walls: radial walls (|phi| <= beta, beta = w / (2 r_o)
for the width w along the outer circumference) or, for parallel-wall notches, the planes
|y| <= r_o sin(beta) of a fixed-direction laser. When s = h (tooth of length 0) the notch
is plain.

This is the one description of the tooth: the tube mesh and the cut pattern
(`geometry.notchcut`, `geometry.cutpattern`) draw it from `stop_teeth`, and design
validation calls `check_stop`. The finite-element model (`solvers.fea`) leaves the tooth
out on purpose: it hangs from one ring and carries no load until it touches the distal
face, so below closure the FE stiffness and stresses are those of the plain notch; the FE
does not model contact, i.e. nothing at or beyond the closure angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from notchtube.solvers.design import Design, DesignError
from notchtube.solvers.sections import (
    _strip_area,
    contact_radius,
    cut_offset,
    window_half_angle,
)

_LENGTH_TOL = 1e-12
"""mm: a tooth shorter than this is no tooth (stop gap equal to the width)."""


@dataclass(frozen=True)
class StopTooth:
    """The stop tooth of a notch; lengths in mm, angles in rad (polar, from +x to +y).
    Pure geometry: identical notches have equal (and equally hashed) teeth."""

    length: float
    """t = h - s, mm: axial length from the notch's proximal face."""
    gap: float
    """s, mm: axial gap between the tooth's top and the notch's distal face."""
    width: float
    """w, mm: width along the outer circumference (`notches.stop_width`)."""
    walls: str
    """"radial" (|phi| <= half_angle) or "parallel" (|y| <= half_width, x > 0)."""
    outer_radius: float
    """r_o, mm."""
    inner_radius: float
    """r_i, mm."""
    contact_radius: float
    """r_t, mm: neutral axis to the tooth's outer edge at x = r_o."""

    @property
    def half_angle(self) -> float:
        """beta = w / (2 r_o), rad: half the polar angle the tooth spans on the outer surface."""
        return 0.5 * self.width / self.outer_radius

    @property
    def half_width(self) -> float:
        """r_o sin(beta), mm: half the tooth's extent along y at the outer surface."""
        return self.outer_radius * math.sin(self.half_angle)

    @property
    def closure_angle(self) -> float:
        """s / r_t, rad: the notch angle at which the distal face meets the tooth."""
        return self.gap / self.contact_radius

    def half_angle_at(self, radius: float) -> float:
        """rad, half the polar angle the tooth spans on the circle of `radius` (mm)."""
        if self.walls == "radial":
            return self.half_angle
        return math.asin(min(1.0, self.half_width / radius))

    @property
    def area(self) -> float:
        """mm^2, the tooth's cross-section (part of the annulus r_i..r_o)."""
        r_o, r_i = self.outer_radius, self.inner_radius
        if self.walls == "radial":
            return self.half_angle * (r_o**2 - r_i**2)
        k = self.half_width
        return _strip_area(r_o, k) - _strip_area(r_i, min(k, r_i))

    def material_fraction(self, radius: float) -> float:
        """Fraction (0..1) of the circle of `radius` (mm) the tooth occupies."""
        return self.half_angle_at(radius) / math.pi


def stop_teeth(design: Design) -> tuple[StopTooth | None, ...]:
    """The stop tooth of every notch, base first (None: plain notch, or s equal to h)."""
    n, t = design.notches, design.tube
    s = n.stop_gap
    out: list[StopTooth | None] = []
    for depth, width in zip(n.depths, n.widths, strict=True):
        length = width - s
        if s <= 0.0 or length <= _LENGTH_TOL:
            out.append(None)
            continue
        r_t = contact_radius(t.outer_radius, t.inner_radius, depth, n.pattern, n.walls)
        out.append(
            StopTooth(
                length=length,
                gap=s,
                width=n.stop_width,
                walls=n.walls,
                outer_radius=t.outer_radius,
                inner_radius=t.inner_radius,
                contact_radius=r_t,
            )
        )
    return tuple(out)


def window_half_angle_at(design: Design, depth: float, radius: float) -> float:
    """rad, half the polar angle the contact-side window of a notch of `depth` spans on the
    circle of `radius` (mm); 0 where the cut does not reach that circle."""
    n, r_o = design.notches, design.tube.outer_radius
    if n.walls == "radial":
        return window_half_angle(r_o, depth, n.pattern, n.walls)
    offset = cut_offset(r_o, depth)  # the window is x > offset
    if offset >= radius:
        return 0.0
    return math.acos(max(-1.0, offset / radius))


def slot_widths(design: Design, depth: float, tooth: StopTooth) -> list[tuple[str, float]]:
    """(where, mm) arc width of the slot the laser cuts on each side of `tooth` in a notch
    of `depth` (mm), on the outer surface and, where the window reaches it, the inner."""
    out = []
    for where, radius in (("OD", tooth.outer_radius), ("ID", tooth.inner_radius)):
        window = window_half_angle_at(design, depth, radius)
        if window > 0.0:
            out.append((where, radius * (window - tooth.half_angle_at(radius))))
    return out


def check_stop(design: Design) -> None:
    """Raise `DesignError` (key, value, limit) unless the laser can cut every stop tooth.

    With s = `notches.stop_gap` > 0: the gap s must be wider than `manufacturing.kerf`; a
    tooth (t = h - s > 0) must be at least `manufacturing.laser_resolution` long, at least
    `manufacturing.min_beam_width` wide (the narrowest material the laser leaves) and leave
    a slot wider than the kerf on both sides, on the outer and inner surface.
    """
    n, mf = design.notches, design.manufacturing
    s = n.stop_gap
    if s <= 0.0:
        return
    if not s > mf.kerf:
        raise DesignError(
            "notches.stop_gap",
            f"{s:g} mm is out of range: a stop gap must be wider than manufacturing.kerf "
            f"{mf.kerf:g} mm (the laser cannot cut a narrower gap), or 0 for a plain notch",
        )
    for j, tooth in enumerate(stop_teeth(design)):
        length = n.widths[j] - s
        if tooth is None:
            continue
        if length < mf.laser_resolution:
            raise DesignError(
                "notches.stop_gap",
                f"{s:g} mm leaves a {length:.4g} mm stop tooth in notch {j + 1} (width "
                f"{n.widths[j]:g} mm); the limit is manufacturing.laser_resolution "
                f"{mf.laser_resolution:g} mm (or a stop gap equal to the width: no tooth)",
            )
        if tooth.width < mf.min_beam_width:
            raise DesignError(
                "notches.stop_width",
                f"{tooth.width:g} mm is out of range: the stop tooth must be at least "
                f"manufacturing.min_beam_width {mf.min_beam_width:g} mm wide",
            )
        for where, slot in slot_widths(design, n.depths[j], tooth):
            if not slot > mf.kerf:
                raise DesignError(
                    "notches.stop_width",
                    f"{tooth.width:g} mm leaves a {max(slot, 0.0):.4g} mm slot at the {where} "
                    f"beside the stop tooth of notch {j + 1}; the limit is a slot wider than "
                    f"manufacturing.kerf {mf.kerf:g} mm (use a narrower tooth)",
                )
