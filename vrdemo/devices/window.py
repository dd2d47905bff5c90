"""The PyBullet window of the keyboard device, in a process of its own.

The take's physics runs in DIRECT mode, as every recording does; the window is a second
PyBullet client (GUI) in a child process that only draws: the world's bodies as visual
shapes built from the web core's scene description (vrdemo.web.scene), moved to each pose
frame (vrdemo.web.poses), the particles as debug points (one call per group), and the
instruction, the take's clock, the real-time factor and the keys as debug text. It reads the
keyboard with `getKeyboardEvents` and sends the keys back.

Why a process: in GUI mode every PyBullet call waits for the window's render loop, which
with software rendering (no GPU, Xvfb) costs tens of milliseconds a frame; a physics step of
the pancake world makes dozens of calls, so stepping the GUI client itself ran at a few
steps a second here. Apart, the physics never waits for drawing: the window shows the
newest frame whenever it is ready, and a slow window draws fewer frames, never slows the
take; and the window's process yields the CPU to the physics (NICENESS). Within the
window, moving one of a few bodies costs microseconds (a window with a body per particle
took milliseconds a move), while debug items (text, points) wait for a rendered frame each:
so the particles are redrawn 10 times a second, the clock's text twice, and the keys are
read between, many times a second.

Messages, each a tuple through pipes: to the window ("scene", description, text lines),
("frame", pose frame bytes), ("text", lines), ("close",); from it ("keys", held, pressed,
time, previous read's time) whenever a key goes down or up (perf_counter times, one clock
for both processes), ("ready",) once a scene and its first frame are drawn, ("closed",)
when its window was closed, and ("drawn", frames, seconds) when told to close: the frames
it rendered after the last scene was ready, and the seconds from then to the last of them.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from multiprocessing.connection import Connection
from typing import Any

#: The window's size in pixels (software rendering costs grow with it).
WIDTH, HEIGHT = 960, 640
#: Seconds between two redraws of the particles (each group's redraw waits for a frame).
POINTS_EVERY_S = 0.1
#: Seconds between keyboard reads when nothing else is to be done.
IDLE_S = 0.005
#: How long a take waits for the window to draw its world before it starts.
READY_TIMEOUT_S = 120.0
#: The window's process runs at a lower priority than the physics (os.nice): PyBullet's GUI
#: busy-waits in two threads, always runnable, and renders in software where there is no
#: GPU; where the CPU is short the window now draws fewer frames instead of slowing the
#: physics, and where it is to spare nothing changes (docs/performance.md, "Where a take's
#: time went").
NICENESS = 10


def _visual(pb: Any, client: int, parts: list[dict[str, Any]]) -> int:
    """One multi-shape visual of a body's parts (boxes, cylinders, spheres)."""
    kinds = {"box": pb.GEOM_BOX, "cylinder": pb.GEOM_CYLINDER, "sphere": pb.GEOM_SPHERE}
    drawn = [p for p in parts if p["type"] in kinds]
    return int(
        pb.createVisualShapeArray(
            shapeTypes=[kinds[p["type"]] for p in drawn],
            halfExtents=[[s / 2 for s in p.get("size", (0, 0, 0))] for p in drawn],
            radii=[p.get("radius", 0.0) for p in drawn],
            lengths=[p.get("length", 0.0) for p in drawn],
            rgbaColors=[p["color"] for p in drawn],
            visualFramePositions=[p["offset"] for p in drawn],
            visualFrameOrientations=[p["quaternion"] for p in drawn],
            physicsClientId=client,
        )
    )


class _Window:
    """The child's side: one GUI client, rebuilt for each scene."""

    def __init__(self, pb: Any) -> None:
        self.pb = pb
        self.client = pb.connect(pb.GUI, options=f"--width={WIDTH} --height={HEIGHT}")
        for flag in (
            pb.COV_ENABLE_GUI,
            pb.COV_ENABLE_SHADOWS,
            pb.COV_ENABLE_KEYBOARD_SHORTCUTS,
            pb.COV_ENABLE_RGB_BUFFER_PREVIEW,
            pb.COV_ENABLE_DEPTH_BUFFER_PREVIEW,
            pb.COV_ENABLE_SEGMENTATION_MARK_PREVIEW,
        ):
            pb.configureDebugVisualizer(flag, 0, physicsClientId=self.client)
        # Render only when asked (`render`), not in a busy loop: the window then takes what
        # drawing needs of the CPU, and the physics beside it the rest.
        pb.configureDebugVisualizer(
            pb.COV_ENABLE_SINGLE_STEP_RENDERING, 1, physicsClientId=self.client
        )
        self.bodies: list[int | None] = []  # per scene body: its visual body (None: floor)
        self.groups: list[tuple[int, list[float]]] = []  # each particle group's count, colour
        self.points: list[int | None] = []  # each group's debug points
        self.next_points = 0.0
        self.texts: list[int] = []
        self.lines: list[str] = []

    def scene(self, description: dict[str, Any]) -> None:
        pb, client = self.pb, self.client
        pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 0, physicsClientId=client)
        pb.resetSimulation(physicsClientId=client)
        pb.removeAllUserDebugItems(physicsClientId=client)
        self.bodies = []
        for body in description["bodies"]:
            if body["model"] == "floor":
                self.bodies.append(None)  # the window's own grid is the floor
                continue
            visual = _visual(pb, client, body["parts"])
            self.bodies.append(
                pb.createMultiBody(baseMass=0, baseVisualShapeIndex=visual, physicsClientId=client)
            )
        self.groups = [(g["count"], list(g["color"][:3])) for g in description["particles"]]
        self.points = [None] * len(self.groups)
        self.next_points = 0.0
        self.texts, self.lines = [], []
        top = float(description["table_top"])
        # From the -y side of the table, so that the arrow keys move the hand as they point.
        pb.resetDebugVisualizerCamera(
            cameraDistance=1.0,
            cameraYaw=0.0,
            cameraPitch=-38.0,
            cameraTargetPosition=(0.0, 0.08, top + 0.15),
            physicsClientId=client,
        )
        self.text_origin = (-0.5, 0.5, top + 0.58)
        pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 1, physicsClientId=client)

    def frame(self, message: bytes) -> None:
        from vrdemo.web.poses import unpack_frame

        pb, client = self.pb, self.client
        poses = unpack_frame(message)
        for body, pose in zip(self.bodies, poses.links, strict=False):
            if body is not None:
                pb.resetBasePositionAndOrientation(
                    body, pose[:3].tolist(), pose[3:].tolist(), physicsClientId=client
                )
        now = time.perf_counter()
        if now < self.next_points:
            return
        self.next_points = now + POINTS_EVERY_S
        start = 0
        for i, (count, colour) in enumerate(self.groups):
            points = poses.particles[start : start + count].tolist()
            start += count
            replace = {"replaceItemUniqueId": self.points[i]} if self.points[i] is not None else {}
            self.points[i] = pb.addUserDebugPoints(
                points, [colour] * len(points), pointSize=6, physicsClientId=client, **replace
            )

    def text(self, lines: list[str]) -> None:
        pb, client = self.pb, self.client
        x, y, z = self.text_origin
        for i, line in enumerate(lines):
            if i < len(self.lines) and self.lines[i] == line:
                continue
            replace = {"replaceItemUniqueId": self.texts[i]} if i < len(self.texts) else {}
            item = pb.addUserDebugText(
                line,
                (x, y, z - 0.05 * i),
                textColorRGB=(0.1, 0.2, 0.6) if i == 0 else (0.1, 0.1, 0.1),
                textSize=1.5 if i == 0 else 1.2,
                physicsClientId=client,
                **replace,
            )
            if i >= len(self.texts):
                self.texts.append(item)
        self.lines = list(lines)

    def render(self) -> None:
        """Draw one frame (the window has no dynamic bodies: its step only renders)."""
        self.pb.stepSimulation(physicsClientId=self.client)

    def keys(self) -> tuple[set[int], list[int]]:
        """Keys down now, and keys that went down since the last read."""
        pb = self.pb
        events = pb.getKeyboardEvents(physicsClientId=self.client)
        held = {k for k, s in events.items() if s & pb.KEY_IS_DOWN}
        pressed = [k for k, s in events.items() if s & pb.KEY_WAS_TRIGGERED]
        return held, pressed


def run_window(inbox: Connection, outbox: Connection) -> None:
    """The child process: draw what comes in, send the keys out, until told to close or the
    window is closed."""
    import pybullet as pb

    if hasattr(os, "nice"):
        os.nice(NICENESS)
    window = _Window(pb)
    held: set[int] = set()
    last_read = time.perf_counter()
    warming = False  # a scene is built and its first frame not yet drawn
    # Frames rendered since the scene was ready, from when, and when the last one was.
    drawn, since = 0, time.perf_counter()
    last_drawn = since
    try:
        while True:
            latest: dict[str, Any] = {}
            while inbox.poll():  # drain: only the newest frame and text are drawn
                message = inbox.recv()
                if message[0] == "close":
                    outbox.send(("drawn", drawn, last_drawn - since))
                    return
                if message[0] == "scene":
                    window.scene(message[1])
                    window.text(message[2])  # all lines now: only the clock changes later
                    window.keys()  # what was pressed while the scene was built is stale
                    warming = True
                    latest.clear()
                else:
                    latest[message[0]] = message[1]
            if "frame" in latest and window.bodies:
                window.frame(latest["frame"])
            if "text" in latest:
                window.text(latest["text"])
            if latest:
                window.render()
                drawn, last_drawn = drawn + 1, time.perf_counter()
            if warming and "frame" in latest:
                # The take's world is on screen, its particles too: the costly first
                # frame of a scene is drawn before the take's clock starts, not in it.
                warming = False
                drawn, since = 0, time.perf_counter()
                last_drawn = since
                outbox.send(("ready",))
            now_held, pressed = window.keys()
            now = time.perf_counter()
            if now_held != held or pressed:
                held = now_held
                # A key that went down since the last read went down after it: a slow
                # window tells when it could have, so that the hold is counted in full.
                outbox.send(("keys", sorted(held), pressed, now, last_read))
            last_read = now
            if not latest:
                time.sleep(IDLE_S)
    except pb.error:
        outbox.send(("closed",))  # the window was closed
    except (EOFError, BrokenPipeError):
        pass  # the main process is gone
    finally:
        if pb.isConnected(window.client):
            pb.disconnect(window.client)


class WindowProcess:
    """The main process's handle on the window: a child Python process (started with
    ``python -m vrdemo.devices.window``, its output, which PyBullet's GUI fills with log
    lines, discarded) and two pipes. Messages to it go through a thread of ours that sends
    only the newest of each kind, so that a window that draws slowly never blocks the take."""

    def __init__(self) -> None:
        to_child, child_in = os.pipe()
        child_out, from_child = os.pipe()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "vrdemo.devices.window", str(to_child), str(from_child)],
            pass_fds=(to_child, from_child),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        os.close(to_child)
        os.close(from_child)
        self._out = Connection(child_in, readable=False)
        self._in = Connection(child_out, writable=False)
        self._pending: dict[str, tuple[Any, ...]] = {}
        self._order: list[str] = []
        self._wake = threading.Condition()
        self._sender = threading.Thread(target=self._send_loop, name="vrdemo-window", daemon=True)
        self._sender.start()
        #: Frames a second the window drew in the last take, once it is closed (bench/).
        self.frame_rate: float | None = None

    def send(self, kind: str, *payload: Any) -> None:
        """Queue a message; a newer message of the same kind replaces one not yet sent (a
        scene also drops the frames and text queued before it)."""
        with self._wake:
            if kind == "scene":
                self._pending.clear()
                self._order.clear()
            if kind not in self._pending:
                self._order.append(kind)
            self._pending[kind] = (kind, *payload)
            self._wake.notify()

    def _send_loop(self) -> None:
        while True:
            with self._wake:
                while not self._order:
                    self._wake.wait()
                kind = self._order.pop(0)
                message = self._pending.pop(kind)
            try:
                self._out.send(message)
            except OSError:
                return  # the window is gone
            if kind == "close":
                return

    def wait_until_ready(self, timeout: float = READY_TIMEOUT_S) -> bool:
        """Wait for the window to have drawn the last scene sent and a frame of it (False:
        it closed first)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and self.alive:
            if self._in.poll(0.05):
                try:
                    message = self._in.recv()
                except (EOFError, OSError):
                    return False
                if message[0] == "ready":
                    return True
                if message[0] == "closed":
                    return False
        return False

    def received(self) -> list[tuple[Any, ...]]:
        messages = []
        try:
            while self._in.poll():
                messages.append(self._in.recv())
        except (EOFError, OSError):
            pass  # the window is gone: `alive` says so
        return messages

    @property
    def alive(self) -> bool:
        return self.process.poll() is None

    def close(self) -> None:
        if self.alive:
            self.send("close")
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.terminate()
                self.process.wait(timeout=5)
        for message in self.received():
            if message[0] == "drawn" and message[2] > 0:
                self.frame_rate = message[1] / message[2]
        self._out.close()
        self._in.close()


if __name__ == "__main__":
    run_window(
        Connection(int(sys.argv[1]), writable=False), Connection(int(sys.argv[2]), readable=False)
    )
