"""The live loop: a device drives the hand through the recorder's own loop."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from live_helpers import FakeDevice

from vrdemo.devices.base import Control, Take, TakeEvent
from vrdemo.devices.teleop import LEASH, WORKSPACE, Teleop, advance, rotate
from vrdemo.record.episode import RecordSettings, run_demonstration
from vrdemo.record.takes import Session, demonstrate
from vrdemo.sim import World, WorldSpec


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += max(seconds, 0.0)


def take_of(world: World, max_seconds: float = 0.0) -> Take:
    return Take(world, 1, 0, "put the cup on the saucer", max_seconds)


def test_velocities_move_the_target_on_the_control_grid(cup_spec: WorldSpec) -> None:
    def script(step: int) -> Control:
        if step >= 120:
            return Control(events=frozenset({TakeEvent.SAVE}))
        return Control(linear=(0.1, 0.0, 0.0), grip=1.0 if step >= 60 else 0.0)

    clock = Clock()
    with World.build(cup_spec, seed=1) as world:
        start = world.hand.target[0]
        device = FakeDevice(script)
        device.begin(take_of(world))
        teleop = Teleop(take_of(world), device, 4, clock=clock, sleep=clock.sleep)
        recording = run_demonstration(world, teleop, RecordSettings())
        assert teleop.ended is TakeEvent.SAVE
        assert world.step_index == 120  # the take ends where the event came, unstepped
        assert device.reads == 31  # steps 0, 4, ..., 120
        x = world.hand.target[0][0]
        # 30 ticks of 4 steps at 0.1 m/s, each rounded to float32
        assert x == pytest.approx(start[0] + 30 * 4 * world.dt * 0.1, abs=1e-5)
        assert world.hand.target[2] == 1.0
        # every command is a float32 value, so actions.parquet holds them exactly
        table = recording.actions.table()
        assert table.column("step").to_pylist() == list(range(0, 121, 4))
        assert table.column("x").to_numpy()[-1] == np.float32(x)
        assert clock.now == pytest.approx(120 * world.dt)  # paced: one dt per step
        clock.now += 10.0  # what follows the take (writing it) is not part of its factor
        assert teleop.realtime_factor() == pytest.approx(1.0)


def test_the_leash_and_the_workspace_hold_the_target() -> None:
    palm = (0.0, 0.0, 0.76)
    target = ((0.0, 0.0, 0.76), (0.0, 0.0, 0.0, 1.0))
    down = Control(linear=(0.0, 0.0, -1.0))
    for _ in range(100):  # the hand rests on the table; the target must not run away
        target = advance(target, palm, down, 0.05)
    assert target[0][2] == pytest.approx(max(palm[2] - LEASH, WORKSPACE[2][0]))
    far = advance(((0.0, 0.0, 1.0), (0, 0, 0, 1)), (0.0, 0.0, 1.0), Control(pose=None), 1.0)
    assert far[0] == (0.0, 0.0, 1.0)
    turned = rotate((0.0, 0.0, 0.0, 1.0), (np.pi, 0.0, 0.0))
    assert turned == pytest.approx((1.0, 0.0, 0.0, 0.0), abs=1e-12)


def test_a_paused_device_stops_the_physics(cup_spec: WorldSpec) -> None:
    paused_reads = []

    def script(step: int) -> Control:
        if step == 40 and len(paused_reads) < 5:
            paused_reads.append(step)
            return Control(paused=True)
        if step >= 80:
            return Control(events=frozenset({TakeEvent.SAVE}))
        return Control()

    clock = Clock()
    with World.build(cup_spec, seed=1) as world:
        device = FakeDevice(script)
        device.begin(take_of(world))
        teleop = Teleop(take_of(world), device, 4, clock=clock, sleep=clock.sleep)
        run_demonstration(world, teleop, RecordSettings())
        assert paused_reads == [40] * 5  # five reads at step 40: no step while paused
        assert any(s.state == "paused" for s in device.shown)
        assert world.step_index == 80
        # the pause is not counted: the take ran at real time
        assert teleop.realtime_factor() == pytest.approx(1.0, rel=0.05)


def test_past_the_limit_the_take_waits_for_a_decision(cup_spec: WorldSpec) -> None:
    decided = []

    def script(step: int) -> Control:
        if step >= 60:
            decided.append(step)
            if len(decided) > 3:
                return Control(events=frozenset({TakeEvent.DISCARD}))
        return Control(linear=(0.0, 0.1, 0.0))

    clock = Clock()
    with World.build(cup_spec, seed=1) as world:
        device = FakeDevice(script)
        take = take_of(world, max_seconds=0.5)  # 60 steps
        device.begin(take)
        teleop = Teleop(take, device, 4, clock=clock, sleep=clock.sleep)
        run_demonstration(world, teleop, RecordSettings())
        assert world.step_index == 60
        assert teleop.ended is TakeEvent.DISCARD
        assert any(s.state == "time is up" for s in device.shown)


def test_takes_save_discard_restart_and_quit(tmp_path: Path, cup_spec: WorldSpec) -> None:
    decisions = iter([TakeEvent.RESTART, TakeEvent.DISCARD, TakeEvent.SAVE, TakeEvent.QUIT])
    current: list[TakeEvent] = []

    def script(step: int) -> Control:
        if step == 0:
            current[:] = [next(decisions)]
        if step >= 8:
            return Control(events=frozenset(current))
        return Control(linear=(0.05, 0.0, 0.0))

    device = FakeDevice(script)
    session = Session(cup_spec, tmp_path, device, base_seed=3, takes=5, pace=False)
    reports = demonstrate(session)
    assert [r.end for r in reports] == ["restarted", "discarded", "saved", "quit"]
    # a restart keeps the world's draw, a discard draws the next
    assert reports[0].seed == reports[1].seed != reports[2].seed
    saved = sorted(p.name for p in (tmp_path / "scenario=cup").iterdir())
    assert saved == ["episode=000001"]  # attempt 1 (attempt 0 was restarted, then discarded)
    assert device.ends == ["restarted", "discarded", "saved as 000001", "quit"]
    actions = pq.read_table(tmp_path / "scenario=cup" / "episode=000001" / "actions.parquet")
    assert actions.num_rows == 3  # steps 0, 4, 8


def test_an_interrupted_take_leaves_nothing(tmp_path: Path, cup_spec: WorldSpec) -> None:
    takes = []

    def script(step: int) -> Control:
        if step == 0:
            takes.append(1)
        if len(takes) == 1 and step >= 8:
            return Control(events=frozenset({TakeEvent.SAVE}))
        if step >= 20:
            raise KeyboardInterrupt  # Ctrl-C during the second take
        return Control()

    session = Session(cup_spec, tmp_path, FakeDevice(script), takes=3, pace=False)
    with pytest.raises(KeyboardInterrupt):
        demonstrate(session)
    entries = sorted(p.name for p in (tmp_path / "scenario=cup").iterdir())
    assert entries == ["episode=000000"]  # the first take, complete; no temporary folder
