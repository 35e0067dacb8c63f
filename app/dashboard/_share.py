"""Share links: a design and its view options as a compact, versioned URL token.

A link is ``<dashboard>/d/<token>``; version 1 tokens are ``"1." + base64url(zlib(JSON))``
(no padding) of ``{"p": preset, "d": {dotted key: value}, "v": {view option: value}}``:
the design as the values that differ from the shipped preset closest to it (fewest
differing keys), plus the pose/view options. Decoding treats the token as untrusted
data: bounded length, bounded decompressed size (zip-bomb safe), JSON parsed as data
only with the design-file limits, every value validated by `Design`; anything wrong is a
`DesignError` whose one-line message names what is wrong and the limit. Pure: no viser.
"""

from __future__ import annotations

import base64
import binascii
import functools
import json
import re
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from notchtube.app.dashboard.text import error_text, quoted
from notchtube.geometry.review import COLOUR_MODES
from notchtube.solvers.design import Design, DesignError, excerpt, parse_design_text, preset_names

TOKEN_VERSION = "1"
"""The version this dashboard writes and reads."""
SHARE_PREFIX = "/d/"
"""URL path prefix of a share link: ``/d/<token>``."""
SHARE_KEY = "share link"
"""The key named in error messages."""
MAX_TOKEN_CHARS = 6000
"""Longest token accepted or written, characters (the websocket handshake's request line
is limited to 8 kB)."""
MAX_JSON_BYTES = 64 * 1024
"""Largest decompressed token payload, bytes."""
OPTION_CHOICES: dict[str, tuple[Any, ...]] = {
    "unloading": (False, True),
    "colour_mode": COLOUR_MODES,
    "show_ghost": (False, True),
    "show_cables": (False, True),
}
"""The view options a link carries and their valid values."""
_BASE64URL = re.compile(r"[A-Za-z0-9_-]*")


@dataclass(frozen=True)
class Shared:
    """What a share link opens."""

    design: Design
    options: dict[str, Any]
    """View options from OPTION_CHOICES (only those the link carries)."""


def design_values(design: Design) -> dict[str, Any]:
    """Dotted key -> value (lists for per-notch values) of every key of `design`."""
    out: dict[str, Any] = {}
    for table, values in design.to_dict().items():
        if isinstance(values, dict):
            out.update({f"{table}.{key}": value for key, value in values.items()})
        else:
            out[table] = values
    return out


@functools.lru_cache(maxsize=8)
def _preset_flat(name: str) -> dict[str, Any]:
    return design_values(Design.preset(name))


def _differences(design: Design) -> tuple[str, dict[str, Any]]:
    """(preset name, the values of `design` that differ from it), for the preset with the
    fewest differences."""
    flat = design_values(design)
    best: tuple[str, dict[str, Any]] | None = None
    for name in preset_names():
        base = _preset_flat(name)
        diff = {key: value for key, value in flat.items() if base.get(key) != value}
        if best is None or len(diff) < len(best[1]):
            best = (name, diff)
    assert best is not None  # the default preset always exists
    return best


def encode(design: Design, options: Mapping[str, Any]) -> str:
    """The version-1 token of `design` and the view `options` (keys of OPTION_CHOICES;
    others are left out). Exact: `decode` gives an equal design back."""
    preset, values = _differences(design)
    view = {key: options[key] for key in OPTION_CHOICES if key in options}
    payload = json.dumps(
        {"p": preset, "d": values, "v": view}, separators=(",", ":"), ensure_ascii=False
    ).encode("utf-8")
    packed = base64.urlsafe_b64encode(zlib.compress(payload, 9)).rstrip(b"=").decode("ascii")
    return f"{TOKEN_VERSION}.{packed}"


def _error(message: str) -> DesignError:
    return DesignError(SHARE_KEY, message)


def _inflate(data: bytes) -> bytes:
    """zlib-decompress at most MAX_JSON_BYTES (more is an error, never allocated)."""
    inflater = zlib.decompressobj()
    try:
        raw = inflater.decompress(data, MAX_JSON_BYTES + 1)
    except zlib.error:
        raise _error("the data is not zlib-compressed (damaged or edited link)") from None
    if len(raw) > MAX_JSON_BYTES:
        raise _error(f"the data decompresses to more than the limit of {MAX_JSON_BYTES} bytes")
    if not inflater.eof:
        raise _error("the compressed data is cut short (incomplete link)")
    if inflater.unused_data:
        raise _error("the link has extra data after the compressed design")
    return raw


def _payload(token: object) -> dict[str, Any]:
    """The JSON object of a token (its version, encoding and size checked)."""
    if not isinstance(token, str):
        raise _error(f"{excerpt(token)} is not text")
    if len(token) > MAX_TOKEN_CHARS:
        raise _error(f"{len(token)} characters; the limit is {MAX_TOKEN_CHARS}")
    version, dot, body = token.partition(".")
    if not dot:
        raise _error(
            f"{excerpt(token)} is not a share link token (expected {TOKEN_VERSION}.<data>)"
        )
    if version != TOKEN_VERSION:
        raise _error(
            f"version {excerpt(version)} is not supported (this dashboard reads version "
            f"{TOKEN_VERSION})"
        )
    if not _BASE64URL.fullmatch(body) or len(body) % 4 == 1:
        raise _error("the data is not base64url (letters, digits, '-' and '_' only)")
    try:
        data = base64.urlsafe_b64decode(body + "=" * (-len(body) % 4))
    except (binascii.Error, ValueError):
        raise _error("the data is not base64url (letters, digits, '-' and '_' only)") from None
    payload = parse_design_text(
        _inflate(data), json_format=True, source="share link data", key=SHARE_KEY
    )
    unknown = set(payload) - {"p", "d", "v"}
    if unknown:
        raise _error(f"unknown field {excerpt(sorted(unknown)[0])} (fields: p, d, v)")
    return payload


def _options(view: object) -> dict[str, Any]:
    if not isinstance(view, dict):
        raise _error(f"view options must be a table, got {excerpt(view)}")
    out: dict[str, Any] = {}
    for key, value in view.items():
        choices = OPTION_CHOICES.get(key)
        if choices is None:
            raise _error(f"unknown view option {excerpt(key)} (known: {', '.join(OPTION_CHOICES)})")
        if not any(type(value) is type(c) and value == c for c in choices):
            shown = ", ".join(json.dumps(c) for c in choices)
            raise _error(f"view option {key} = {excerpt(value)} is not one of {shown}")
        out[key] = value
    return out


def decode(token: object) -> Shared:
    """The design and view options of a token (DesignError when malformed, tampered with,
    too large, of another version, or when a design value is invalid)."""
    payload = _payload(token)
    preset = payload.get("p", "default")
    if not isinstance(preset, str) or preset not in preset_names():
        raise _error(f"preset {excerpt(preset)} is not one of {', '.join(preset_names())}")
    values = payload.get("d", {})
    if not isinstance(values, dict):
        raise _error(f"design values must be a table, got {excerpt(values)}")
    options = _options(payload.get("v", {}))
    design = Design.preset(preset)
    return Shared(design.with_values(values) if values else design, options)


@dataclass(frozen=True)
class Opening:
    """What a new tab opens with."""

    design: Design
    options: dict[str, Any]
    """View options to set (empty: the panel's defaults)."""
    notice: str
    """Markdown for the status line (escaped), or empty."""
    origin: str
    """The page's origin (``http://host:port``), for the share link."""


def opening(path: str | None, origin: str, default: Design) -> Opening:
    """The design and view of a tab whose page is at `path`: the share link's, or
    `default` (with a one-line error when the link is malformed or invalid)."""
    token = None if path is None else token_from_path(path)
    if token is None:
        return Opening(default, {}, "", origin)
    try:
        shared = decode(token)
    except DesignError as exc:
        prefix = "" if exc.key == SHARE_KEY else f"{SHARE_KEY}: "
        notice = f"**Error:** {prefix}{error_text(exc)}. Opened the default design instead."
        return Opening(default, {}, notice, origin)
    notice = f"Opened the shared design {quoted(shared.design.name)}."
    return Opening(shared.design, shared.options, notice, origin)


def token_from_path(path: str) -> str | None:
    """The token of a share-link request path (``/d/<token>``, query ignored), or None
    when the path is not a share link."""
    path = path.partition("?")[0]
    if not path.startswith(SHARE_PREFIX):
        return None
    token = path[len(SHARE_PREFIX) :]
    return token if token and "/" not in token else None


def is_share_path(path: str) -> bool:
    """True for a page request the dashboard answers with its page: ``/d/<one segment>``."""
    return token_from_path(path) is not None
