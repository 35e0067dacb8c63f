"""Handler of `notchtube serve`: checks the host, port and origins, then runs the
dashboard (`notchtube.app.dashboard`)."""

from __future__ import annotations

import argparse
import errno
import socket

from notchtube.app.cli._inputs import load_design
from notchtube.solvers.design import DesignError, excerpt


def cmd_serve(args: argparse.Namespace) -> int:
    from notchtube.app.dashboard import normalise_origins, serve

    if not 1 <= args.port <= 65535:
        raise DesignError("--port", f"{args.port} is out of range: must be in [1, 65535]")
    if not args.host.strip():
        raise DesignError("--host", "must name an interface, e.g. 127.0.0.1")
    design = load_design(args)
    normalise_origins(args.allow_origin)  # a malformed --allow-origin fails before binding
    check_bindable(args.host, args.port)
    serve(design, host=args.host, port=args.port, allowed_origins=args.allow_origin)
    return 0


def check_bindable(host: str, port: int) -> None:
    """Refuse (exit 2) a --host that is no address of this machine (viser would wait
    forever): bind a socket to it once. A port already in use is left to the server."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise DesignError("--host", f"{excerpt(host)} is not a known address: {reason}") from None
    failure: OSError | None = None
    for family, kind, proto, _, address in infos:
        try:
            with socket.socket(family, kind, proto) as sock:
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                sock.bind(address)
            return
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                return
            failure = exc
    if failure is not None and failure.errno == errno.EACCES:
        raise DesignError("--port", f"{port} needs privileges to listen on: {failure.strerror}")
    reason = failure.strerror if failure is not None else "no address found"
    raise DesignError(
        "--host", f"cannot listen on {excerpt(host)}: {reason} (not an address of this machine)"
    )
