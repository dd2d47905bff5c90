"""Fixtures every test folder may use (this folder is on sys.path for them: tests/browser.py)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from browser import chromium


@pytest.fixture(scope="session")
def browser() -> Iterator[Any]:
    """One headless Chromium for the session (skips where Chromium or Playwright is missing)."""
    with chromium() as launched:
        yield launched
