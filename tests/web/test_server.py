"""The web server: a port in use, assets only from the package, the websocket channel."""

from __future__ import annotations

import http.client
import json
import socket
import time
from collections.abc import Iterator

import numpy as np
import pytest
from websockets.sync.client import connect

from vrdemo.web.channel import Channel
from vrdemo.web.poses import pack_frame
from vrdemo.web.server import PortInUse, WebServer, create_app


@pytest.fixture(scope="module")
def server() -> Iterator[WebServer]:
    with WebServer(create_app(pages={"/": "view.html"}), port=0) as running:
        yield running


def get(server: WebServer, path: str) -> tuple[int, bytes]:
    """A GET of `path` exactly as written (http.client does not normalise it)."""
    connection = http.client.HTTPConnection(server.host, server.port, timeout=5)
    try:
        connection.request("GET", path)
        response = connection.getresponse()
        return response.status, response.read()
    finally:
        connection.close()


def test_port_in_use_names_the_port() -> None:
    holder = socket.socket()
    holder.bind(("127.0.0.1", 0))
    holder.listen(1)
    port = holder.getsockname()[1]
    try:
        with pytest.raises(PortInUse, match=f"port {port} on 127.0.0.1 is in use"):
            WebServer(create_app(), port=port).start()
    finally:
        holder.close()


def test_serves_pages_and_stops() -> None:
    with WebServer(create_app(pages={"/": "view.html"}), port=0) as running:
        assert b"WorldView" in get(running, "/")[1]
        status, licence = get(running, "/static/vendor/three/LICENSE")
        assert status == 200 and b"MIT" in licence
        port = running.port
    # stopped: the port is free again
    WebServer(create_app(), port=port).start().stop()


@pytest.mark.parametrize(
    "path",
    [
        "/static/../server.py",
        "/static/%2e%2e/server.py",
        "/static/..%2fserver.py",
        "/static/js/../../scene.py",
        "/static/%2e%2e/%2e%2e/sim/spec.py",
        "/static//etc/passwd",
        "/static/..%5cserver.py",
        "/server.py",
    ],
)
def test_nothing_outside_the_assets(server: WebServer, path: str) -> None:
    status, body = get(server, path)
    assert status in (400, 404)
    assert b"import" not in body and b"root:" not in body


def test_missing_page_is_an_error() -> None:
    with pytest.raises(FileNotFoundError, match=r"no page 'nothing\.html'"):
        create_app(pages={"/": "nothing.html"})


def test_channel_round_trip() -> None:
    channel = Channel()
    channel.publish("scene", {"type": "scene", "scene": {"name": "w"}})
    channel.publish("frame", pack_frame(1, 0.0, np.zeros((1, 7)), np.zeros((0, 3))))
    # replaces the first: a page gets the latest of each kind
    channel.publish("frame", pack_frame(2, 0.0, np.zeros((1, 7)), np.zeros((0, 3))))
    with (
        WebServer(create_app(channel), port=0) as running,
        connect(running.url.replace("http", "ws") + "ws") as ws,
    ):
        assert channel.wait_for_page(timeout=5)
        assert json.loads(ws.recv(timeout=5))["type"] == "scene"
        frame = ws.recv(timeout=5)
        assert isinstance(frame, bytes) and frame[4:8] == (2).to_bytes(4, "little")
        ws.send(json.dumps({"type": "grip", "value": 1}))
        ws.send("not json")
        assert json.loads(ws.recv(timeout=5))["type"] == "error"
        ws.send(b"\x00")
        assert json.loads(ws.recv(timeout=5))["type"] == "error"
        channel.notify({"type": "saved", "episode": "000000"})
        assert json.loads(ws.recv(timeout=5)) == {"type": "saved", "episode": "000000"}
        deadline = time.monotonic() + 5
        kinds: list[str] = []
        while "grip" not in kinds and time.monotonic() < deadline:
            kinds += [m["type"] for m in channel.poll()]
        assert kinds[:2] == ["connected", "grip"]
    deadline = time.monotonic() + 5
    while "disconnected" not in kinds and time.monotonic() < deadline:
        kinds += [m["type"] for m in channel.poll()]
    assert kinds[-1] == "disconnected"
    assert channel.pages == 0
