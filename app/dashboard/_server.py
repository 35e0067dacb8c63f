"""`notchtube serve`: the viser server, one Session per connected browser tab.

Starts and stops the server and creates/drops sessions on connect/disconnect; must not
hold design state of its own (each tab owns its design) nor do per-update work.
"""

from __future__ import annotations

import logging
import signal
import sys
import threading
import time
from collections.abc import Iterable
from dataclasses import dataclass, field

import viser
from notchtube.app.dashboard._guard import LOOPBACK_HOSTS, handshake, viser_server
from notchtube.app.dashboard._session import Session
from notchtube.app.dashboard._share import opening
from notchtube.solvers.design import Design

log = logging.getLogger(__name__)


@dataclass
class Dashboard:
    """A running dashboard server (returned by `start`)."""

    server: viser.ViserServer
    design: Design
    """The design every new tab starts from."""
    host: str
    sessions: dict[int, Session] = field(default_factory=dict)
    """Live sessions by viser client id."""
    _lock: threading.Lock = field(default_factory=threading.Lock)
    _changed: threading.Condition = field(init=False)

    def __post_init__(self) -> None:
        self._changed = threading.Condition(self._lock)

    @property
    def port(self) -> int:
        """The bound TCP port (useful with port=0)."""
        return self.server.get_port()

    @property
    def url(self) -> str:
        """http URL of the dashboard."""
        host = self.host if self.host not in ("0.0.0.0", "::") else "127.0.0.1"
        if ":" in host:
            host = f"[{host}]"
        return f"http://{host}:{self.port}"

    def connect(self, client: viser.ClientHandle) -> None:
        """viser connect callback: build the tab's session, on the design of the page's
        share link (``/d/<token>``, also what a reload opens) or the default one."""
        shake = handshake(self.server, client.client_id)
        path, origin = (None, self.url) if shake is None else (shake.path, shake.origin)
        session = Session(client, self.design, opening(path, origin, self.design))
        with self._changed:
            self.sessions[client.client_id] = session
            self._changed.notify_all()
        if client.client_id not in self.server.get_clients():  # left while being built
            self.disconnect(client)

    def disconnect(self, client: viser.ClientHandle) -> None:
        """viser disconnect callback: stop the tab's worker."""
        with self._changed:
            session = self.sessions.pop(client.client_id, None)
            self._changed.notify_all()
        if session is not None:
            session.close()

    def wait_for_session(self, known: set[int] | None = None, timeout: float = 10.0) -> Session:
        """Block until a tab whose client id is not in `known` connects; its session."""
        known = known or set()

        def fresh() -> list[int]:
            return [k for k in self.sessions if k not in known]

        with self._changed:
            if not self._changed.wait_for(fresh, timeout):
                raise TimeoutError(f"no new dashboard tab connected within {timeout:g} s")
            return self.sessions[min(fresh())]

    def stop(self) -> None:
        """Stop every session and the server."""
        with self._changed:
            sessions = list(self.sessions.values())
            self.sessions.clear()
        for session in sessions:
            session.close()
        self.server.stop()


def start(
    design: Design, host: str = "127.0.0.1", port: int = 0, allowed_origins: Iterable[str] = ()
) -> Dashboard:
    """Start the dashboard without blocking (port 0 picks a free port). Browser pages of
    other origins than the dashboard's own and `allowed_origins` (e.g.
    ``https://proxy.example:443``) are refused (`notchtube.app.dashboard._guard`)."""
    server = viser_server(host, port, allowed_origins)
    dashboard = Dashboard(server=server, design=design, host=host)
    server.on_client_connect(dashboard.connect)
    server.on_client_disconnect(dashboard.disconnect)
    return dashboard


def serve(design: Design, host: str, port: int, allowed_origins: Iterable[str] = ()) -> None:
    """Run the dashboard until Ctrl-C; says the URL (and warns off-localhost) on start."""
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    dashboard = start(design, host, port, allowed_origins)
    sys.stderr.write(f"notchtube dashboard: {dashboard.url}  (Ctrl-C to stop)\n")
    if port and dashboard.port != port:  # viser moves on when the asked-for port is taken
        sys.stderr.write(
            f"warning: port {port} is busy; the dashboard listens on {dashboard.port} instead\n"
        )
    if host.strip().strip("[]").lower() not in LOOPBACK_HOSTS:
        sys.stderr.write(
            f"warning: listening on {host}: anyone who can reach port {dashboard.port} "
            "can use this dashboard\n"
        )
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _interrupt)  # `kill` stops as cleanly as Ctrl-C
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        sys.stderr.write("notchtube dashboard: stopping\n")
    finally:
        dashboard.stop()


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt
