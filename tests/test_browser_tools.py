"""Real-browser tests of the Plots and Tools folders (Debian chromium via Playwright):
labelled static plot legends with the check's limit lines, whole-number notch ticks,
calibration fields by human name and unit, and an FEA result marked stale after an edit."""

from __future__ import annotations

from typing import Any

import pytest
from notchtube.app.dashboard import Session
from notchtube.app.dashboard._plots import knock_down
from notchtube.app.dashboard._tools import FIT_CHOICES
from notchtube.app.present import fitted_label
from notchtube.solvers import check

from tests.support.browser import number_box

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

CHARTS_JS = """() => Object.values(window.__viserTestpoints?.uplots ?? {}).map((t) => ({
  title: t.chart.root.querySelector('.u-title')?.textContent ?? '',
  legend: t.chart.root.querySelector('.u-legend')?.innerText ?? '',
  labels: t.chart.series.map((s) => s.label ?? ''),
  xSplits: t.chart.axes[0]._splits ?? [],
  yMin: t.chart.scales.y.min,
  data: t.chart.data.map((column) => Array.from(column, (v) => (v == null || isNaN(v)) ? null : v)),
}))"""


def _open(page: Any, *folders: str) -> None:
    """Fold the three open top folders away, then expand `folders` in order."""
    for title in ("Results", "Actuation", "Design", *folders):
        page.get_by_text(title, exact=True).first.click()


def _charts(page: Any, count: int = 4) -> dict[str, dict[str, Any]]:
    page.wait_for_function(
        f"() => Object.keys(window.__viserTestpoints?.uplots ?? {{}}).length >= {count}",
        timeout=60_000,
    )
    return {c["title"]: c for c in page.evaluate(CHARTS_JS)}


def test_plot_legends_are_labelled_with_the_checks_limits(
    page_session: tuple[Any, Session],
) -> None:
    tab, session = page_session
    tab.get_by_text("Stress check:").first.wait_for(timeout=60_000)
    _open(tab, "Plots")
    charts = _charts(tab)
    assert {"Θ vs bending tension", "Utilisation per notch", "Jaw force vs jaw angle"} <= set(
        charts
    )
    for title, chart in charts.items():
        assert "--" not in chart["legend"], title  # no cursor values in a static legend
        for label in chart["labels"][1:]:
            assert label and label in chart["legend"], (title, label)
    notches = charts["Utilisation per notch"]
    assert notches["xSplits"] and all(float(s).is_integer() for s in notches["xSplits"])
    result = check(session.design).to_dict()
    factor = knock_down(result, "stress utilisation", "utilisation")
    limit = notches["labels"].index(f"limit 1 ÷ {factor:.3g} model knock-down")
    shown = [v for v in notches["data"][limit] if v is not None]
    assert shown and shown == pytest.approx([1.0 / factor] * len(shown))
    (deflection,) = [c for t, c in charts.items() if t.startswith("Tip deflection vs Θ")]
    assert deflection["yMin"] == 0.0
    factor = knock_down(result, "tip deflection", "tip_deflection_mm")
    limit_mm = session.design.optimisation.max_tip_deflection
    index = deflection["labels"].index(f"limit {limit_mm:g} mm ÷ {factor:.3g} model knock-down")
    shown = [v for v in deflection["data"][index] if v is not None]
    assert shown == pytest.approx([limit_mm / factor] * len(shown))


def test_calibration_fields_have_human_names_and_units(page_session: tuple[Any, Session]) -> None:
    tab, _ = page_session
    _open(tab, "Tools", "Calibrate")
    for key in FIT_CHOICES:
        label = f"Fit {fitted_label(key)}"
        tab.get_by_text(label, exact=True).first.wait_for(timeout=10_000)
    assert tab.get_by_text("Fit Young's modulus E1 (MPa)", exact=True).is_visible()
    assert tab.get_by_text("Fit youngs_modulus").count() == 0


def _revealed(page: Any, folder: str, label: str) -> Any:
    """The number box `label` inside `folder`, clicking the folder's title until the box is
    visible (a folder title toggles; under load a click can land before the panel is
    built, so one click is not enough to know the state)."""
    box = number_box(page, label)
    for _ in range(4):
        if box.is_visible():
            return box
        page.get_by_text(folder, exact=True).first.click()
        try:
            box.wait_for(state="visible", timeout=5_000)
        except Exception:  # still folded: toggle again
            continue
    box.wait_for(state="visible", timeout=5_000)
    return box


def test_fea_result_is_marked_stale_after_an_edit(page_session: tuple[Any, Session]) -> None:
    tab, session = page_session
    tools = session.tools
    _open(tab, "Tools")
    box = _revealed(tab, "Verify with FEA", "Proximal notches")
    box.fill("1")
    box.press("Enter")
    tools.fea_refinement.value = "1"  # the fastest mesh
    tab.get_by_role("button", name="Run FEA").click()
    tab.get_by_text("FEA of 1 proximal notch(es)").first.wait_for(timeout=90_000)
    assert tab.get_by_text("Stale:").count() == 0
    name = session.design.name
    tab.get_by_text("Design", exact=True).first.click()  # open it again
    box = number_box(tab, "Notch count")
    box.fill(str(session.design.notches.count - 1))
    box.press("Enter")
    stale = tab.get_by_text("Stale:").first
    stale.wait_for(timeout=30_000)
    header = stale.locator("xpath=..").inner_text()
    assert f"computed for “{name}”, before notches.count changed" in header
    opacity = tab.evaluate(
        """() => {
          const cell = [...document.querySelectorAll('td')]
            .find((e) => e.closest('div[style*="opacity"]'));
          return cell ? getComputedStyle(cell.closest('div[style*="opacity"]')).opacity : null;
        }"""
    )
    assert opacity is not None and float(opacity) < 0.6  # the old table is greyed
