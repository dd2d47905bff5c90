"""The live loop's demonstrator: a device drives the hand's target, paced to the wall clock.

`Teleop` is what vrdemo.record's loop calls a demonstrator (`act()` before every physics
step), so a take is recorded by exactly the code that records scripted episodes. Each
`act()`:

1. waits until the coming step is due on the wall clock (vrdemo.devices.pacing: a slow
   machine slows the simulated clock; no step is ever skipped or stretched);
2. on a control tick (every `control_every` steps: the frame grid, so that actions.parquet
   logs every command), reads the device and moves the target: by the device's velocities
   over the tick (kept within `LEASH` of the palm, so that a hand blocked by the table does
   not wind up a target far below it, and within `WORKSPACE`), or to its absolute pose;
   then `Hand.set_target` with the values rounded to float32, the precision of
   actions.parquet, so that the logged actions are the commands exactly and a replay from
   them repeats the take;
3. shows the person the take's state a few tens of times a second.

A device that is not usable (a browser page that left) pauses the take: no step is taken
and the wall clock is not counted until it is back. Past `max_seconds` the take stops
stepping and waits for the person to save, discard, restart or quit. A take ends when a
control carries an event; `ended` says which.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from vrdemo.devices.base import Control, Device, Pose, Quaternion, Status, Take, TakeEvent, Vec3
from vrdemo.devices.pacing import Pacer

#: How far (m, per axis) the target may lead the palm when the device moves it.
LEASH = 0.06
#: The box (m, world) the device-moved target stays in: the table and a little around it.
WORKSPACE = ((-0.9, 0.9), (-0.7, 0.7), (0.7, 1.6))
#: Seconds between two `show` calls, and between two reads while paused or waiting.
SHOW_EVERY_S = 1.0 / 30.0
#: Steps per take when no limit is set: ends only by an event.
UNLIMITED_STEPS = 2**31 - 1


def f32(values: tuple[float, ...] | list[float] | np.ndarray) -> tuple[float, ...]:
    """Each value rounded to the nearest float32 (what actions.parquet keeps)."""
    return tuple(float(v) for v in np.asarray(values, dtype=np.float32))


def quaternion_multiply(a: Quaternion, b: Quaternion) -> Quaternion:
    """a ⊗ b for xyzw quaternions (b first, then a)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def rotate(orientation: Quaternion, rotation: Vec3) -> Quaternion:
    """`orientation` turned further by the rotation vector `rotation` (world axes)."""
    angle = math.sqrt(sum(r * r for r in rotation))
    if angle == 0.0:
        return orientation
    s = math.sin(angle / 2) / angle
    turn = (rotation[0] * s, rotation[1] * s, rotation[2] * s, math.cos(angle / 2))
    q = quaternion_multiply(turn, orientation)
    norm = math.sqrt(sum(c * c for c in q))
    return (q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm)


def clamp_to_workspace(position: Vec3) -> Vec3:
    (x0, x1), (y0, y1), (z0, z1) = WORKSPACE
    x, y, z = position
    return (min(x1, max(x0, x)), min(y1, max(y0, y)), min(z1, max(z0, z)))


def _leashed(position: float, palm: float, velocity: float, seconds: float) -> float:
    moved = position + velocity * seconds
    if velocity == 0.0:
        return moved  # a target the device does not move stays where it is
    return min(palm + LEASH, max(palm - LEASH, moved))


def advance(target: Pose, palm: Vec3, control: Control, seconds: float) -> Pose:
    """The target after `seconds` of the control's velocities (leashed to the palm), or its
    absolute pose as given."""
    if control.pose is not None:
        return control.pose
    (x, y, z), orientation = target
    (vx, vy, vz), (wx, wy, wz) = control.linear, control.angular
    position = (
        _leashed(x, palm[0], vx, seconds),
        _leashed(y, palm[1], vy, seconds),
        _leashed(z, palm[2], vz, seconds),
    )
    turned = rotate(orientation, (wx * seconds, wy * seconds, wz * seconds))
    return clamp_to_workspace(position), turned


class Teleop:
    """One take driven by a device (a vrdemo.record DemonstratorLike)."""

    def __init__(
        self,
        take: Take,
        device: Device,
        control_every: int,
        pacer: Pacer | None = None,
        clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
        on_start: Callable[[Take], None] | None = None,
    ) -> None:
        self.take = take
        self._on_start = on_start
        self.world = take.world
        self.device = device
        self.instruction = take.instruction
        self.params: dict[str, float] = {}
        self.control_every = control_every
        self.max_steps = UNLIMITED_STEPS
        limit = round(take.max_seconds / self.world.dt) if take.max_seconds > 0 else 0
        # The limit on the control grid, where the take's end is read.
        self.limit_steps = -(-limit // control_every) * control_every if limit else 0
        self.pacer = pacer or Pacer(self.world.dt, clock, sleep)
        self._clock = clock
        self._sleep = sleep
        self._next_show = 0.0
        self._started = False
        self.ended: TakeEvent | None = None
        #: (perf_counter time, step, input stamp) of each control tick that moved the
        #: target; bench/demonstrate.py reads it for the input-to-motion latency.
        self.trace: list[tuple[float, int, float | None]] = []

    @property
    def provenance(self) -> dict[str, Any]:
        """meta.json's demonstrator."""
        return {
            "kind": "human",
            "device": self.device.name,
            "control_every_steps": self.control_every,
        }

    def realtime_factor(self) -> float:
        return self.pacer.realtime_factor(self.world.step_index)

    def act(self) -> bool:
        """Pace, read the device on a control tick, move the target; False when the take
        has ended (`ended` says how)."""
        step = self.world.step_index
        if not self._started:
            self._started = True
            if self._on_start is not None:
                self._on_start(self.take)  # the take is live from here
            self.pacer.start(step)
        if self.ended is not None:
            return False
        self.pacer.wait(step)
        if step % self.control_every == 0:
            control = self.device.read()
            if control.paused:
                control = self._wait_while_paused(step)
            if not control.events and self.limit_steps and step >= self.limit_steps:
                control = self._wait_for_decision()
            if control.events:
                self.ended = _decisive(control.events)
                self.pacer.finish(step)  # the take ends here: its real-time factor too
                return False
            self._apply(control, step)
        self._show("running")
        return True

    def _apply(self, control: Control, step: int) -> None:
        hand = self.world.hand
        position, orientation, grip = hand.target
        seconds = self.control_every * self.world.dt
        new_position, new_orientation = advance(
            (position, orientation), hand.pose()[0], control, seconds
        )
        new_grip = grip if control.grip is None else min(1.0, max(0.0, control.grip))
        command = (f32(new_position), f32(new_orientation), f32((new_grip,))[0])
        if command != (tuple(position), tuple(orientation), grip):
            hand.set_target(*command)
            self.trace.append((self._clock(), step, control.stamp))

    def _wait_while_paused(self, step: int) -> Control:
        self.pacer.pause()
        while True:
            self._show("paused", force=True)
            self._sleep(SHOW_EVERY_S)
            control = self.device.read()
            if not control.paused or control.events:
                self.pacer.resume(step)
                return control

    def _wait_for_decision(self) -> Control:
        self.pacer.pause()  # the clock of the take stops with the physics
        while True:
            self._show("time is up", force=True)
            self._sleep(SHOW_EVERY_S)
            control = self.device.read()
            if control.events:
                return control

    def _show(self, state: str, force: bool = False) -> None:
        now = self._clock()
        if not force and now < self._next_show:
            return
        self._next_show = now + SHOW_EVERY_S
        position, orientation, grip = self.world.hand.target
        self.device.show(
            Status(
                take=self.take.number,
                sim_seconds=self.world.time,
                max_seconds=self.take.max_seconds,
                realtime_factor=self.realtime_factor(),
                grip=grip,
                holding=self.world.hand.holding,
                state=state,
                target=(tuple(position), tuple(orientation)),  # type: ignore[arg-type]
            )
        )


def _decisive(events: frozenset[TakeEvent]) -> TakeEvent:
    """Of events given together, the one that keeps least: quit, restart, discard, save
    (a take is saved only when nothing else was asked for)."""
    for event in (TakeEvent.QUIT, TakeEvent.RESTART, TakeEvent.DISCARD, TakeEvent.SAVE):
        if event in events:
            return event
    raise ValueError("no event")
