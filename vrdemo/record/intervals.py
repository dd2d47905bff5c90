"""Turning sampled truth values into debounced intervals, in physics steps.

A relation sampled every `period` steps holds at some sample steps. Each sample stands
for the `period` steps that follow it, so a run of consecutive samples from step a to
step b is the interval [a, b + period). Working in integer steps keeps intervals exact
and deterministic; they become seconds only when written.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True, order=True)
class Interval:
    start: int  # first step (inclusive)
    end: int  # last step (exclusive)

    @property
    def length(self) -> int:
        return self.end - self.start


def runs(sample_steps: Iterable[int], period: int, last_step: int) -> list[Interval]:
    """Intervals of consecutive samples; each sample covers `period` steps, clipped at last_step."""
    intervals: list[Interval] = []
    start = previous = -1
    for step in sample_steps:
        if previous >= 0 and step == previous + period:
            previous = step
            continue
        if previous >= 0:
            intervals.append(Interval(start, min(previous + period, last_step)))
        start = previous = step
    if previous >= 0:
        intervals.append(Interval(start, min(previous + period, last_step)))
    return intervals


def merge_gaps(intervals: list[Interval], max_gap: int) -> list[Interval]:
    """Join intervals separated by fewer than max_gap steps (flicker, not a new event)."""
    merged: list[Interval] = []
    for interval in sorted(intervals):
        if merged and interval.start - merged[-1].end < max_gap:
            merged[-1] = Interval(merged[-1].start, max(merged[-1].end, interval.end))
        else:
            merged.append(interval)
    return merged


def debounce(intervals: list[Interval], max_gap: int, min_length: int) -> list[Interval]:
    """Merge short gaps first, then drop what is still shorter than min_length steps."""
    return [i for i in merge_gaps(intervals, max_gap) if i.length >= min_length]
