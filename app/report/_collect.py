"""Everything a design-review report shows, computed once: the pose, the stress check,
the plots, the rendered views, the cut pattern, the gripper, and (when asked for) the FEA
comparison and the baseline design. No formatting here (`_html.py` does that).
"""

from __future__ import annotations

import datetime
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TypeVar

from notchtube.app.dashboard._analysis import pose_stress, stress_check
from notchtube.app.dashboard._plots import cached_theta_curves, plot_baseline
from notchtube.app.report._plots import RecordedPlots, record_plots
from notchtube.app.report._views import RenderedView, mode_legend, review_views
from notchtube.geometry.colours import Legend
from notchtube.geometry.cutpattern import CutPattern, cut_pattern, program_version, svg_bytes
from notchtube.geometry.review import COLOUR_MODES, DEFAULT_COLOUR_MODE
from notchtube.solvers.bending import State, solve
from notchtube.solvers.design import Design, DesignError, excerpt
from notchtube.solvers.gripper import gripper_report
from notchtube.solvers.stress import CheckResult, LoadResponse

T = TypeVar("T")

BASELINE_LABEL = "baseline"
"""Legend prefix of the baseline's curves."""


class ReportError(DesignError):
    """A report that cannot be made as asked; str() is the one-line `key: message`."""


@dataclass(frozen=True)
class ReportRequest:
    """What a report is about. Strings marked untrusted are escaped by the HTML writer."""

    design: Design
    """The design, its cables' tensions setting the pose shown."""
    unloading: bool = False
    """The pose on the unloading branch (friction reversed)."""
    colour_mode: str = DEFAULT_COLOUR_MODE
    """Colour of the rendered tube: one of `geometry.review.COLOUR_MODES`."""
    source: str = ""
    """Where the design came from (untrusted: a file name, a preset, "dashboard")."""
    baseline: Design | None = None
    """A second design to compare with (the pinned baseline), or None."""
    baseline_source: str = ""
    """Where the baseline came from (untrusted)."""
    fea: dict[str, Any] | None = None
    """An FEA verification of `design` (`FeaResult.to_dict()`, the JSON of `notchtube fea
    --json` / `--out`), or None when none was run."""
    fea_source: str = ""
    """Where the FEA came from (untrusted: "run at refinement 2", a file name)."""
    fea_stale_for: str = ""
    """With no `fea`: the name of the earlier design the tab's last FEA was computed for
    (untrusted), so the report says the FEA is stale rather than never run."""


@dataclass(frozen=True, eq=False)
class Part:
    """A result that may be missing for this design: `value`, or the one-line `error`."""

    value: Any
    error: str = ""


@dataclass(frozen=True, eq=False)
class DesignResults:
    """The mechanics of one design at its pose."""

    design: Design
    state: State
    pose: LoadResponse
    check: CheckResult | None
    check_error: str
    """Why the stress check is missing ("" when it ran)."""

    @property
    def check_dict(self) -> dict[str, Any] | None:
        """The check's `to_dict()` (the `notchtube check --json` keys), or None."""
        return None if self.check is None else self.check.to_dict()


@dataclass(frozen=True, eq=False)
class ReportData:
    """Every computed part of a report."""

    request: ReportRequest
    results: DesignResults
    plots: RecordedPlots
    views: list[RenderedView]
    legend: Legend
    pattern: CutPattern
    cut_svg: bytes
    gripper: Part
    """`GripperReport`, or why not."""
    baseline: DesignResults | None
    created: str
    """UTC time the report was made, ISO 8601."""
    version: str
    """notchtube version."""
    timings_ms: dict[str, float] = field(default_factory=dict)
    """Wall time of each part, ms."""


def _attempt(compute: Callable[[], T]) -> tuple[T | None, str]:
    """(value, "") or (None, the one-line reason) for a result this design may not have."""
    try:
        return compute(), ""
    except (DesignError, ValueError) as exc:
        return None, str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


def check_colour_mode(mode: str) -> None:
    """Refuse a colour mode the dashboard does not offer (`--colour` names it)."""
    if mode not in COLOUR_MODES:
        raise ReportError("--colour", f"{excerpt(mode)} is not one of {', '.join(COLOUR_MODES)}")


def design_results(design: Design, unloading: bool = False) -> DesignResults:
    """Solve the design's pose (its cables' tensions, the branch), the transverse-load
    stress there and the full stress check (cached like the dashboard's)."""
    state = solve(design, unloading=unloading)
    check, error = _attempt(lambda: stress_check(design))
    return DesignResults(design, state, pose_stress(state), check, error)


def collect(request: ReportRequest) -> ReportData:
    """Compute every part of the report of `request` (seconds: a check, the Θ sweep of each
    design, three software renderings)."""
    check_colour_mode(request.colour_mode)
    timings: dict[str, float] = {}

    def timed(name: str, compute: Callable[[], T]) -> T:
        start = time.perf_counter()
        value = compute()
        timings[name] = (time.perf_counter() - start) * 1e3
        return value

    results = timed("mechanics", lambda: design_results(request.design, request.unloading))
    base = None
    overlay = None
    if request.baseline is not None:
        baseline = request.baseline
        base = timed("baseline", lambda: design_results(baseline, request.unloading))
        overlay = timed(
            "baseline_plots", lambda: plot_baseline(base.state, base.check_dict, BASELINE_LABEL)
        )
    theta = timed("theta_curves", lambda: cached_theta_curves(request.design))
    plots = timed(
        "plots",
        lambda: record_plots(results.state, results.pose, theta, results.check_dict, overlay),
    )
    views = timed("views", lambda: review_views(results.state, request.colour_mode))
    pattern = timed("cut_pattern", lambda: cut_pattern(request.design))
    report, error = _attempt(lambda: gripper_report(request.design.gripper))
    return ReportData(
        request=request,
        results=results,
        plots=plots,
        views=views,
        legend=mode_legend(results.state, request.colour_mode),
        pattern=pattern,
        cut_svg=svg_bytes(pattern, request.design.name),
        gripper=Part(report, error),
        baseline=base,
        created=datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        version=program_version(),
        timings_ms=timings,
    )
