"""Shared fixtures: the D1 design, a dashboard server (one per test module) and a probe
tab on it. Helpers are in tests/support/."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from notchtube.app.dashboard import Dashboard, start
from notchtube.solvers.design import Design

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
