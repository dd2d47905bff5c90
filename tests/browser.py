"""A real browser for the tests: headless Chromium (Debian's /usr/bin/chromium) driven by
Playwright, with the flags that give WebGL2 on this kind of machine (TEAM.md)."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


@contextmanager
def chromium() -> Iterator[Any]:
    """A launched browser; skips the test when Chromium or Playwright is missing."""
    if shutil.which("chromium") is None:
        pytest.skip("chromium is not installed (Debian package chromium; .ci/run installs it)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="Playwright (test extra)")
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            yield browser
        finally:
            browser.close()


DRAWN = """(selector) => {
    const canvas = document.querySelector(selector);
    const probe = document.createElement("canvas");
    probe.width = 64; probe.height = 48;
    const ctx = probe.getContext("2d");
    ctx.drawImage(canvas, 0, 0, 64, 48);
    const data = ctx.getImageData(0, 0, 64, 48).data;
    const colours = new Set();
    for (let i = 0; i < data.length; i += 4) {
        const r = data[i] >> 4, g = data[i + 1] >> 4, b = data[i + 2] >> 4;
        colours.add(r * 256 + g * 16 + b);
    }
    return colours.size > 8;
}"""


def canvas_is_drawn(page: Any, selector: str = "canvas", timeout: float = 10_000) -> bool:
    """Does the WebGL canvas show more than one colour (a blank canvas is one flat colour),
    within ``timeout`` ms? (A canvas drawn by a worker shows its frame a display frame after
    the worker drew it.)"""
    try:
        page.wait_for_function(DRAWN, arg=selector, timeout=timeout)
    except Exception as error:  # Playwright's TimeoutError
        if "Timeout" not in type(error).__name__:
            raise
        return False
    return True
