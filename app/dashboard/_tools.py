"""The Tools folder of one tab: compensate (target angle while gripping), calibrate
(upload measured CSV, fit, draw the fit over the data), optimise (background, progress
bar, result beside the current design, one click to apply) and verify with FEA
(background, one FEA at a time across all tabs, comparison table and FE skin).

Callbacks only start background tasks; results are applied through the session's load
path so validation and the latest-wins worker stay in charge of the design.
"""

from __future__ import annotations

import logging
import math
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, Protocol

import numpy as np
import viser
from notchtube.app.dashboard._controls import bounded, offered
from notchtube.app.dashboard._plots import add_xy_plot
from notchtube.app.dashboard._scene import SceneView, fea_skin
from notchtube.app.dashboard._tasks import Task, TaskRunner, TaskStopped
from notchtube.app.dashboard.text import error_text, quoted, safe
from notchtube.app.present import (
    calibrate_markdown,
    compensate_markdown,
    fea_markdown,
    optimise_markdown,
)
from notchtube.solvers.calibrate import MAX_CSV_BYTES
from notchtube.solvers.design import MAX_TENSION_N, Design, DesignError

log = logging.getLogger(__name__)

CSV_UPLOAD_LIMIT = MAX_CSV_BYTES
"""Largest accepted measurement upload, bytes: the calibrate CSV limit (10 MB)."""

FIT_CHOICES = ("youngs_modulus", "friction", "first_yield_stress", "plateau_modulus")
"""Design keys calibration can fit (interfaces.md)."""

FEA_LOCK = threading.Lock()
"""One FEA at a time in this process, across all tabs (a refinement-2 run holds ~2 GB)."""
FEA_MAX_NOTCHES = 5
"""Most proximal notches the dashboard models (the FE cost grows with each)."""
FEA_BUSY = "**Busy:** another tab is running an FEA; try again when it is done."
FEA_REFINEMENTS = ("1", "2")
"""Mesh refinements offered (2 holds ~2 GB; nothing finer is accepted)."""
STOCK_CHOICES = ("design tube", "stock catalogue")
"""Tube sources of the optimiser."""
TARGET_RANGE_DEG = (0.1, 359.0)
"""Offered range of the compensation target angle, deg."""
GRIP_RANGE_N = (0.0, MAX_TENSION_N)
"""Offered range of the compensation gripping tension, N."""
TOOL_TIME_LIMIT_S = 120.0
"""Time limit of the short tools (compensate, calibrate, exports), s."""
OPTIMISE_TIME_LIMIT_S = 600.0
"""Time limit of an optimisation, s."""
FEA_TIME_LIMIT_S = 300.0
"""Time limit of an FEA (refinement 2 takes 10–20 s alone), s."""


class ToolHost(Protocol):
    """What the tools need from their session."""

    @property
    def design(self) -> Design:
        """The last good design."""

    def load(self, make: Callable[[], Design], source: str) -> None:
        """Replace the design on the worker (validated there)."""

    @property
    def scene(self) -> SceneView:
        """The tab's 3D scene (the FE skin goes there)."""


def changes(before: Design, after: Design) -> dict[str, Any]:
    """Dotted keys whose values differ from `before` to `after` (name excluded)."""
    out: dict[str, Any] = {}
    old, new = before.to_dict(), after.to_dict()
    for section, values in new.items():
        if not isinstance(values, dict):
            continue
        for key, value in values.items():
            if old[section][key] != value:
                out[f"{section}.{key}"] = value
    return out


class ToolsPanel:
    """GUI and background jobs of the Tools folder."""

    def __init__(self, gui: viser.GuiApi, folder: Any, host: ToolHost, name: str) -> None:
        self.gui = gui
        self.host = host
        self.tasks = TaskRunner(f"{name}-tools", self._task_failed, TOOL_TIME_LIMIT_S)
        """Short jobs (compensate, calibrate, exports); one at a time."""
        self.optimiser = TaskRunner(f"{name}-optimiser", self._task_failed, OPTIMISE_TIME_LIMIT_S)
        """The optimisation (long; runs beside the short jobs)."""
        self.fea = TaskRunner(f"{name}-fea", self._task_failed, FEA_TIME_LIMIT_S)
        """The FEA verification (long; also limited to one in the process by FEA_LOCK)."""
        self._texts: dict[str, Any] = {}
        """Task label (its first word) -> markdown handle its failures are shown in."""
        self._results: dict[str, dict[str, Any]] = {}
        """Tool name -> dotted-key changes its result would apply to the current design."""
        self._fit_plot: Any = None
        design = host.design
        with folder:
            with gui.add_folder("Compensate", expand_by_default=False):
                self.target = gui.add_number(
                    "Target angle (deg)",
                    60.0,
                    min=TARGET_RANGE_DEG[0],
                    max=TARGET_RANGE_DEG[1],
                    step=0.5,
                )
                self.grip = gui.add_number(
                    "Gripping tension (N)",
                    float(design.cables.gripper_tension) or 1.0,
                    min=GRIP_RANGE_N[0],
                    max=GRIP_RANGE_N[1],
                    step=0.1,
                )
                gui.add_button("Compensate").on_click(lambda _e: self.compensate())
                self.compensate_text = gui.add_markdown("")
                self.apply_compensation = gui.add_button(
                    "Apply compensated tensions", disabled=True
                )
                self.apply_compensation.on_click(lambda _e: self._apply("compensated"))
            with gui.add_folder("Calibrate", expand_by_default=False):
                self.fit = {
                    key: gui.add_checkbox(f"Fit {key}", key in ("youngs_modulus", "friction"))
                    for key in FIT_CHOICES
                }
                self.csv = gui.add_upload_button(
                    "Upload measured CSV (≤ 10 MB)", mime_type=".csv,text/csv,text/plain"
                )
                self.csv.on_upload(
                    lambda _e: self.calibrate(self.csv.value.name, self.csv.value.content)
                )
                self.calibrate_text = gui.add_markdown(
                    "Columns: `tension_n` and `total_deg` or `notch1_deg` … (optional "
                    "`trial`, `branch`, `gripper_tension_n`)."
                )
                self.fit_folder = gui.add_folder("Fit over data", expand_by_default=True)
                self.apply_calibration = gui.add_button("Apply calibrated values", disabled=True)
                self.apply_calibration.on_click(lambda _e: self._apply("calibrated"))
            with gui.add_folder("Optimise", expand_by_default=False):
                self.stock = gui.add_dropdown("Tubes", STOCK_CHOICES, initial_value="design tube")
                self.optimise_button = gui.add_button("Optimise")
                self.optimise_button.on_click(lambda _e: self.optimise())
                self.progress = gui.add_progress_bar(0.0, animated=False)
                self.optimise_text = gui.add_markdown("")
                self.apply_optimum = gui.add_button("Apply optimum", disabled=True)
                self.apply_optimum.on_click(lambda _e: self._apply("optimum"))
            with gui.add_folder("Verify with FEA", expand_by_default=False):
                self.fea_notches = gui.add_number(
                    "Proximal notches",
                    min(3, self._fea_notch_limit(design)),
                    min=1,
                    max=self._fea_notch_limit(design),
                    step=1,
                )
                self.fea_refinement = gui.add_dropdown(
                    "Refinement (default 1 for speed, ~3 s; 2: 10–20 s, ~2 GB)",
                    FEA_REFINEMENTS,
                    initial_value="1",
                )
                self.fea_show = gui.add_checkbox("Show FE skin (von Mises)", True)
                self.fea_show.on_update(
                    lambda _e: self.host.scene.set_fea_skin_visible(bool(self.fea_show.value))
                )
                self.fea_button = gui.add_button("Run FEA")
                self.fea_button.on_click(lambda _e: self.verify_fea())
                self.fea_progress = gui.add_progress_bar(0.0, animated=False)
                self.fea_text = gui.add_markdown(
                    "Finite-element check of the proximal notches against the analytic model."
                )

    # -- compensate ---------------------------------------------------------------------
    def compensate(self) -> None:
        """Bending tension that holds the target angle with the gripping tension."""
        design = self.host.design
        try:
            target = bounded("Target angle (deg)", self.target.value, *TARGET_RANGE_DEG)
            grip = bounded("Gripping tension (N)", self.grip.value, *GRIP_RANGE_N)
        except DesignError as exc:
            self.compensate_text.content = f"**Error:** {error_text(exc)}"
            return

        def job(task: Task) -> None:
            from notchtube.solvers.compensation import compensate

            self.compensate_text.content = "Computing…"
            try:
                result = compensate(design, target, grip)
            except DesignError as exc:
                self.compensate_text.content = f"**Error:** {error_text(exc)}"
                return
            task.check()
            self._results["compensated"] = {
                "cables.bending_tension": result.bending_tension,
                "cables.gripper_tension": grip,
            }
            self.compensate_text.content = compensate_markdown(result)
            self.apply_compensation.disabled = False

        self._start(self.tasks, "compensate", job, self.compensate_text)

    # -- calibrate ----------------------------------------------------------------------
    def calibrate(self, filename: str, content: bytes) -> None:
        """Fit the checked constants to an uploaded measurement CSV (data only)."""
        if len(content) > CSV_UPLOAD_LIMIT:
            self.calibrate_text.content = (
                f"**Error:** {quoted(filename)} is {len(content) / 1e6:.1f} MB; measurement "
                "files are limited to 10 MB. Nothing was fitted."
            )
            return
        design = self.host.design
        names = [key for key, box in self.fit.items() if box.value is True]

        def job(task: Task) -> None:
            from notchtube.solvers.calibrate import calibrate, parse_measurements

            self.calibrate_text.content = f"Reading {quoted(filename)}…"
            try:  # the parser bounds and checks the file before any fitting starts
                data = parse_measurements(content, design.notches.count)
                task.check()
                self.calibrate_text.content = f"Fitting {', '.join(names) or 'nothing'}…"
                result = calibrate(design, data, fit=names)
            except DesignError as exc:
                self.calibrate_text.content = (
                    f"**Error:** {quoted(filename)}: {error_text(exc)}. Nothing was fitted."
                )
                return
            task.check()
            self._results["calibrated"] = changes(design, result.design)
            self.calibrate_text.content = calibrate_markdown(result)
            self._draw_fit(result.to_dict())
            self.apply_calibration.disabled = False

        self._start(self.tasks, "calibrate", job, self.calibrate_text)

    def _draw_fit(self, report: dict[str, Any]) -> None:
        """Measured and fitted Θ vs tension, per branch (points: data; lines: model)."""
        tension = np.asarray(report["tension_n"], dtype=float)
        measured = np.asarray(report["measured_total_deg"], dtype=float)
        model = np.asarray(report["model_total_deg"], dtype=float)
        unloading = np.array([b == "unloading" for b in report["branch"]])
        order = np.argsort(tension, kind="stable")
        columns = []
        for values in (measured, model):
            for branch in (False, True):
                column = np.where(unloading == branch, values, np.nan)[order]
                columns.append(column)
        data = (tension[order], *columns)
        dots = {"show": True, "size": 7}
        series = (
            {"label": "F_b (N)"},
            {"label": "measured, loading", "stroke": "#1f5fd0", "width": 0, "points": dots},
            {"label": "measured, unloading", "stroke": "#d0701f", "width": 0, "points": dots},
            {"label": "fit, loading", "stroke": "#1f5fd0", "width": 2, "spanGaps": True},
            {
                "label": "fit, unloading",
                "stroke": "#d0701f",
                "width": 2,
                "spanGaps": True,
                "dash": (6, 4),
            },
        )
        if self._fit_plot is not None:
            self._fit_plot.remove()
        with self.fit_folder:
            self._fit_plot = add_xy_plot(
                self.gui, data, series, "Θ: measured and fitted", ("bending tension (N)", "Θ (deg)")
            )

    # -- optimise -----------------------------------------------------------------------
    def optimise(self) -> None:
        """Maximise Θ_max in the background; the result is shown, not applied."""
        design = self.host.design
        try:
            tubes = offered("Tubes", self.stock.value, STOCK_CHOICES)
        except DesignError as exc:
            self.optimise_text.content = f"**Error:** {error_text(exc)}"
            return
        stock = "default" if tubes == "stock catalogue" else None

        def job(task: Task) -> None:
            from notchtube.solvers.optimise import optimise
            from notchtube.solvers.stress import check

            progress = self._reporter(self.progress, self.optimise_text, "Optimising", task)
            with self._busy(self.optimise_button, self.progress):
                try:
                    result = optimise(design, stock=stock, progress=progress)
                except DesignError as exc:
                    self.optimise_text.content = f"**Error:** {error_text(exc)}"
                    return
            current = math.degrees(check(design).bending_angle_max)
            task.check()
            self._results["optimum"] = changes(design, result.design)
            self.progress.value = 100.0
            self.optimise_text.content = optimise_markdown(design, result, current)
            self.apply_optimum.disabled = False

        self._start(self.optimiser, "optimise", job, self.optimise_text)

    # -- verify with FEA ----------------------------------------------------------------
    @staticmethod
    def _fea_notch_limit(design: Design) -> int:
        return max(1, min(FEA_MAX_NOTCHES, design.notches.count))

    def design_changed(self, design: Design) -> None:
        """The as-cut geometry changed: drop the stale FE skin, re-limit the notch slider."""
        self.host.scene.remove_fea_skin()
        limit = self._fea_notch_limit(design)
        self.fea_notches.max = limit
        try:  # a crafted client may have sent any value; the run re-checks it (bounded)
            over = not float(self.fea_notches.value) <= limit
        except (TypeError, ValueError):
            over = True
        if over:
            self.fea_notches.value = limit

    def verify_fea(self) -> None:
        """FEA of the proximal notches in the background (one in the process at a time):
        comparison table in the panel, von Mises skin beside the tube."""
        design = self.host.design
        try:
            limit = self._fea_notch_limit(design)
            count = bounded("Proximal notches", self.fea_notches.value, 1, limit)
            if count != int(count):
                raise DesignError("Proximal notches", f"{count:g} is not a whole number")
            notches = int(count)
            refinement = int(offered("Refinement", self.fea_refinement.value, FEA_REFINEMENTS))
        except DesignError as exc:
            self.fea_text.content = f"**Error:** {error_text(exc)}"
            return
        if not FEA_LOCK.acquire(blocking=False):
            self.fea_text.content = FEA_BUSY
            return

        def job(task: Task) -> None:
            from notchtube.solvers.fea import verify

            try:
                progress = self._reporter(self.fea_progress, self.fea_text, "Running FEA", task)
                with self._busy(self.fea_button, self.fea_progress):
                    try:
                        result = verify(design, notches, refinement, progress=progress)
                    except (ValueError, DesignError) as exc:
                        log.warning("FEA of %r rejected: %s", design.name, exc)
                        self.fea_text.content = f"**Error:** {error_text(exc)}"
                        return
                    task.check()
                    text = fea_markdown(result)
                    surface = result.surface("transverse")
                    skin = fea_skin(design, surface.vertices, surface.triangles, surface.von_mises)
                    del result, surface  # the factorisation is the bulk of the memory
            finally:
                FEA_LOCK.release()
            task.check()
            self.fea_progress.value = 100.0
            current = self.host.design
            if current.geometry_key() != design.geometry_key():
                self.fea_text.content = (
                    text + "\n\n*The geometry changed while the FEA ran: skin not shown.*"
                )
                return
            self.host.scene.show_fea_skin(skin, bool(self.fea_show.value))
            self.fea_text.content = (
                text + f"\n\nFE skin beside the tube (+y), coloured by utilisation "
                f"σ_vm / (σ_y / SF) under the transverse load (peak {skin.peak_utilisation:.2f})."
            )

        if not self._start(self.fea, "FEA", job, self.fea_text):
            FEA_LOCK.release()

    # -- shared -------------------------------------------------------------------------
    def _start(
        self, runner: TaskRunner, label: str, job: Callable[[Task], None], text: Any
    ) -> bool:
        """Start `job` on `runner`; say so in `text` when it is busy. True if started."""
        if not runner.start(label, job):
            text.content = (
                f"**Busy:** {runner.running} is still running; try again when it is done."
            )
            return False
        return True

    @staticmethod
    def _reporter(bar: Any, text: Any, verb: str, task: Task) -> Callable[[float, str], None]:
        """progress(fraction in [0, 1], message) that drives a progress bar (%) and a text,
        and stops the job (TaskStopped) when its tab closed or its time is up."""

        def progress(fraction: float, message: str) -> None:
            task.check()
            bar.value = float(np.clip(100.0 * fraction, 0.0, 100.0))
            text.content = f"{verb}… {safe(message)}"

        return progress

    @staticmethod
    @contextmanager
    def _busy(button: Any, bar: Any) -> Iterator[None]:
        """Disable `button` and animate `bar` while a long job runs."""
        button.disabled = True
        bar.animated = True
        try:
            yield
        finally:
            button.disabled = False
            bar.animated = False

    def _apply(self, which: str) -> None:
        """Apply a tool's result to the current design (other edits are kept)."""
        values = self._results.get(which)
        if values:
            host = self.host
            self.host.load(lambda: host.design.with_values(values), f"the {which} values")

    def report_to(self, label: str, text: Any) -> None:
        """Show failures of tasks whose label starts with `label` in `text` (a markdown
        handle outside the Tools folder, e.g. the Files status for "export")."""
        self._texts[label] = text

    def close(self) -> None:
        """Cancel every background task of the tab and refuse new ones (tab closed)."""
        for runner in (self.tasks, self.optimiser, self.fea):
            runner.close()

    def _task_failed(self, label: str, exc: BaseException) -> None:
        text = {
            "compensate": self.compensate_text,
            "calibrate": self.calibrate_text,
            "optimise": self.optimise_text,
            "FEA": self.fea_text,
            **self._texts,
        }.get(label.split()[0])
        if text is None:
            return
        if isinstance(exc, TaskStopped):
            text.content = f"**Stopped:** {error_text(exc)}."
        else:
            text.content = f"**Error:** {label} failed: {error_text(exc)}; see the server log."
