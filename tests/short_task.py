"""Short real episodes for tests: a task's scenario cut after a few physics steps, recorded
through the recorder's own record_dataset (imported by the tests of several folders)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vrdemo.record import RecordSettings, record_dataset, task_scenario
from vrdemo.record.world_api import DemonstratorLike, WorldLike


@dataclass(frozen=True)
class ShortTask:
    """A task's scenario whose demonstrations stop after ``steps`` physics steps."""

    name: str
    steps: int

    def build(self, seed: int) -> tuple[WorldLike, DemonstratorLike]:
        world, demo = task_scenario(self.name).build(seed)
        demo.max_steps = self.steps  # type: ignore[misc]
        return world, demo

    def outcome(self, world: WorldLike) -> dict[str, Any]:
        return task_scenario(self.name).outcome(world)


def record_short(root: Path, task: str, steps: int, episodes: int, base_seed: int) -> Path:
    """Record episodes 0..episodes-1 of ``task``, each cut after ``steps``, into ``root``."""
    results = list(
        record_dataset(ShortTask(task, steps), root, episodes, base_seed, RecordSettings())
    )
    errors = [r.error for r in results if r.error]
    assert not errors, errors
    return root
