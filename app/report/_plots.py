"""The report's plots: exactly the series the dashboard's Plots folder draws (Θ vs
tension on both branches, utilisation per notch, tip deflection vs Θ, jaw force), with the
same limit lines, knock-down labels and baseline overlay, recorded as `Chart`s instead of
being sent to a browser.

`RecordedPlots` is the dashboard's `Plots` whose one viser call (`_plot`) records the
chart; every curve comes from the same code as the live plots.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from notchtube.app.dashboard._plots import (
    Curve,
    PlotBaseline,
    Plots,
    ThetaCurves,
)
from notchtube.app.report._svg import Chart
from notchtube.solvers.bending import State
from notchtube.solvers.stress import LoadResponse

PLOT_NAMES = ("theta", "notches", "deflection", "jaw")
"""The plots of the report, in order."""


class RecordedPlots(Plots):
    """`Plots` without a GUI: each update stores its chart in `charts` (by plot name)."""

    def __init__(self, baseline: PlotBaseline | None = None) -> None:
        super().__init__(None, None)  # type: ignore[arg-type]  # no GUI: _plot never calls it
        self.charts: dict[str, Chart] = {}
        self.notes: dict[str, str] = {}
        """Plot name -> why it is missing (e.g. no stress check for this design)."""
        self.baseline = baseline

    def _plot(  # the one place `Plots` talks to viser
        self,
        name: str,
        curves: Sequence[Curve],
        title: str,
        axes: tuple[str, str],
        integer_x: bool = False,
    ) -> None:
        self.charts[name] = Chart(title, axes[0], axes[1], tuple(curves), integer_x)


def record_plots(
    state: State,
    pose: LoadResponse,
    theta: ThetaCurves,
    check: dict[str, Any] | None,
    baseline: PlotBaseline | None = None,
) -> RecordedPlots:
    """Every plot of the dashboard for `state` (its check's `to_dict()`, None when the check
    is not available for this design), with `baseline` overlaid."""
    plots = RecordedPlots(baseline)
    plots.update_theta(theta, state)
    plots.update_notches(state, pose, check)
    if check is None:
        plots.notes["deflection"] = "tip deflection vs Θ: the stress check is not available"
    else:
        plots.update_deflection(check, pose, state, "")
    plots.update_jaw(state.design)
    return plots
