"""The keys, the same in the PyBullet window and on the browser page (docs/demonstrate.md).

Keys are named as the browser's `KeyboardEvent.key` names them (letters in lower case); the
keyboard device translates PyBullet's key codes to these names. Fixed keys decide the take,
so that tools can drive any device the same way: Enter saves, Backspace discards, r restarts,
Escape quits. The motion keys move the hand's target while held, in world axes, which the
starting camera of both views shows as: arrows left/right along x, up/down along y (away /
towards you), a/z up and down; i/k, j/l and u/o turn it about x, y and z. Space opens or
closes the grip. Shift held moves slowly (a quarter), Control fast (three times).
"""

from __future__ import annotations

from collections.abc import Iterable

from vrdemo.devices.base import Control, TakeEvent, Vec3

LINEAR_SPEED = 0.15  # m/s
ANGULAR_SPEED = 1.2  # rad/s
SLOW, FAST = 0.25, 3.0

EVENT_KEYS = {
    "Enter": TakeEvent.SAVE,
    "Backspace": TakeEvent.DISCARD,
    "r": TakeEvent.RESTART,
    "Escape": TakeEvent.QUIT,
}
GRIP_KEY = " "
LINEAR_KEYS: dict[str, Vec3] = {
    "ArrowRight": (1.0, 0.0, 0.0),
    "ArrowLeft": (-1.0, 0.0, 0.0),
    "ArrowUp": (0.0, 1.0, 0.0),
    "ArrowDown": (0.0, -1.0, 0.0),
    "a": (0.0, 0.0, 1.0),
    "z": (0.0, 0.0, -1.0),
}
ANGULAR_KEYS: dict[str, Vec3] = {
    "i": (1.0, 0.0, 0.0),
    "k": (-1.0, 0.0, 0.0),
    "j": (0.0, 1.0, 0.0),
    "l": (0.0, -1.0, 0.0),
    "u": (0.0, 0.0, 1.0),
    "o": (0.0, 0.0, -1.0),
}
MODIFIERS = {"Shift": SLOW, "Control": FAST}

#: The help shown beside the view (the keyboard device's overlay, the page's panel).
HELP_LINES = (
    "arrows: move in x/y   a/z: up/down   i/k j/l u/o: turn about x y z",
    "space: grip   shift: slow   ctrl: fast",
    "Enter: save   Backspace: discard   r: restart   Esc: quit",
)


def _sum(vectors: Iterable[Vec3], scale: float) -> Vec3:
    x = y = z = 0.0
    for vx, vy, vz in vectors:
        x, y, z = x + vx, y + vy, z + vz
    return (x * scale, y * scale, z * scale)


class KeyState:
    """Held keys and pressed keys into a `Control`; the grip toggles with Space."""

    def __init__(self) -> None:
        self.grip = 0.0

    def control(
        self, held: set[str], pressed: Iterable[str], stamp: float | None = None
    ) -> Control:
        """`held`: keys down now; `pressed`: keys that went down since the last call."""
        events = set()
        for key in pressed:
            if key in EVENT_KEYS:
                events.add(EVENT_KEYS[key])
            elif key == GRIP_KEY:
                self.grip = 0.0 if self.grip >= 0.5 else 1.0
        speed = 1.0
        for key, factor in MODIFIERS.items():
            if key in held:
                speed *= factor
        linear = _sum((v for k, v in LINEAR_KEYS.items() if k in held), LINEAR_SPEED * speed)
        angular = _sum((v for k, v in ANGULAR_KEYS.items() if k in held), ANGULAR_SPEED * speed)
        return Control(
            linear=linear, angular=angular, grip=self.grip, events=frozenset(events), stamp=stamp
        )
