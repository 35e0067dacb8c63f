"""Live plots of one tab (uPlot): Θ vs bending tension on both branches with the current
point, per-notch strain/utilisation, jaw force vs jaw angle, tip deflection vs Θ.

Curve data are computed here from solver calls (cached per tension-independent design)
on the session's plot worker; never on a callback thread, never invented.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser
from notchtube.geometry.cache import BuildCache
from notchtube.solvers.bending import State, closing_tension, tension_sweep
from notchtube.solvers.design import Design
from notchtube.solvers.gripper import jaw_force_curve
from notchtube.solvers.stress import LoadResponse

CURVE_POINTS = 25
"""Bending tensions per branch in the Θ–tension curve."""

LOADING_RGB = "#1f5fd0"
UNLOADING_RGB = "#d0701f"
CURRENT_RGB = "#d01f6a"


@dataclass(frozen=True)
class ThetaCurves:
    """Θ over bending tension on both friction branches (one design, one gripper tension)."""

    tension_n: np.ndarray
    """(m,) N, ascending from 0."""
    loading_deg: np.ndarray
    """(m,) deg, loading branch."""
    unloading_deg: np.ndarray
    """(m,) deg, unloading branch."""


def theta_curves(design: Design, pause: Callable[[], None] = lambda: None) -> ThetaCurves:
    """Θ(F_b) on both branches over [0, 1.1 × closing tension] at the design's F_g (the
    closing tension capped at twice optimisation.max_bending_tension)."""
    f_g = design.cables.gripper_tension
    cap = 2.0 * design.optimisation.max_bending_tension
    top = 1.1 * min(closing_tension(design, f_g, pause=pause), cap)
    sweep = tension_sweep(design, top, CURVE_POINTS, f_g, pause)
    return ThetaCurves(sweep.tensions, np.degrees(sweep.loading), np.degrees(sweep.unloading))


_CURVES: BuildCache[ThetaCurves] = BuildCache(32)


def cached_theta_curves(design: Design, pause: Callable[[], None] = lambda: None) -> ThetaCurves:
    """`theta_curves` cached per design without its bending tension (the curves sweep it):
    its mechanics key and the gripper tension."""
    key = (design.mechanics_key(), design.cables.gripper_tension)
    return _CURVES.get(key, lambda: theta_curves(design, pause))


def with_current_point(curves: ThetaCurves, state: State) -> tuple[np.ndarray, ...]:
    """uPlot data (x, loading, unloading, current): the curves with the state's tension
    inserted on the x axis; the current series is NaN except at that tension, where it is
    the solved Θ of the state. The other branch's line is interpolated there (its drawn
    line passes through that point anyway)."""
    f = float(state.bending_tension)
    theta = math.degrees(state.bending_angle)
    x = np.append(curves.tension_n, f)
    order = np.argsort(x, kind="stable")
    loading = np.append(curves.loading_deg, np.interp(f, curves.tension_n, curves.loading_deg))
    unloading = np.append(
        curves.unloading_deg, np.interp(f, curves.tension_n, curves.unloading_deg)
    )
    (loading if not state.unloading else unloading)[-1] = theta
    current = np.full(len(x), np.nan)
    current[-1] = theta
    return x[order], loading[order], unloading[order], current[order]


def jaw_force_data(design: Design) -> tuple[tuple[np.ndarray, ...], tuple[float, ...]]:
    """uPlot data (jaw angle, F_j per input force) for 0.5, 1 and 2 × the design's input
    force (1, 2, 5 N when it is 0), and those forces."""
    base = design.gripper.input_force
    forces = (0.5 * base, base, 2.0 * base) if base > 0 else (1.0, 2.0, 5.0)
    curve = jaw_force_curve(design.gripper, np.array(forces))
    return (curve.jaw_angles_deg, *curve.jaw_force_n), forces


MARKER = {"show": True, "size": 10, "fill": CURRENT_RGB}
"""uPlot points style of the current-pose marker."""


def xy_scales(data: tuple[np.ndarray, ...]) -> dict[str, Any]:
    """uPlot scales: a numeric x axis (not uPlot's default time axis) and an explicit y
    range over the finite values (+5 %). NaN marks 'no value here' (the current-pose
    marker, a branch outside its range); uPlot's own auto-range breaks on NaN."""
    values = np.concatenate([np.asarray(column, dtype=float) for column in data[1:]])
    finite = values[np.isfinite(values)]
    lo, hi = (float(finite.min()), float(finite.max())) if len(finite) else (0.0, 1.0)
    pad = 0.05 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.05
    return {"x": {"time": False}, "y": {"auto": False, "range": (lo - pad, hi + pad)}}


def add_xy_plot(
    gui: viser.GuiApi,
    data: tuple[np.ndarray, ...],
    series: tuple[dict[str, Any], ...],
    title: str,
    axes: tuple[str, str],
) -> Any:
    """A uPlot x-y chart in the current GUI container (see `xy_scales`)."""
    return gui.add_uplot(
        data, series, title=title, axes=_axes(*axes), aspect=1.5, scales=xy_scales(data)
    )


def _series(label: str, stroke: str, **extra: Any) -> dict[str, Any]:
    return {"label": label, "stroke": stroke, "width": 2, **extra}


def _axes(x_label: str, y_label: str) -> tuple[dict[str, Any], ...]:
    return ({"label": x_label}, {"label": y_label})


class Plots:
    """The uPlot handles in the Plots folder; created on the first update (worker thread)."""

    def __init__(self, gui: viser.GuiApi, folder: Any) -> None:
        self.gui = gui
        self.folder = folder
        self._theta: Any = None
        self._notches: Any = None
        self._jaw: Any = None
        self._jaw_forces: tuple[float, ...] = ()
        self._deflection_note: Any = None
        self._deflection: Any = None
        self._notch_mode = ""

    def update_theta(self, curves: ThetaCurves, state: State) -> None:
        """Θ vs bending tension, loading and unloading, current point marked."""
        series = (
            {"label": "F_b (N)"},
            _series("loading Θ (deg)", LOADING_RGB),
            _series("unloading Θ (deg)", UNLOADING_RGB, dash=(6, 4)),
            _series("this pose", CURRENT_RGB, width=0, points=MARKER),
        )
        self._theta = self._plot(
            self._theta,
            False,
            with_current_point(curves, state),
            series,
            "Θ vs bending tension",
            ("bending tension (N)", "Θ (deg)"),
        )

    def update_notches(
        self, state: State, pose: LoadResponse, check: dict[str, Any] | None
    ) -> None:
        """Per-notch utilisation (at this pose and the max over all poses), or, when the
        check failed for this design, the max strain against first yield."""
        n = len(state.angles)
        x = np.arange(1, n + 1, dtype=float)
        if check is not None:
            mode = "utilisation"
            data = (
                x,
                pose.utilisation,
                np.asarray(check["notch_utilisation_max"], float),
                np.ones(n),
            )
            series = (
                {"label": "notch"},
                _series("this pose", CURRENT_RGB),
                _series("max over poses", LOADING_RGB, dash=(6, 4)),
                _series("limit", "#888888", dash=(2, 4)),
            )
            title, y_label = "Utilisation per notch", "utilisation (-)"
        else:
            mode = "strain"
            data = (
                x,
                100.0 * state.strains,
                np.full(n, 100.0 * state.design.material.yield_strain),
            )
            series = (
                {"label": "notch"},
                _series("max strain (%)", CURRENT_RGB),
                _series("first yield (%)", "#888888", dash=(4, 4)),
            )
            title, y_label = "Max strain per notch (stress check not available)", "strain (%)"
        self._notches = self._plot(
            self._notches,
            mode != self._notch_mode,
            data,
            series,
            title,
            ("notch (base = 1)", y_label),
        )
        self._notch_mode = mode

    def update_deflection(
        self, check: dict[str, Any] | None, pose: LoadResponse, state: State, note: str
    ) -> None:
        """Tip deflection vs Θ under the transverse load on both branches (from the check's
        sweep), with the current pose marked."""
        if check is None:
            if self._deflection_note is None:
                with self.folder:
                    self._deflection_note = self.gui.add_markdown("")
            self._deflection_note.content = f"*Tip deflection vs Θ: {note}*"
            return
        curves = check["curves"]
        theta = math.degrees(state.bending_angle)
        x = [theta]
        for c in curves.values():
            x.extend(c["bending_angle_deg"])
        x_axis = np.unique(np.array(x))
        columns = []
        for branch in ("loading", "unloading"):
            if branch in curves:
                c = curves[branch]
                columns.append(
                    np.interp(
                        x_axis,
                        c["bending_angle_deg"],
                        c["tip_deflection_mm"],
                        left=np.nan,
                        right=np.nan,
                    )
                )
            else:
                columns.append(np.full(len(x_axis), np.nan))
        current = np.where(x_axis == theta, pose.tip_deflection, np.nan)
        series = (
            {"label": "Θ (deg)"},
            _series("loading (mm)", LOADING_RGB),
            _series("unloading (mm)", UNLOADING_RGB, dash=(6, 4)),
            _series(
                "this pose",
                CURRENT_RGB,
                width=0,
                points={"show": True, "size": 10, "fill": CURRENT_RGB},
            ),
        )
        self._deflection = self._plot(
            self._deflection,
            False,
            (x_axis, *columns, current),
            series,
            f"Tip deflection vs Θ under {state.design.load.transverse_tip_force:g} N",
            ("Θ (deg)", "tip deflection (mm)"),
        )

    def _plot(
        self,
        handle: Any,
        replace: bool,
        data: tuple[np.ndarray, ...],
        series: tuple[dict[str, Any], ...],
        title: str,
        axes: tuple[str, str],
    ) -> Any:
        """Update a plot's data, or (re)create it when it is new or its series changed."""
        if handle is not None and not replace:
            scales = xy_scales(data)
            if handle.scales != scales:
                handle.scales = scales
            handle.data = data
            return handle
        if handle is not None:
            handle.remove()
        with self.folder:
            return add_xy_plot(self.gui, data, series, title, axes)

    def update_jaw(self, design: Design) -> None:
        """Jaw force vs jaw angle for three input forces."""
        data, forces = jaw_force_data(design)
        colours = ("#6a9be0", "#1f5fd0", "#0b2c6b")
        lines = (_series(f"F_in {f:g} N", c) for f, c in zip(forces, colours, strict=True))
        self._jaw = self._plot(
            self._jaw,
            forces != self._jaw_forces,
            data,
            ({"label": "jaw angle (deg)"}, *lines),
            "Jaw force vs jaw angle",
            ("jaw angle (deg)", "jaw force (N)"),
        )
        self._jaw_forces = forces
