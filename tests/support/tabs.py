"""A dashboard tab for tests: a probe client and its server-side session."""

from __future__ import annotations

import html

from notchtube.app.dashboard import Dashboard, Session

from tests.support.probe import ProbeClient


class Tab:
    """A probe client and its server-side session."""

    def __init__(self, board: Dashboard) -> None:
        before = set(board.sessions)
        self.probe = ProbeClient(board.url)
        self.session: Session = board.wait_for_session(before)
        assert self.session.wait_idle(30)

    def set(self, key: str, value: object) -> None:
        """Move a control from Python (runs its callback) and wait for the update."""
        self.session.panels.controls[key].handle.value = value
        assert self.session.wait_idle(30)

    @property
    def status(self) -> str:
        """The status line as the browser shows it (markdown entities decoded)."""
        return html.unescape(self.session.panels.status.content)

    @property
    def results(self) -> str:
        return self.session.panels.results.content
