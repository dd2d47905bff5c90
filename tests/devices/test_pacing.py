"""Pacing to the wall clock, with a fake clock: steps are never skipped or stretched; a slow
machine slows the simulated clock instead of racing to catch up."""

from __future__ import annotations

from itertools import pairwise

import pytest

from vrdemo.devices.pacing import MAX_LAG_S, Pacer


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


def test_a_hiccup_is_made_up_for() -> None:
    clock = FakeClock()
    pacer = Pacer(DT, clock, clock.sleep)
    pacer.start(0)
    for step in range(240):
        pacer.wait(step)
        clock.work(0.05 if step == 60 else 0.001)  # one step of 50 ms, under MAX_LAG_S
    assert MAX_LAG_S > 0.05
    assert pacer.late_steps == 0
    assert pacer.realtime_factor(240) == pytest.approx(1.0, rel=0.02)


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
