"""The web server: a FastAPI app on uvicorn, run in a thread of its own beside the program.

`create_app` makes the app: the package's assets under `/static/` (three.js and vrdemo's own
modules; nothing outside vrdemo/web/static is ever served), optional pages (an asset served at a
path, e.g. `/` for the demonstration page) and, with a `Channel`, its websocket at `/ws`.
Callers add their own routes to the app as to any FastAPI app (the studio's JSON API), and
their own asset folders with `mount_assets`.

`WebServer(app, host, port).start()` binds the port first, in the caller's thread, so that a
port in use is a `PortInUse` error naming it (uvicorn alone would log it and exit the
process), then serves until `stop()`. Port 0 takes a free port (tests); `url` says which.
"""

from __future__ import annotations

import errno
import socket
import threading
import time
from importlib.resources import files
from pathlib import Path
from types import TracebackType

import uvicorn
from fastapi import FastAPI
from fastapi.responses import FileResponse
from fastapi.staticfiles import StaticFiles

from vrdemo.web.channel import Channel

#: How long `start` waits for uvicorn to be serving.
START_TIMEOUT_S = 15.0


def assets_dir() -> Path:
    """vrdemo/web/static in the installed package (a folder: vrdemo is never run zipped)."""
    return Path(str(files("vrdemo.web") / "static"))


class PortInUse(OSError):
    """The port cannot be bound: another server (maybe another vrdemo) listens there."""

    def __init__(self, host: str, port: int) -> None:
        self.host = host
        self.port = port
        super().__init__(
            f"port {port} on {host} is in use (another vrdemo or another server listens "
            f"there); choose another with --port, or stop that server"
        )


def mount_assets(app: FastAPI, prefix: str, directory: Path) -> None:
    """Serve the files under `directory` at `prefix` (e.g. "/static"), and nothing else:
    Starlette's StaticFiles resolves each request inside the folder and refuses paths that
    leave it (``..``, encoded or not, and symbolic links pointing out of it)."""
    app.mount(prefix, StaticFiles(directory=directory, follow_symlink=False), name=prefix)


def create_app(channel: Channel | None = None, pages: dict[str, str] | None = None) -> FastAPI:
    """The app: `/static/` from the package's assets, each of `pages` (URL path -> asset
    name, e.g. {"/": "demonstrate.html"}) and, with a channel, its websocket at `/ws`."""
    app = FastAPI(docs_url=None, redoc_url=None, openapi_url=None)
    root = assets_dir()
    for path, asset in (pages or {}).items():
        page = root / asset
        if not page.is_file():
            raise FileNotFoundError(f"no page {asset!r} in {root}")

        def serve_page(page: Path = page) -> FileResponse:
            return FileResponse(page, headers={"Cache-Control": "no-store"})

        app.add_api_route(path, serve_page, methods=["GET"], include_in_schema=False)
    mount_assets(app, "/static", root)
    if channel is not None:
        app.add_api_websocket_route("/ws", channel.serve)
    return app


def _bind(host: str, port: int) -> socket.socket:
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    # Lets a restarted server take its port while old connections linger in TIME_WAIT (on
    # Linux it never lets two servers listen on one port).
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as error:
        sock.close()
        if error.errno in (errno.EADDRINUSE, errno.EACCES):
            raise PortInUse(host, port) from None
        raise
    sock.listen(64)
    sock.set_inheritable(True)
    return sock


class WebServer:
    """uvicorn serving `app` in a daemon thread; `start()`, `url`, `stop()` (or `with`)."""

    def __init__(self, app: FastAPI, host: str = "127.0.0.1", port: int = 8080) -> None:
        self.app = app
        self.host = host
        self.port = port
        self._server: uvicorn.Server | None = None
        self._thread: threading.Thread | None = None
        self._socket: socket.socket | None = None

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/"

    def start(self) -> WebServer:
        self._socket = _bind(self.host, self.port)
        self.port = self._socket.getsockname()[1]
        config = uvicorn.Config(
            self.app,
            log_level="warning",
            lifespan="off",
            ws_ping_interval=5.0,
            ws_ping_timeout=10.0,
        )
        server = uvicorn.Server(config)
        self._server = server
        self._thread = threading.Thread(
            target=server.run, kwargs={"sockets": [self._socket]}, name="vrdemo-web", daemon=True
        )
        self._thread.start()
        deadline = time.monotonic() + START_TIMEOUT_S
        while not server.started and self._thread.is_alive() and time.monotonic() < deadline:
            time.sleep(0.02)
        if not server.started:
            self.stop()
            raise RuntimeError(f"the web server did not start on {self.url}")
        return self

    def stop(self) -> None:
        if self._server is not None:
            self._server.should_exit = True
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        if self._socket is not None:
            self._socket.close()
            self._socket = None
        self._server = None

    def __enter__(self) -> WebServer:
        return self.start()

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.stop()
