"""Pacing the physics to the wall clock: step k is due `k * dt` seconds after the take began.

Before each step the loop waits until that step is due. A machine that cannot keep up makes
the loop late; the steps are still taken one by one, each of exactly `dt` of simulated time
(never skipped, never stretched): once the lag passes `max_lag`, the pacer stops trying to
catch up and counts from the late step, so the simulated clock runs slower than the wall
clock for as long as the machine is slow, instead of racing later to make up for it. The
achieved real-time factor is simulated time over wall time, pauses (a browser page that
left) not counted.

The clock and the sleep are parameters, so that tests pace with a fake clock.
"""

from __future__ import annotations

import time
from collections.abc import Callable

#: A loop later than this stops catching up (a short hiccup is made up for; a slow machine
#: is not raced against). A quarter second: on a loaded machine the process is descheduled
#: for a tenth of a second now and then (bench/demonstrate.py), which a tenth lost for good.
MAX_LAG_S = 0.25


class Pacer:
    def __init__(
        self,
        dt: float,
        clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
        max_lag: float = MAX_LAG_S,
    ) -> None:
        self.dt = dt
        self._clock = clock
        self._sleep = sleep
        self._max_lag = max_lag
        self._origin = 0.0  # wall time at which `_origin_step` was due
        self._origin_step = 0
        self._began = 0.0
        self._start_step = 0
        self._paused_since: float | None = None
        self._paused_total = 0.0
        self.late_steps = 0  # steps started after their due time plus max_lag

    def start(self, step: int = 0) -> None:
        now = self._clock()
        self._origin, self._origin_step, self._began = now, step, now
        self._start_step = step
        self._paused_total = 0.0
        self._paused_since = None

    def wait(self, step: int) -> None:
        """Return when `step` is due (at once if it is late)."""
        if self._paused_since is not None:
            self.resume(step)
        due = self._origin + (step - self._origin_step) * self.dt
        now = self._clock()
        if now < due:
            self._sleep(due - now)
        elif now - due > self._max_lag:
            self._origin, self._origin_step = now, step  # slow down instead of racing
            self.late_steps += 1

    def pause(self) -> None:
        """The physics waits (a device is not usable); wall time from now on is not counted."""
        if self._paused_since is None:
            self._paused_since = self._clock()

    def resume(self, step: int) -> None:
        """Go on from `step`, due now."""
        if self._paused_since is None:
            return
        now = self._clock()
        self._paused_total += now - self._paused_since
        self._paused_since = None
        self._origin, self._origin_step = now, step

    @property
    def paused(self) -> bool:
        return self._paused_since is not None

    def wall_seconds(self) -> float:
        """Wall time since `start`, pauses excluded."""
        now = self._clock()
        paused = self._paused_total + (now - self._paused_since if self._paused_since else 0.0)
        return now - self._began - paused

    def realtime_factor(self, step: int) -> float:
        """Simulated over wall time since `start` (1.0 before any wall time has passed)."""
        wall = self.wall_seconds()
        return ((step - self._start_step) * self.dt) / wall if wall > 0 else 1.0
