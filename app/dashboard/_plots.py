"""Live plots of one tab (uPlot): Θ vs bending tension on both branches with the current
point, per-notch utilisation (or strain), jaw force vs jaw angle, tip deflection vs Θ.

Curve data are computed here from solver calls (cached per tension-independent design)
on the session's analysis worker; never on a callback thread, never invented.

Every plot is a list of `Curve`s (each with its own x), merged onto one x axis by
`assemble`, so any plot can take extra series. Limit lines show what the stress check
judges: when the FEA-corrected model applies a knock-down K to a criterion (the check's
judged value is K x the model's value), the limit is drawn at limit / K against the
model's curves and the legend says so.

Baseline overlay (for the pinned design of `_baseline.py`): build a `PlotBaseline` with
`plot_baseline(state, check, label)` on a background thread (it solves the Θ curves of
the baseline design, cached), then call `Plots.set_baseline(baseline)` (None clears it)
and wake the analysis worker: the next `update_*` calls draw the baseline in grey beside
the current design's curves (one series per branch, labelled "<label> ..."). The legend
is static (labels and markers, no cursor values).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import viser
from notchtube.app.dashboard.text import one_line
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
LIMIT_RGB = "#b00020"
LIMIT_DASH = (2, 3)
BASELINE_RGB = "#8a8a8a"
LEGEND = {"show": True, "live": False}
"""uPlot legend of every plot: each series' marker and label, no cursor values (a live
legend shows "--" for every series until the pointer is over the plot)."""
INTEGER_INCRS = (1, 2, 5, 10, 20, 50, 100, 200, 500)
"""Tick spacings of a whole-number axis (notch numbers)."""
INTEGER_SPACE_PX = 24
"""Smallest distance between two ticks of a whole-number axis, CSS pixels."""
BASELINE_LABEL_CHARS = 40
"""Longest baseline label in a legend, characters."""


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


def jaw_force_data(design: Design) -> tuple[tuple[np.ndarray, ...], tuple[float, ...]]:
    """uPlot data (jaw angle, F_j per input force) for 0.5, 1 and 2 × the design's input
    force (1, 2, 5 N when it is 0), and those forces."""
    base = design.gripper.input_force
    forces = (0.5 * base, base, 2.0 * base) if base > 0 else (1.0, 2.0, 5.0)
    curve = jaw_force_curve(design.gripper, np.array(forces))
    return (curve.jaw_angles_deg, *curve.jaw_force_n), forces


# -- series and their merge onto one x axis ------------------------------------------------
@dataclass(frozen=True, eq=False)
class Curve:
    """One series of an x-y plot with its own x values (any order; NaN y: no value)."""

    x: np.ndarray
    y: np.ndarray
    style: dict[str, Any]
    """uPlot series options, "label" included."""
    line: bool = True
    """True: drawn as a line, interpolated at the other curves' x inside its own x range;
    False: points only at its own x (a marker)."""


def _series(label: str, stroke: str, **extra: Any) -> dict[str, Any]:
    """uPlot series options (no point markers unless `points` is given)."""
    return {"label": label, "stroke": stroke, "width": 2, "points": {"show": False}, **extra}


def line(x: Any, y: Any, label: str, stroke: str, **extra: Any) -> Curve:
    """A line series (x, y in the plot's units)."""
    return Curve(np.asarray(x, float), np.asarray(y, float), _series(label, stroke, **extra))


def marker(x: float, y: float, label: str, stroke: str = CURRENT_RGB) -> Curve:
    """A single marked point (e.g. this pose)."""
    style = _series(label, stroke, width=0, points={"show": True, "size": 10, "fill": stroke})
    return Curve(np.array([x], float), np.array([y], float), style, line=False)


def assemble(
    x_label: str, curves: Sequence[Curve]
) -> tuple[tuple[np.ndarray, ...], tuple[dict[str, Any], ...]]:
    """uPlot (data, series): one ascending x axis holding every curve's x values; a line is
    interpolated linearly between its own points (NaN outside its x range), a marker is
    NaN except at its own x. Of a curve's points with equal x the last one counts."""
    xs = [c.x[np.isfinite(c.x)] for c in curves]
    x_axis = np.unique(np.concatenate(xs)) if xs else np.zeros(0)
    columns = []
    for c in curves:
        keep = np.isfinite(c.x) & np.isfinite(c.y)
        cx, cy = c.x[keep], c.y[keep]
        column = np.full(len(x_axis), np.nan)
        if len(cx):
            # ascending x; of equal x values the one given last wins
            last = len(cx) - 1 - np.unique(cx[::-1], return_index=True)[1]
            cx, cy = cx[last], cy[last]
            if c.line:
                inside = (x_axis >= cx[0]) & (x_axis <= cx[-1])
                column[inside] = np.interp(x_axis[inside], cx, cy)
            else:
                column[np.searchsorted(x_axis, cx)] = cy
        columns.append(column)
    return (x_axis, *columns), ({"label": x_label}, *(c.style for c in curves))


def xy_scales(data: tuple[np.ndarray, ...], from_zero: bool = True) -> dict[str, Any]:
    """uPlot scales: a numeric x axis (not uPlot's default time axis) and an explicit y
    range over the finite values (+5 %), from 0 when `from_zero` and no value is negative.
    NaN marks 'no value here' (a marker, a branch outside its range); uPlot's own
    auto-range breaks on NaN."""
    values = np.concatenate([np.asarray(column, dtype=float) for column in data[1:]])
    finite = values[np.isfinite(values)]
    lo, hi = (float(finite.min()), float(finite.max())) if len(finite) else (0.0, 1.0)
    if from_zero and lo >= 0.0:
        lo = 0.0
    pad = 0.05 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.05
    return {
        "x": {"time": False},
        "y": {"auto": False, "range": (lo if lo == 0.0 else lo - pad, hi + pad)},
    }


def _axes(x_label: str, y_label: str, integer_x: bool = False) -> tuple[dict[str, Any], ...]:
    x_axis: dict[str, Any] = {"label": x_label}
    if integer_x:
        x_axis["incrs"] = INTEGER_INCRS
        x_axis["space"] = INTEGER_SPACE_PX
    return (x_axis, {"label": y_label})


def add_xy_plot(
    gui: viser.GuiApi,
    data: tuple[np.ndarray, ...],
    series: tuple[dict[str, Any], ...],
    title: str,
    axes: tuple[str, str],
    integer_x: bool = False,
    order: float | None = None,
) -> Any:
    """A uPlot x-y chart in the current GUI container (see `xy_scales`), static legend;
    `order` places it among the container's elements (None: last)."""
    return gui.add_uplot(
        data,
        series,
        title=title,
        axes=_axes(*axes, integer_x=integer_x),
        aspect=1.5,
        scales=xy_scales(data),
        legend=LEGEND,
        order=order,
    )


def knock_down(check: dict[str, Any], criterion: str, model_key: str) -> float:
    """K = the check's judged value of `criterion` / the model's own value `check[model_key]`
    (1 when they agree or the criterion is missing): the corrected model's knock-down."""
    row = next((c for c in check["criteria"] if c["name"] == criterion), None)
    model = float(check[model_key])
    if row is None or row["value"] is None or model <= 0.0:
        return 1.0
    return float(row["value"]) / model


def limit_label(limit: float, unit: str, factor: float) -> str:
    """Legend text of a limit line drawn at limit / factor."""
    shown = f"limit {limit:g}{' ' + unit if unit else ''}"
    if abs(factor - 1.0) < 1e-9:
        return shown
    return f"{shown} ÷ {factor:.3g} model knock-down"


# -- the baseline overlay ----------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PlotBaseline:
    """A pinned design's curves for the overlay (see the module docstring)."""

    label: str
    """Legend prefix, one line, at most BASELINE_LABEL_CHARS (uPlot shows it as text)."""
    theta: ThetaCurves
    notch_utilisation_max: np.ndarray | None
    """(N_b,) max utilisation over poses per notch (the check's), None without a check."""
    notch_strain_pct: np.ndarray
    """(N_b,) % max bending strain per notch at the baseline's pose."""
    deflection: dict[str, dict[str, list[float]]] = field(default_factory=dict)
    """The baseline check's `curves` (branch -> bending_angle_deg, tip_deflection_mm)."""
    jaw: tuple[np.ndarray, np.ndarray, float] | None = None
    """(jaw angle deg, jaw force N, input force N) at the baseline's middle input force."""


def plot_baseline(
    state: State,
    check: dict[str, Any] | None,
    label: str,
    pause: Callable[[], None] = lambda: None,
) -> PlotBaseline:
    """The overlay data of a baseline design from its solved state and its check's
    `to_dict()` (None when the check failed); solves its Θ curves (cached), so call it
    off the callback threads."""
    design = state.design
    data, forces = jaw_force_data(design)
    return PlotBaseline(
        label=one_line(label, BASELINE_LABEL_CHARS),
        theta=cached_theta_curves(design, pause),
        notch_utilisation_max=None
        if check is None
        else np.asarray(check["notch_utilisation_max"], float),
        notch_strain_pct=100.0 * np.asarray(state.strains, float),
        deflection={} if check is None else dict(check["curves"]),
        jaw=(data[0], data[2], forces[1]),  # the middle of the three input forces
    )


def _baseline_lines(base: PlotBaseline | None, which: str) -> list[Curve]:
    """The baseline's curves for one plot ("theta", "utilisation", "strain", "deflection",
    "jaw"); [] without a baseline."""
    if base is None:
        return []
    grey, dash = BASELINE_RGB, (6, 4)
    if which == "theta":
        t = base.theta
        return [
            line(t.tension_n, t.loading_deg, f"{base.label} loading", grey),
            line(t.tension_n, t.unloading_deg, f"{base.label} unloading", grey, dash=dash),
        ]
    if which in ("utilisation", "strain"):
        values = base.notch_utilisation_max if which == "utilisation" else base.notch_strain_pct
        if values is None:
            return []
        x = np.arange(1, len(values) + 1)
        what = "max over poses" if which == "utilisation" else "max strain"
        return [line(x, values, f"{base.label} {what}", grey, points={"show": True, "size": 5})]
    if which == "deflection":
        return [
            line(
                c["bending_angle_deg"],
                c["tip_deflection_mm"],
                f"{base.label} {branch}",
                grey,
                **({"dash": dash} if branch == "unloading" else {}),
            )
            for branch, c in base.deflection.items()
        ]
    if which == "jaw" and base.jaw is not None:
        angles, force, f_in = base.jaw
        return [line(angles, force, f"{base.label} F_in {f_in:g} N", grey, dash=dash)]
    return []


class Plots:
    """The uPlot handles in the Plots folder; created on the first update (worker thread)."""

    def __init__(self, gui: viser.GuiApi, folder: Any) -> None:
        self.gui = gui
        self.folder = folder
        self._handles: dict[str, Any] = {}
        self._labels: dict[str, tuple[str, tuple[str, ...]]] = {}
        """Plot name -> (title, series labels) it was created with."""
        self._order: dict[str, float] = {}
        """Plot name -> its place in the folder (kept when a plot is re-created)."""
        self._deflection_note: Any = None
        self.baseline: PlotBaseline | None = None
        """The overlaid baseline (None: none); set with `set_baseline`."""

    def set_baseline(self, baseline: PlotBaseline | None) -> None:
        """Overlay `baseline` on every plot from the next update on (None: remove it)."""
        self.baseline = baseline

    def update_theta(self, curves: ThetaCurves, state: State) -> None:
        """Θ vs bending tension, loading and unloading, current point marked (the branch
        it is on passes through the solved Θ)."""
        f = float(state.bending_tension)
        theta = math.degrees(state.bending_angle)
        branches = {"loading": curves.loading_deg, "unloading": curves.unloading_deg}
        mine = "unloading" if state.unloading else "loading"
        lines = []
        for name, values in branches.items():
            x, y = curves.tension_n, values
            if name == mine:
                x, y = np.append(x, f), np.append(y, theta)
            style = {"dash": (6, 4)} if name == "unloading" else {}
            colour = UNLOADING_RGB if name == "unloading" else LOADING_RGB
            lines.append(line(x, y, f"{name} Θ", colour, **style))
        self._plot(
            "theta",
            [*lines, marker(f, theta, "this pose"), *_baseline_lines(self.baseline, "theta")],
            "Θ vs bending tension",
            ("bending tension (N)", "Θ (deg)"),
        )

    def update_notches(
        self, state: State, pose: LoadResponse, check: dict[str, Any] | None
    ) -> None:
        """Per-notch utilisation (at this pose and the max over all poses) against the
        check's limit, or, when the check failed for this design, the max strain against
        first yield. Whole-number notch ticks."""
        n = len(state.angles)
        x = np.arange(1, n + 1, dtype=float)
        ends = np.array([0.5, n + 0.5])
        dots = {"show": True, "size": 5}
        if check is not None:
            factor = knock_down(check, "stress utilisation", "utilisation")
            curves = [
                line(x, pose.utilisation, "this pose", CURRENT_RGB, points=dots),
                line(x, check["notch_utilisation_max"], "max over poses", LOADING_RGB, dash=(6, 4)),
                line(
                    ends,
                    np.full(2, 1.0 / factor),
                    limit_label(1.0, "", factor),
                    LIMIT_RGB,
                    dash=LIMIT_DASH,
                ),
                *_baseline_lines(self.baseline, "utilisation"),
            ]
            title, y_label = "Utilisation per notch", "utilisation (-)"
        else:
            yield_pct = 100.0 * state.design.material.yield_strain
            curves = [
                line(x, 100.0 * state.strains, "max strain", CURRENT_RGB, points=dots),
                line(ends, np.full(2, yield_pct), "first yield", LIMIT_RGB, dash=LIMIT_DASH),
                *_baseline_lines(self.baseline, "strain"),
            ]
            title = "Max strain per notch (stress check not available)"
            y_label = "strain (%)"
        self._plot("notches", curves, title, ("notch (base = 1)", y_label), integer_x=True)

    def update_deflection(
        self, check: dict[str, Any] | None, pose: LoadResponse, state: State, note: str
    ) -> None:
        """Tip deflection vs Θ under the transverse load on both branches (from the check's
        sweep) against the tip-deflection limit, the current pose marked; y from 0."""
        if check is None:
            if self._deflection_note is None:
                with self.folder:
                    self._deflection_note = self.gui.add_markdown("")
            self._deflection_note.content = f"*Tip deflection vs Θ: {note}*"
            old = self._handles.get("deflection")
            if old is not None and old.visible:
                old.visible = False  # it shows an earlier design
            return
        if self._deflection_note is not None:
            self._deflection_note.content = ""
        old = self._handles.get("deflection")
        if old is not None and not old.visible:
            old.visible = True
        branches = check["curves"]
        curves = [
            line(
                c["bending_angle_deg"],
                c["tip_deflection_mm"],
                name,
                UNLOADING_RGB if name == "unloading" else LOADING_RGB,
                **({"dash": (6, 4)} if name == "unloading" else {}),
            )
            for name, c in branches.items()
        ]
        theta = math.degrees(state.bending_angle)
        angles = [a for c in branches.values() for a in c["bending_angle_deg"]] + [theta]
        row = next(c for c in check["criteria"] if c["name"] == "tip deflection")
        factor = knock_down(check, "tip deflection", "tip_deflection_mm")
        curves += [
            marker(theta, float(pose.tip_deflection), "this pose"),
            line(
                [min(angles), max(angles)],
                np.full(2, row["limit"] / factor),
                limit_label(row["limit"], "mm", factor),
                LIMIT_RGB,
                dash=LIMIT_DASH,
            ),
            *_baseline_lines(self.baseline, "deflection"),
        ]
        self._plot(
            "deflection",
            curves,
            f"Tip deflection vs Θ under {state.design.load.transverse_tip_force:g} N",
            ("Θ (deg)", "tip deflection (mm)"),
        )

    def update_jaw(self, design: Design) -> None:
        """Jaw force vs jaw angle for three input forces."""
        data, forces = jaw_force_data(design)
        colours = ("#6a9be0", "#1f5fd0", "#0b2c6b")
        curves = [
            line(data[0], y, f"F_in {f:g} N", c)
            for y, f, c in zip(data[1:], forces, colours, strict=True)
        ]
        self._plot(
            "jaw",
            [*curves, *_baseline_lines(self.baseline, "jaw")],
            "Jaw force vs jaw angle",
            ("jaw angle (deg)", "jaw force (N)"),
        )

    def series_labels(self, name: str) -> tuple[str, ...]:
        """Legend labels of plot `name` ("theta", "notches", "deflection", "jaw"), x first
        (tests)."""
        return self._labels.get(name, ("", ()))[1]

    def _plot(
        self,
        name: str,
        curves: Sequence[Curve],
        title: str,
        axes: tuple[str, str],
        integer_x: bool = False,
    ) -> None:
        """Update a plot's data, or (re)create it when it is new or its series changed."""
        data, series = assemble(axes[0], curves)
        labels = (title, tuple(s["label"] for s in series))
        handle = self._handles.get(name)
        if handle is not None and labels == self._labels.get(name):
            scales = xy_scales(data)
            if handle.scales != scales:
                handle.scales = scales
            handle.data = data
            return
        if handle is not None:
            handle.remove()
        with self.folder:
            handle = add_xy_plot(
                self.gui, data, series, title, axes, integer_x, self._order.get(name)
            )
        self._handles[name], self._labels[name] = handle, labels
        self._order.setdefault(name, handle.order)
