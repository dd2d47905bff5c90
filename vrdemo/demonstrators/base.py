"""What every scripted demonstrator shares: the task description, parameter drawing and `act`."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vrdemo.sim import World


@dataclass(frozen=True)
class Task:
    """A task: its world file, its instructions (the first is the episode's, the others name
    its steps) and the default ranges its skill parameters are drawn from (uniformly)."""

    name: str
    world_file: Path
    instructions: tuple[str, ...]
    parameter_ranges: dict[str, tuple[float, float]]


def draw_parameters(
    ranges: dict[str, tuple[float, float]], seed: int, overrides: dict[str, float] | None = None
) -> dict[str, float]:
    """One value per parameter, uniform in its range, from the seed; `overrides` win."""
    # A stream of its own, so the draw does not depend on how the world used its seed.
    rng = np.random.default_rng([seed, 0x5EED])
    params = {name: float(rng.uniform(lo, hi)) for name, (lo, hi) in ranges.items()}
    for name, value in (overrides or {}).items():
        if name not in ranges:
            raise KeyError(f"unknown skill parameter {name!r}; known: {sorted(ranges)}")
        params[name] = float(value)
    return params


class Demonstrator:
    """Runs a script (a generator yielding once per step) in a world."""

    def __init__(
        self, task: Task, world: World, params: dict[str, float], max_seconds: float
    ) -> None:
        self.task = task
        self.world = world
        self.params = params
        self.instruction = task.instructions[0]
        self.max_steps = round(max_seconds / world.dt)
        self.phase = ""
        self._script = self.script()
        self._done = False

    def script(self) -> Iterator[None]:
        raise NotImplementedError

    def act(self) -> bool:
        """Set the hand target for the coming step; False once the demonstration is over."""
        if self._done:
            return False
        try:
            next(self._script)
        except StopIteration:
            self._done = True
            return False
        return True

    def run(self) -> None:
        """Act and step until the demonstration is over (or max_steps)."""
        while self.world.step_index < self.max_steps and self.act():
            self.world.step()
