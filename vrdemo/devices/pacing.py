"""Pacing the physics to the wall clock: step k is due `k * dt` seconds after the take's clock
started.

Before each step the loop waits until that step is due. A machine that cannot keep up makes
the loop late; the steps are still taken one by one, each of exactly `dt` of simulated time
(never skipped, never stretched). How the loop gets back on time (after Glenn Fiedler's "Fix
Your Timestep!", whose accumulator is clamped the same way):

- a lag of up to `max_lag` is made up for: the loop takes the steps it owes without waiting,
  but never more than `catch_up` times faster than real time (steps at least
  `dt / catch_up` of wall time apart), so that the world the person sees hurries for a
  moment instead of jumping;
- a lag beyond `max_lag` is given up: the steps are due from then on as if the take had
  started that much later, so a machine that is slow for long slows the simulated clock
  for as long as it is slow, instead of racing afterwards to make up for it. `lost_seconds`
  counts the wall time given up.

The achieved real-time factor (`realtime_factor`) is the simulated time stepped, from the
step the clock started at (`start`) to the take's last step (`finish`), over the wall time
between the two, pauses (a browser page that left, the time limit reached) not counted:
what happens after the last step (measuring the outcome, writing the episode) is not part
of the take. A take on time throughout has a factor of 1.0 exactly.

The clock and the sleep are parameters, so that tests pace with a fake clock.
"""

from __future__ import annotations

import time
from collections.abc import Callable

#: The lag that is still made up for (a stall of the machine, a slow stretch of physics);
#: beyond it the simulated clock slows for good. A second: the pancake world's first
#: seconds cost six times what its later ones do (its batter settling), and on a loaded
#: machine they ran behind by up to about that (bench/demonstrate.py); a quarter second
#: lost most of it.
MAX_LAG_S = 1.0
#: How much faster than real time the loop may run while it makes up a lag.
CATCH_UP = 2.0


class Pacer:
    def __init__(
        self,
        dt: float,
        clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
        max_lag: float = MAX_LAG_S,
        catch_up: float = CATCH_UP,
    ) -> None:
        self.dt = dt
        self._clock = clock
        self._sleep = sleep
        self._max_lag = max_lag
        self._min_gap = dt / catch_up
        self._origin = 0.0  # wall time at which `_origin_step` was due
        self._origin_step = 0
        self._last_start = float("-inf")  # when the last step was let go
        self._began = 0.0
        self._start_step = 0
        self._finished: tuple[float, int] | None = None  # (wall time, step) of the end
        self._paused_since: float | None = None
        self._paused_total = 0.0
        self.late_steps = 0  # steps that found the loop behind by more than max_lag
        self.lost_seconds = 0.0  # wall time given up (lags beyond max_lag)

    def start(self, step: int = 0) -> None:
        """The take's clock starts now, at `step`."""
        now = self._clock()
        self._origin, self._origin_step, self._began = now, step, now
        self._start_step = step
        self._last_start = float("-inf")
        self._finished = None
        self._paused_total = 0.0
        self._paused_since = None
        self.late_steps, self.lost_seconds = 0, 0.0

    def wait(self, step: int) -> None:
        """Return when `step` may start: when it is due, or, while the loop makes up a
        lag, `dt / catch_up` after the step before it."""
        if self._paused_since is not None:
            self.resume(step)
        now = self._clock()
        due = self._origin + (step - self._origin_step) * self.dt
        lag = now - due
        if lag > self._max_lag:  # give up what is beyond the bound: the clock slows
            given_up = lag - self._max_lag
            self._origin += given_up
            self.lost_seconds += given_up
            self.late_steps += 1
            due += given_up
        start = max(due, self._last_start + self._min_gap)
        if now < start:
            self._sleep(start - now)
        self._last_start = max(now, start)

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

    def finish(self, step: int) -> None:
        """The take's last step was `step - 1`: its time is the take's end (a second call
        keeps the first)."""
        if self._finished is None:
            self._finished = (self._clock(), step)

    def wall_seconds(self) -> float:
        """Wall time from `start` to `finish` (or now), pauses excluded."""
        now = self._finished[0] if self._finished else self._clock()
        paused = self._paused_total + (now - self._paused_since if self._paused_since else 0.0)
        return now - self._began - paused

    def realtime_factor(self, step: int) -> float:
        """Simulated over wall time from `start` to `finish` (or to now and `step`); 1.0
        before any wall time has passed."""
        if self._finished is not None:
            step = self._finished[1]
        wall = self.wall_seconds()
        return ((step - self._start_step) * self.dt) / wall if wall > 0 else 1.0
