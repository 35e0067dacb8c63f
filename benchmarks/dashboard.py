"""`notchtube bench` entries of the dashboard: GUI event -> update flushed for tension and
geometry changes, a 20-event drag, undo -> undone readout, and (when Debian chromium is
there) key press -> readout painted in a real headless browser, for the dashboard and for
a bare viser page (one slider, one text readout, no scene: the floor of this machine and
browser), with the dashboard's figure as a ratio to that floor.

Runs a real server on 127.0.0.1 port 0 with protocol-level probe tabs; measures only,
asserts nothing.
"""

from __future__ import annotations

import os
import random
import statistics
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
import viser
from notchtube.app.dashboard import Dashboard, Session, Timing, start
from notchtube.app.dashboard._history import COALESCE_S
from notchtube.solvers.design import Design

from tests.support.probe import ProbeClient

TARGETS_MS = {
    "dashboard_tension_change_event_to_flush": 30.0,
    "dashboard_geometry_change_event_to_flush": 120.0,
    "dashboard_drag_20_events_to_last_readout": 300.0,
    "dashboard_browser_keypress_to_readout": 300.0,
    "dashboard_undo_to_readout": 300.0,
}
"""Median targets, ms (issue 5)."""
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
)  # fmt: skip
BENCH_NOTCHES = 20


def summary(samples: list[float], target: float | None = None) -> dict[str, float]:
    """median/p95 (ms) of samples, with the target when there is one."""
    values = np.asarray(samples, dtype=float)
    out = {
        "median_ms": float(np.median(values)),
        "p95_ms": float(np.percentile(values, 95)),
        "runs": len(values),
    }
    if target is not None:
        out["target_ms"] = target
    return out


@contextmanager
def bench_tab(count: int = BENCH_NOTCHES) -> Iterator[tuple[Dashboard, ProbeClient, Session]]:
    """A dashboard on a free local port with one probe tab, opened on `count` notches."""
    board = start(Design.default().with_values({"notches.count": count}))
    probe = ProbeClient(board.url)
    try:
        session = board.wait_for_session()
        session.wait_idle(60)
        probe.wait_for(lambda p: "Bending tension (N)" in p.labels)
        yield board, probe, session
    finally:
        probe.close()
        board.stop()


def _event_timings(
    probe: ProbeClient, session: Session, label: str, values: list[Any]
) -> list[Timing]:
    """The session's timing of the update each probe event (one per value) caused."""
    out = []
    for value in values:
        before = len(session.timings)
        probe.set_value(label, value)
        deadline = time.monotonic() + 30.0
        while len(session.timings) == before and time.monotonic() < deadline:
            time.sleep(0.001)
        session.wait_idle(30)
        if len(session.timings) > before:
            out.append(session.timings[before])
    return out


def server_benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """Tension change, geometry change and a 20-event drag on a 20-notch design."""
    repeat = 10 if quick else 40
    out: dict[str, dict[str, float]] = {}
    with bench_tab() as (_board, probe, session):
        tensions = [round(1.0 + 0.05 * (i % 20), 2) for i in range(repeat + 1)][1:]
        timings = _event_timings(probe, session, "Bending tension (N)", tensions)
        out["dashboard_tension_change_event_to_flush"] = summary(
            [t.latency_ms for t in timings], TARGETS_MS["dashboard_tension_change_event_to_flush"]
        )
        out["dashboard_tension_change_event_to_readout_flush"] = summary(
            [t.readout_ms for t in timings]
        )
        depths = [round(1.30 + 0.002 * i, 4) for i in range(1, repeat // 2 + 1)]
        timings = _event_timings(probe, session, "Notch depth (mm)", depths)
        out["dashboard_geometry_change_event_to_flush"] = summary(
            [t.latency_ms for t in timings], TARGETS_MS["dashboard_geometry_change_event_to_flush"]
        )
        drags, runs = [], []
        for trial in range(3 if quick else 8):
            values = [round(0.5 + 0.05 * i + 0.01 * trial, 2) for i in range(20)]
            before = session.worker.runs
            started = time.perf_counter()
            for value in values:
                probe.set_value("Bending tension (N)", value)
            last = f"F_b {values[-1]:.2f} N"
            probe.wait_for(lambda p, last=last: last in (p.markdown_containing("Bending") or ""))
            drags.append((time.perf_counter() - started) * 1e3)
            session.wait_idle(30)
            runs.append(session.worker.runs - before)
        row = summary(drags, TARGETS_MS["dashboard_drag_20_events_to_last_readout"])
        row["updates_per_drag"] = float(statistics.median(runs))
        out["dashboard_drag_20_events_to_last_readout"] = row
        out.update(undo_benchmark(probe, session, repeat // 2))
    return out


def _readout_shows(probe: ProbeClient, tension: float, timeout: float = 30.0) -> bool:
    """Wait until the tab's results readout shows bending tension `tension` (N)."""
    text = f"F_b {tension:.2f} N"
    return probe.wait_for(lambda p: text in (p.markdown_containing("Bending angle") or ""), timeout)


def undo_benchmark(probe: ProbeClient, session: Session, repeat: int) -> dict[str, Any]:
    """Undo clicked (a protocol message to the History buttons) -> the undone tension's
    readout received by the tab; plus the live update's own event -> readout flush and
    how many live updates pushed each undo (1: it applies within one update)."""
    received, flushed, updates = [], [], []
    for i in range(repeat):
        before = round(0.6 + 0.05 * (i % 10), 2)
        for value in (before, round(before + 0.5, 2)):
            probe.set_value("Bending tension (N)", value)
            _readout_shows(probe, value)
            session.wait_idle(30)
            time.sleep(COALESCE_S + 0.05)  # a step of its own, not one drag
        pushes = len(session.timings)
        sent = probe.set_value("History", "Undo")
        if not _readout_shows(probe, before):
            continue
        received.append((time.perf_counter() - sent) * 1e3)
        session.wait_idle(30)
        updates.append(len(session.timings) - pushes)
        flushed.append(session.timings[pushes].readout_ms)
    row = summary(received, TARGETS_MS["dashboard_undo_to_readout"])
    row["live_updates_per_undo"] = float(statistics.median(updates))
    row["update_event_to_readout_flush_median_ms"] = float(np.median(flushed))
    return {"dashboard_undo_to_readout": row}


BOX_XPATH = (
    "xpath=//label[normalize-space()='{label}']"
    "/ancestor::div[.//input[not(@type='hidden')]][1]//input[not(@type='hidden')]"
)


ARM_READOUT_PROBE = """(target) => {
  window.__notchtubeReadout = new Promise((resolve) => {
    let pressed = null;
    window.addEventListener('keydown', () => { pressed = performance.now(); },
                            {capture: true, once: true});
    const check = () => {
      if (pressed === null || !document.body.textContent.includes(target)) return;
      observer.disconnect();
      const committed = performance.now();
      // The frame that paints the new text: its rAF callback runs before the paint,
      // a task queued there runs once that frame (WebGL canvas included) is committed.
      requestAnimationFrame(() => setTimeout(
        () => resolve([committed - pressed, performance.now() - pressed]), 0));
    };
    const observer = new MutationObserver(check);
    observer.observe(document.body, {subtree: true, childList: true, characterData: true});
  });
}"""
"""Page-side probe: ms from the key press to the readout text in the DOM, and to the end
of the frame that paints it."""


BARE_LABEL = "Bending tension (N)"
"""The bare page's slider: the same label, range and step as the dashboard's."""


@contextmanager
def bare_viser_page() -> Iterator[str]:
    """A bare viser server on a free local port: one slider and one markdown readout set
    from the slider's callback, no scene, no solving (the floor); yields its URL."""
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        slider = server.gui.add_slider(BARE_LABEL, 0.0, 20.0, 0.05, 2.0)
        readout = server.gui.add_markdown("**Bending angle Θ** F_b 2.00 N")

        @slider.on_update
        def _(_event: Any) -> None:
            readout.content = f"**Bending angle Θ** F_b {slider.value:.2f} N"

        yield f"http://127.0.0.1:{server.get_port()}"
    finally:
        server.stop()


def _keypress_samples(browser: Any, url: str, presses: int) -> tuple[list[float], ...]:
    """(painted, in DOM, playwright round trip) ms per ArrowUp in the bending-tension box
    of the page at `url`, timed inside the page (keydown to the end of the frame that
    shows the new readout)."""
    rng = random.Random(5)
    painted: list[float] = []
    committed: list[float] = []
    outside: list[float] = []
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    try:
        page = context.new_page()
        page.goto(url)
        page.get_by_text("Bending angle Θ").first.wait_for(timeout=60_000)
        page.wait_for_timeout(3000)
        box = page.locator(BOX_XPATH.format(label=BARE_LABEL)).first
        box.focus()
        tension = float(box.input_value())
        for _ in range(presses):
            tension = round(tension + 0.05, 2)
            page.evaluate(ARM_READOUT_PROBE, f"F_b {tension:.2f} N")
            started = time.perf_counter()
            page.keyboard.press("ArrowUp")
            in_dom, shown = page.evaluate("window.__notchtubeReadout")
            outside.append((time.perf_counter() - started) * 1e3)
            committed.append(float(in_dom))
            painted.append(float(shown))
            # Separate presses by 0.4-0.8 s (not in phase with viser's 1 s redraw).
            page.wait_for_timeout(400 + rng.uniform(0.0, 400.0))
    finally:
        context.close()
    return painted, committed, outside


def browser_benchmark(presses: int = 30) -> dict[str, dict[str, float]]:
    """ArrowUp in the bending-tension box of a real headless chromium -> the new readout
    painted, for the dashboard and for a bare viser page in the same run; the dashboard's
    median is also given as a ratio to the bare page's. Empty when chromium or
    playwright is missing."""
    if not os.path.exists(CHROMIUM):
        return {}
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        return {}
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS))
        try:
            with bare_viser_page() as url:
                floor = _keypress_samples(browser, url, presses)
            with bench_tab() as (board, _probe, _session):
                ours = _keypress_samples(browser, board.url, presses)
        finally:
            browser.close()
    bare = summary(floor[0])
    bare["text_in_dom_median_ms"] = float(np.median(floor[1]))
    row = summary(ours[0], TARGETS_MS["dashboard_browser_keypress_to_readout"])
    row["text_in_dom_median_ms"] = float(np.median(ours[1]))
    row["playwright_round_trip_median_ms"] = float(np.median(ours[2]))
    row["ratio_to_bare_viser"] = row["median_ms"] / bare["median_ms"]
    return {
        "dashboard_browser_keypress_to_readout": row,
        "dashboard_browser_bare_viser_keypress_to_readout": bare,
    }


def benchmarks(quick: bool = False) -> dict[str, dict[str, float]]:
    """Every dashboard benchmark (the browser one only when not quick)."""
    out = server_benchmarks(quick)
    if not quick:
        out.update(browser_benchmark())
    return out
