"""What a live take costs: the real-time factor achieved with the PyBullet window and with the
browser page connected, and the latency from an input event to the target applied.

    .venv/bin/python bench/demonstrate.py                   # pancake, 12 s takes, 3 repeats
    .venv/bin/python bench/demonstrate.py --world pizza --seconds 20 --repeat 5
    .venv/bin/python bench/demonstrate.py --screenshots docs/img   # also the docs' pictures

Arms, each a take of the world at its default particle counts, recorded by the recorder's
own loop (vrdemo.record.episode.run_demonstration) as `vrdemo demonstrate` records it:

- `capacity` (the peer): the same take unpaced, with no view: simulated seconds per wall
  second the machine manages now; the paced arms cannot exceed it.
- `paced`: paced to the wall clock, no view: what pacing alone achieves.
- `window`: the keyboard device's PyBullet window (under Xvfb when there is no display); a
  key is held for 0.3 s once a second with xdotool.
- `browser`: the browser device with headless Chromium (Playwright) on the page; the same
  key presses through the page.

Latency: from just before the key press is sent (xdotool keydown; Playwright's
keyboard.down) to the first control tick that moved the target (`Teleop.trace`). It includes
the sender's own cost (starting xdotool is a process), the window's or the page's delivery,
and up to one control tick (1/30 s) of waiting; the target is then applied to the physics at
the next step. Figures: docs/performance.md "Demonstrating".
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from vrdemo.devices.base import Control, Device, Status, Take, TakeEvent
from vrdemo.devices.pacing import Pacer
from vrdemo.devices.teleop import Teleop
from vrdemo.record.episode import RecordSettings, run_demonstration
from vrdemo.record.takes import resolve_world
from vrdemo.sim import World, WorldSpec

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
PRESS_EVERY_S = 1.0
PRESS_FOR_S = 0.3


class Idle:
    """A device that gives no input (the capacity and paced arms)."""

    name = "idle"

    def begin(self, take: Take) -> None:
        pass

    def read(self) -> Control:
        return Control()

    def show(self, status: Status) -> None:
        pass

    def end(self, outcome: str) -> None:
        pass

    def close(self) -> None:
        pass


class Ending:
    """A device whose take is saved after `steps` physics steps."""

    def __init__(self, device: Device, steps: int) -> None:
        self.device = device
        self.name = device.name
        self.steps = steps
        self.world: World | None = None

    def begin(self, take: Take) -> None:
        self.world = take.world
        self.device.begin(take)

    def read(self) -> Control:
        control = self.device.read()
        assert self.world is not None
        if self.world.step_index >= self.steps:
            return Control(events=frozenset({TakeEvent.SAVE}))
        return control

    def show(self, status: Status) -> None:
        self.device.show(status)

    def end(self, outcome: str) -> None:
        self.device.end(outcome)

    def close(self) -> None:
        self.device.close()


def take(
    spec: WorldSpec,
    device: Device,
    seconds: float,
    paced: bool = True,
    on_start: Callable[[Take], None] | None = None,
) -> Teleop:
    """One take of `seconds` simulated seconds; returns its Teleop (realtime factor, trace)."""
    settings = RecordSettings()
    with World.build(spec, seed=1) as world:
        steps = round(seconds / world.dt)
        wrapped = Ending(device, steps)
        the_take = Take(world, 1, 1, spec.instruction, 0.0)
        wrapped.begin(the_take)
        pacer = None if paced else Pacer(world.dt, sleep=lambda s: None)
        teleop = Teleop(the_take, wrapped, settings.log_every(world.dt), pacer, on_start=on_start)
        run_demonstration(world, teleop, settings)
        return teleop


def latencies(teleop: Teleop, presses: list[float]) -> tuple[list[float], list[float]]:
    """For each press, the delay to the first tick after it that moved the target: from the
    sender's call, and from the device's own time of the input (the page's keydown event;
    the window's read of the key) where the device gives one."""
    from_sender, from_device = [], []
    for pressed in presses:
        later = [(t, stamp) for t, _, stamp in teleop.trace if t >= pressed]
        if later:
            applied, stamp = later[0]
            from_sender.append(applied - pressed)
            if stamp is not None and stamp >= pressed:
                from_device.append(applied - stamp)
    return from_sender, from_device


@contextmanager
def display() -> Iterator[str]:
    """The current display, or an Xvfb of our own."""
    if os.environ.get("DISPLAY"):
        yield os.environ["DISPLAY"]
        return
    read, write = os.pipe()
    server = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write), "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
        pass_fds=(write,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(write)
    with os.fdopen(read) as lines:
        number = lines.readline().strip()
    os.environ["DISPLAY"] = f":{number}"
    try:
        yield f":{number}"
    finally:
        del os.environ["DISPLAY"]
        server.terminate()
        server.wait(timeout=10)


def window_arm(
    spec: WorldSpec, seconds: float, screenshot: Path | None
) -> tuple[float, tuple[list[float], list[float]]]:
    from vrdemo.devices.keyboard import KeyboardDevice

    device = KeyboardDevice()
    presses: list[float] = []
    stop = threading.Event()

    def press_keys(_: Take) -> None:
        def run() -> None:
            window = ""
            while not window and not stop.is_set():
                found = subprocess.run(
                    ["xdotool", "search", "--name", "Bullet"], capture_output=True, text=True
                ).stdout.split()
                window = found[-1] if found else ""
            subprocess.run(["xdotool", "windowfocus", window], check=False)
            keys = ["Right", "Left"]
            while not stop.wait(PRESS_EVERY_S - PRESS_FOR_S):
                key = keys[len(presses) % 2]
                presses.append(time.perf_counter())
                subprocess.run(["xdotool", "keydown", key], check=False)
                time.sleep(PRESS_FOR_S)
                subprocess.run(["xdotool", "keyup", key], check=False)
                if screenshot is not None and len(presses) == 2:
                    grab_screen(screenshot)

        threading.Thread(target=run, daemon=True).start()

    try:
        teleop = take(spec, device, seconds, on_start=press_keys)
    finally:
        stop.set()
        device.close()
    return teleop.realtime_factor(), latencies(teleop, presses)


def grab_screen(path: Path) -> None:
    from PIL import ImageGrab

    from vrdemo.devices.window import HEIGHT, WIDTH

    ImageGrab.grab(xdisplay=os.environ["DISPLAY"]).crop((0, 0, WIDTH, HEIGHT)).save(path)


def browser_arm(
    spec: WorldSpec, seconds: float, screenshot: Path | None
) -> tuple[float, tuple[list[float], list[float]]]:
    from playwright.sync_api import sync_playwright

    from vrdemo.devices.browser import BrowserDevice

    device = BrowserDevice(port=0)
    result: dict[str, Any] = {}

    def run_take() -> None:
        result["teleop"] = take(spec, device, seconds)

    runner = threading.Thread(target=run_take, daemon=True)
    presses: list[float] = []
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(
                executable_path=shutil.which("chromium") or "/usr/bin/chromium",
                args=CHROMIUM_ARGS,
            )
            page = browser.new_page(viewport={"width": 1100, "height": 700})
            runner.start()
            page.goto(device.url)
            page.wait_for_function("window.vrdemo && window.vrdemo.state.status !== null")
            page.focus("#view")
            keys = ["ArrowRight", "ArrowLeft"]
            while runner.is_alive():
                time.sleep(PRESS_EVERY_S - PRESS_FOR_S)
                key = keys[len(presses) % 2]
                presses.append(time.perf_counter())
                page.keyboard.down(key)
                time.sleep(PRESS_FOR_S)
                page.keyboard.up(key)
                if screenshot is not None and len(presses) == 1:
                    page.screenshot(path=str(screenshot))
            browser.close()
    finally:
        runner.join()
        device.close()
    teleop: Teleop = result["teleop"]
    return teleop.realtime_factor(), latencies(teleop, presses)


def summary(values: list[float]) -> str:
    if not values:
        return "-"
    return (
        f"{statistics.median(values) * 1000:.0f} ms (max {max(values) * 1000:.0f}, n={len(values)})"
    )


def load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.1f} (1 min), {five:.1f} (5 min) on {os.cpu_count()} CPUs"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--world", default="pancake")
    parser.add_argument("--seconds", type=float, default=12.0, help="simulated seconds a take")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--arms", default="capacity,paced,window,browser")
    parser.add_argument("--screenshots", type=Path, help="save the window's and page's pictures")
    options = parser.parse_args()
    spec = resolve_world(options.world)
    arms = options.arms.split(",")
    rows: dict[str, list[float]] = {arm: [] for arm in arms}
    delays: dict[str, list[float]] = {arm: [] for arm in arms}
    device_delays: dict[str, list[float]] = {arm: [] for arm in arms}
    print(f"{options.world}, {options.seconds:g} s takes, {options.repeat} repeats; {load()}")
    with display():
        for run in range(options.repeat):
            shots = options.screenshots if run == 0 else None
            for arm in arms:
                lags: tuple[list[float], list[float]] = ([], [])
                if arm == "capacity":
                    rtf = take(spec, Idle(), options.seconds, paced=False).realtime_factor()
                elif arm == "paced":
                    rtf = take(spec, Idle(), options.seconds).realtime_factor()
                elif arm == "window":
                    path = shots / "demonstrate-window.png" if shots else None
                    rtf, lags = window_arm(spec, options.seconds, path)
                else:
                    path = shots / "demonstrate-browser.png" if shots else None
                    rtf, lags = browser_arm(spec, options.seconds, path)
                rows[arm].append(rtf)
                delays[arm] += lags[0]
                device_delays[arm] += lags[1]
                print(f"  run {run + 1} {arm:8s} real-time factor {rtf:5.2f}", flush=True)
    capacity = statistics.median(rows["capacity"]) if rows.get("capacity") else None
    print(
        f"\n| arm | real-time factor (median of {options.repeat}) | range | / capacity | "
        "key to target, from the sender | from the device's input event |"
    )
    print("|---|---:|---:|---:|---:|---:|")
    for arm in arms:
        median = statistics.median(rows[arm])
        ratio = f"{median / capacity:.2f}" if capacity else "-"
        spread = f"{min(rows[arm]):.2f}-{max(rows[arm]):.2f}"
        print(
            f"| {arm} | {median:.2f} | {spread} | {ratio} | {summary(delays[arm])} | "
            f"{summary(device_delays[arm])} |"
        )
    print(f"\n{load()} at the end")


if __name__ == "__main__":
    main()
