"""The websocket channel between a program's own thread and the pages connected to it.

The program (a live demonstration loop, the studio) runs in its own thread; the server runs
asyncio in another (vrdemo.web.server). The channel is the only thing they share:

- `publish(kind, message)` sends a JSON-able dict or a binary message (a pose frame) to every
  page, from any thread, without waiting. Each kind keeps only its latest message per page:
  a page that draws slower than the program steps skips to the newest frame instead of
  falling behind, and the program never blocks on a slow page. A page that connects gets the
  latest message of every kind first (the scene, the status, the newest frame), so a reload
  or a reconnect shows the current state at once.
- `notify(message)` sends a JSON message that is never dropped or merged (in order, per page).
- `poll()` returns what pages sent (JSON objects, each with a `type`) since the last poll, and
  the channel's own `{"type": "connected"}` / `{"type": "disconnected"}` events, in arrival
  order, so the program sees a disconnect exactly where it happened among the commands.

Messages from pages that are not a JSON object with a string `type` are answered with
`{"type": "error", ...}` and never reach the program.
"""

from __future__ import annotations

import asyncio
import itertools
import json
import queue
import threading
from collections import deque
from dataclasses import dataclass, field
from typing import Any

from starlette.websockets import WebSocket, WebSocketDisconnect

Message = dict[str, Any] | bytes


@dataclass
class _Page:
    """One connected page: what is still to be sent to it, and how to wake its sender."""

    ident: int
    loop: asyncio.AbstractEventLoop
    wake: asyncio.Event
    ordered: deque[Message] = field(default_factory=deque)
    latest: dict[str, Message] = field(default_factory=dict)

    def take(self) -> list[Message]:
        messages = list(self.ordered) + list(self.latest.values())
        self.ordered.clear()
        self.latest.clear()
        return messages


class Channel:
    """Latest-per-kind broadcasts to pages, and a queue of what pages send."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._pages: dict[int, _Page] = {}
        self._latest: dict[str, Message] = {}
        self._inbox: queue.Queue[dict[str, Any]] = queue.Queue()
        self._ids = itertools.count(1)
        self._connected = threading.Condition(self._lock)

    # -- the program's side -----------------------------------------------------------------

    @property
    def pages(self) -> int:
        """How many pages are connected now."""
        with self._lock:
            return len(self._pages)

    def publish(self, kind: str, message: Message) -> None:
        """Send `message` as the newest of its `kind` to every page (and to pages that connect
        later); an older message of that kind not yet sent is dropped."""
        with self._lock:
            self._latest[kind] = message
            for page in self._pages.values():
                page.latest[kind] = message
                page.loop.call_soon_threadsafe(page.wake.set)

    def notify(self, message: dict[str, Any]) -> None:
        """Send a JSON message to every connected page, in order, never dropped."""
        with self._lock:
            for page in self._pages.values():
                page.ordered.append(message)
                page.loop.call_soon_threadsafe(page.wake.set)

    def poll(self) -> list[dict[str, Any]]:
        """What pages sent since the last call, oldest first (never blocks)."""
        received = []
        while True:
            try:
                received.append(self._inbox.get_nowait())
            except queue.Empty:
                return received

    def wait_for_page(self, timeout: float | None = None) -> bool:
        """Block until at least one page is connected; False if `timeout` passed first."""
        with self._connected:
            return self._connected.wait_for(lambda: bool(self._pages), timeout)

    # -- the server's side ------------------------------------------------------------------

    async def serve(self, websocket: WebSocket) -> None:
        """Run one page's connection until it closes (the server's websocket route)."""
        await websocket.accept()
        page = self._join(asyncio.get_running_loop())
        sender = asyncio.create_task(self._send(websocket, page))
        try:
            while True:
                received = await websocket.receive()
                if received["type"] == "websocket.disconnect":
                    break
                self._receive(page, received.get("text"))
        except (WebSocketDisconnect, RuntimeError):
            pass  # the server is shutting down
        finally:
            sender.cancel()
            self._leave(page)

    def _join(self, loop: asyncio.AbstractEventLoop) -> _Page:
        page = _Page(next(self._ids), loop, asyncio.Event())
        with self._lock:
            page.latest.update(self._latest)
            self._pages[page.ident] = page
            self._inbox.put({"type": "connected", "page": page.ident})
            self._connected.notify_all()
        page.wake.set()
        return page

    def _leave(self, page: _Page) -> None:
        with self._lock:
            self._pages.pop(page.ident, None)
            self._inbox.put({"type": "disconnected", "page": page.ident})

    def _receive(self, page: _Page, text: str | None) -> None:
        try:
            message = json.loads(text) if text is not None else None
        except json.JSONDecodeError:
            message = None
        if not isinstance(message, dict) or not isinstance(message.get("type"), str):
            self._reply(page, {"type": "error", "message": "expected a JSON object with a type"})
            return
        message["page"] = page.ident
        self._inbox.put(message)

    def _reply(self, page: _Page, message: dict[str, Any]) -> None:
        with self._lock:
            page.ordered.append(message)
        page.wake.set()

    async def _send(self, websocket: WebSocket, page: _Page) -> None:
        try:
            while True:
                await page.wake.wait()
                page.wake.clear()
                with self._lock:
                    messages = page.take()
                for message in messages:
                    if isinstance(message, bytes):
                        await websocket.send_bytes(message)
                    else:
                        await websocket.send_text(json.dumps(message))
        except (WebSocketDisconnect, RuntimeError, OSError):
            pass  # the receiving side notices and cleans up
