"""How the studio draws a replay, in a real browser (headless Chromium, Playwright): in a
worker (OffscreenCanvas, as it ships) and on the page's main thread (`?draw=main`) the same
pixels; a frame drawn only where things moved (the scissor) the same pixels as the whole
frame drawn again; and what the page shows (a screenshot) what the worker drew."""

from __future__ import annotations

import base64
import io
from typing import Any

import numpy as np
from PIL import Image

from vrdemo.web.server import WebServer

VIEWPORT = {"width": 1400, "height": 860}  # the bench's
EPISODE = "pancake/000000"


def pixels(data_url: str) -> np.ndarray:
    """The RGB pixels of a PNG data URL (the view's snapshot) or PNG bytes (a screenshot)."""
    raw = base64.b64decode(data_url.split(",", 1)[1]) if isinstance(data_url, str) else data_url
    return np.asarray(Image.open(io.BytesIO(raw)).convert("RGB"), dtype=np.int16)


def open_studio(browser: Any, url: str, init_script: str | None = None) -> Any:
    page = browser.new_page(viewport=VIEWPORT)
    if init_script is not None:
        page.add_init_script(init_script)
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.errors = errors
    warnings: list[str] = []
    page.on("console", lambda message: message.type == "warning" and warnings.append(message.text))
    page.warnings = warnings
    page.goto(url)
    page.wait_for_function(
        f"window.studio && studio.ready && studio.state.selected === '{EPISODE}'"
        " && studio.stats.firstFrameMs !== null"
    )
    return page


def step_through(page: Any, frames: range) -> tuple[np.ndarray, np.ndarray, dict[str, int]]:
    """Show each of `frames` in turn (each drawn where it changed), snapshot the last, then
    draw it all again and snapshot that; and the view's counts of draws."""
    for frame in frames:
        page.evaluate("(i) => studio.seek(i)", frame)
        page.evaluate("studio.view.snapshot()")  # drawn before the next
    partial = page.evaluate("studio.view.snapshot()")
    counts = page.evaluate("({...studio.view.stats.drawing})")
    page.evaluate("studio.view.invalidate()")
    full = page.evaluate("studio.view.snapshot()")
    return pixels(partial), pixels(full), counts


def test_the_worker_draws_what_the_main_thread_draws(browser: Any, studio: WebServer) -> None:
    worker = open_studio(browser, studio.url + "?draw=worker")
    main = open_studio(browser, studio.url + "?draw=main")
    assert worker.evaluate("studio.view.constructor.name") == "OffscreenView"
    assert main.evaluate("studio.view.constructor.name") == "WorldView"
    frames = range(150, 171)  # the hand carries the bottle, batter pours (particles every 3rd)
    drawn = {}
    for name, page in (("worker", worker), ("main", main)):
        partial, full, counts = step_through(page, frames)
        # Drawing only what moved gives the frame a whole draw gives.
        assert counts["partial"] >= len(frames) - 2, counts
        assert np.array_equal(partial, full), f"{name}: partial draws differ from a full draw"
        drawn[name] = full
    # The worker's pixels are the main thread's (the same shaders, the same SwiftShader).
    assert drawn["worker"].shape == drawn["main"].shape
    assert np.abs(drawn["worker"] - drawn["main"]).max() <= 1
    # And the page shows what the worker drew: the canvas in a screenshot (the compositor's
    # copy of the worker's frame; it arrives a display frame or two after the draw).
    box = worker.locator("#view canvas").bounding_box()
    assert box is not None
    height, width = drawn["worker"].shape[:2]  # the canvas's pixels (one per CSS pixel)
    clip = {"x": round(box["x"]), "y": round(box["y"]), "width": width, "height": height}
    for _ in range(20):
        shown = pixels(worker.screenshot(clip=clip))
        if shown.shape == drawn["worker"].shape and np.abs(shown - drawn["worker"]).max() <= 2:
            break
        worker.wait_for_timeout(100)
    assert shown.shape == drawn["worker"].shape
    assert np.abs(shown - drawn["worker"]).max() <= 2
    for page in (worker, main):
        assert page.errors == []
        page.close()


# A browser whose workers get no WebGL: every request to the worker fails, as init does when
# the worker cannot make a WebGL context on its OffscreenCanvas.
NO_WEBGL_IN_WORKERS = """
window.Worker = class extends Worker {
  constructor(url, options) {
    const script = 'self.onmessage = (e) => self.postMessage('
      + '{type: "error", id: e.data.id, message: "no WebGL context in this worker"});';
    super(URL.createObjectURL(new Blob([script], {type: "text/javascript"})));
  }
};
"""


def test_a_worker_without_webgl_falls_back_to_the_page(browser: Any, studio: WebServer) -> None:
    """Where the worker cannot draw, the page's main thread draws the replay: the same pixels
    as `?draw=main`, and the reason in the console."""
    fallen = open_studio(browser, studio.url + "?draw=worker", NO_WEBGL_IN_WORKERS)
    assert fallen.evaluate("studio.view.constructor.name") == "WorldView"
    assert fallen.evaluate("studio.view.fellBack") == (
        "drawing in a worker: no WebGL context in this worker"
    )
    assert fallen.locator("#view canvas").count() == 1  # the worker's canvas is gone
    assert any("the replay is drawn on the page: drawing in a worker" in w for w in fallen.warnings)
    main = open_studio(browser, studio.url + "?draw=main")
    for page in (fallen, main):
        page.evaluate("studio.seek(160)")
    shown = [pixels(page.evaluate("studio.view.snapshot()")) for page in (fallen, main)]
    assert np.array_equal(shown[0], shown[1])
    for page in (fallen, main):
        assert page.errors == []
        page.close()


def test_playing_in_the_worker_follows_the_clock_and_the_controls(
    browser: Any, studio: WebServer
) -> None:
    """Playing: the worker picks its frames from the clock, the slider and the clock text
    follow the same clock, and pausing leaves the view on the slider's frame."""
    page = open_studio(browser, studio.url + "?draw=worker")
    page.evaluate("studio.seek(0); studio.play()")
    page.wait_for_function("studio.state.frame > 45")  # 1.5 s of the recorded 30 a second
    page.evaluate("studio.pause()")
    frame = page.evaluate("studio.state.frame")
    assert page.evaluate("Number(document.getElementById('slider').value)") == frame
    page.wait_for_function("(i) => studio.view.stats.shown === i", arg=frame)
    stats = page.evaluate("({...studio.view.stats})")
    assert stats["drawn"] > 20 and stats["ticks"] >= stats["drawn"] - 5
    # The drawn hand is the recorded hand of that frame, as the main thread draws it.
    main = open_studio(browser, studio.url + "?draw=main")
    main.evaluate("(i) => studio.seek(i)", frame)
    pose = "studio.view.pose('hand')"
    assert page.evaluate(pose) == main.evaluate(pose)
    for each in (page, main):
        assert each.errors == []
        each.close()


def test_the_panes_do_not_overlap_in_a_narrow_window(browser: Any, studio: WebServer) -> None:
    """At widths below the 1400 px the layout was made for, the replay keeps within its pane
    (the controls' width once pushed the canvas under the console), a third of it or more."""
    box = (
        "(s) => { const b = document.querySelector(s).getBoundingClientRect();"
        " return [b.left, b.right]; }"
    )
    for width in (900, 1100, 1400):
        page = browser.new_page(viewport={"width": width, "height": 760})
        page.goto(studio.url)
        page.wait_for_function(
            "window.studio && studio.ready && studio.stats.firstFrameMs !== null"
        )
        stage, canvas, side = (page.evaluate(box, s) for s in ("#stage", "#view canvas", "#side"))
        assert canvas[1] <= side[0] and stage[1] <= side[0], (width, canvas, side)
        assert canvas[1] - canvas[0] >= width / 3, (width, canvas)
        page.close()
