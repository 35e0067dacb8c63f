"""Compare two designs: a pinned baseline beside the current design.

- `Snapshot`, `snapshot`, `comparison_markdown` (pure): the headline numbers of a design
  at its pose (Θ, tip deflection under the transverse load, utilisation at the pose) and
  of its check (governing criterion as value / limit, verdict), side by side with the
  difference;
- `BaselineView`: the pinned baseline of one tab, its comparison readout and its ghost in
  the 3D view (`BaselineGhost`: scene node ``/baseline``, translucent, standing beside the
  current tube on the -x side, never over it, so the current tube keeps exactly the
  colours of the legend; `SceneView.show_baseline` places it).

Pin, swap and clear are one call each; what needs computing (the baseline's check, its
plot overlay (`_plots.plot_baseline`, drawn by `Plots.set_baseline`) and its bent mesh)
runs on the session's analysis worker (`refresh`).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import viser
from notchtube.app.dashboard.text import quoted
from notchtube.geometry import bend_tube, tube_mesh
from notchtube.solvers.bending import State
from notchtube.solvers.design import Design
from notchtube.solvers.stress import LoadResponse

BASELINE_NODE = "/baseline"
"""Scene node of the baseline ghost."""
BASELINE_LABEL_NODE = "/baseline_label"
"""Scene label naming the baseline ghost."""
BASELINE_RGB = (40, 110, 230)
BASELINE_OPACITY = 0.35
BASELINE_GAP_OD = 1.5
"""The ghost's right-most point stands this many of its own outer diameters left (-x) of
whatever is left-most beside the current tube (its sweep, or the FE skin when shown): the
segment bends towards +x, so nothing of the current design ever comes near it."""
BASELINE_LABEL = "baseline"
"""Legend prefix of the baseline's curves in the plots."""
GHOST_NAME_CHARS = 60
"""Longest part of the baseline's name shown in its scene label."""


@dataclass(frozen=True, eq=False)
class BaselineGhost:
    """The baseline bent to its pinned pose, ready for the scene (no viser calls)."""

    vertices: np.ndarray
    """(V, 3) float32 mm, in the tube frame (base at the origin)."""
    faces: np.ndarray
    """(F, 3) uint32 vertex indices."""
    label: str
    """Plain text of its scene label (no markup: a scene label is not Markdown)."""

    def position(self, free_left_x: float) -> tuple[float, float, float]:
        """mm, node position that puts the ghost's right-most point `BASELINE_GAP_OD` of
        its outer diameters left of `free_left_x` (mm), level with the base."""
        width = float(np.ptp(self.vertices[:, 1])) if len(self.vertices) else 0.0
        right = float(np.max(self.vertices[:, 0])) if len(self.vertices) else 0.0
        return (free_left_x - BASELINE_GAP_OD * width - right, 0.0, 0.0)


def baseline_ghost(state: State) -> BaselineGhost:
    """The ghost of a pinned design at its pose (bent as-cut tube mesh)."""
    bent = bend_tube(tube_mesh(state.design), state.chain)
    name = " ".join(state.design.name.split())
    if len(name) > GHOST_NAME_CHARS:
        name = name[: GHOST_NAME_CHARS - 1] + "…"
    return BaselineGhost(
        vertices=np.asarray(bent.vertices, dtype=np.float32),
        faces=np.asarray(bent.faces, dtype=np.uint32),
        label=f"Baseline: {name} (Θ {math.degrees(state.bending_angle):.1f}°)",
    )


class GhostHost(Protocol):
    """Where the ghost is drawn (`SceneView`)."""

    def show_baseline(self, ghost: BaselineGhost) -> None:
        """Draw `ghost` beside the current tube (replacing an earlier one)."""

    def remove_baseline(self) -> None:
        """Remove the ghost (no-op without one)."""


@dataclass(frozen=True)
class Snapshot:
    """The compared numbers of one design at its pose."""

    name: str
    theta_deg: float
    """Bending angle Θ at the pose, deg."""
    tip_deflection_mm: float
    """Tip deflection under the transverse load at the pose, mm."""
    pose_utilisation: float
    """Largest notch utilisation σ_vm / (σ_y / SF) at the pose."""
    governing: tuple[str, float] | None = None
    """(criterion, value / limit) of the check's criterion closest to or beyond its limit;
    None while the check runs or when it is not available."""
    passes: bool | None = None
    """The check's verdict (None while it runs)."""


def governing_criterion(check: dict[str, Any]) -> tuple[str, float] | None:
    """(name, value / limit) of the check criterion with the largest ratio (≥ 1 fails)."""
    best: tuple[str, float] | None = None
    for row in check.get("criteria", ()):
        value, limit = row.get("value"), row.get("limit")
        if value is None or not limit:
            continue
        ratio = float(value) / float(limit)
        if best is None or ratio > best[1]:
            best = (str(row["name"]), ratio)
    return best


def snapshot(state: State, pose: LoadResponse, check: dict[str, Any] | None) -> Snapshot:
    """The `Snapshot` of a solved state, its pose response and (when done) its check's
    ``to_dict()``."""
    return Snapshot(
        name=state.design.name,
        theta_deg=math.degrees(state.bending_angle),
        tip_deflection_mm=float(pose.tip_deflection),
        pose_utilisation=float(np.max(pose.utilisation)),
        governing=None if check is None else governing_criterion(check),
        passes=None if check is None else bool(check["passes"]),
    )


def _verdict(passes: bool | None) -> str:
    return "…" if passes is None else ("PASS" if passes else "**FAIL**")


def comparison_markdown(baseline: Snapshot, current: Snapshot) -> str:
    """Both designs' numbers and the difference (current − baseline) as a Markdown table."""
    rows = [
        f"**Compared with the baseline** {quoted(baseline.name)}",
        "",
        "| | baseline | current | Δ |",
        "|---|---:|---:|---:|",
    ]

    def number(label: str, a: float, b: float, spec: str) -> None:
        rows.append(f"| {label} | {a:{spec}} | {b:{spec}} | {b - a:+{spec}} |")

    number("Θ (°)", baseline.theta_deg, current.theta_deg, ".2f")
    number("Tip deflection (mm)", baseline.tip_deflection_mm, current.tip_deflection_mm, ".3f")
    number("Utilisation at pose", baseline.pose_utilisation, current.pose_utilisation, ".2f")
    a, b = baseline.governing, current.governing
    if a is None or b is None:
        shown_a = "…" if a is None else f"{a[1]:.2f} ({a[0]})"
        shown_b = "…" if b is None else f"{b[1]:.2f} ({b[0]})"
        rows.append(f"| Governing value / limit | {shown_a} | {shown_b} | |")
    else:
        rows.append(
            f"| Governing value / limit | {a[1]:.2f} ({a[0]}) | {b[1]:.2f} ({b[0]}) "
            f"| {b[1] - a[1]:+.2f} |"
        )
    if baseline.passes is None or current.passes is None:
        change = ""
    else:
        change = "same" if baseline.passes == current.passes else "changed"
    rows.append(f"| Check | {_verdict(baseline.passes)} | {_verdict(current.passes)} | {change} |")
    return "\n".join(rows)


@dataclass(frozen=True, eq=False)
class Pinned:
    """A pinned baseline: the design at the pose it was pinned in."""

    state: State
    pose: LoadResponse
    check: dict[str, Any] | None = None
    """The check's ``to_dict()`` once known."""
    overlay: Any = None
    """Its plot overlay (`_plots.PlotBaseline`) once computed."""

    @property
    def design(self) -> Design:
        return self.state.design


class BaselineView:
    """The baseline of one tab: what is pinned, the comparison readout and the ghost.

    `pin`, `clear` and `show_current` are cheap (callback or live-worker threads);
    `refresh` computes on the analysis worker."""

    def __init__(self, gui: viser.GuiApi, scene: GhostHost | None = None) -> None:
        self.scene = scene
        """Where the ghost is drawn (`attach`)."""
        self.readout = gui.add_markdown("")
        self._lock = threading.Lock()
        self._pinned: Pinned | None = None
        self._current: Snapshot | None = None
        self._current_check: tuple[Design, dict[str, Any]] | None = None
        self._ghost: BaselineGhost | None = None
        self._ghost_for: Pinned | None = None

    def attach(self, scene: GhostHost) -> None:
        """Draw the ghost in `scene` (the tab's `SceneView`, made after the panel)."""
        self.scene = scene

    @property
    def pinned(self) -> Pinned | None:
        """The pinned baseline, or None."""
        return self._pinned

    def pin(self, state: State, pose: LoadResponse) -> None:
        """Pin a solved design (its check is reused when already known)."""
        with self._lock:
            known = self._current_check
            check = known[1] if known is not None and known[0] == state.design else None
            self._pinned = Pinned(state, pose, check)
        self._show()

    def clear(self) -> None:
        """Drop the baseline, its readout and its ghost."""
        with self._lock:
            self._pinned = None
            ghost, self._ghost, self._ghost_for = self._ghost, None, None
        if ghost is not None and self.scene is not None:
            self.scene.remove_baseline()
        self.readout.content = ""

    def show_current(self, state: State, pose: LoadResponse) -> None:
        """The current design's live numbers (after each live update)."""
        with self._lock:
            known = self._current_check
            check = known[1] if known is not None and known[0] == state.design else None
            self._current = snapshot(state, pose, check)
        self._show()

    def current_checked(self, design: Design, check: dict[str, Any] | None) -> None:
        """The analysis worker finished the current design's check (None: not available)."""
        with self._lock:
            self._current_check = None if check is None else (design, check)
            current = self._current
            if current is not None and check is not None:
                self._current = Snapshot(
                    current.name,
                    current.theta_deg,
                    current.tip_deflection_mm,
                    current.pose_utilisation,
                    governing_criterion(check),
                    bool(check["passes"]),
                )
        self._show()

    def refresh(
        self,
        check: Callable[[Design], Any],
        overlay: Callable[[State, dict[str, Any] | None, str], Any],
    ) -> Any:
        """On the analysis worker: the baseline's check (``check(design).to_dict()``) and
        plot overlay (``overlay(state, check, label)``) when missing, and its ghost when
        not drawn yet. Returns the overlay for `Plots.set_baseline` (None: no baseline)."""
        pinned = self._pinned
        if pinned is None:
            return None
        if pinned.check is None or pinned.overlay is None:
            result = pinned.check if pinned.check is not None else check(pinned.design).to_dict()
            drawn = pinned.overlay
            if drawn is None:
                drawn = overlay(pinned.state, result, BASELINE_LABEL)
            updated = Pinned(pinned.state, pinned.pose, result, drawn)
            with self._lock:
                if self._pinned is not pinned:
                    return None  # swapped or cleared meanwhile: the next run draws it
                self._pinned = pinned = updated
        if self._ghost_for is not pinned:
            self._push_ghost(pinned)
        self._show()
        return pinned.overlay

    def _push_ghost(self, pinned: Pinned) -> None:
        ghost = baseline_ghost(pinned.state)
        with self._lock:
            if self._pinned is not pinned or self.scene is None:
                return
            self._ghost_for = pinned
            self._ghost = ghost
            self.scene.show_baseline(ghost)  # replaces an earlier ghost node

    def _show(self) -> None:
        with self._lock:
            pinned, current = self._pinned, self._current
        if pinned is None or current is None:
            if pinned is None:
                self.readout.content = ""
            return
        base = snapshot(pinned.state, pinned.pose, pinned.check)
        text = comparison_markdown(base, current)
        if self.readout.content != text:
            self.readout.content = text

    @property
    def ghost_shown(self) -> bool:
        """True while the ghost is drawn (tests)."""
        return self._ghost is not None

    @property
    def ghost(self) -> BaselineGhost | None:
        """The ghost drawn, or None."""
        return self._ghost
