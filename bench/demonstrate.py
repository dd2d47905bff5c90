"""What a live take costs: the real-time factor achieved with the PyBullet window and with the
browser page connected, and the latency from an input event to the target applied.

    .venv/bin/python bench/demonstrate.py                   # pancake, 12 s takes, 3 repeats
    .venv/bin/python bench/demonstrate.py --world pizza --seconds 20 --repeat 5
    .venv/bin/python bench/demonstrate.py --screenshots docs/img   # also the docs' pictures
    .venv/bin/python bench/demonstrate.py --contend 2       # beside two niced busy loops

Arms, each a take of the world at its default particle counts, recorded by the recorder's
own loop (vrdemo.record.episode.run_demonstration) as `vrdemo demonstrate` records it:

- `capacity` (the peer): the same take unpaced, with no view: simulated seconds per wall
  second the machine manages now; the paced arms cannot exceed it.
- `paced`: paced to the wall clock, no view: what pacing alone achieves.
- `window`: the keyboard device's PyBullet window (under Xvfb when there is no display); a
  key is held for 0.3 s once a second with xdotool.
- `browser`: the browser device with headless Chromium (Playwright) on the page; the same
  key presses through the page.

Each take's real-time factor is the pacer's (vrdemo.devices.pacing): simulated seconds from
the take's first step to its last over the wall seconds between the two (the clock starts
once the view has drawn the take's world). Beside it, the slowest second: the least
simulated time any second of wall time of the take advanced by (1.00: the person never saw
the world slow down), and the wall seconds the pacer gave up (lags beyond its bound).

`--contend N` runs N busy loops at the lowest priority (`nice -n 19`) for the whole run: the
machine's spare CPU taken, as by other developers' work that yields to ours.

Latency: from just before the key press is sent (xdotool keydown; Playwright's
keyboard.down) to the first control tick that moved the target (`Teleop.trace`). It includes
the sender's own cost (starting xdotool is a process), the window's or the page's delivery,
and up to one control tick (1/30 s) of waiting; the target is then applied to the physics at
the next step. Figures: docs/performance.md "Demonstrating".
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from vrdemo.devices.base import Control, Device, Status, Take, TakeEvent
from vrdemo.devices.pacing import Pacer
from vrdemo.devices.teleop import Teleop
from vrdemo.record.episode import RecordSettings, run_demonstration
from vrdemo.record.takes import resolve_world
from vrdemo.sim import World, WorldSpec

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the tests' browser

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


class Probed(Pacer):
    """The live loop's pacer, noting when each step was let go."""

    def __init__(self, dt: float, paced: bool) -> None:
        super().__init__(dt, sleep=time.sleep if paced else lambda seconds: None)
        self.starts: list[tuple[float, int]] = []

    def wait(self, step: int) -> None:
        super().wait(step)
        self.starts.append((time.perf_counter(), step))

    def slowest_second(self) -> float:
        """The least simulated time any second of wall time advanced by, per second (over
        the control ticks' starts; 1.0 for a take shorter than two seconds)."""
        starts = self.starts
        slowest, j = 1.0, 0
        for t, step in starts:
            while j < len(starts) and starts[j][0] < t + 1.0:
                j += 1
            if j == len(starts):
                break
            t_end, step_end = starts[j]
            slowest = min(slowest, (step_end - step) * self.dt / (t_end - t))
        return slowest


@dataclass
class Result:
    realtime_factor: float
    slowest_second: float
    lost_seconds: float
    view_fps: float | None = None
    from_sender: list[float] = field(default_factory=list)
    from_device: list[float] = field(default_factory=list)


def take(
    spec: WorldSpec,
    device: Device,
    seconds: float,
    paced: bool = True,
    on_start: Callable[[Take], None] | None = None,
) -> Teleop:
    """One take of `seconds` simulated seconds; returns its Teleop (realtime factor, trace;
    its pacer a Probed)."""
    settings = RecordSettings()
    with World.build(spec, seed=1) as world:
        steps = round(seconds / world.dt)
        wrapped = Ending(device, steps)
        the_take = Take(world, 1, 1, spec.instruction, 0.0)
        wrapped.begin(the_take)
        pacer = Probed(world.dt, paced)
        teleop = Teleop(the_take, wrapped, settings.log_every(world.dt), pacer, on_start=on_start)
        run_demonstration(world, teleop, settings)
        return teleop


def result(
    teleop: Teleop, presses: list[float] | None = None, view_fps: float | None = None
) -> Result:
    pacer = teleop.pacer
    assert isinstance(pacer, Probed)
    lags = latencies(teleop, presses) if presses else ([], [])
    rtf, slowest = teleop.realtime_factor(), pacer.slowest_second()
    return Result(rtf, slowest, pacer.lost_seconds, view_fps, *lags)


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


def window_arm(spec: WorldSpec, seconds: float, screenshot: Path | None) -> Result:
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
    return result(teleop, presses, device.frame_rate)


def grab_screen(path: Path) -> None:
    from PIL import ImageGrab

    from vrdemo.devices.window import HEIGHT, WIDTH

    ImageGrab.grab(xdisplay=os.environ["DISPLAY"]).crop((0, 0, WIDTH, HEIGHT)).save(path)


def browser_arm(spec: WorldSpec, seconds: float, screenshot: Path | None) -> Result:
    from browser import CHROMIUM, CHROMIUM_ARGS
    from playwright.sync_api import sync_playwright

    from vrdemo.devices.browser import BrowserDevice

    device = BrowserDevice(port=0)
    taken: dict[str, Teleop] = {}

    def run_take() -> None:
        taken["teleop"] = take(spec, device, seconds)

    runner = threading.Thread(target=run_take, daemon=True)
    presses: list[float] = []
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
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
    return result(taken["teleop"], presses)


def summary(values: list[float]) -> str:
    if not values:
        return "-"
    return (
        f"{statistics.median(values) * 1000:.0f} ms (max {max(values) * 1000:.0f}, n={len(values)})"
    )


def load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.1f} (1 min), {five:.1f} (5 min) on {os.cpu_count()} CPUs"


@contextmanager
def contention(busy: int) -> Iterator[None]:
    """`busy` CPU-bound loops at the lowest priority for as long as the block runs."""
    loops = [
        subprocess.Popen(["nice", "-n", "19", "sh", "-c", "while :; do :; done"])
        for _ in range(busy)
    ]
    try:
        yield
    finally:
        for loop in loops:
            loop.terminate()
            loop.wait(timeout=10)


def run_arm(arm: str, spec: WorldSpec, seconds: float, shots: Path | None) -> Result:
    if arm == "capacity":
        return result(take(spec, Idle(), seconds, paced=False))
    if arm == "paced":
        return result(take(spec, Idle(), seconds))
    if arm == "window":
        return window_arm(spec, seconds, shots / "demonstrate-window.png" if shots else None)
    return browser_arm(spec, seconds, shots / "demonstrate-browser.png" if shots else None)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--world", default="pancake")
    parser.add_argument("--seconds", type=float, default=12.0, help="simulated seconds a take")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--arms", default="capacity,paced,window,browser")
    parser.add_argument("--contend", type=int, default=0, help="busy loops at nice 19 beside")
    parser.add_argument("--screenshots", type=Path, help="save the window's and page's pictures")
    options = parser.parse_args()
    spec = resolve_world(options.world)
    arms = options.arms.split(",")
    results: dict[str, list[Result]] = {arm: [] for arm in arms}
    contended = f", {options.contend} busy loops at nice 19 beside" if options.contend else ""
    print(
        f"{options.world}, {options.seconds:g} s takes, {options.repeat} repeats{contended}; "
        f"{load()}"
    )
    with display(), contention(options.contend):
        for run in range(options.repeat):
            shots = options.screenshots if run == 0 else None
            for arm in arms:
                outcome = run_arm(arm, spec, options.seconds, shots)
                results[arm].append(outcome)
                print(
                    f"  run {run + 1} {arm:8s} real-time factor {outcome.realtime_factor:5.2f}"
                    f", slowest second {outcome.slowest_second:4.2f}"
                    f", {outcome.lost_seconds:.2f} s lost"
                    + (
                        f", the window drew {outcome.view_fps:.0f} frames/s"
                        if outcome.view_fps
                        else ""
                    )
                    + f"; {load()}",
                    flush=True,
                )
    capacity = (
        statistics.median(r.realtime_factor for r in results["capacity"])
        if results.get("capacity")
        else None
    )
    print(
        f"\n| arm | real-time factor (median of {options.repeat}) | range | / capacity | "
        "slowest second | wall s lost | key to target, from the sender | "
        "from the device's input event |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for arm in arms:
        factors = [r.realtime_factor for r in results[arm]]
        median = statistics.median(factors)
        ratio = f"{median / capacity:.2f}" if capacity else "-"
        spread = f"{min(factors):.2f}-{max(factors):.2f}"
        paced = arm != "capacity"
        slowest = statistics.median(r.slowest_second for r in results[arm]) if paced else None
        lost = statistics.median(r.lost_seconds for r in results[arm]) if paced else None
        print(
            f"| {arm} | {median:.2f} | {spread} | {ratio} | "
            f"{'-' if slowest is None else f'{slowest:.2f}'} | "
            f"{'-' if lost is None else f'{lost:.2f}'} | "
            f"{summary([d for r in results[arm] for d in r.from_sender])} | "
            f"{summary([d for r in results[arm] for d in r.from_device])} |"
        )
    print(f"\n{load()} at the end")


if __name__ == "__main__":
    main()
