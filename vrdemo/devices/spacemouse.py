"""The SpaceMouse device (pyspacemouse over hidapi, in the `teleop` extra): its six axes
move and turn the target, as robosuite's SpaceMouse device does.

The mapping is a pure function of one reading (`spacemouse_control`), tested on fake readings.
pyspacemouse reports x, y, z, roll, pitch, yaw in -1..1 and a list of buttons.

| input | does |
|---|---|
| push / pull the cap | move in x, y, z |
| tilt / twist it | turn about x (roll), y (pitch), z (yaw) |
| left button | grip: close / open |
| right button | save the take |
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from vrdemo.devices.base import Control, Status, Take, TakeEvent, missing_extra
from vrdemo.devices.keys import ANGULAR_SPEED, LINEAR_SPEED

DEAD_ZONE = 0.05


@dataclass(frozen=True)
class MouseReading:
    x: float
    y: float
    z: float
    roll: float
    pitch: float
    yaw: float
    buttons: Sequence[int]


def _clean(value: float) -> float:
    value = max(-1.0, min(1.0, float(value)))
    return 0.0 if abs(value) < DEAD_ZONE else value


def spacemouse_control(
    reading: MouseReading, previous: MouseReading | None, grip: float
) -> Control:
    """The control of one reading; buttons act when they go down (against `previous`)."""

    def pressed(index: int) -> bool:
        down = index < len(reading.buttons) and bool(reading.buttons[index])
        was = previous is not None and index < len(previous.buttons) and previous.buttons[index]
        return down and not was

    if pressed(0):
        grip = 0.0 if grip >= 0.5 else 1.0
    linear = tuple(_clean(v) * LINEAR_SPEED for v in (reading.x, reading.y, reading.z))
    angular = tuple(_clean(v) * ANGULAR_SPEED for v in (reading.roll, reading.pitch, reading.yaw))
    events = frozenset({TakeEvent.SAVE}) if pressed(1) else frozenset()
    return Control(
        linear=(linear[0], linear[1], linear[2]),
        angular=(angular[0], angular[1], angular[2]),
        grip=grip,
        events=events,
    )


class SpaceMouseDevice:
    name = "spacemouse"

    def __init__(self) -> None:
        try:
            import pyspacemouse
        except ImportError:
            raise missing_extra("pyspacemouse") from None
        from vrdemo.devices.base import DeviceError

        try:
            opened = pyspacemouse.open()
        except Exception as error:  # hidapi's errors are its own
            raise DeviceError(f"cannot open the SpaceMouse: {error}") from None
        if not opened:
            raise DeviceError("no SpaceMouse found (pyspacemouse.open() found none)")
        self._mouse = pyspacemouse
        self._previous: MouseReading | None = None
        self._grip = 0.0

    def begin(self, take: Take) -> None:
        self._grip = 0.0
        self._previous = None

    def read(self) -> Control:
        state = self._mouse.read()
        reading = MouseReading(
            state.x, state.y, state.z, state.roll, state.pitch, state.yaw, list(state.buttons)
        )
        control = spacemouse_control(reading, self._previous, self._grip)
        self._previous = reading
        self._grip = control.grip if control.grip is not None else self._grip
        return control

    def show(self, status: Status) -> None:
        pass

    def end(self, outcome: str) -> None:
        pass

    def close(self) -> None:
        close = getattr(self._mouse, "close", None)
        if close is not None:
            close()
