"""The "History and compare" rows at the top of a tab's panel: Undo / Redo / Reset with
keyboard shortcuts, Pin as baseline / Swap / Clear baseline, and the share link that is
also the page URL (so a reload reopens the newest design).

Owns the tab's `History` (guarded by a lock: callbacks and the live worker both use it).
The buttons only call the session's `KeepActions`; the session commits designs and calls
`committed` after each live update. Page scripts go through `_page.PageScript`; the share
token is passed into them with `js_string` only.
"""

from __future__ import annotations

import dataclasses
import logging
import threading
import time
from typing import Any, Protocol

import viser
from notchtube.app.dashboard._controls import offered
from notchtube.app.dashboard._history import History
from notchtube.app.dashboard._page import PageScript, js_string
from notchtube.app.dashboard._share import (
    MAX_TOKEN_CHARS,
    SHARE_PREFIX,
    design_values,
    encode,
)
from notchtube.solvers.design import Design, DesignError

log = logging.getLogger(__name__)

HISTORY_BUTTONS = ("Undo", "Redo", "Reset")
BASELINE_BUTTONS = ("Pin as baseline", "Swap", "Clear baseline")

KEYS_JS = """
if (!window.__notchtubeKeys) {
  window.__notchtubeKeys = true;
  window.addEventListener('keydown', (event) => {
    if (!(event.ctrlKey || event.metaKey) || event.altKey) return;
    const focus = document.activeElement;
    if (focus && (focus.isContentEditable
        || ['INPUT', 'TEXTAREA', 'SELECT'].includes(focus.tagName))) return;
    const key = event.key.toLowerCase();
    let label = null;
    if (key === 'z') label = event.shiftKey ? 'Redo' : 'Undo';
    else if (key === 'y' && !event.shiftKey) label = 'Redo';
    if (label === null) return;
    const button = [...document.querySelectorAll('button')]
      .find((b) => b.textContent.trim() === label);
    if (!button || button.disabled) return;
    event.preventDefault();
    button.click();
  }, true);
}
"""
"""Ctrl+Z undo, Ctrl+Shift+Z / Ctrl+Y redo (Cmd on a Mac), not while typing in an input:
clicks the button with that label. Installed once per page."""

URL_JS = """
(() => {
  const share = window.__notchtubeShare || (window.__notchtubeShare = {});
  if (!share.replace) {
    share.replace = history.replaceState.bind(history);
    // viser's client writes ?websocket=<its first server URL> into the page URL when
    // that URL has a path; keep the newest share link instead, so a reload opens it.
    history.replaceState = function (state, title, url) {
      if (share.url && typeof url === 'string' && url.indexOf('websocket=') >= 0) {
        url = share.url;
      }
      return share.replace(state, title, url);
    };
  }
  const base = location.pathname.split(PREFIX)[0].replace(/\\/$/, '');
  share.url = base + PREFIX + TOKEN;
  share.replace(history.state, '', share.url);
})();
"""
"""Set the page URL to the share link of TOKEN (both placeholders become JS strings)."""


class KeepActions(Protocol):
    """What the rows ask of their session (cheap: record and wake)."""

    def undo(self) -> None:
        """Load the previous step."""

    def redo(self) -> None:
        """Load the next (undone) step."""

    def reset(self) -> None:
        """Load the design the tab opened with (undoable)."""

    def pin_baseline(self) -> None:
        """Pin the current design as the baseline."""

    def swap_baseline(self) -> None:
        """Make the baseline current and the current design the baseline."""

    def clear_baseline(self) -> None:
        """Drop the baseline."""


def changed_keys(before: Design, after: Design) -> frozenset[str]:
    """Dotted keys whose values differ between two designs."""
    a, b = design_values(before), design_values(after)
    return frozenset(key for key in a.keys() | b.keys() if a.get(key) != b.get(key))


def url_script(token: str) -> str:
    """The page script that makes the page URL the share link of `token`."""
    return URL_JS.replace("PREFIX", js_string(SHARE_PREFIX)).replace("TOKEN", js_string(token))


class HistoryBar:
    """The rows' handles and the tab's history (built in the current GUI container)."""

    def __init__(
        self, gui: viser.GuiApi, design: Design, actions: KeepActions, origin: str
    ) -> None:
        self._origin = origin.rstrip("/")
        self._lock = threading.Lock()
        self._history: History[Design] = History(design, now=time.monotonic())
        self._token = ""
        self.link = ""
        """The current share link (empty before the first update or when too long)."""
        self.history = gui.add_button_group(
            "History",
            HISTORY_BUTTONS,
            hint="Undo: Ctrl+Z; Redo: Ctrl+Shift+Z or Ctrl+Y; Reset: the design this tab "
            "opened with (undoable)",
        )
        self.baseline = gui.add_button_group(
            "Baseline",
            BASELINE_BUTTONS,
            hint="Pin the current design as a baseline to compare with (drawn translucent "
            "blue beside the tube, left); Swap makes it the current design",
        )
        self.steps = gui.add_markdown("")
        self.share = gui.add_text(
            "Share link",
            "",
            hint="Opens this design and view on any machine that can reach this dashboard; "
            "it is also the page URL, so a reload keeps the work",
        )
        self._keys = PageScript(gui, KEYS_JS)
        self._url = PageScript(gui)
        history_calls = {
            "Undo": actions.undo,
            "Redo": actions.redo,
            "Reset": actions.reset,
        }
        baseline_calls = {
            "Pin as baseline": actions.pin_baseline,
            "Swap": actions.swap_baseline,
            "Clear baseline": actions.clear_baseline,
        }
        self.history.on_click(lambda e: self._click(e.target.value, history_calls))
        self.baseline.on_click(lambda e: self._click(e.target.value, baseline_calls))
        self.share.on_update(self._keep_link)

    @staticmethod
    def _click(value: Any, calls: dict[str, Any]) -> None:
        try:
            label = offered("button", value, tuple(calls))
        except DesignError as exc:  # a crafted client sent a label the panel lacks
            log.warning("ignored a button click: %s", exc)
            return
        calls[label]()

    def _keep_link(self, event: Any) -> None:
        """The field shows the link; typing in it changes nothing."""
        if event.client is not None and self.share.value != self.link:
            self.share.value = self.link

    # -- history ------------------------------------------------------------------------
    @property
    def origin(self) -> Design:
        """The design the tab opened with."""
        return self._history.origin

    def undo(self) -> Design | None:
        """Move back one step: the design to load, or None at the oldest."""
        with self._lock:
            return self._history.undo()

    def redo(self) -> Design | None:
        """Move forward one step: the design to load, or None at the newest."""
        with self._lock:
            return self._history.redo()

    def barrier(self) -> None:
        """The next committed design is a step of its own (a load)."""
        with self._lock:
            self._history.barrier()

    @property
    def position(self) -> tuple[int, int]:
        """(current step, steps), 0-based step."""
        with self._lock:
            return self._history.position

    def committed(self, before: Design | None, design: Design, options: Any) -> None:
        """After a live update pushed `design` with view `options` (a dataclass): record
        the step, show it, and update the share link and the page URL."""
        keys = frozenset() if before is None else changed_keys(before, design)
        with self._lock:
            self._history.record(design, keys, time.monotonic())
            cursor, steps = self._history.position
        token = encode(design, dataclasses.asdict(options))
        if len(token) > MAX_TOKEN_CHARS:
            note = (
                f" · this design needs {len(token)} characters, more than a link holds "
                f"({MAX_TOKEN_CHARS}): use Download design to share it"
            )
            self.link = ""
        else:
            note = ""
            if token != self._token:
                self._token = token
                self.link = f"{self._origin}{SHARE_PREFIX}{token}"
                self._url.run(url_script(token))
        text = f"Step {cursor + 1} of {steps}{note}"
        if self.steps.content != text:
            self.steps.content = text
        if self.share.value != self.link:
            self.share.value = self.link


def show_view_options(panels: Any, options: dict[str, Any]) -> None:
    """Set the View/Actuation inputs a share link carries (`_share.OPTION_CHOICES` keys)."""
    handles = {
        "colour_mode": panels.colour_mode,
        "show_ghost": panels.show_ghost,
        "show_cables": panels.show_cables,
    }
    for key, value in options.items():
        if key == "unloading":
            panels.branch.value = "unloading" if value else "loading"
        elif key in handles:
            handles[key].value = value
