"""One design session per browser tab: the last good design, its panels and scene, and the
latest-wins worker that validates, solves and bends, then pushes in two frames: first the
readouts, then the scene (docs/architecture.md §4.1).

GUI callbacks only record and wake the worker; nothing here runs heavy work on viser's
callback threads, and a failed update never replaces the last good design.
"""

from __future__ import annotations

import logging
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import viser
from notchtube.app.dashboard._analysis import pose_stress, stress_check
from notchtube.app.dashboard._baseline import BaselineView
from notchtube.app.dashboard._controls import number, offered
from notchtube.app.dashboard._downloads import design_file, export_file, review_file
from notchtube.app.dashboard._edits import apply_edits, rejection_notice
from notchtube.app.dashboard._history_bar import HistoryBar, show_view_options
from notchtube.app.dashboard._overlay import LegendOverlay, VerdictBadge
from notchtube.app.dashboard._panels import Panels, ViewOptions
from notchtube.app.dashboard._plots import Plots, cached_theta_curves, plot_baseline
from notchtube.app.dashboard._scene import SceneFrame, SceneView, colouring, prepare, scene_note
from notchtube.app.dashboard._share import Opening
from notchtube.app.dashboard._tasks import Task, TaskStopped
from notchtube.app.dashboard._tools import ToolsPanel
from notchtube.app.dashboard._transport import wait_until_sent
from notchtube.app.dashboard._worker import ActivityGate, FairLock, LatestWinsWorker, Wake
from notchtube.app.dashboard.text import error_text, one_line, quoted, safe
from notchtube.app.present import (
    check_markdown,
    gripper_markdown,
    notch_table_markdown,
    summary_markdown,
)
from notchtube.app.report import REPORT_DOWNLOADS, report_download
from notchtube.geometry.review import DEFAULT_COLOUR_MODE
from notchtube.solvers.bending import State, solve
from notchtube.solvers.design import (
    MAX_DESIGN_BYTES,
    Design,
    DesignError,
    Retube,
    parse_design_text,
    retube,
)
from notchtube.solvers.gripper import gripper_report
from notchtube.solvers.stress import LoadResponse

log = logging.getLogger(__name__)

DESIGN_UPLOAD_LIMIT = MAX_DESIGN_BYTES
"""Largest accepted design upload, bytes: the design-file limit (1 MB)."""


ANALYSIS_INTERVAL_S = 0.3
"""Shortest time between two runs of the check/plots worker, s."""
ANALYSIS_MAX_DEFER_S = 1.0
"""The check/plots worker waits at most this long for live updates of any tab, s."""

LIVE_LOCK = FairLock()
"""One live update computes at a time in this process: with the GIL, concurrent updates
of several tabs only slow each other down (measured: 8 dragging tabs, median compute
6 ms alone, 170 ms interleaved)."""
READOUT_LEAD_S = 0.015
"""When no other tab is waiting, the scene leaves at least this long after the readouts
(about one 60 Hz display frame), s."""
LIVE_ACTIVITY = ActivityGate()
"""Live workers of every tab with an update waiting or running (the analysis waits)."""
ANALYSIS_LOCK = FairLock()
"""One tab's check/plots run at a time in this process (they yield to live updates)."""


@dataclass(frozen=True)
class _Load:
    """A requested replacement of the design (preset, upload, tool result, tube change)."""

    make: Callable[[], Design]
    """Builds the design (on the worker; may raise)."""
    source: str
    """What it is, markdown-safe (e.g. 'uploaded “a.toml”')."""
    notify: str | None = None
    """Plain name of an uploaded file: its verdict also goes into a notification."""
    message: Callable[[Design], str] | None = None
    """The markdown-safe notice once built (default "Loaded <source>: <name>")."""


def gripper_readout(design: Design) -> str:
    """The Gripper panel: jaw force at the design's input force and jaw angle, needles."""
    return gripper_markdown(gripper_report(design.gripper))


def _attempt(part: str, compute: Callable[[], Any]) -> tuple[Any, str | None]:
    """(compute(), None), or (None, the escaped one-line reason) when it raised."""
    try:
        return compute(), None
    except Exception as exc:  # the reason replaces the part's panel
        if not isinstance(exc, (DesignError, ValueError)):
            log.exception("%s failed", part)
        return None, error_text(exc)


@dataclass(frozen=True, eq=False)
class _View:
    """What one live update computed, ready to push."""

    state: State
    pose: LoadResponse
    frame: SceneFrame
    summary: str
    table: str
    legend_text: str


@dataclass(frozen=True)
class Timing:
    """Latency of one pushed update."""

    kind: str
    """"geometry" when the as-cut geometry changed (mesh rebuilt), else "update"."""
    latency_ms: float
    """ms from the oldest GUI event served to the flush of the update (conservative:
    includes the wait of events a newer one superseded)."""
    newest_ms: float
    """ms from the newest GUI event served (the values shown) to the flush."""
    readout_ms: float
    """ms from the newest GUI event served to the flush of its readouts (results text),
    which leave before the scene."""
    events: int
    """GUI events coalesced into this update."""
    compute_ms: float
    """ms spent solving, writing the readouts and preparing the scene (no viser calls)."""
    push_ms: float
    """ms spent queueing and flushing the readouts and the scene (incl. the readout lead)."""


class Session:
    """The state and worker of one connected client (one browser tab)."""

    def __init__(
        self, client: viser.ClientHandle, design: Design, opening: Opening | None = None
    ) -> None:
        opened = opening or Opening(design, {}, "", "")
        design = opened.design  # a share link's design, else `design`
        self.client = client
        self.design = design
        """Last good design: what the scene and results show."""
        self.state: State | None = None
        """Last solved state of `design`."""
        self.pose: LoadResponse | None = None
        """Transverse-load stress at the state's pose (None before the first update)."""
        self.timings: deque[Timing] = deque(maxlen=2000)
        """Recent update latencies (newest last)."""
        self.errors = 0
        """Number of updates that raised (shown in the panel and logged)."""
        self._lock = threading.Lock()
        self._pending_load: tuple[Callable[[], Design], str] | None = None
        self._notice = ""
        self._shown: tuple[Design, ViewOptions] | None = None
        self._analysed = 0.0
        self._closed = False
        self._ready = False  # inputs may fire while the panels are still being built

        # Workers first (idle until woken), so no callback can find one missing.
        self.worker = LatestWinsWorker(
            self._update,
            name=f"notchtube-session-{client.client_id}",
            on_error=self._failed,
            gate=LIVE_ACTIVITY,
            lock=LIVE_LOCK,  # the panels are read once the tab has its turn
        )
        self.analysis = LatestWinsWorker(
            self._update_analysis,
            name=f"notchtube-analysis-{client.client_id}",
            on_error=self._failed,
        )
        client.gui.configure_theme(control_width="large", show_share_button=False)
        with client.gui.add_folder("History and compare", expand_by_default=True):
            self.keep = HistoryBar(client.gui, design, self, opened.origin)
            self.baseline = BaselineView(client.gui)
        self.badge = VerdictBadge(client.gui)  # first in the panel (its own GUI order)
        self.panels = Panels(client.gui, design, self)
        self.overlay = LegendOverlay(client.gui)  # the legend over the 3D view
        self.scene = SceneView(client.scene, client.camera, self.overlay)
        self.baseline.attach(self.scene)
        self.plots = Plots(client.gui, self.panels.plots_folder)
        self.tools = ToolsPanel(
            client.gui, self.panels.tools_folder, self, f"session-{client.client_id}"
        )
        self.tools.report_to("export", self.panels.files_status)
        show_view_options(self.panels, opened.options)  # before _ready: no extra update
        self._notice = opened.notice
        self._ready = True
        self.worker.wake()

    # -- PanelActions (callback threads: record and wake only) ---------------------------
    def changed(self) -> None:
        """An input moved: the worker re-reads all panels (latest wins)."""
        if self._ready and not self._closed:
            self.worker.wake()

    def load(
        self,
        make: Callable[[], Design],
        source: str,
        *,
        notify: str | None = None,
        message: Callable[[Design], str] | None = None,
    ) -> None:
        """Replace the design by `make()` on the worker (validation errors are shown);
        `notify`: an uploaded file's plain name (the verdict is also a notification);
        `message`: the notice once it is built (markdown-safe)."""
        with self._lock:
            self._pending_load = _Load(make, source, notify, message)
        self.keep.barrier()  # a load is an undo step of its own
        self.worker.wake()

    def load_preset(self, name: str) -> None:
        """Load a shipped preset (only the names the Preset dropdown offers: a crafted
        client could send a path)."""
        try:
            name = offered("Preset", name, self.panels.preset_names)
        except DesignError as exc:
            self._set_notice(
                f"**Error:** Could not load the preset: {error_text(exc)}. Kept the last good "
                "design."
            )
            return
        self.load(lambda: Design.preset(name), f"preset {quoted(name)}")

    def upload_design(self, filename: str, content: bytes) -> None:
        """Load an uploaded TOML/JSON design (≤ 1 MB, parsed as data only)."""
        if len(content) > DESIGN_UPLOAD_LIMIT:
            reason = (
                f"{len(content) / 1e6:.1f} MB; design files are limited to "
                f"{DESIGN_UPLOAD_LIMIT / 1e6:.0f} MB"
            )
            self._set_notice(
                f"**Error:** Upload rejected: {quoted(filename)} is {reason}. Kept the last "
                "good design."
            )
            self._notify_upload(filename, f"is {reason}. Kept the last good design.")
            return
        json_format = filename.lower().endswith(".json")

        def make() -> Design:
            return Design.from_dict(
                parse_design_text(content, json_format=json_format, source="uploaded file")
            )

        self.load(make, f"uploaded {quoted(filename)}", notify=filename)

    def change_tube(self, outer_diameter: Any, inner_diameter: Any) -> None:
        """Put the design on a new tube (both diameters, mm) with the dependent values
        rescaled (`solvers.design.retube`), as one load on the worker."""
        try:
            outer = number("tube.outer_diameter", outer_diameter)
            inner = number("tube.inner_diameter", inner_diameter)
        except DesignError as exc:
            self._set_notice(
                f"**Error:** Could not change the tube: {error_text(exc)}. Kept the last good "
                "design."
            )
            return
        done: list[Retube] = []

        def make() -> Design:
            done.append(retube(self.design, outer, inner))
            return done[-1].design

        self.load(make, "the new tube", message=lambda _design: safe(done[-1].message(), 600))

    def _refusal(self, review: bool = False) -> str | None:
        """Why a download now would not be what the panel shows (markdown), or None: an
        input that cannot be read, edits not applied yet, or (`review`) no pose of the
        design solved yet."""
        edits, unparsed = self.panels.edits(self.design)
        if unparsed:
            return f"{unparsed[0].text()}; fix that input first"
        if edits:
            names = ", ".join(safe(e.label) for e in edits[:3])
            return (
                f"the panel shows edits not applied to the design yet ({names}); download "
                "again when the readouts have updated"
            )
        state = self.state
        if review and (state is None or state.design != self.design):
            return "the pose of the design on screen is still being solved; try again"
        return None

    def download_design(self, json_format: bool) -> None:
        """Send the last good design file to the browser (generated in memory); refused
        while the panel shows anything else."""
        refusal = self._refusal()
        if refusal is not None:
            self.panels.files_status.content = f"**Not sent:** {refusal}."
            return
        try:
            filename, data = design_file(self.design, json_format)
        except Exception as exc:  # e.g. a name that cannot be written as UTF-8
            log.warning("design download failed: %s", exc)
            self.panels.files_status.content = (
                f"**Error:** Design download failed: {error_text(exc)}."
            )
            return
        self.client.send_file_download(filename, data, save_immediately=True)
        self.panels.files_status.content = f"Sent {filename} ({len(data) / 1024:.0f} kB)."

    def export(self, fmt: str) -> None:
        """Build a manufacturing/review file in the background and send it ("review" is
        the bent, coloured GLB of the pose on screen); refused while the panel shows
        anything else than the design."""
        refusal = self._refusal(review=fmt == "review" or fmt in REPORT_DOWNLOADS)
        if refusal is not None:
            self.panels.files_status.content = f"**Not sent:** {refusal}."
            return
        design, state = self.design, self.state
        shown = self.options_shown()
        colour_mode = DEFAULT_COLOUR_MODE if shown is None else shown.colour_mode

        def job(task: Task) -> None:
            self.panels.files_status.content = f"Building {fmt.upper()}…"
            try:
                if fmt == "review":
                    if state is None:
                        raise ValueError("no pose solved yet")
                    filename, data = review_file(state, colour_mode)
                elif fmt in REPORT_DOWNLOADS:
                    pinned, fea = self.baseline.pinned, self.tools.fea_report_for(state.design)
                    stale = self.tools.fea_stale_for(state.design)
                    filename, data = report_download(
                        state, colour_mode, fmt, pinned, fea, fea_stale_for=stale
                    )
                else:
                    filename, data = export_file(design, fmt)
                task.check()
            except TaskStopped:
                raise
            except Exception as exc:  # shown and logged; the session carries on
                log.exception("export %s failed", fmt)
                self.panels.files_status.content = (
                    f"**Error:** {fmt.upper()} export failed: {error_text(exc)}"
                )
                return
            self.client.send_file_download(filename, data, save_immediately=True)
            self.panels.files_status.content = f"Sent {filename} ({len(data) / 1024:.0f} kB)."

        if not self.tools.tasks.start(f"export {fmt}", job):
            self.panels.files_status.content = (
                f"**Busy:** {self.tools.tasks.running} is still running; try again when it is done."
            )

    # -- KeepActions: history and baseline (callback threads: record and wake only) ------
    def undo(self) -> None:
        """Load the previous step of the history (applied by the next live update)."""
        design = self.keep.undo()
        if design is None:
            self._set_notice("Nothing to undo.")
        else:
            self.load(lambda: design, "the previous step (Undo)")

    def redo(self) -> None:
        """Load the next, undone step of the history."""
        design = self.keep.redo()
        if design is None:
            self._set_notice("Nothing to redo.")
        else:
            self.load(lambda: design, "the next step (Redo)")

    def reset(self) -> None:
        """Load the design this tab opened with (a new, undoable step)."""
        design = self.keep.origin
        self.load(lambda: design, "the opening design (Reset)")

    def pin_baseline(self) -> None:
        """Pin the shown design as the baseline (ghost and check follow in the background)."""
        state, pose = self.state, self.pose
        if state is None or pose is None:
            self._set_notice("Nothing to pin yet: the first update is still running.")
            return
        self.baseline.pin(state, pose)
        self._set_notice(f"Pinned {quoted(state.design.name)} as the baseline.")
        self.analysis.wake()

    def swap_baseline(self) -> None:
        """The baseline becomes the current design and the current design the baseline."""
        pinned, state, pose = self.baseline.pinned, self.state, self.pose
        if pinned is None or state is None or pose is None:
            self._set_notice("No baseline to swap with: pin one first.")
            return
        self.baseline.pin(state, pose)
        self.load(lambda: pinned.design, "the baseline (Swap)")
        self.analysis.wake()

    def clear_baseline(self) -> None:
        """Drop the baseline, its ghost and its curves."""
        self.baseline.clear()
        self._set_notice("Cleared the baseline.")
        self.analysis.wake()

    def _kept(
        self, before: Design | None, design: Design, options: ViewOptions, view: _View
    ) -> None:
        """After a pushed update: the history step, share link and baseline readout (a
        failure here is logged; the update itself is done)."""
        try:
            self.keep.committed(before, design, options)
            self.baseline.show_current(view.state, view.pose)
        except Exception:
            log.exception("history/share/baseline update failed")

    # -- lifecycle ----------------------------------------------------------------------
    def close(self) -> None:
        """Stop the workers and cancel the background tasks (client disconnected)."""
        self._closed = True
        self.tools.close()
        self.worker.close()
        self.analysis.close()

    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until every requested update (live view, then plots) has been pushed."""
        deadline = time.monotonic() + timeout
        while True:
            if not self.worker.wait_idle(max(0.0, deadline - time.monotonic())):
                return False
            if not self.analysis.wait_idle(max(0.0, deadline - time.monotonic())):
                return False
            if not self.worker.pending:
                return True

    # -- worker -------------------------------------------------------------------------
    def _set_notice(self, text: str) -> None:
        with self._lock:
            self._notice = text
        self.panels.show_status(text)

    def _take_load(self) -> _Load | None:
        with self._lock:
            pending, self._pending_load = self._pending_load, None
            return pending

    def _notify_upload(self, filename: str, verdict: str, ok: bool = False) -> None:
        """The project's verdict on an upload as a notification (plain text: viser shows
        a notification's title and body as text, never as markup)."""
        title = f"{'Loaded' if ok else 'Upload rejected:'} {one_line(filename, 80)}"
        try:
            self.client.add_notification(
                title,
                one_line(verdict),
                color="green" if ok else "red",
                auto_close_seconds=8.0 if ok else 30.0,
            )
        except Exception:  # the status line has the verdict too
            log.warning("could not show the upload notification", exc_info=True)

    def _apply_load(self) -> tuple[Design, _Load] | None:
        """Build a requested design and show it in the panels, without committing it:
        (design, request), or None when nothing was requested or it was rejected."""
        pending = self._take_load()
        if pending is None:
            return None
        try:
            design = pending.make()
        except Exception as exc:  # DesignError, or a file the parser could not read
            if not isinstance(exc, DesignError):
                log.warning("could not load %s: %s", pending.source, exc)
            self._set_notice(
                f"**Error:** Could not load {pending.source}: {error_text(exc)}. Kept the last "
                "good design."
            )
            if pending.notify is not None:
                self._notify_upload(pending.notify, f"{exc}. Kept the last good design.")
            return None
        self.panels.show_design(design)  # fires on_update -> one more, empty, pass
        if pending.message is not None:
            self._set_notice(pending.message(design))
        else:
            self._set_notice(f"Loaded {pending.source}: {quoted(design.name)}")
        return design, pending

    def _roll_back(self, request: _Load, reason: str, plain: str) -> None:
        """A loaded design failed its first update: show the last good design again
        (`reason` markdown-safe, `plain` the same as plain text)."""
        self._shown = None  # push the last good design again (readouts and scene)
        self.panels.show_design(self.design)
        self._set_notice(
            f"**Error:** Could not load {request.source}: {reason}. Kept the last good design."
        )
        if request.notify is not None:
            self._notify_upload(request.notify, f"{plain}. Kept the last good design.")

    def _update(self, wake: Wake) -> None:
        """Worker job (holds LIVE_LOCK): read the panels, validate, solve, prepare, push.
        A loaded design becomes the last good design only once its update is pushed.

        Edits apply on top of the last good design one by one where they do not validate
        together (`_edits.apply_edits`); each rejected input is shown the design's value
        again, outlined, and named in the status line with the key, value and limit, so
        the panel never shows a value the design does not have."""
        loaded = self._apply_load()
        base = self.design if loaded is None else loaded[0]
        try:
            options = self.panels.options()
        except DesignError as exc:
            if loaded is not None:
                self._roll_back(loaded[1], error_text(exc), one_line(str(exc)))
                return
            self.panels.show_status(f"**Error:** {error_text(exc)} — kept the last good design.")
            return
        edits, unparsed = self.panels.edits(base)
        outcome = apply_edits(base, edits)
        design, rejected = outcome.design, (*unparsed, *outcome.rejected)
        if design != base:
            self.panels.show_values(base, design, outcome.applied)
        notes = " ".join(e.note for e in outcome.applied if e.note)
        if rejected:
            self.panels.revert([r.key for r in rejected], design)
            with self._lock:
                self._notice = rejection_notice(rejected) + (f" {safe(notes)}" if notes else "")
        elif outcome.applied and loaded is None:
            with self._lock:
                self._notice = safe(notes) if notes else ""
        if self._shown == (design, options):
            self.design = design
            self.panels.show_status(self._notice)
            return
        if self._closed:
            return
        try:
            self._push(wake, design, options)
        except Exception as exc:
            if loaded is None:
                raise  # the worker logs it and calls _failed
            log.exception("first update of %s failed", loaded[1].source)
            self.errors += 1
            reason = f"its update failed ({error_text(exc)})"
            self._roll_back(loaded[1], reason, f"its update failed ({one_line(str(exc))})")
            return
        try:
            with self.client.atomic():  # slider ranges etc. of the design now shown
                self.panels.show_ranges(design)
            self.client.flush()
        except Exception:  # the update itself is done; the ranges follow next time
            log.exception("slider ranges for the new design failed")
        if loaded is not None and loaded[1].notify is not None:
            self._notify_upload(loaded[1].notify, f"“{one_line(design.name)}”", ok=True)

    def _push(self, wake: Wake, design: Design, options: ViewOptions) -> None:
        """Compute and push one live update (under LIVE_LOCK): the readouts first, in a
        GUI-only frame the browser shows at once, then the scene (dashboard._transport)."""
        start = time.perf_counter()
        previous = self.state
        view = self._compute(design, options, previous)  # all of it before anything is sent
        computed = time.perf_counter()
        with self.client.atomic():
            self.panels.results.content = view.summary
            self.panels.notch_table.content = view.table
            self.panels.show_legend(view.legend_text)
            self.panels.show_status(self._notice)
        self.client.flush()
        readout = time.perf_counter()
        if LIVE_ACTIVITY.active <= 1:  # no other tab waiting for the CPU
            # Give the browser a display frame to paint the readouts before the scene
            # arrives and its WebGL frame (100–250 ms in software) delays that paint.
            time.sleep(READOUT_LEAD_S)
        wait_until_sent(self.client)
        geometry = previous is None or previous.design.geometry_key() != design.geometry_key()
        with self.client.atomic():
            # tool results of another design go stale; the FE skin showed the old geometry
            self.tools.design_changed(design, geometry)
            self.scene.push(
                view.frame, show_ghost=options.show_ghost, show_cables=options.show_cables
            )
            self.overlay.show(view.frame.colouring, scene_note(design))
        self.client.flush()
        done = time.perf_counter()
        self.design, self.state, self._shown = design, view.state, (design, options)
        self.pose = view.pose
        self._kept(None if previous is None else previous.design, design, options, view)
        self.analysis.wake()
        self.timings.append(
            Timing(
                kind="geometry" if geometry else "update",
                latency_ms=(done - wake.first) * 1e3,
                newest_ms=(done - wake.last) * 1e3,
                readout_ms=(readout - wake.last) * 1e3,
                events=wake.count,
                compute_ms=(computed - start) * 1e3,
                push_ms=(done - computed) * 1e3,
            )
        )

    def _compute(self, design: Design, options: ViewOptions, previous: State | None) -> _View:
        """Solve, check the pose, write the readouts and prepare the scene (no viser calls)."""
        initial = None
        if previous is not None and len(previous.angles) == design.notches.count:
            initial = previous.angles
        state = solve(design, unloading=options.unloading, initial=initial)
        pose = pose_stress(state)
        colour = colouring(state, options.colour_mode, pose.utilisation)
        return _View(
            state=state,
            pose=pose,
            frame=prepare(state, colour),
            summary=summary_markdown(state, pose),
            table=notch_table_markdown(state),
            legend_text=f"{colour.text}\n\n{scene_note(design)}",
        )

    def _yield_to_live(self) -> None:
        """Pause the analysis worker while a live update of any tab is waiting or running
        (at most ANALYSIS_MAX_DEFER_S, so plots still follow under continuous drags)."""
        if not self._closed:
            LIVE_ACTIVITY.wait_quiet(ANALYSIS_MAX_DEFER_S)

    def _update_analysis(self, wake: Wake) -> None:
        """Analysis worker job: stress check, plots and gripper report for the newest state
        (at most every ANALYSIS_INTERVAL_S, so a drag spends its CPU on the live view)."""
        wait = self._analysed + ANALYSIS_INTERVAL_S - time.monotonic()
        if wait > 0.0:
            time.sleep(wait)
        with ANALYSIS_LOCK:
            self._analyse()

    def _analyse(self) -> None:
        """Compute and push the check/plots of the newest state (under ANALYSIS_LOCK).

        Each part stands alone: a part that fails for this design replaces its panel
        with the reason, so no panel keeps a verdict of an earlier design."""
        self._yield_to_live()
        self._analysed = time.monotonic()
        state = self.state
        if state is None:
            return
        curves = cached_theta_curves(state.design, pause=self._yield_to_live)
        self._yield_to_live()
        check, check_error = _attempt("stress check", lambda: stress_check(state.design))
        latest, pose = self.state, self.pose
        if latest is None or pose is None or latest.design != state.design:
            self.analysis.wake()  # the design moved on while this was computed
            return
        report, report_error = _attempt("gripper report", lambda: gripper_readout(latest.design))
        if check is not None:
            text = check_markdown(check)
        else:
            text = f"**Stress check: not available for this design** — {check_error}"
        if report_error is not None:
            report = f"**Gripper report: not available for this design** — {report_error}"
        if self._closed:
            return
        overlay, _ = _attempt(
            "baseline",
            lambda: self.baseline.refresh(
                stress_check,
                lambda *args: plot_baseline(*args, pause=self._yield_to_live),
            ),
        )
        self.plots.set_baseline(overlay)
        with self.client.atomic():
            self.baseline.current_checked(latest.design, None if check is None else check.to_dict())
            self.panels.check_text.content = text
            if check is not None:
                self.badge.show_check(check)
            else:
                self.badge.show_unavailable()
            self.panels.gripper_report.content = report
            self.plots.update_theta(curves, latest)
            data = None if check is None else check.to_dict()
            self.plots.update_notches(latest, pose, data)
            self.plots.update_deflection(data, pose, latest, "not available for this design")
            if report_error is None:
                self.plots.update_jaw(latest.design)
        self.client.flush()

    def _failed(self, exc: BaseException) -> None:
        self.errors += 1
        self.panels.show_status(
            f"**Error:** Update failed: {error_text(exc)}. Still showing the last good "
            "design; the next change retries."
        )

    def options_shown(self) -> ViewOptions | None:
        """The view options of the last pushed update."""
        return None if self._shown is None else self._shown[1]

    def describe(self) -> dict[str, Any]:
        """Small JSON-friendly summary (tests and diagnostics)."""
        return {
            "client_id": self.client.client_id,
            "design": self.design.name,
            "bending_angle_deg": None
            if self.state is None
            else self.state.to_dict()["bending_angle_deg"],
            "updates": len(self.timings),
            "errors": self.errors,
        }
