"""The one small contract every device keeps (after robosuite's `Device.get_controller_state`
and LeRobot's teleoperators with their `TeleopEvents`).

A device is read once per control tick and answers with a `Control`: a velocity of the
hand's target (linear, m/s, and angular, rad/s, both in world axes) or an absolute target pose,
the grip, the take's events (save, discard, restart, quit), and whether it is usable now (a
browser device whose page is gone pauses the take). The live loop (vrdemo.devices.teleop)
turns that into `Hand.set_target` calls, the same path the scripted demonstrators use. A
device also shows the person the take's state (`show`), and hears how each take ended.

Adding a device is one module with one class that has these members, and one line in
vrdemo/devices/__init__.py.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from vrdemo.sim.world import World

Vec3 = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]
Pose = tuple[Vec3, Quaternion]
ZERO: Vec3 = (0.0, 0.0, 0.0)


class TakeEvent(Enum):
    """What a person can decide about the take in progress."""

    SAVE = "save"  # keep it: write the episode, start the next take
    DISCARD = "discard"  # throw it away, start the next take (a new draw of the world)
    RESTART = "restart"  # throw it away, try the same world again
    QUIT = "quit"  # throw it away and stop


@dataclass(frozen=True)
class Control:
    """A device's answer at one control tick."""

    linear: Vec3 = ZERO  # target velocity, m/s, world axes
    angular: Vec3 = ZERO  # target rotation rate, rad/s, about world axes
    pose: Pose | None = None  # an absolute target: wins over the velocities
    grip: float | None = None  # 0 open .. 1 closed; None keeps the current grip
    events: frozenset[TakeEvent] = frozenset()
    paused: bool = False  # the device cannot be used now: the physics waits
    #: perf_counter() time of the input this control answers, when the device knows it
    #: (for the latency benchmark).
    stamp: float | None = None


@dataclass(frozen=True)
class Take:
    """A take about to start: its world (built, not stepped) and what to tell the person."""

    world: World
    number: int  # 1, 2, ... in this session
    seed: int
    instruction: str
    max_seconds: float


@dataclass
class Status:
    """What the person is shown during a take (devices draw it their own way)."""

    take: int
    sim_seconds: float
    max_seconds: float
    realtime_factor: float
    grip: float
    holding: str | None
    state: str  # "running", "paused", "time is up"
    target: Pose = field(default=(ZERO, (0.0, 0.0, 0.0, 1.0)))


class DeviceError(Exception):
    """A device that cannot be used here (no display, a missing extra, no joystick...)."""


class Device(Protocol):
    """What the live loop needs of a device."""

    #: The name `--device` takes, written to meta.json's demonstrator.
    name: str

    def begin(self, take: Take) -> None:
        """A take starts in `take.world` (after the previous take's `end`)."""
        ...

    def read(self) -> Control:
        """The control for the coming steps (never blocks for long)."""
        ...

    def show(self, status: Status) -> None:
        """Show the take's state (called a few tens of times a second at most)."""
        ...

    def end(self, outcome: str) -> None:
        """The take ended: "saved as <id>", "discarded", ... (for the person to see)."""
        ...

    def close(self) -> None:
        """Release what the device holds (a window, a server, a joystick)."""
        ...


def missing_extra(module: str, extra: str = "teleop") -> DeviceError:
    """The error for a device whose optional dependency is not installed."""
    return DeviceError(
        f"this device needs the Python package {module!r}, which is not installed: "
        f"pip install 'vrdemo[{extra}]' (or, in a checkout, pip install -e '.[{extra}]')"
    )
