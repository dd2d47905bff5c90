"""The gamepad and SpaceMouse mappings on fake readings, the keys, and the errors of devices
that cannot be used here."""

from __future__ import annotations

import importlib.util

import pytest

from vrdemo.devices import DeviceError, make_device
from vrdemo.devices.base import TakeEvent
from vrdemo.devices.gamepad import PadReading, gamepad_control
from vrdemo.devices.keys import ANGULAR_SPEED, LINEAR_SPEED, SLOW, KeyState
from vrdemo.devices.spacemouse import MouseReading, spacemouse_control

REST = PadReading(axes=[0.0, 0.0, -1.0, 0.0, 0.0, -1.0], buttons=[False] * 11)


def pad(axes: dict[int, float] | None = None, buttons: tuple[int, ...] = ()) -> PadReading:
    values = list(REST.axes)
    for index, value in (axes or {}).items():
        values[index] = value
    return PadReading(values, [i in buttons for i in range(11)])


def test_a_pad_at_rest_commands_nothing() -> None:
    control = gamepad_control(pad({0: 0.05, 1: -0.08}), None, 0.0)  # stick noise
    assert control.linear == (0.0, 0.0, 0.0) and control.angular == (0.0, 0.0, 0.0)
    assert control.events == frozenset() and control.grip == 0.0


def test_sticks_and_triggers_move_and_turn() -> None:
    control = gamepad_control(pad({0: 1.0, 1: -1.0, 5: 1.0}), None, 0.0)
    assert control.linear == pytest.approx((LINEAR_SPEED, LINEAR_SPEED, LINEAR_SPEED))
    control = gamepad_control(pad({2: 1.0, 3: 0.5, 4: -1.0}, buttons=(4,)), None, 0.0)
    assert control.linear[2] == pytest.approx(-LINEAR_SPEED)
    assert control.angular == pytest.approx((ANGULAR_SPEED, 0.5 * ANGULAR_SPEED, ANGULAR_SPEED))


def test_pad_buttons_act_when_they_go_down() -> None:
    held_a = pad(buttons=(0,))
    assert gamepad_control(held_a, REST, 0.0).grip == 1.0  # A pressed: close
    assert gamepad_control(held_a, held_a, 1.0).grip == 1.0  # still held: no toggle
    assert gamepad_control(held_a, REST, 1.0).grip == 0.0  # pressed again: open
    events = {7: TakeEvent.SAVE, 6: TakeEvent.DISCARD, 3: TakeEvent.RESTART, 8: TakeEvent.QUIT}
    for button, event in events.items():
        assert gamepad_control(pad(buttons=(button,)), REST, 0.0).events == {event}
        assert gamepad_control(pad(buttons=(button,)), pad(buttons=(button,)), 0.0).events == set()


def test_a_pad_with_fewer_axes_reads_the_missing_as_rest() -> None:
    control = gamepad_control(PadReading([0.5, 0.0], []), None, 0.0)
    assert control.linear == pytest.approx((0.5 * LINEAR_SPEED, 0.0, 0.0))


def test_the_spacemouse_maps_its_six_axes() -> None:
    reading = MouseReading(0.5, -1.0, 0.02, 1.0, 0.0, -0.5, [0, 0])
    control = spacemouse_control(reading, None, 0.0)
    assert control.linear == pytest.approx((0.5 * LINEAR_SPEED, -LINEAR_SPEED, 0.0))
    assert control.angular == pytest.approx((ANGULAR_SPEED, 0.0, -0.5 * ANGULAR_SPEED))
    wild = MouseReading(3.0, 0, 0, 0, 0, 0, [])  # out of range: clipped
    assert spacemouse_control(wild, None, 0.0).linear[0] == pytest.approx(LINEAR_SPEED)
    left = MouseReading(0, 0, 0, 0, 0, 0, [1, 0])
    assert spacemouse_control(left, None, 0.0).grip == 1.0
    assert spacemouse_control(left, left, 1.0).grip == 1.0
    right = MouseReading(0, 0, 0, 0, 0, 0, [0, 1])
    assert spacemouse_control(right, None, 0.0).events == {TakeEvent.SAVE}


def test_keys() -> None:
    keys = KeyState()
    control = keys.control({"ArrowRight", "a", "Shift"}, ["Enter", " "])
    assert control.linear == pytest.approx((LINEAR_SPEED * SLOW, 0.0, LINEAR_SPEED * SLOW))
    assert control.events == {TakeEvent.SAVE} and control.grip == 1.0
    assert keys.control(set(), [" "]).grip == 0.0
    assert keys.control({"ArrowLeft", "ArrowRight"}, []).linear == (0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    ("device", "module"), [("gamepad", "pygame"), ("spacemouse", "pyspacemouse")]
)
def test_a_missing_extra_is_named(device: str, module: str) -> None:
    if importlib.util.find_spec(module) is not None:
        pytest.skip(f"{module} is installed here")
    with pytest.raises(DeviceError, match=r"pip install 'vrdemo\[teleop\]'"):
        make_device(device)


def test_the_keyboard_without_a_display_suggests_the_browser(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(DeviceError, match="use --device browser"):
        make_device("keyboard")


def test_replay_needs_targets_and_unknown_devices_are_listed() -> None:
    with pytest.raises(DeviceError, match="needs --targets"):
        make_device("replay")
    with pytest.raises(DeviceError, match="the devices are: keyboard, browser"):
        make_device("joystick")
