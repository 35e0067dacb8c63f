"""One-at-a-time background tasks of a session (exports, compensation, calibration,
optimisation, FEA), so slow tools never run on a viser callback thread or the live worker.

Runs one task per runner at a time on its own daemon thread, with a time limit, and
reports failures to a callback; knows nothing about viser or designs. Python cannot kill
a thread: a job stops at its next `Task.check()` (progress callbacks call it), and a job
must call it before it shows or applies a result, so a task that was cancelled (its tab
closed) or ran out of time never delivers one.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable

log = logging.getLogger(__name__)

DEFAULT_TIME_LIMIT_S = 120.0
"""Longest run of a background task unless its runner says otherwise, s."""


class TaskStopped(Exception):
    """Raised by `Task.check` inside a job: the task was cancelled or hit its time limit."""

    def __init__(self, label: str, time_limit_s: float | None) -> None:
        self.label = label
        self.time_limit_s = time_limit_s
        """The limit that was hit, s; None when the task was cancelled (tab closed)."""
        if time_limit_s is None:
            super().__init__(f"{label}: cancelled (the tab closed)")
        else:
            super().__init__(
                f"{label}: stopped after its time limit of {time_limit_s:g} s; nothing was applied"
            )


class Task:
    """What a running job can ask: whether it should stop."""

    def __init__(self, label: str, time_limit_s: float) -> None:
        self.label = label
        self.time_limit_s = time_limit_s
        """s from the start."""
        self.started = time.monotonic()
        self._cancelled = threading.Event()
        self.reported = False
        """True once its failure or time limit has been reported (once per task)."""

    def cancel(self) -> None:
        """Ask the job to stop at its next check."""
        self._cancelled.set()

    @property
    def expired(self) -> bool:
        """True once the time limit has passed."""
        return time.monotonic() - self.started > self.time_limit_s

    def check(self) -> None:
        """Raise TaskStopped when the task was cancelled or is over its time limit."""
        if self._cancelled.is_set():
            raise TaskStopped(self.label, None)
        if self.expired:
            raise TaskStopped(self.label, self.time_limit_s)


Job = Callable[[Task], None]


class TaskRunner:
    """Runs at most one named task at a time; `start` refuses while one is running."""

    def __init__(
        self,
        name: str,
        on_error: Callable[[str, BaseException], None],
        time_limit_s: float = DEFAULT_TIME_LIMIT_S,
    ) -> None:
        self._name = name
        self._on_error = on_error
        self.time_limit_s = time_limit_s
        """Time limit of the tasks started from now on, s."""
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._task: Task | None = None
        self._timer: threading.Timer | None = None
        self._closed = False
        self.running: str | None = None
        """Label of the running task, or None."""

    def start(self, label: str, job: Job) -> bool:
        """Start `job(task)` in the background unless a task is running or the runner is
        closed; True if started."""
        with self._lock:
            if self.running is not None or self._closed:
                return False
            task = Task(label, self.time_limit_s)
            self.running, self._task = label, task
            self._thread = threading.Thread(
                target=self._run, args=(task, job), name=f"{self._name}-{label}", daemon=True
            )
            # The timer reports the limit at once, even while the job is inside a
            # computation without checkpoints (it stops, or is discarded, later).
            self._timer = threading.Timer(task.time_limit_s, self._expire, args=(task,))
            self._timer.daemon = True
            self._thread.start()
            self._timer.start()
            return True

    def _expire(self, task: Task) -> None:
        self._report(task, TaskStopped(task.label, task.time_limit_s))

    def _report(self, task: Task, exc: BaseException) -> None:
        with self._lock:
            if task is not self._task or task.reported or self._closed:
                return  # finished, already reported, or nobody to tell
            task.reported = True
        log.warning("%s: task %s: %s", self._name, task.label, exc)
        try:
            self._on_error(task.label, exc)
        except Exception:
            log.exception("%s: error handler of %s failed", self._name, task.label)

    def _run(self, task: Task, job: Job) -> None:
        try:
            job(task)
        except TaskStopped as exc:
            if exc.time_limit_s is not None:
                self._report(task, exc)
        except Exception as exc:  # a failed tool must never kill the session
            log.exception("%s: task %s failed", self._name, task.label)
            self._report(task, exc)
        finally:
            with self._lock:
                if self._timer is not None:
                    self._timer.cancel()
                self.running, self._task, self._timer = None, None, None

    def cancel(self) -> None:
        """Ask the running task to stop at its next check (no report)."""
        with self._lock:
            task = self._task
        if task is not None:
            task.cancel()

    def close(self) -> None:
        """Cancel the running task and refuse new ones (the tab closed)."""
        with self._lock:
            self._closed = True
        self.cancel()

    def join(self, timeout: float = 30.0) -> bool:
        """Wait for the running task (tests); False on timeout."""
        thread = self._thread
        if thread is None:
            return True
        thread.join(timeout)
        return not thread.is_alive()
