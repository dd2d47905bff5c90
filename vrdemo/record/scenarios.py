"""Scenarios: how to build a world and its demonstrator for one seed, and measure the outcome.

The recorder takes a scenario rather than importing the simulation directly, so that tests
record tiny scenes of their own through exactly the same code path.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

from vrdemo.record.world_api import DemonstratorLike, WorldLike


class Scenario(Protocol):
    @property
    def name(self) -> str: ...

    def build(self, seed: int) -> tuple[WorldLike, DemonstratorLike]: ...

    def outcome(self, world: WorldLike) -> dict[str, Any]: ...


class UnknownScenario(ValueError):
    pass


def task_names() -> list[str]:
    """The tasks of vrdemo.demonstrators (none if the simulation packages are absent)."""
    try:
        from vrdemo.demonstrators import TASKS
    except ImportError:
        return []
    return sorted(TASKS)


@dataclass(frozen=True)
class TaskScenario:
    """A task of vrdemo.demonstrators in its world of vrdemo.sim."""

    name: str

    def build(self, seed: int) -> tuple[WorldLike, DemonstratorLike]:
        from vrdemo.demonstrators import TASKS, make_demonstrator
        from vrdemo.sim import World, load_world_spec

        world = World.build(load_world_spec(TASKS[self.name].world_file), seed=seed, gui=False)
        return world, make_demonstrator(self.name, world, seed=seed)

    def outcome(self, world: WorldLike) -> dict[str, Any]:
        from vrdemo.sim import World
        from vrdemo.sim.outcome import measure_outcome

        if not isinstance(world, World):
            raise TypeError(f"{self.name}: the outcome is measured on a vrdemo.sim World")
        return dict(measure_outcome(self.name, world))


def task_scenario(name: str) -> TaskScenario:
    names = task_names()
    if name not in names:
        known = ", ".join(names) or "none (vrdemo.sim and vrdemo.demonstrators are missing)"
        raise UnknownScenario(f"unknown task {name!r}; the tasks are: {known}")
    return TaskScenario(name)
