"""One-at-a-time background tasks of a session (exports, compensation, calibration,
optimisation), so slow tools never run on a viser callback thread or the live worker.

Runs one task per session at a time on its own daemon thread and reports failures to a
callback; knows nothing about viser or designs.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable

log = logging.getLogger(__name__)


class TaskRunner:
    """Runs at most one named task at a time; `start` refuses while one is running."""

    def __init__(self, name: str, on_error: Callable[[str, BaseException], None]) -> None:
        self._name = name
        self._on_error = on_error
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self.running: str | None = None
        """Label of the running task, or None."""

    def start(self, label: str, job: Callable[[], None]) -> bool:
        """Start `job` in the background unless a task is running; True if started."""
        with self._lock:
            if self.running is not None:
                return False
            self.running = label
            self._thread = threading.Thread(
                target=self._run, args=(label, job), name=f"{self._name}-{label}", daemon=True
            )
            self._thread.start()
            return True

    def _run(self, label: str, job: Callable[[], None]) -> None:
        try:
            job()
        except Exception as exc:  # a failed tool must never kill the session
            log.exception("%s: task %s failed", self._name, label)
            self._on_error(label, exc)
        finally:
            with self._lock:
                self.running = None

    def join(self, timeout: float = 30.0) -> bool:
        """Wait for the running task (tests); False on timeout."""
        thread = self._thread
        if thread is None:
            return True
        thread.join(timeout)
        return not thread.is_alive()
