"""Rendered views of the bent, coloured review assembly (the tube and gripper of the
review GLB, `app/dashboard/_downloads.py` `review_file`) for the report, drawn by the
software renderer `geometry.render`, and the colour legend of the mode.
"""

from __future__ import annotations

from dataclasses import dataclass

from notchtube.geometry.colours import (
    Legend,
    governing_scale,
    legend,
    strain_scale,
    utilisation_scale,
)
from notchtube.geometry.export import deformed_assembly
from notchtube.geometry.render import View, render
from notchtube.geometry.review import vertex_colours
from notchtube.geometry.tube import tube_mesh
from notchtube.solvers.bending import State

VIEWS = (
    View("bending plane, seen from −y", (0.0, 1.0, 0.0)),
    View("three-quarter view from −y, inside of the bend", (-0.55, 1.0, -0.45)),
    View("three-quarter view from +y, outside of the bend", (0.7, -1.0, -0.45)),
)
"""The report's cameras (the tube axis is z, the bending cable on +x, beams on ±y)."""
VIEW_SIZE = (640, 480)
"""Pixels of each view."""


@dataclass(frozen=True, eq=False)
class RenderedView:
    """One PNG view of the review assembly."""

    caption: str
    png: bytes
    width: int
    height: int
    pixels_per_mm: float


def mode_legend(state: State, mode: str) -> Legend:
    """The legend (text and PNG colour bar) of a colour mode on its fixed scale ("sections"
    and any mode without a scale: the sections palette)."""
    design = state.design
    scales = {
        "governing": governing_scale,
        "utilisation": utilisation_scale,
        "strain": strain_scale,
    }
    maker = scales.get(mode)
    return legend(None if maker is None else maker(design))


def review_views(state: State, mode: str) -> list[RenderedView]:
    """The VIEWS of the tube bent to the pose of `state`, coloured per vertex by `mode`
    exactly as the review GLB, with the gripper at its jaw angle."""
    design = state.design
    colours = vertex_colours(tube_mesh(design), state, mode)
    meshes = deformed_assembly(design, state.chain, colours)
    out = []
    for view in VIEWS:
        image = render(meshes, view, *VIEW_SIZE)
        out.append(
            RenderedView(view.name, image.png, image.width, image.height, image.pixels_per_unit)
        )
    return out
