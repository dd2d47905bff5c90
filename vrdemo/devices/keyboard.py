"""The keyboard device: a PyBullet GUI window, read with `getKeyboardEvents` (no extra
dependency). The window is drawn by a process of its own (vrdemo.devices.window), while the
take's physics runs in DIRECT mode like every recording. The keys are vrdemo.devices.keys';
PyBullet's own keyboard shortcuts (w for wireframe, a for bounding boxes, ...) are turned off
so that they do not fire under the motion keys. The instruction, the take's clock, the
real-time factor and the keys are drawn in the window with `addUserDebugText`; the camera
moves with the mouse as in any PyBullet window (Ctrl or Alt + drag to turn, wheel to zoom).

Closing the window ends the session: the take in progress is discarded.
"""

from __future__ import annotations

import os
import sys
import time

from vrdemo.devices.base import Control, DeviceError, Status, Take, TakeEvent
from vrdemo.devices.keys import HELP_LINES, KeyState
from vrdemo.sim.bullet import pb
from vrdemo.web.poses import live_frame
from vrdemo.web.scene import BodyRef, body_layout, scene_description

#: Seconds between two redraws of the clock (drawing text in the window is not free).
TEXT_EVERY_S = 0.5


def _key_names() -> dict[int, str]:
    """PyBullet key codes to the names of vrdemo.devices.keys."""
    names = {
        pb.B3G_LEFT_ARROW: "ArrowLeft",
        pb.B3G_RIGHT_ARROW: "ArrowRight",
        pb.B3G_UP_ARROW: "ArrowUp",
        pb.B3G_DOWN_ARROW: "ArrowDown",
        pb.B3G_RETURN: "Enter",
        pb.B3G_SHIFT: "Shift",
        pb.B3G_CONTROL: "Control",
        27: "Escape",  # the window closes itself on Escape: the session ends either way
        # PyBullet's X11 window reports Backspace (and Delete, Tab, Insert, Home, End, Page
        # Up and Down) as one unknown key, -1: in the window, any of them discards.
        -1: "Backspace",
        ord(" "): " ",
    }
    names.update({ord(c): c for c in "abcdefghijklmnopqrstuvwxyz"})
    return names


def check_display() -> None:
    """Raise DeviceError where a window cannot open (Linux with no X display)."""
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        raise DeviceError(
            "the keyboard device opens a PyBullet window, and there is no display here "
            "($DISPLAY is not set); use --device browser and open its page in a browser "
            "(on this machine or, through an SSH tunnel, on yours)"
        )


class KeyboardDevice:
    name = "keyboard"

    def __init__(self) -> None:
        check_display()
        from vrdemo.devices.window import WindowProcess

        self._names = _key_names()
        self._keys = KeyState()
        self._window = WindowProcess()
        self._take: Take | None = None
        self._layout: list[BodyRef] = []
        self._held: set[str] = set()
        # Keys down, since when (the window's clock) and since when this side knows it; keys
        # still owed some holding, until when.
        self._down: dict[str, tuple[float, float]] = {}
        self._late: dict[str, float] = {}
        self._closed = False
        self._next_text = 0.0
        self._state = ""

    def begin(self, take: Take) -> None:
        self._take = take
        self._keys = KeyState()
        self._held = set()
        self._down, self._late = {}, {}
        spec = take.world.spec
        self._layout = body_layout(spec)
        waiting = Status(take.number, 0.0, take.max_seconds, 1.0, 0.0, None, "running")
        self._window.send(
            "scene",
            scene_description(spec, take.instruction),
            status_lines(take.instruction, waiting),
        )
        self._window.send("frame", live_frame(take.world, self._layout))
        # The take's clock starts once the person sees its world, drawn in full.
        if not self._window.wait_until_ready():
            self._closed = True
        self._next_text = 0.0

    def read(self) -> Control:
        """The keys since the last read: a key held at any moment since then counts as
        held for this tick. A window that reads the keyboard seldom (a loaded machine) sees
        a hold late or not at all; each key then counts as held for as long as the window's
        reads say it may have been down, late rather than lost."""
        pressed: list[str] = []
        stamp = None
        held = set(self._held)
        now = time.perf_counter()
        for message in self._window.received():
            if message[0] == "closed":
                self._closed = True
            elif message[0] == "keys":
                _, codes, down, stamp, since = message
                for key in (self._names[k] for k in down if k in self._names):
                    pressed.append(key)
                    self._down[key] = (since, now)
                self._held = {self._names[k] for k in codes if k in self._names}
                held |= self._held
                for key in [k for k in self._down if k not in self._held]:
                    went_down, seen = self._down.pop(key)
                    owed = (stamp - went_down) - (now - seen)  # down longer than applied
                    if owed > 0:
                        self._late[key] = now + owed
        self._late = {key: until for key, until in self._late.items() if until > now}
        held |= set(self._late)
        if self._closed or not self._window.alive:
            return Control(events=frozenset({TakeEvent.QUIT}))  # the window is gone
        return self._keys.control(held, pressed, stamp)

    @property
    def frame_rate(self) -> float | None:
        """Frames a second the window drew in the last take (known once it is closed)."""
        return self._window.frame_rate

    @property
    def window_closed(self) -> bool:
        return self._closed or not self._window.alive

    def show(self, status: Status) -> None:
        if self._take is None:
            return
        self._window.send("frame", live_frame(self._take.world, self._layout))
        now = time.perf_counter()
        if now < self._next_text and status.state == self._state:
            return
        self._next_text, self._state = now + TEXT_EVERY_S, status.state
        self._window.send("text", status_lines(self._take.instruction, status))

    def end(self, outcome: str) -> None:
        pass  # the command line reports it; the window shows the next take's world

    def close(self) -> None:
        self._window.close()


def status_lines(instruction: str, status: Status) -> list[str]:
    """The instruction, the take's clock and state, and the keys (the window's text)."""
    limit = f" / {status.max_seconds:.0f}" if status.max_seconds else ""
    grip = "closed" if status.grip >= 0.5 else "open"
    holding = f", holding {status.holding}" if status.holding else ""
    state = "" if status.state == "running" else f"   [{status.state.upper()}]"
    return [
        f"take {status.take}: {instruction}",
        f"t = {status.sim_seconds:5.1f}{limit} s   {status.realtime_factor:4.2f}x real time"
        f"   grip {grip}{holding}{state}",
        *HELP_LINES,
    ]
