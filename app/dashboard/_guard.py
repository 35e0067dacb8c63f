"""The dashboard's websocket door: which pages may open a session, and which frames a
session accepts.

viser 1.1 has no option for either, so `viser_server` adds two narrow hooks:

- the handshake (HTTP and websocket upgrade) goes through `OriginPolicy.refusal` before
  viser's own request handler: a request whose Host is not this dashboard's (DNS
  rebinding) or whose Origin is a foreign page (cross-site websocket hijacking) gets
  HTTP 403. The hook is websockets' public ``process_request`` argument, wrapped while
  viser's server thread calls ``websockets.asyncio.server.serve`` (its only call);
- every received frame is checked before viser decodes it: a frame that is not a viser
  message, or a GUI update that changes anything but an input's value, is dropped with
  one log line, and the tab and the server carry on;
- a page request for a share link (``GET /d/<token>``, `_share.is_share_path`) is served
  viser's page, as ``/`` is; the page's websocket then connects to the same path, which
  `handshake` reads back for the session.

Knows nothing about designs or sessions.
"""

from __future__ import annotations

import asyncio
import dataclasses
import http
import ipaddress
import logging
import threading
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any
from urllib.parse import urlsplit

import viser
import websockets.asyncio.server
from notchtube.app.dashboard._share import is_share_path
from notchtube.app.dashboard.text import one_line
from notchtube.solvers.design import DesignError, excerpt

log = logging.getLogger(__name__)

LOOPBACK_HOSTS = frozenset({"127.0.0.1", "localhost", "::1"})
"""Names of this machine: a loopback bind accepts all three as its own host."""
WILDCARD_HOSTS = frozenset({"0.0.0.0", "::", ""})
"""Binds on every interface."""
DEFAULT_PORTS = {"http": 80, "https": 443, "ws": 80, "wss": 443}

_INSTALL_LOCK = threading.Lock()

Authority = tuple[str, int]
"""(lower-case host without brackets, port)."""


def _authority(netloc: str, scheme: str = "http") -> Authority | None:
    """(host, port) of "host[:port]" (IPv6 in brackets), or None when malformed."""
    try:
        parts = urlsplit(f"//{netloc}")
        host, port = parts.hostname, parts.port
    except ValueError:
        return None
    if not host or parts.username is not None or parts.path or parts.query:
        return None
    return host.lower(), DEFAULT_PORTS.get(scheme, 80) if port is None else port


def parse_origin(origin: str) -> tuple[str, Authority] | None:
    """(scheme, (host, port)) of an Origin such as ``http://127.0.0.1:8080``, or None."""
    try:
        parts = urlsplit(origin.strip())
    except ValueError:
        return None
    scheme = parts.scheme.lower()
    if scheme not in ("http", "https") or parts.path not in ("", "/") or parts.query:
        return None
    authority = _authority(parts.netloc, scheme)
    return None if authority is None else (scheme, authority)


def normalise_origins(origins: Iterable[str]) -> frozenset[tuple[str, Authority]]:
    """The `--allow-origin` values, checked (DesignError names a malformed one)."""
    out = set()
    for origin in origins:
        parsed = parse_origin(origin)
        if parsed is None:
            raise DesignError(
                "--allow-origin",
                f"{excerpt(origin, 80)} is not an origin like http://host:8080 "
                "(scheme http or https, a host, an optional port, no path)",
            )
        out.add(parsed)
    return frozenset(out)


def _is_ip(host: str) -> bool:
    try:
        ipaddress.ip_address(host)
    except ValueError:
        return False
    return True


@dataclass(frozen=True)
class OriginPolicy:
    """Which Host and Origin headers the dashboard accepts.

    Own host: for a loopback bind 127.0.0.1, localhost and [::1]; for a specific
    interface its address; for a wildcard bind (0.0.0.0, ::) any IP address or localhost
    (a DNS-rebinding page has a domain name as its Host), always on the port the request
    arrived at. Accepted Origin: absent (a non-browser client such as `ProbeClient`:
    browsers always send one on a websocket handshake, so this does not open the door to
    pages), the own host (for a wildcard bind, the request's own Host), or one of the
    `allowed` origins (``notchtube serve --allow-origin``), whose hosts are then also
    accepted as Host.
    """

    bind_host: str
    """The interface the server listens on."""
    allowed: frozenset[tuple[str, Authority]] = frozenset()
    """Extra accepted origins: (scheme, (host, port))."""

    def _own(self, authority: Authority, port: int) -> bool:
        host, request_port = authority
        if request_port != port:
            return False
        bind = self.bind_host.strip("[]").lower()
        if bind in LOOPBACK_HOSTS:
            return host in LOOPBACK_HOSTS
        if bind in WILDCARD_HOSTS:
            return host == "localhost" or _is_ip(host)
        return host == bind

    def refusal(self, headers: Any, port: int) -> str | None:
        """Why a request with these headers, arriving at local `port`, is refused, or
        None when it is accepted."""
        hosts, origins = headers.get_all("Host"), headers.get_all("Origin")
        if len(hosts) != 1 or len(origins) > 1:
            return "missing or repeated Host or Origin header"
        host_header = hosts[0]
        host = _authority(host_header)
        allowed_hosts = {authority for _scheme, authority in self.allowed}
        if host is None:
            return f"Host {excerpt(host_header, 80)} is malformed"
        if not self._own(host, port) and host not in allowed_hosts:
            return f"Host {excerpt(host_header, 80)} is not this dashboard"
        origin = origins[0] if origins else None
        if origin is None:
            return None  # not a browser page (browsers send Origin on every handshake)
        parsed = parse_origin(origin)
        if parsed is None:
            return f"Origin {excerpt(origin, 80)} is not accepted"
        if parsed in self.allowed:
            return None
        own = self._own(parsed[1], port)
        if self.bind_host.strip("[]").lower() in WILDCARD_HOSTS:
            own = own and parsed[1] == host
        return None if own else f"Origin {excerpt(origin, 80)} is not this dashboard"

    def wrap(self, inner: Callable[..., Any] | None) -> Callable[..., Any]:
        """A websockets ``process_request`` that refuses with HTTP 403, else runs `inner`."""

        def process_request(connection: Any, request: Any) -> Any:
            try:
                port = int(connection.local_address[1])
            except (TypeError, IndexError, ValueError):
                port = -1
            reason = self.refusal(request.headers, port)
            if reason is not None:
                log.warning("refused a request from %s: %s", connection.remote_address, reason)
                return connection.respond(http.HTTPStatus.FORBIDDEN, f"Forbidden: {reason}\n")
            return None if inner is None else inner(connection, page_request(request))

        return process_request


def page_request(request: Any) -> Any:
    """`request`, or for a page request of a share link (not a websocket upgrade) the
    same request for ``/``, so that viser's file handler serves its page."""
    if request.headers.get("Upgrade", "").lower() == "websocket":
        return request
    if not is_share_path(request.path):
        return request
    return dataclasses.replace(request, path="/")


@dataclass(frozen=True)
class Handshake:
    """What a tab's websocket handshake said."""

    path: str
    """Request path, e.g. ``/`` or ``/d/<token>`` (the page's path: viser's client
    connects to its page URL without the query)."""
    origin: str
    """The page's origin (``http://host:port``): the Origin header, else from Host."""


def handshake(server: viser.ViserServer, client_id: int) -> Handshake | None:
    """The websocket handshake of a connected client, or None (logged) when this viser
    version does not expose it (read from viser's private connection table)."""
    try:
        request = server._websock_server._live_connections[client_id].request
        path, headers = str(request.path), request.headers
        origin = headers.get("Origin") or f"http://{headers['Host']}"
    except (AttributeError, KeyError, TypeError) as exc:
        log.warning(
            "viser %s: cannot read the handshake of client %s (%s); share links and "
            "reloads open the default design",
            viser.__version__,
            client_id,
            type(exc).__name__,
        )
        return None
    return Handshake(path=path, origin=str(origin))


@contextmanager
def _guarded_serve(policy: OriginPolicy) -> Iterator[list[bool]]:
    """While active, ``websockets.asyncio.server.serve`` (called by viser's server thread)
    runs `policy` before viser's request handler; the yielded list gets an entry per
    call."""
    real = websockets.asyncio.server.serve
    calls: list[bool] = []

    def serve(*args: Any, process_request: Any = None, **kwargs: Any) -> Any:
        calls.append(True)
        return real(*args, process_request=policy.wrap(process_request), **kwargs)

    with _INSTALL_LOCK:
        websockets.asyncio.server.serve = serve  # type: ignore[misc,assignment]
        try:
            yield calls
        finally:
            websockets.asyncio.server.serve = real  # type: ignore[misc]


def malformed(raw: object, message_class: Any) -> str | None:
    """Why a received frame is not a `message_class` message a viser browser client
    sends, or None."""
    if not isinstance(raw, bytes):
        return "a text frame"
    try:
        message = message_class.deserialize(raw)
    except Exception as exc:  # any decoding failure: the frame is dropped
        return f"undecodable ({type(exc).__name__}: {one_line(str(exc), 120)})"
    updates = getattr(message, "updates", None)
    if type(message).__name__ == "GuiUpdateMessage" and (
        not isinstance(updates, dict) or set(updates) - {"value"}
    ):
        return "a GUI update that changes more than an input's value"
    return None


def _filter_frames(connection: Any, client_id: int, message_class: Any) -> None:
    """Make `connection.recv` skip malformed frames (one log line each)."""
    recv = connection.recv

    async def checked_recv(*args: Any, **kwargs: Any) -> Any:
        while True:
            raw = await recv(*args, **kwargs)
            problem = malformed(raw, message_class)
            if problem is None:
                return raw
            log.warning("client %s: dropped a malformed websocket frame: %s", client_id, problem)

    connection.recv = checked_recv


def _log_loop_error(loop: asyncio.AbstractEventLoop, context: dict[str, Any]) -> None:
    """viser's event loop: a failed message handler is one log line, not a traceback."""
    exc = context.get("exception")
    detail = "" if exc is None else f": {type(exc).__name__}: {one_line(str(exc), 160)}"
    log.warning("viser event loop: %s%s", context.get("message", "error"), detail)


def viser_server(host: str, port: int, allowed_origins: Iterable[str] = ()) -> viser.ViserServer:
    """A started `viser.ViserServer` behind the origin policy and the frame filter.

    Raises DesignError for a malformed allowed origin, RuntimeError when this viser
    version cannot be guarded (the server is stopped rather than run open).
    """
    policy = OriginPolicy(host, normalise_origins(allowed_origins))
    with _guarded_serve(policy) as calls:
        server = viser.ViserServer(host=host, port=port, label="notchtube", verbose=False)
    infra = getattr(server, "_websock_server", None)
    live = getattr(infra, "_live_connections", None)
    loop = getattr(infra, "_background_event_loop", None)
    message_class = getattr(infra, "_message_class", None)
    if not calls or not isinstance(live, dict) or loop is None or message_class is None:
        server.stop()
        raise RuntimeError(
            f"viser {viser.__version__}: cannot install the dashboard's websocket guard "
            "(tested with viser 1.1)"
        )
    loop.call_soon_threadsafe(loop.set_exception_handler, _log_loop_error)

    def connected(client: Any) -> None:  # runs before viser reads the first frame
        connection = live.get(client.client_id)
        if connection is not None:
            _filter_frames(connection, client.client_id, message_class)

    infra.on_client_connect(connected)
    return server
