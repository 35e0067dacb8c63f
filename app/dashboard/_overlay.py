"""The verdict at a glance: the colour legend as an overlay of the 3D view and the PASS/FAIL
badge at the top of the control panel.

- `LegendOverlay`: a fixed strip along the top of the canvas, left of the control panel
  (the camera framing keeps the segment below it, `_scene.LEGEND_FRACTION`), appended to the page body by `_page.PageScript`, so folding any panel folder (or
  the whole panel) never hides it. It holds the colour bar of the view (PNG data URL), a
  title, a caption for the pose (which criterion governs where, the worst notch), the
  scene note, and the FE skin's own legend while one is shown. Separate script slots, so
  a tension change resends only the caption when it changed.
- `VerdictBadge`: one coloured line above everything in the panel, the check's verdict and
  governing criterion (`notchtube.app.present.verdict`).

Only this module's source text becomes script; every run-time value goes through
`js_string` and is set as text or as an image source, never as HTML.
"""

from __future__ import annotations

import base64
import html
from typing import Any

import numpy as np
import viser
from notchtube.app.dashboard._page import PageScript, js_string
from notchtube.app.dashboard._scene import FEA_SKIN_LABEL, Colouring, FeaSkin
from notchtube.app.present import Verdict, verdict
from notchtube.geometry import Legend
from notchtube.solvers.bending import segment_model
from notchtube.solvers.design import Design
from notchtube.solvers.sections import bending_strain
from notchtube.solvers.stress import CheckResult

OVERLAY_ID = "notchtube-legend-overlay"
"""DOM id of the legend box (tests find it by this id or by its aria-label)."""
OVERLAY_LABEL = "Colour legend"
"""aria-label of the legend box."""
BADGE_LABEL = "Verdict"
"""aria-label of the badge."""
BADGE_ORDER = -1.0e9
"""GUI order of the badge: before every other element of the panel."""
SCRIPT_ORDER = 1.0e9
"""GUI order of the hidden script slots: after every other element (they take no room)."""
PASS_RGB = "#2e7d32"
FAIL_RGB = "#c62828"
PENDING_RGB = "#757575"

_BOX = (
    "var box=document.getElementById('" + OVERLAY_ID + "');"
    "if(!box){box=document.createElement('div');box.id='" + OVERLAY_ID + "';"
    "box.setAttribute('role','region');box.setAttribute('aria-label','" + OVERLAY_LABEL + "');"
    "box.style.cssText='position:fixed;top:8px;left:8px;right:408px;z-index:10;"
    "background:rgba(255,255,255,0.93);border:1px solid #d0d0d8;border-radius:6px;"
    "padding:4px 8px;font:12px/1.3 system-ui,sans-serif;color:#222;pointer-events:none';"
    "var row='display:flex;gap:10px;align-items:center';"
    'box.innerHTML=\'<div style="\'+row+\'"><img data-part="image" alt="colour bar" '
    'style="flex:none;width:320px;height:64px"><div style="min-width:0">'
    '<div data-part="title" style="font-weight:600"></div>'
    '<div data-part="caption" style="font-weight:500"></div>'
    '<div data-part="note" style="color:#555;font-size:11px"></div></div></div>'
    '<div data-part="fea" style="display:none;margin-top:4px;border-top:1px solid #ddd;'
    'padding-top:4px"><div style="\'+row+\'"><img data-part="fea-image" '
    'alt="FE skin colour bar" style="flex:none;width:320px;height:64px">'
    '<div data-part="fea-title" style="font-weight:600"></div></div></div>\';'
    "document.body.appendChild(box);}"
    "var part=function(n){return box.querySelector('[data-part=\"'+n+'\"]');};"
)
"""Finds (or creates, once per page) the legend box; every slot's script starts with it."""


def png_data_url(png: bytes) -> str:
    """A PNG as a data: URL."""
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


class LegendOverlay:
    """The legend box over the 3D view of one client (see the module docstring)."""

    def __init__(self, gui: viser.GuiApi) -> None:
        self._legend = PageScript(gui, _BOX)
        self._caption = PageScript(gui)
        self._fea = PageScript(gui)
        self.title = ""
        """Heading shown (tests)."""
        self.caption = ""
        """Caption shown (tests)."""
        self.fea_title = ""
        """FE skin heading shown, "" when no skin is shown (tests)."""
        self._shown: tuple[Any, str, str] | None = None

    def show(self, colour: Colouring, note: str) -> None:
        """The legend of `colour` with the scene note; only changed parts are resent."""
        key = (colour.legend, colour.title, note)
        if key != self._shown:
            self._shown = key
            self.title = colour.title
            self._legend.run(
                _BOX
                + f"part('title').textContent={js_string(colour.title)};"
                + f"part('image').src={js_string(png_data_url(colour.legend.png))};"
                + f"part('image').alt={js_string(colour.legend.text)};"
                + f"part('note').textContent={js_string(note)};"
            )
        if colour.caption != self.caption:
            self.caption = colour.caption
            self._caption.run(_BOX + f"part('caption').textContent={js_string(colour.caption)};")

    def show_fea(self, skin: FeaSkin | None, legend: Legend | None) -> None:
        """The FE skin's legend under the view's (None: hide it)."""
        if skin is None or legend is None:
            self.fea_title = ""
            self._fea.run(_BOX + "part('fea').style.display='none';")
            return
        self.fea_title = (
            f"{FEA_SKIN_LABEL}; peak {skin.peak_utilisation:.2f} (the skin left of the tube)"
        )
        self._fea.run(
            _BOX
            + f"part('fea-title').textContent={js_string(self.fea_title)};"
            + f"part('fea-image').src={js_string(png_data_url(legend.png))};"
            + "part('fea').style.display='block';"
        )


def closure_strains(design: Design) -> np.ndarray:
    """(N,) extreme-fibre strain of each notch when it closes (the closure-strain
    criterion's per-notch values, `solvers.sections.bending_strain`)."""
    model = segment_model(design)
    return np.asarray(
        bending_strain(model.closure, model.rest, model.widths, model.extreme_fibre), dtype=float
    )


def badge_html(text: str, colour: str) -> str:
    """The badge element: one line of `text` (escaped) on a `colour` background."""
    return (
        f'<div role="status" aria-label="{BADGE_LABEL}" data-notchtube-verdict="1" '
        f'style="background:{colour};color:#fff;font-weight:600;padding:6px 10px;'
        f'border-radius:6px;font-size:0.9em;line-height:1.3">{html.escape(text)}</div>'
    )


class VerdictBadge:
    """The PASS/FAIL line at the top of the control panel of one client."""

    def __init__(self, gui: viser.GuiApi) -> None:
        self.text = "Checking the design…"
        """The line shown (tests)."""
        self.verdict: Verdict | None = None
        """The verdict shown (None before the first check or when it failed)."""
        self._handle = gui.add_html(badge_html(self.text, PENDING_RGB), order=BADGE_ORDER)

    def show_check(self, result: CheckResult) -> None:
        """The verdict of a finished check."""
        shown = verdict(result.to_dict(), closure_strains(result.design).tolist())
        self.verdict = shown
        self._set(shown.text, PASS_RGB if shown.passes else FAIL_RGB)

    def show_unavailable(self) -> None:
        """No verdict for this design (the check failed; its reason is in Results)."""
        self.verdict = None
        self._set("No verdict: the stress check is not available for this design", PENDING_RGB)

    def _set(self, text: str, colour: str) -> None:
        if text != self.text or self._handle.content != badge_html(text, colour):
            self.text = text
            self._handle.content = badge_html(text, colour)
