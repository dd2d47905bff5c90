"""How a person drives the hand: devices behind one small contract (vrdemo.devices.base), the
live loop that paces a take to the wall clock (teleop, pacing), and the registry below.

Each device is one module, imported only when it is chosen: the keyboard in the PyBullet
window (keyboard), a page in a browser (browser), a gamepad (gamepad, pygame) and a
SpaceMouse (spacemouse, pyspacemouse) from the `teleop` extra, and a recorded episode's or a
script's targets (replay). docs/demonstrate.md.
"""

from __future__ import annotations

from pathlib import Path

from vrdemo.devices.base import Control, Device, DeviceError, Status, Take, TakeEvent

DEVICE_NAMES = ("keyboard", "browser", "gamepad", "spacemouse", "replay")


def make_device(
    name: str,
    *,
    targets: Path | None = None,
    dt: float | None = None,
    host: str = "127.0.0.1",
    port: int = 8080,
) -> Device:
    """The device `name` (DEVICE_NAMES); raises DeviceError when it cannot be used here."""
    if name == "keyboard":
        from vrdemo.devices.keyboard import KeyboardDevice

        return KeyboardDevice()
    if name == "browser":
        from vrdemo.devices.browser import BrowserDevice

        return BrowserDevice(host, port)
    if name == "gamepad":
        from vrdemo.devices.gamepad import GamepadDevice

        return GamepadDevice()
    if name == "spacemouse":
        from vrdemo.devices.spacemouse import SpaceMouseDevice

        return SpaceMouseDevice()
    if name == "replay":
        from vrdemo.dataset.layout import ACTIONS_FILE
        from vrdemo.devices.replay import ReplayDevice, Targets

        if targets is None:
            raise DeviceError(
                "the replay device needs --targets: an episode folder, its actions.parquet, "
                "or a CSV script of targets"
            )
        path = targets / ACTIONS_FILE if targets.is_dir() else targets
        return ReplayDevice(Targets.read(path, dt))
    raise DeviceError(f"unknown device {name!r}; the devices are: {', '.join(DEVICE_NAMES)}")


__all__ = [
    "DEVICE_NAMES",
    "Control",
    "Device",
    "DeviceError",
    "Status",
    "Take",
    "TakeEvent",
    "make_device",
]
