"""Text rendering of a sweep's progress for the command line (the CLI owns the stream)."""

from __future__ import annotations

import time
from importlib.util import find_spec
from typing import TextIO

from notchtube.app.sweep.engine import SweepProgress


class ProgressBar:
    """A progress callback drawing ``[#####.....] 50/100 points, 1 failed, 12.3 pt/s,
    ETA 4 s`` on `stream`: redrawn in place on a terminal (at most every `interval` s),
    else one line every 10 % of the points. Prints the dashboard link once."""

    def __init__(self, stream: TextIO, interval: float = 0.2, width: int = 30) -> None:
        self.stream = stream
        self.interval = interval
        self.width = width
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self._last = 0.0
        self._decile = -1
        self._dashboard_shown = False
        self._first_done: tuple[float, int] | None = None
        self._rate = 0.0

    def __call__(self, state: SweepProgress) -> None:
        now = time.perf_counter()
        if state.dashboard and not self._dashboard_shown:
            self._dashboard_shown = True
            note = "" if find_spec("bokeh") else " (install bokeh>=3.1 to see it)"
            self.stream.write(f"dask dashboard: {state.dashboard}{note}; {state.workers} workers\n")
            self._first_done = (now, state.done)  # the rate from the cluster's start
        if self._first_done is None:
            self._first_done = (now, state.done)
        fraction = state.done / state.total if state.total else 1.0
        if state.done == state.total and state.skipped == state.total and not state.finished:
            return  # nothing to do: only the final line
        if self.tty:
            if not state.finished and now - self._last < self.interval:
                return
            self._last = now
            self.stream.write("\r" + self.line(state, now) + ("\n" if state.finished else ""))
        else:
            decile = 10 if state.finished else min(int(10 * fraction), 9)
            if decile == self._decile:
                return
            self._decile = decile
            self.stream.write(self.line(state, now) + "\n")
        self.stream.flush()

    def line(self, state: SweepProgress, now: float) -> str:
        """The bar text."""
        fraction = state.done / state.total if state.total else 1.0
        filled = int(self.width * min(max(fraction, 0.0), 1.0))
        bar = "#" * filled + "." * (self.width - filled)
        text = f"[{bar}] {state.done}/{state.total} points"
        if state.skipped:
            text += f" ({state.skipped} already done)"
        if state.failed:
            text += f", {state.failed} failed"
        assert self._first_done is not None
        t0, d0 = self._first_done
        rate = (state.done - d0) / (now - t0) if now > t0 and not state.finished else 0.0
        if state.finished:
            rate = self._rate
        self._rate = rate
        if rate > 0:
            text += f", {rate:.1f} pt/s"
            if not state.finished:
                text += f", ETA {(state.total - state.done) / rate:.0f} s"
        return text
