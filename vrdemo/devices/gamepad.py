"""The gamepad device (pygame, in the `teleop` extra): sticks and triggers move the target.

The mapping is a pure function of one reading (`gamepad_control`), tested on fake readings;
`GamepadDevice` reads the first joystick pygame finds. The layout is SDL's for an Xbox-style
pad: axes 0/1 the left stick, 2 the left trigger, 3/4 the right stick, 5 the right trigger
(triggers rest at -1); buttons 0 A, 1 B, 2 X, 3 Y, 4 LB, 5 RB, 6 Back, 7 Start, 8 Guide.

| input | does |
|---|---|
| left stick | move in x (right) and y (up: away) |
| triggers | down (left) and up (right) |
| right stick | turn about y (right) and x (up) |
| LB / RB | turn about z |
| A | grip: close / open |
| Start / Back / Y / Guide | save / discard / restart / quit |
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from vrdemo.devices.base import Control, Status, Take, TakeEvent, missing_extra
from vrdemo.devices.keys import ANGULAR_SPEED, LINEAR_SPEED

DEAD_ZONE = 0.12  # stick values below this are rest (sticks never read exactly 0)
BUTTON_EVENTS = {7: TakeEvent.SAVE, 6: TakeEvent.DISCARD, 3: TakeEvent.RESTART, 8: TakeEvent.QUIT}
GRIP_BUTTON = 0


@dataclass(frozen=True)
class PadReading:
    axes: Sequence[float]
    buttons: Sequence[bool]


def _axis(reading: PadReading, index: int) -> float:
    value = float(reading.axes[index]) if index < len(reading.axes) else 0.0
    return 0.0 if abs(value) < DEAD_ZONE else value


def _trigger(reading: PadReading, index: int) -> float:
    """A trigger's press, 0 (rest, -1 raw) to 1 (full)."""
    value = float(reading.axes[index]) if index < len(reading.axes) else -1.0
    press = (value + 1.0) / 2.0
    return 0.0 if press < DEAD_ZONE else press


def _button(reading: PadReading, index: int) -> bool:
    return index < len(reading.buttons) and bool(reading.buttons[index])


def gamepad_control(reading: PadReading, previous: PadReading | None, grip: float) -> Control:
    """The control of one reading; buttons act when they go down (against `previous`)."""

    def pressed(index: int) -> bool:
        return _button(reading, index) and not (previous is not None and _button(previous, index))

    if pressed(GRIP_BUTTON):
        grip = 0.0 if grip >= 0.5 else 1.0
    linear = (
        _axis(reading, 0) * LINEAR_SPEED,
        -_axis(reading, 1) * LINEAR_SPEED,  # sticks read -1 when pushed up
        (_trigger(reading, 5) - _trigger(reading, 2)) * LINEAR_SPEED,
    )
    angular = (
        -_axis(reading, 4) * ANGULAR_SPEED,
        _axis(reading, 3) * ANGULAR_SPEED,
        (float(_button(reading, 4)) - float(_button(reading, 5))) * ANGULAR_SPEED,
    )
    events = frozenset(event for index, event in BUTTON_EVENTS.items() if pressed(index))
    return Control(linear=linear, angular=angular, grip=grip, events=events)


class GamepadDevice:
    name = "gamepad"

    def __init__(self) -> None:
        try:
            import pygame
        except ImportError:
            raise missing_extra("pygame") from None
        from vrdemo.devices.base import DeviceError

        pygame.init()
        pygame.joystick.init()
        if pygame.joystick.get_count() == 0:
            raise DeviceError("no gamepad found (pygame sees no joystick); is it plugged in?")
        self._pygame = pygame
        self._pad = pygame.joystick.Joystick(0)
        self._pad.init()
        self._previous: PadReading | None = None
        self._grip = 0.0

    def begin(self, take: Take) -> None:
        self._grip = 0.0
        self._previous = None

    def read(self) -> Control:
        self._pygame.event.pump()
        pad = self._pad
        reading = PadReading(
            [pad.get_axis(i) for i in range(pad.get_numaxes())],
            [bool(pad.get_button(i)) for i in range(pad.get_numbuttons())],
        )
        control = gamepad_control(reading, self._previous, self._grip)
        self._previous = reading
        self._grip = control.grip if control.grip is not None else self._grip
        return control

    def show(self, status: Status) -> None:
        pass  # a gamepad has no screen: watch the terminal, or a page (docs/demonstrate.md)

    def end(self, outcome: str) -> None:
        pass

    def close(self) -> None:
        self._pygame.quit()
