"""The live viser dashboard (`notchtube serve`): one `Session` per browser tab.

- `_server.py`: the viser server, sessions on connect/disconnect (`start`, `serve`);
- `_session.py`: a tab's design, live and analysis workers, the two-frame push;
- `_worker.py`: `LatestWinsWorker`, `FairLock`, `ActivityGate` (no viser, no designs);
- `_transport.py`: waits until viser's sender has taken the readouts into their own frame;
- `_guard.py`: own-origin websocket and frame guard (`OriginPolicy`, `normalise_origins`);
- `_analysis.py`: pose stress and the cached full check;
- `_panels.py`, `_controls.py`: GUI folders; control specs bound to dotted design keys;
- `_scene.py`, `_sections.py`: part colours, scene frame preparation and push, camera
  framing; the tube cut into notch bands (or pieces);
- `_overlay.py`: the colour legend over the 3D view and the PASS/FAIL badge;
- `_plots.py`: uPlot curves (cached); `_tools.py`, `_tasks.py`: compensate, calibrate,
  optimise and FEA tools on background tasks; `_downloads.py`: files for download;
- `_history.py`: the bounded undo/redo history (pure); `_share.py`: share-link tokens
  (pure codec, untrusted input); `_baseline.py`: the pinned baseline, its comparison and
  ghost; `_history_bar.py`: the History/Baseline rows, keyboard shortcuts, share link and
  page URL (`_page.py` page scripts);
- `text.py`: untrusted text made safe for markdown (public: the presentation uses it).

The readouts' markdown comes from `notchtube.app.present`. Names are exported lazily, so
importing `notchtube.app.dashboard.text` (the command line does, through the presentation)
does not load viser.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from notchtube.app.dashboard._guard import OriginPolicy, normalise_origins
    from notchtube.app.dashboard._server import Dashboard, serve, start
    from notchtube.app.dashboard._session import Session, Timing
    from notchtube.app.dashboard._tools import FEA_LOCK

_EXPORTS = {
    "FEA_LOCK": "_tools",
    "Dashboard": "_server",
    "OriginPolicy": "_guard",
    "Session": "_session",
    "Timing": "_session",
    "normalise_origins": "_guard",
    "serve": "_server",
    "start": "_server",
}

__all__ = [
    "FEA_LOCK",
    "Dashboard",
    "OriginPolicy",
    "Session",
    "Timing",
    "normalise_origins",
    "serve",
    "start",
]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{module}"), name)
