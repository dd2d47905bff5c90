"""The browser device for real: headless Chromium on the demonstration page."""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Any

import pytest
from browser import canvas_is_drawn
from live_helpers import world_spec

from vrdemo.devices.browser import BrowserDevice
from vrdemo.record.takes import Session, TakeReport, demonstrate


class Running:
    """A demonstration session in a thread, as `vrdemo demonstrate --device browser` runs."""

    def __init__(self, out: Path, takes: int = 1) -> None:
        self.device = BrowserDevice(port=0)
        self.reports: list[TakeReport] = []
        self.error: BaseException | None = None
        session = Session(world_spec("pancake"), out, self.device, takes=takes, max_seconds=60)
        self.thread = threading.Thread(target=self._run, args=(session,), daemon=True)
        self.thread.start()

    def _run(self, session: Session) -> None:
        try:
            self.reports = demonstrate(session)
        except BaseException as error:  # reported by the test
            self.error = error

    def stop(self) -> None:
        self.thread.join(timeout=60)
        self.device.close()
        if self.error is not None:
            raise self.error


def open_page(browser: Any, url: str) -> Any:
    page = browser.new_page(viewport={"width": 900, "height": 600})
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(url)
    page.wait_for_function("window.vrdemo && window.vrdemo.state.status !== null", timeout=60000)
    page.errors = errors
    return page


def status(page: Any) -> dict[str, Any]:
    return page.evaluate("window.vrdemo.state.status")


def test_keys_drive_the_hand_and_save_writes_the_episode(browser: Any, tmp_path: Path) -> None:
    running = Running(tmp_path / "takes")
    try:
        page = open_page(browser, running.device.url)
        page.wait_for_function("window.vrdemo.view.stats.drawn > 2")
        assert canvas_is_drawn(page)
        assert page.text_content("#instruction") == "make a pancake"
        start = status(page)["target"]["position"]
        page.focus("#view")
        page.keyboard.down("ArrowRight")
        page.wait_for_function(
            "(x) => window.vrdemo.state.status.target.position[0] > x + 0.02",
            arg=start[0],
            timeout=30000,
        )
        page.keyboard.up("ArrowRight")
        page.click("#save")
        running.thread.join(timeout=60)
        assert page.errors == []
    finally:
        running.stop()
    assert [r.end for r in running.reports] == ["saved"]
    meta = json.loads((tmp_path / "takes/scenario=pancake/episode=000000/meta.json").read_text())
    assert meta["demonstrator"]["device"] == "browser"
    assert meta["realtime_factor"] > 0


def test_the_gizmo_moves_the_target(browser: Any, tmp_path: Path) -> None:
    running = Running(tmp_path / "takes")
    try:
        page = open_page(browser, running.device.url)
        page.evaluate(
            """() => { const g = window.vrdemo.ghost; g.position.x += 0.1; g.position.z += 0.05;
                       window.vrdemo.state.lastDrag = performance.now();
                       window.vrdemo.sendTarget(); }"""
        )
        page.wait_for_function(
            "() => window.vrdemo.state.status.target.position[2] > 1.12", timeout=30000
        )
        page.keyboard.press("Backspace")  # discard: nothing is written
        page.wait_for_function("() => window.vrdemo.state.status.take === 2", timeout=30000)
        page.keyboard.press("Escape")  # and quit
        running.thread.join(timeout=60)
    finally:
        running.stop()
    assert [r.end for r in running.reports] == ["discarded", "quit"]
    assert not list((tmp_path / "takes").glob("scenario=*/episode=*"))


def test_a_disconnect_pauses_the_take(browser: Any, tmp_path: Path) -> None:
    running = Running(tmp_path / "takes")
    try:
        page = open_page(browser, running.device.url)
        page.close()
        # wait until the loop has seen it: the step stops advancing
        import time

        def step() -> int:
            return running.device._take.world.step_index if running.device._take else -1

        time.sleep(1.0)
        paused_at = step()
        time.sleep(1.0)
        assert step() == paused_at  # the physics waits for a page
        page = open_page(browser, running.device.url)
        page.wait_for_function(
            f"() => window.vrdemo.state.status.t > {paused_at * (1 / 120) + 0.2}", timeout=30000
        )
        assert page.evaluate("window.vrdemo.state.status.state") == "running"
        page.click("#quit")
        running.thread.join(timeout=60)
    finally:
        running.stop()
    assert [r.end for r in running.reports] == ["quit"]


def test_a_port_in_use_is_named() -> None:
    from vrdemo.web.server import PortInUse

    first = BrowserDevice(port=0)
    try:
        with pytest.raises(PortInUse, match=f"port {first.server.port} "):
            BrowserDevice(port=first.server.port)
    finally:
        first.close()


def test_the_take_waits_for_a_page_to_draw_its_world(tmp_path: Path) -> None:
    """A page that is connected but has not yet drawn the take's world holds the take's
    clock (as the window's does); the page's word that it has drawn it starts it, and a page
    that comes back is waited for again. A websocket client stands in for the page."""
    import time

    from websockets.sync.client import connect

    running = Running(tmp_path / "takes")
    url = running.device.url.replace("http", "ws") + "ws"

    def step() -> int:
        take = running.device._take
        return take.world.step_index if take else -1

    def advances() -> bool:
        before = step()
        time.sleep(0.8)
        return step() > before

    try:
        while running.device._take is None:  # the take's world is being built
            time.sleep(0.05)
        with connect(url) as page:
            assert not advances()  # connected, nothing drawn yet
            page.send(json.dumps({"type": "shown"}))
            assert advances()
        with connect(url) as page:  # back, and not yet drawn again
            time.sleep(0.3)  # the device hears of the page that left
            assert not advances()
            page.send(json.dumps({"type": "shown"}))
            assert advances()
            page.send(json.dumps({"type": "event", "event": "quit"}))
            running.thread.join(timeout=60)
    finally:
        running.stop()
    assert [r.end for r in running.reports] == ["quit"]
