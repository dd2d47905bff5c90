"""Pacing to the wall clock, with a fake clock: steps are never skipped or stretched; a lag
within the bound is made up for at a bounded speed, a longer one slows the simulated clock
instead of racing to catch up; the real-time factor spans the take's steps only."""

from __future__ import annotations

from itertools import pairwise

import pytest

from vrdemo.devices.pacing import CATCH_UP, MAX_LAG_S, Pacer


class FakeClock:
    """Wall time that moves only when the loop sleeps or works."""

    def __init__(self) -> None:
        self.now = 100.0
        self.slept: list[float] = []

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        assert seconds > 0
        self.slept.append(seconds)
        self.now += seconds

    def work(self, seconds: float) -> None:
        self.now += seconds


DT = 1.0 / 120.0


def run(pacer: Pacer, clock: FakeClock, steps: int, cost: float) -> list[float]:
    """Step `steps` times, each step costing `cost` seconds; returns each step's start."""
    starts = []
    pacer.start(0)
    for step in range(steps):
        pacer.wait(step)
        starts.append(clock.now)
        clock.work(cost)
    return starts


def test_a_fast_machine_waits_for_each_step() -> None:
    clock = FakeClock()
    pacer = Pacer(DT, clock, clock.sleep)
    starts = run(pacer, clock, 240, cost=0.002)
    # step k starts exactly k * dt after the first
    assert [s - starts[0] for s in starts] == pytest.approx([k * DT for k in range(240)])
    assert all(s == pytest.approx(DT - 0.002) for s in clock.slept[1:])
    assert pacer.realtime_factor(240) == pytest.approx(1.0, rel=0.01)
    assert pacer.late_steps == 0


def test_a_slow_machine_slows_the_clock_and_never_races() -> None:
    clock = FakeClock()
    pacer = Pacer(DT, clock, clock.sleep)
    cost = 2 * DT  # each step takes twice its simulated time
    starts = run(pacer, clock, 240, cost)
    gaps = [b - a for a, b in pairwise(starts)]
    # every step is taken (240 of them, one dt of simulated time each), none faster than
    # the machine: no burst to catch up
    assert len(starts) == 240
    assert min(gaps) == pytest.approx(cost)
    assert pacer.realtime_factor(240) == pytest.approx(0.5, rel=0.01)
    assert pacer.late_steps > 0


def stalled(pacer: Pacer, clock: FakeClock, steps: int, stall_at: int, stall: float) -> list[float]:
    """Steps of 1 ms each, one of which stalls the machine for `stall` seconds; returns each
    step's start."""
    starts = []
    pacer.start(0)
    for step in range(steps):
        pacer.wait(step)
        starts.append(clock.now)
        clock.work(stall if step == stall_at else 0.001)
    pacer.wait(steps)  # the act that ends the take paces its step too
    pacer.finish(steps)
    return starts


def test_a_stall_within_the_bound_is_made_up_for_at_a_bounded_speed() -> None:
    clock = FakeClock()
    pacer = Pacer(DT, clock, clock.sleep)
    stall = 0.6  # longer than the quarter second of old, within MAX_LAG_S
    assert stall < MAX_LAG_S
    starts = stalled(pacer, clock, 480, stall_at=60, stall=stall)
    gaps = [b - a for a, b in pairwise(starts)]
    # all 480 steps are taken; while behind, the loop hurries but never faster than
    # CATCH_UP times real time, and it is back on time before the end
    assert len(starts) == 480
    assert min(gaps) == pytest.approx(DT / CATCH_UP)
    behind = [k for k, g in enumerate(gaps) if g == pytest.approx(DT / CATCH_UP)]
    assert behind[0] == 61 and len(behind) == pytest.approx(stall / (DT - DT / CATCH_UP), abs=2)
    assert starts[-1] - starts[0] == pytest.approx(479 * DT)
    assert pacer.late_steps == 0 and pacer.lost_seconds == 0.0
    assert pacer.realtime_factor(480) == pytest.approx(1.0)


def test_a_stall_beyond_the_bound_loses_only_what_is_beyond_it() -> None:
    clock = FakeClock()
    pacer = Pacer(DT, clock, clock.sleep)
    starts = stalled(pacer, clock, 720, stall_at=60, stall=3.0)
    gaps = [b - a for a, b in pairwise(starts)]
    assert len(starts) == 720 and min(gaps) == pytest.approx(DT / CATCH_UP)
    # two seconds given up, the bound's one second made up: the take ends on the clock
    # that started two seconds late
    assert pacer.lost_seconds == pytest.approx(3.0 - DT - MAX_LAG_S)  # step 61 was due DT later
    assert pacer.late_steps == 1
    assert starts[-1] - starts[0] == pytest.approx(719 * DT + pacer.lost_seconds)
    assert pacer.realtime_factor(720) == pytest.approx(6.0 / (6.0 + pacer.lost_seconds))


def test_the_factor_spans_the_take_not_what_follows_it() -> None:
    clock = FakeClock()
    pacer = Pacer(DT, clock, clock.sleep)
    run(pacer, clock, 240, cost=0.002)
    pacer.wait(240)  # the act that ends the take paces its step too
    pacer.finish(240)
    clock.work(5.0)  # measuring the outcome, writing the episode
    pacer.finish(245)  # a second call changes nothing
    assert pacer.wall_seconds() == pytest.approx(2.0)
    assert pacer.realtime_factor(245) == pytest.approx(1.0)


def test_a_take_that_ends_while_paused() -> None:
    clock = FakeClock()
    pacer = Pacer(DT, clock, clock.sleep)
    run(pacer, clock, 120, cost=0.001)
    pacer.wait(120)
    pacer.pause()  # the time limit: the take waits for the person's decision
    clock.work(20.0)
    pacer.finish(120)
    clock.work(1.0)
    assert pacer.wall_seconds() == pytest.approx(1.0)
    assert pacer.realtime_factor(120) == pytest.approx(1.0)


def test_pauses_are_not_counted() -> None:
    clock = FakeClock()
    pacer = Pacer(DT, clock, clock.sleep)
    run(pacer, clock, 120, cost=0.001)
    pacer.pause()
    clock.work(30.0)  # a page away for half a minute
    pacer.resume(120)
    for step in range(120, 240):
        pacer.wait(step)
        clock.work(0.001)
    assert pacer.realtime_factor(240) == pytest.approx(1.0, rel=0.02)
    assert pacer.wall_seconds() == pytest.approx(2.0, rel=0.02)
