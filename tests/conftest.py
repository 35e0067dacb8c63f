"""Shared fixtures: the D1 design, a dashboard server (one per test module), a probe tab on
it, and headless chromium with a browser tab (`page`, or `page_session` with the tab's
server-side session). Helpers are in tests/support/."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from notchtube.app.dashboard import Dashboard, start
from notchtube.solvers.design import Design

from tests.support.browser import chromium, open_tab
from tests.support.tabs import Tab


@pytest.fixture(scope="session")
def d1() -> Design:
    """The reference design D1 (the default preset)."""
    return Design.default()


@pytest.fixture(scope="module")
def dashboard(d1: Design) -> Iterator[Dashboard]:
    """A real dashboard server on 127.0.0.1, port 0, opening D1."""
    board = start(d1, host="127.0.0.1", port=0)
    yield board
    board.stop()


@pytest.fixture
def tab(dashboard: Dashboard) -> Iterator[Tab]:
    """A connected probe tab whose first update is done."""
    t = Tab(dashboard)
    yield t
    t.probe.close()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Headless Debian chromium through playwright (fails, never skips, without it)."""
    with chromium() as launched:
        yield launched


@pytest.fixture
def page(browser: Any, dashboard: Dashboard) -> Iterator[Any]:
    """A dashboard tab in a fresh browser context, loaded and solved."""
    tab = open_tab(browser, dashboard.url)
    yield tab
    tab.context.close()


@pytest.fixture
def page_session(browser: Any, dashboard: Dashboard) -> Iterator[tuple[Any, Any]]:
    """A dashboard tab in a fresh browser context and its server-side `Session`."""
    before = set(dashboard.sessions)
    tab = open_tab(browser, dashboard.url)
    session = dashboard.wait_for_session(before)
    yield tab, session
    tab.context.close()
