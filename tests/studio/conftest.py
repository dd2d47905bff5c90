"""A studio served over data/sample for the tests (one per test module), and its client."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from served import RULES, SAMPLE, Client

from vrdemo.studio import create_studio_app
from vrdemo.web.server import WebServer


@pytest.fixture(scope="module")
def studio() -> Iterator[WebServer]:
    with WebServer(create_studio_app(SAMPLE, RULES), port=0) as server:
        yield server


@pytest.fixture(scope="module")
def client(studio: WebServer) -> Client:
    return Client(studio.url)
