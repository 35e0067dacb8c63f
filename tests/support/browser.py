"""Real-browser helpers: Debian chromium through the PyPI playwright package (never
`playwright install`), a page per dashboard tab, and selectors by label and role (the
set-up of tests/test_app_browser.py).

Use in a test module::

    @pytest.fixture(scope="module")
    def browser():
        with chromium() as launched:
            yield launched
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import pytest

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 1280, "height": 800}


@contextmanager
def chromium() -> Iterator[Any]:
    """Headless Debian chromium (the test fails, never skips, when it is missing)."""
    from playwright import sync_api

    if not os.path.exists(CHROMIUM):
        pytest.fail(f"{CHROMIUM} is missing: scripts/test installs Debian's chromium")
    with sync_api.sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            yield launched
        finally:
            launched.close()


def open_tab(browser: Any, url: str) -> Any:
    """A fresh browser context and page on the dashboard at `url`, loaded and solved
    (the software-WebGL notice closed)."""
    context = browser.new_context(viewport=VIEWPORT, accept_downloads=True)
    page = context.new_page()
    page.goto(url)
    page.get_by_text("Bending angle Θ").first.wait_for(timeout=30_000)
    page.locator("canvas").first.wait_for(timeout=30_000)
    notice = page.get_by_text("Software WebGL rendering detected")
    if notice.count():
        close = page.locator(".mantine-Notification-root").get_by_role("button")
        if close.count():
            close.first.click()
    return page


def number_box(page: Any, label: str) -> Any:
    """The typed-entry box of the slider (or number) labelled `label` (keys go there, not
    to the slider thumb, which would also move the camera)."""
    return page.locator(
        f"xpath=//label[normalize-space()='{label}']"
        "/ancestor::div[.//input[not(@type='hidden')]][1]//input[not(@type='hidden')]"
    ).first


def type_value(page: Any, label: str, value: str) -> None:
    """Type `value` into the box labelled `label` and press Enter."""
    box = number_box(page, label)
    box.fill(value)
    box.press("Enter")


READOUT_JS = """() => {
  let node = [...document.querySelectorAll('strong')]
    .find((e) => e.textContent.includes('Bending angle'));
  while (node && !node.innerText.includes('Solver:')) node = node.parentElement;
  return node ? node.innerText : '';
}"""
"""Page script: the whole Results summary as the browser shows it (angle to solver line)."""


def readout(page: Any) -> str:
    """The whole Results summary as the browser shows it (angle, closure, solver line)."""
    return page.evaluate(READOUT_JS)


def wait_for_text(page: Any, text: str, timeout_ms: int = 15_000) -> None:
    """Until the page's visible text contains `text`."""
    page.wait_for_function(
        "(t) => document.body.innerText.includes(t)", arg=text, timeout=timeout_ms
    )
