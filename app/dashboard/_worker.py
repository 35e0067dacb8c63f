"""Latest-wins background worker: callbacks mark it dirty, one thread runs the job.

Coalesces any number of wake-ups into one run of the newest state; never runs the job
twice at once and never in the caller's thread. Knows nothing about viser or designs.
"""

from __future__ import annotations

import logging
import threading
import time
from collections import deque
from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from typing import Any

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Wake:
    """The wake-ups one run serves (`time.perf_counter()` seconds)."""

    first: float
    """The oldest wake-up (latency of a superseded event is measured from here)."""
    last: float
    """The newest wake-up (the event whose values the run shows)."""
    count: int
    """How many wake-ups were coalesced into this run."""


class FairLock:
    """A mutex granted in arrival order (threading.Lock is not fair), so that when several
    tabs queue for the CPU each waits for at most one update of every other tab."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._queue: deque[threading.Event] = deque()
        self._held = False

    def __enter__(self) -> FairLock:
        with self._lock:
            if not self._held and not self._queue:
                self._held = True
                return self
            turn = threading.Event()
            self._queue.append(turn)
        turn.wait()
        return self

    def __exit__(self, *exc: object) -> None:
        with self._lock:
            if self._queue:
                self._queue.popleft().set()  # hand over; stays held
            else:
                self._held = False


class ActivityGate:
    """Counts the workers that have work waiting or running, so that lower-priority work
    can wait for a quiet moment without polling."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._active = 0

    @property
    def active(self) -> int:
        """Workers with work waiting or running."""
        with self._cond:
            return self._active

    def enter(self) -> None:
        """A worker became active."""
        with self._cond:
            self._active += 1

    def leave(self) -> None:
        """A worker became idle."""
        with self._cond:
            self._active -= 1
            if self._active == 0:
                self._cond.notify_all()

    def wait_quiet(self, timeout: float) -> bool:
        """Block until no worker is active (True) or `timeout` s passed (False)."""
        with self._cond:
            return self._cond.wait_for(lambda: self._active == 0, timeout)


class LatestWinsWorker:
    """One daemon thread that runs `job(wake)` whenever it has been marked dirty.

    `job` receives the times of the oldest and newest wake-up it serves, so it can
    measure event-to-result latency. Exceptions from `job` are logged and passed to
    `on_error`; the worker keeps running. With a `gate`, the worker counts as active there
    from its first wake-up until it has no work left. With a `lock`, each run holds it,
    and wake-ups that arrive while the worker waits for it are served by that run.
    """

    def __init__(
        self,
        job: Callable[[Wake], None],
        *,
        name: str,
        on_error: Callable[[BaseException], None] | None = None,
        gate: ActivityGate | None = None,
        lock: AbstractContextManager[Any] | None = None,
    ) -> None:
        self._job = job
        self._lock: AbstractContextManager[Any] = lock if lock is not None else nullcontext()
        self._on_error = on_error
        self._gate = gate
        self._active = False
        self._cond = threading.Condition()
        self._dirty_since: float | None = None
        self._dirty_last = 0.0
        self._dirty_count = 0
        self._busy = False
        self._closed = False
        self.runs = 0
        """Number of completed job runs (diagnostics and tests)."""
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._thread.start()

    def wake(self) -> None:
        """Mark dirty (cheap; safe from any thread, including viser's callback pool)."""
        now = time.perf_counter()
        with self._cond:
            if self._closed:
                return
            self._set_active(True)
            if self._dirty_since is None:
                self._dirty_since = now
            self._dirty_last = now
            self._dirty_count += 1
            self._cond.notify_all()

    def _set_active(self, active: bool) -> None:
        """Track activity in the gate (caller holds self._cond)."""
        if active == self._active:
            return
        self._active = active
        if self._gate is not None:
            if active:
                self._gate.enter()
            else:
                self._gate.leave()

    @property
    def pending(self) -> bool:
        """True while a wake-up is waiting or the job is running."""
        with self._cond:
            return self._busy or self._dirty_since is not None

    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until nothing is pending; False on timeout."""
        with self._cond:
            return self._cond.wait_for(
                lambda: self._closed or (not self._busy and self._dirty_since is None), timeout
            )

    def close(self, timeout: float = 2.0) -> None:
        """Stop the thread after the current run (pending wake-ups are dropped)."""
        with self._cond:
            self._closed = True
            self._set_active(False)
            self._cond.notify_all()
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    def _loop(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._closed or self._dirty_since is not None)
                if self._closed:
                    return
            with self._lock:
                # Wake-ups that arrive while waiting for the lock join this run.
                with self._cond:
                    if self._closed:
                        return
                    first = self._dirty_since or time.perf_counter()
                    wake = Wake(first, max(first, self._dirty_last), self._dirty_count)
                    self._dirty_since, self._dirty_count = None, 0
                    self._busy = True
                self._run(wake)

    def _run(self, wake: Wake) -> None:
        try:
            self._job(wake)
        except Exception as exc:  # a failed run must never kill the worker
            log.exception("%s: job failed", self._thread.name)
            if self._on_error is not None:
                try:
                    self._on_error(exc)
                except Exception:
                    log.exception("%s: error handler failed", self._thread.name)
        finally:
            with self._cond:
                self._busy = False
                self.runs += 1
                if self._dirty_since is None or self._closed:
                    self._set_active(False)
                self._cond.notify_all()
