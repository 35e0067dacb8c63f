"""Server-authored scripts in the browser page: the one way this dashboard runs JavaScript.

viser's prebuilt client has no API for keyboard shortcuts, the page URL, overlays on the 3D
view or its own notifications. Its HTML element renders with ``innerHTML``, where a
``<script>`` tag does not run but an element's event handler does: each `PageScript` is
one hidden HTML element whose image fails to load and whose ``onerror`` runs the script,
once per change of the script text (a re-render creates a new element).

Only source text of this package goes into a script. Values computed at run time (a share
token, a number) must be passed through `js_string` (a JSON string literal), never pasted
in; untrusted text (names, file names) must never be put into a script at all.
"""

from __future__ import annotations

import html
import itertools
import json
import threading
from typing import Any

import viser

_SERIAL = itertools.count()
_SERIAL_LOCK = threading.Lock()


def js_string(value: str) -> str:
    """`value` as a JavaScript string literal (JSON-escaped, and ``<``, ``>``, ``&`` as
    ``\\u`` escapes so it cannot close an element or an attribute)."""
    text = json.dumps(value, ensure_ascii=True)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def script_html(js: str) -> str:
    """A hidden HTML element that runs `js` once when the browser renders it."""
    with _SERIAL_LOCK:
        serial = next(_SERIAL)  # a new element (and a new run) even for the same script
    handler = html.escape(f"this.remove();{js}", quote=True)
    return (
        f'<img alt="" data-notchtube-script="{serial}" src="data:image/gif;base64,AA==" '
        f'style="display:none" onerror="{handler}">'
    )


class PageScript:
    """One script slot in the current GUI container of a client (e.g. "keys", "url").
    `run` replaces the slot's script; the browser runs each new one once."""

    def __init__(self, gui: viser.GuiApi, js: str = "") -> None:
        self._handle: Any = gui.add_html(script_html(js) if js else "")
        self._js = js

    @property
    def script(self) -> str:
        """The script this slot last ran (tests)."""
        return self._js

    def run(self, js: str) -> None:
        """Run `js` in the page (again, when it is the same text)."""
        self._js = js
        self._handle.content = script_html(js)
