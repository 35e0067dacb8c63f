"""Server tests of the "Verify with FEA" tool: a real viser server on port 0 and a probe tab
(fixtures in conftest.py)."""

from __future__ import annotations

import time

import pytest
from notchtube.app.dashboard import FEA_LOCK
from notchtube.app.dashboard._scene import FEA_SKIN_NODE

from tests.support.tabs import Tab

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def _run(tab: Tab, notches: int, refinement: int) -> None:
    tools = tab.session.tools
    tools.fea_notches.value = notches
    tools.fea_refinement.value = str(refinement)
    tools.verify_fea()


def _plain(markdown: str) -> str:
    return markdown.replace("*", "").lower()


def test_fea_tool_shows_table_and_skin(tab: Tab) -> None:
    tools = tab.session.tools
    start = time.perf_counter()
    _run(tab, notches=1, refinement=1)
    assert tools.fea.join(25.0)
    elapsed = time.perf_counter() - start
    text = tools.fea_text.content
    assert "Error" not in text, text
    assert "| 1 |" in text  # the notch-1 row of the comparison table
    assert "Plain tube vs beam theory: bending error" in text and "torsion error" in text
    assert tools.fea_progress.value == 100.0
    assert tab.session.scene.fea_skin_shown
    assert FEA_SKIN_NODE in tab.session.client.scene._handle_from_node_name
    assert not FEA_LOCK.locked()
    assert elapsed < 25.0
    # Hidden by the checkbox, removed when the geometry changes.
    tools.fea_show.value = False
    assert not tab.session.scene._fea.visible
    tab.set("notches.count", 11)
    assert not tab.session.scene.fea_skin_shown


def test_second_fea_is_refused_while_one_runs(tab: Tab) -> None:
    tools = tab.session.tools
    assert FEA_LOCK.acquire(blocking=False)  # another tab's FEA is running
    try:
        _run(tab, notches=1, refinement=1)
        assert "busy: another tab is running an fea" in _plain(tools.fea_text.content)
        assert tools.fea.running is None  # nothing started
    finally:
        FEA_LOCK.release()


def test_fea_of_another_tab_blocks_this_one(tab: Tab, dashboard, monkeypatch) -> None:
    import threading

    import notchtube.solvers.fea as fea_pkg

    release = threading.Event()

    def slow(*args: object, **kwargs: object) -> object:
        release.wait(10.0)
        raise ValueError("stopped by the test")

    monkeypatch.setattr(fea_pkg, "verify", slow)
    other = Tab(dashboard)
    try:
        _run(other, notches=1, refinement=1)
        assert other.session.tools.fea.running == "FEA"
        _run(tab, notches=1, refinement=1)
        assert "busy: another tab is running an fea" in _plain(tab.session.tools.fea_text.content)
        release.set()
        assert other.session.tools.fea.join(10.0)
        assert not FEA_LOCK.locked()
    finally:
        release.set()
        other.probe.close()


def test_fea_error_is_shown_and_session_carries_on(tab: Tab, monkeypatch) -> None:
    import notchtube.solvers.fea as fea_pkg

    def broken(*args: object, **kwargs: object) -> object:
        raise ValueError("notches: 9 exceeds the design")

    monkeypatch.setattr(fea_pkg, "verify", broken)
    tools = tab.session.tools
    _run(tab, notches=1, refinement=1)
    assert tools.fea.join(10.0)
    assert "**Error:** notches: 9 exceeds the design" in tools.fea_text.content
    assert not FEA_LOCK.locked()
    assert not tools.fea_button.disabled
    tab.set("cables.bending_tension", 1.0)
    assert tab.session.state.bending_tension == 1.0
