"""The dashboard's GUI folders for one browser tab: inputs, live results, status, files.

Builds handles on a client's GUI and forwards every user action to the session's
`PanelActions`; callbacks only record or enqueue, they never solve, mesh or export.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import viser
from notchtube.app.dashboard._controls import (
    ACTUATION_CONTROLS,
    DESIGN_CONTROLS,
    GRIPPER_CONTROLS,
    LOAD_CONTROLS,
    Control,
    Edit,
    offered,
)
from notchtube.app.dashboard._edits import Rejected
from notchtube.app.dashboard._feedback import UPLOAD_TOAST_JS, mark_inputs_js
from notchtube.app.dashboard._notch_editor import NotchEditor
from notchtube.app.dashboard._page import PageScript
from notchtube.geometry.review import COLOUR_MODES, DEFAULT_COLOUR_MODE
from notchtube.solvers.design import Design, DesignError, Tube, mean_value, preset_names

"""Tube colour modes offered in the View folder."""

BRANCHES = ("loading", "unloading")
"""Friction branches of the bending cable."""

EXPORT_FORMATS = ("stl", "3mf", "glb", "dxf", "svg")
"""Manufacturing/review downloads (as `notchtube export` writes them)."""
NEW_OD_LABEL = "New outer diameter (mm)"
NEW_ID_LABEL = "New inner diameter (mm)"
CHANGE_TUBE_LABEL = "Change tube"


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

    def change_tube(self, outer_diameter: Any, inner_diameter: Any) -> None:
        """Put the design on a new tube, rescaling the values that depend on it."""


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
            with gui.add_folder("What the colours mean", expand_by_default=False):
                self.legend = gui.add_markdown("")  # the colour bar is over the 3D view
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
                    if title == "Tube":
                        self._build_change_tube(design, actions)
                    if title == "Notches":
                        with gui.add_folder("Per-notch values", expand_by_default=False):
                            self.notch_editor = NotchEditor(gui, design, changed)
        with gui.add_folder("Gripper", expand_by_default=False):
            self._add(GRIPPER_CONTROLS, design, changed)
            self.gripper_report = gui.add_markdown("")
        with gui.add_folder("Load", expand_by_default=False):
            self._add(LOAD_CONTROLS, design, changed)
        with gui.add_folder("View", expand_by_default=False):
            self.colour_mode = gui.add_dropdown(
                "Colour by", COLOUR_MODES, initial_value=DEFAULT_COLOUR_MODE
            )
            self.show_ghost = gui.add_checkbox("Straight outline", True)
            self.show_cables = gui.add_checkbox("Cables", True)
            for handle in (self.colour_mode, self.show_ghost, self.show_cables):
                handle.on_update(lambda _e: changed())
        self.plots_folder = gui.add_folder("Plots", expand_by_default=False)
        self.tools_folder = gui.add_folder("Tools", expand_by_default=False)
        with gui.add_folder("Files", expand_by_default=False):
            self._build_files(design, actions)
        self.upload_toast = PageScript(gui, UPLOAD_TOAST_JS)
        """Rewrites viser's "File uploaded successfully." toast (`_feedback`)."""
        self.marks = PageScript(gui)
        """Outlines rejected inputs in the browser."""

    # -- construction -------------------------------------------------------------------
    def _add(self, specs: Any, design: Design, changed: Any) -> None:
        for spec in specs:
            self.controls[spec.key] = Control.add(self.gui, spec, design, changed)

    def _build_change_tube(self, design: Design, actions: PanelActions) -> None:
        gui, tube = self.gui, design.tube
        hint = "Change tube applies both diameters at once and rescales what depends on them"
        self.new_od = gui.add_number(
            NEW_OD_LABEL, tube.outer_diameter, min=0.01, max=50.0, step=0.01, hint=hint
        )
        self.new_id = gui.add_number(
            NEW_ID_LABEL, tube.inner_diameter, min=0.01, max=50.0, step=0.01, hint=hint
        )
        self._staged_tube: Tube = tube
        button = gui.add_button(
            CHANGE_TUBE_LABEL,
            hint="Both diameters together; notch depth and cable offset scale with the tube, "
            "and whatever else the new tube makes invalid",
        )
        button.on_click(lambda _e: actions.change_tube(self.new_od.value, self.new_id.value))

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
        for label, fmt in (("HTML", "report-html"), ("PDF", "report-pdf")):
            report = gui.add_button(
                f"Download report ({label})",
                hint="Design review of the pose and colours on screen (with the pinned "
                "baseline and this design's FEA, if any)",
            )
            report.on_click(lambda _e, f=fmt: actions.export(f))
        self.files_status = gui.add_markdown("")

    # -- reading ------------------------------------------------------------------------
    def edits(self, design: Design) -> tuple[list[Edit], list[Rejected]]:
        """The inputs the user moved away from `design`: the parsed edits, and the inputs
        whose value cannot be parsed (a malformed list, a value a crafted client sent)."""
        edits: list[Edit] = []
        rejected: list[Rejected] = []
        for key, control in self.controls.items():
            try:
                edit = control.override(design)
            except DesignError as exc:
                rejected.append(Rejected(key, control.spec.label, control.handle.value, exc))
                continue
            if edit is not None:
                edits.append(edit)
        try:
            notch = self.notch_editor.override(design)
        except DesignError as exc:
            value = self.notch_editor.value.value
            rejected.append(Rejected(exc.key, "Value at this notch", value, exc))
            notch = None
        if notch is not None:
            edits = _merge(edits, notch, design)
        return edits, rejected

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
        self.show_ranges(design)

    def show_values(self, base: Design, design: Design, applied: Sequence[Edit]) -> None:
        """After the `applied` edits moved `base` to `design`: each input that still shows
        what the update read (the base's value, or the value entered) shows `design`'s
        value where that differs (the mean of a list another input changed, a shift that
        stopped at a limit). An input moved again since is left for the next update."""
        entered = {e.label: e.entered for e in applied}
        for control in self.controls.values():
            read = entered.get(control.spec.label, control.shown(base))
            if control.handle.value == read and control.shown(design) != read:
                control.show(design)

    def revert(self, keys: Any, design: Design) -> None:
        """Show `design`'s value again in the inputs of the dotted `keys` (rejected
        edits), and outline those inputs in the browser for a few seconds."""
        keys = {key.split("[", 1)[0] for key in keys}
        labels = []
        for key in keys:
            control = self.controls.get(key)
            if control is not None:
                control.show(design)
                labels.append(control.spec.label)
        if any(key.startswith("notches.") for key in keys):
            self.notch_editor.show(design)
            labels.append("Value at this notch")
        if labels:
            self.marks.run(mark_inputs_js(labels))

    def show_ranges(self, design: Design) -> None:
        """Slider ranges, the per-notch editor and the Change tube boxes for the design
        now shown (values the user has moved are left alone)."""
        for control in self.controls.values():
            control.show_range(design)
        self.notch_editor.show(design)
        if design.tube != self._staged_tube:  # a new tube: stage it again
            self._staged_tube = design.tube
            self.new_od.value = design.tube.outer_diameter
            self.new_id.value = design.tube.inner_diameter

    def show_legend(self, text: str) -> None:
        """The long explanation of the colours under the results (the colour bar itself
        is in the overlay of the 3D view, app/dashboard/_overlay.py)."""
        if self.legend.content != text:
            self.legend.content = text

    def show_status(self, text: str) -> None:
        """The one-line status/error message at the top of the panel."""
        if self.status.content != text:
            self.status.content = text


def _merge(edits: list[Edit], notch: Edit, design: Design) -> list[Edit]:
    """`edits` with the per-notch editor's edit; when the key's slider moved too, its
    shift is applied on top of the one changed value (both inputs count)."""
    slider = next((e for e in edits if e.key == notch.key), None)
    if slider is None:
        return [*edits, notch]
    delta = float(slider.entered) - mean_value(design, notch.key)
    values = [v + delta for v in notch.value]
    note = f"{notch.note} {slider.note}".strip()
    both = Edit(notch.key, notch.label, values, notch.entered, note)
    return [both if e is slider else e for e in edits]
