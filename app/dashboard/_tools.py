"""The Tools folder of one tab: compensate (target angle while gripping), calibrate
(upload measured CSV, fit, draw the fit over the data), optimise (background, progress
bar, result beside the current design, one click to apply) and verify with FEA
(background, one FEA at a time across all tabs, comparison table and FE skin).

Callbacks only start background tasks; results are applied through the session's load
path so validation and the latest-wins worker stay in charge of the design.

Each result remembers the design it was computed for. The session calls `design_changed`
after every pushed update: a result whose design differs (other than in its name and cable
tensions, i.e. its mechanics key) is marked stale, greyed, and cannot be applied; back on
that design (undo) it is fresh again. An applied optimum or calibration renames the design
"<name> (optimised)" / "<name> (calibrated)", so its files no longer carry the old name.
"""

from __future__ import annotations

import logging
import math
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import viser
from notchtube.app.dashboard._controls import bounded, offered
from notchtube.app.dashboard._plots import add_xy_plot
from notchtube.app.dashboard._scene import FeaSkin, SceneView, fea_skin
from notchtube.app.dashboard._tasks import Task, TaskRunner, TaskStopped
from notchtube.app.dashboard.text import error_text, quoted, safe
from notchtube.app.present import (
    applied_markdown,
    calibrate_markdown,
    compensate_markdown,
    fea_report_markdown,
    fitted_label,
    optimise_markdown,
    stale_markdown,
)
from notchtube.solvers.calibrate import MAX_CSV_BYTES
from notchtube.solvers.design import MAX_NAME_CHARS, MAX_TENSION_N, Design, DesignError
from notchtube.solvers.fea.mesh import DEFAULT_REFINEMENT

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
FEA_REFINEMENTS = tuple(str(r) for r in range(1, max(2, DEFAULT_REFINEMENT) + 1))
"""Mesh refinements offered: 1 up to the default of `notchtube fea` (solvers.fea's
DEFAULT_REFINEMENT, 2: D1 with 3 notches ~16 s and ~1.9 GB on 2 cores; 1: ~3 s and
0.4 GB, corner stresses far from converged); nothing finer is accepted (3: ~7 GB)."""
FEA_REFINEMENT_LABEL = f"Mesh refinement (default {DEFAULT_REFINEMENT}, as notchtube fea)"
"""Label of the refinement dropdown."""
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


def renamed(name: str, suffix: str) -> str:
    """`name` marked as changed by a tool: "<name> (<suffix>)", once (applying twice does
    not repeat it), within the MAX_NAME_CHARS characters of a design name."""
    tag = f" ({suffix})"
    if name.endswith(tag):
        return name
    return name[: MAX_NAME_CHARS - len(tag)].rstrip() + tag


@dataclass
class ToolResult:
    """A tool's last result and the design it belongs to."""

    basis: Design
    """The design it was computed for."""
    text: str
    """Its markdown as computed (shown under a stale/applied header when those apply)."""
    values: dict[str, Any] | None
    """Dotted-key changes "Apply" sets on the current design (None: nothing to apply)."""
    suffix: str = ""
    """Name suffix of the applied design ("optimised"); "" keeps the name."""
    applied: tuple[Any, ...] | None = None
    """Mechanics key of the design its Apply produced (None: not applied)."""
    status: str = ""
    """What is shown: "fresh", "stale" or "applied" ("" before it is first shown)."""


def fea_skin_caption(skin: FeaSkin, design: Design, notches: int) -> str:
    """The panel line saying where the FE skin is and what colours it."""
    force = design.load.transverse_tip_force
    return (
        f"FE skin left of the tube (−x, undeformed, the {notches} modelled notch(es)), "
        f"coloured by utilisation σ_vm / (σ_y / SF) under the {force:g} N transverse load; "
        f"peak {skin.peak_utilisation:.2f}."
    )


RESULT_CHANGES_IGNORED = ("name", "cables.bending_tension", "cables.gripper_tension")
"""Keys whose change leaves a result current (the name; tensions are the pose)."""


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
        self._results: dict[str, ToolResult] = {}
        """Result name ("compensated", "calibrated", "optimum", "fea") -> its last result."""
        self._results_lock = threading.Lock()
        self.fea_report: dict[str, Any] | None = None
        """`FeaResult.to_dict()` of the last FEA of this tab (see `fea_report_for`)."""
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
                    key: gui.add_checkbox(
                        f"Fit {fitted_label(key)}",
                        key in ("youngs_modulus", "friction"),
                        hint=f"calibrate --fit name: {key}",
                    )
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
                    FEA_REFINEMENT_LABEL,
                    FEA_REFINEMENTS,
                    initial_value=str(DEFAULT_REFINEMENT),
                    hint="2: D1, 3 notches ~16 s, ~2 GB (one FEA at a time on the server); "
                    "1: ~3 s, coarse (corner stresses not converged)",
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

            self._forget("compensated")
            self.compensate_text.content = "Computing…"
            try:
                result = compensate(design, target, grip)
            except DesignError as exc:
                self.compensate_text.content = f"**Error:** {error_text(exc)}"
                return
            task.check()
            values = {
                "cables.bending_tension": result.bending_tension,
                "cables.gripper_tension": grip,
            }
            self._store("compensated", ToolResult(design, compensate_markdown(result), values))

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

            self._forget("calibrated")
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
            self._draw_fit(result.to_dict())
            values = changes(design, result.design)
            text = calibrate_markdown(result)
            self._store("calibrated", ToolResult(design, text, values, "calibrated"))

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

            self._forget("optimum")
            progress = self._reporter(self.progress, self.optimise_text, "Optimising", task)
            with self._busy(self.optimise_button, self.progress):
                try:
                    result = optimise(design, stock=stock, progress=progress)
                except DesignError as exc:
                    self.optimise_text.content = f"**Error:** {error_text(exc)}"
                    return
            current = math.degrees(check(design).bending_angle_max)
            task.check()
            self.progress.value = 100.0
            text = optimise_markdown(design, result, current)
            values = changes(design, result.design)
            self._store("optimum", ToolResult(design, text, values, "optimised"))

        self._start(self.optimiser, "optimise", job, self.optimise_text)

    # -- verify with FEA ----------------------------------------------------------------
    @staticmethod
    def _fea_notch_limit(design: Design) -> int:
        return max(1, min(FEA_MAX_NOTCHES, design.notches.count))

    def design_changed(self, design: Design, geometry: bool = True) -> None:
        """A new design is shown: mark the results of another design stale (or fresh again);
        when its as-cut `geometry` changed, drop the FE skin and re-limit the notch slider."""
        self.show_results(design)
        if not geometry:
            return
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
                self._forget("fea")
                progress = self._reporter(self.fea_progress, self.fea_text, "Running FEA", task)
                with self._busy(self.fea_button, self.fea_progress):
                    try:
                        result = verify(design, notches, refinement, progress=progress)
                    except (ValueError, DesignError) as exc:
                        log.warning("FEA of %r rejected: %s", design.name, exc)
                        self.fea_text.content = f"**Error:** {error_text(exc)}"
                        return
                    task.check()
                    report = result.to_dict()
                    surface = result.surface("transverse")
                    skin = fea_skin(design, surface.vertices, surface.triangles, surface.von_mises)
                    del result, surface  # the factorisation is the bulk of the memory
            finally:
                FEA_LOCK.release()
            task.check()
            self.fea_progress.value = 100.0
            text = fea_report_markdown(report)
            current = self.host.design
            if current.geometry_key() != design.geometry_key():
                text += "\n\n*The geometry changed while the FEA ran: skin not shown.*"
            else:
                self.host.scene.show_fea_skin(skin, bool(self.fea_show.value))
                text += "\n\n" + fea_skin_caption(skin, design, notches)
            self.fea_report = report
            self._store("fea", ToolResult(design, text, None))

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
        """Apply a tool's result to the current design (other edits are kept), renamed
        "<name> (<suffix>)" when the tool changes the design itself. A stale result (of
        another design) is not applied."""
        with self._results_lock:
            result = self._results.get(which)
        if result is None or not result.values or result.status == "stale":
            return
        host, values = self.host, dict(result.values)

        def make() -> Design:
            design = host.design
            name = renamed(design.name, result.suffix) if result.suffix else design.name
            applied = design.with_values({**values, "name": name})
            result.applied = applied.mechanics_key()
            return applied

        self.host.load(make, f"the {which} values")

    # -- results and their design -------------------------------------------------------
    def _parts(self, which: str) -> tuple[Any, Any]:
        """(markdown handle, Apply button or None) of a result."""
        return {
            "compensated": (self.compensate_text, self.apply_compensation),
            "calibrated": (self.calibrate_text, self.apply_calibration),
            "optimum": (self.optimise_text, self.apply_optimum),
            "fea": (self.fea_text, None),
        }[which]

    def _forget(self, which: str) -> None:
        """Drop a result (its tool runs again) and disable its Apply button."""
        with self._results_lock:
            self._results.pop(which, None)
        button = self._parts(which)[1]
        if button is not None:
            button.disabled = True

    def _store(self, which: str, result: ToolResult) -> None:
        """Keep a finished result and show it as it stands against the current design."""
        with self._results_lock:
            self._results[which] = result
        self.show_results(self.host.design)

    def result_status(self, which: str) -> str:
        """ "fresh", "stale", "applied" or "" (no result) of a result (tests, report)."""
        with self._results_lock:
            result = self._results.get(which)
        return "" if result is None else result.status

    def fea_report_for(self, design: Design) -> dict[str, Any] | None:
        """The last FEA report (`FeaResult.to_dict()`) if it was computed for `design`
        (same mechanics key), else None."""
        with self._results_lock:
            result = self._results.get("fea")
        if result is None or result.basis.mechanics_key() != design.mechanics_key():
            return None
        return self.fea_report

    def fea_stale_for(self, design: Design) -> str:
        """The name of the design the last FEA was computed for when that is not
        `design` (its result is stale), else ""."""
        with self._results_lock:
            result = self._results.get("fea")
        if result is None or result.basis.mechanics_key() == design.mechanics_key():
            return ""
        return result.basis.name

    def show_results(self, design: Design) -> None:
        """Show each result as fresh (computed for `design`), applied (its Apply made
        `design`) or stale (computed for another design: greyed, with what changed, and
        its Apply disabled). Sends only the results whose status changed."""
        key = design.mechanics_key()
        with self._results_lock:  # the live worker and the task threads both call this
            for which, result in self._results.items():
                self._show_result(which, result, key, design)

    def _show_result(
        self, which: str, result: ToolResult, key: tuple[Any, ...], design: Design
    ) -> None:
        """`show_results` of one result (under the results lock)."""
        if result.basis.mechanics_key() == key:
            status = "fresh"
        elif result.applied == key:
            status = "applied"
        else:
            status = "stale"
        if status == result.status:
            return
        result.status = status
        text, button = self._parts(which)
        if status == "fresh":
            text.content = result.text
        elif status == "applied":
            text.content = applied_markdown(result.text, design.name)
        else:
            changed = [k for k in changes(result.basis, design) if k not in RESULT_CHANGES_IGNORED]
            text.content = stale_markdown(result.text, result.basis.name, changed)
        if button is not None:
            button.disabled = status != "fresh" or not result.values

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
