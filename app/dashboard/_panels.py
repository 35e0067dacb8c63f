"""The dashboard's GUI folders for one browser tab: inputs, live results, status, files.

Builds handles on a client's GUI and forwards every user action to the session's
`PanelActions`; callbacks only record or enqueue, they never solve, mesh or export.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import viser
from notchtube.app.dashboard._controls import (
    ACTUATION_CONTROLS,
    DESIGN_CONTROLS,
    GRIPPER_CONTROLS,
    LOAD_CONTROLS,
    Control,
    offered,
)
from notchtube.geometry.review import COLOUR_MODES
from notchtube.solvers.design import Design, preset_names

"""Tube colour modes offered in the View folder."""

BRANCHES = ("loading", "unloading")
"""Friction branches of the bending cable."""

EXPORT_FORMATS = ("stl", "3mf", "glb", "dxf", "svg")
"""Manufacturing/review downloads (as `notchtube export` writes them)."""


class PanelActions(Protocol):
    """What the panels ask of their session (all cheap: they record and wake workers)."""

    def changed(self) -> None:
        """Some input moved: re-read the panels on the worker."""

    def load_preset(self, name: str) -> None:
        """Replace the design by a shipped preset."""

    def upload_design(self, filename: str, content: bytes) -> None:
        """Replace the design by an uploaded TOML/JSON file."""

    def download_design(self, json_format: bool) -> None:
        """Send the current design file to the browser."""

    def export(self, fmt: str) -> None:
        """Send a manufacturing/review file (one of EXPORT_FORMATS) to the browser."""


@dataclass(frozen=True)
class ViewOptions:
    """Per-tab options that change what is shown, not the design."""

    unloading: bool
    """Solve on the unloading branch (friction reversed)."""
    colour_mode: str
    """One of COLOUR_MODES."""
    show_ghost: bool
    """Draw the straight as-cut tube faintly."""
    show_cables: bool
    """Draw the bending and gripper cables."""


class Panels:
    """All GUI handles of one tab, built in the client's GUI."""

    def __init__(self, gui: viser.GuiApi, design: Design, actions: PanelActions) -> None:
        self.gui = gui
        self.controls: dict[str, Control] = {}
        changed = actions.changed

        self.status = gui.add_markdown("Starting…")
        with gui.add_folder("Results", expand_by_default=True):
            self.results = gui.add_markdown("Solving…")
            self.check_text = gui.add_markdown("*Stress check: running…*")
            self.legend_image = gui.add_image(
                np.full((8, 320, 3), 255, np.uint8), label="Colour legend", format="png"
            )
            self.legend = gui.add_markdown("")
            with gui.add_folder("Per-notch", expand_by_default=False):
                self.notch_table = gui.add_markdown("")
        with gui.add_folder("Actuation", expand_by_default=True):
            self._add(ACTUATION_CONTROLS, design, changed)
            self.branch = gui.add_dropdown(
                "Branch",
                BRANCHES,
                initial_value="loading",
                hint="loading: cable pulled in; unloading: released",
            )
            self.branch.on_update(lambda _e: changed())
        with gui.add_folder("Design", expand_by_default=True):
            for title, specs in DESIGN_CONTROLS:
                with gui.add_folder(title, expand_by_default=title == "Notches"):
                    self._add(specs, design, changed)
        with gui.add_folder("Gripper", expand_by_default=False):
            self._add(GRIPPER_CONTROLS, design, changed)
            self.gripper_report = gui.add_markdown("")
        with gui.add_folder("Load", expand_by_default=False):
            self._add(LOAD_CONTROLS, design, changed)
        with gui.add_folder("View", expand_by_default=False):
            self.colour_mode = gui.add_dropdown(
                "Colour by", COLOUR_MODES, initial_value="utilisation"
            )
            self.show_ghost = gui.add_checkbox("Straight ghost", True)
            self.show_cables = gui.add_checkbox("Cables", True)
            for handle in (self.colour_mode, self.show_ghost, self.show_cables):
                handle.on_update(lambda _e: changed())
        self.plots_folder = gui.add_folder("Plots", expand_by_default=False)
        self.tools_folder = gui.add_folder("Tools", expand_by_default=False)
        with gui.add_folder("Files", expand_by_default=False):
            self._build_files(design, actions)

    # -- construction -------------------------------------------------------------------
    def _add(self, specs: Any, design: Design, changed: Any) -> None:
        for spec in specs:
            self.controls[spec.key] = Control.add(self.gui, spec, design, changed)

    def _build_files(self, design: Design, actions: PanelActions) -> None:
        gui = self.gui
        names = tuple(preset_names())
        self.preset_names = names
        """The presets offered (the only names `load_preset` accepts)."""
        self.preset = gui.add_dropdown("Preset", names, initial_value=names[0])
        load = gui.add_button("Load preset")
        load.on_click(lambda _e: actions.load_preset(self.preset.value))
        self.upload = gui.add_upload_button(
            "Upload design (TOML/JSON, ≤ 1 MB)", mime_type=".toml,.json,application/json,text/plain"
        )
        self.upload.on_upload(
            lambda _e: actions.upload_design(self.upload.value.name, self.upload.value.content)
        )
        toml = gui.add_button("Download design (TOML)")
        toml.on_click(lambda _e: actions.download_design(False))
        json_button = gui.add_button("Download design (JSON)")
        json_button.on_click(lambda _e: actions.download_design(True))
        for fmt in EXPORT_FORMATS:
            button = gui.add_button(f"Download {fmt.upper()}")
            button.on_click(lambda _e, f=fmt: actions.export(f))
        review = gui.add_button("Download review GLB (bent, coloured)")
        review.on_click(lambda _e: actions.export("review"))
        self.files_status = gui.add_markdown("")

    # -- reading ------------------------------------------------------------------------
    def overrides(self, design: Design) -> dict[str, Any]:
        """Dotted keys the user moved away from `design` (may raise DesignError)."""
        out: dict[str, Any] = {}
        for key, control in self.controls.items():
            changed, value = control.override(design)
            if changed:
                out[key] = value
        return out

    def options(self) -> ViewOptions:
        """The current view options (DesignError for a value the panel did not offer)."""
        branch = offered("Branch", self.branch.value, BRANCHES)
        return ViewOptions(
            unloading=branch == "unloading",
            colour_mode=offered("Colour by", self.colour_mode.value, COLOUR_MODES),
            show_ghost=bool(self.show_ghost.value),
            show_cables=bool(self.show_cables.value),
        )

    def handles(self) -> Iterator[tuple[str, Any]]:
        """(label, handle) of every design control (tests and load scripts)."""
        for control in self.controls.values():
            yield control.spec.label, control.handle

    # -- writing ------------------------------------------------------------------------
    def show_design(self, design: Design) -> None:
        """Make every control display `design` (after a preset/upload/apply)."""
        for control in self.controls.values():
            control.show(design)

    def show_legend(self, image: np.ndarray, text: str) -> None:
        """The colour legend (RGB image) and its explanation under the results."""
        self.legend_image.image = image
        if self.legend.content != text:
            self.legend.content = text

    def show_status(self, text: str) -> None:
        """The one-line status/error message at the top of the panel."""
        if self.status.content != text:
            self.status.content = text
