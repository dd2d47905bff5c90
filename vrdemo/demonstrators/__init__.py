"""Scripted demonstrators, one module per task, and their registry.

`make_demonstrator(task, world, seed)` draws the skill parameters from the seed over the task's
default ranges (`TASKS[task].parameter_ranges`); `overrides` fixes some of them.
"""

from __future__ import annotations

from collections.abc import Callable

from vrdemo.demonstrators.base import Demonstrator, Task
from vrdemo.demonstrators.pancake import TASK as PANCAKE
from vrdemo.demonstrators.pancake import PancakeDemonstrator
from vrdemo.demonstrators.pizza import TASK as PIZZA
from vrdemo.demonstrators.pizza import PizzaDemonstrator
from vrdemo.sim import World

TASKS: dict[str, Task] = {PANCAKE.name: PANCAKE, PIZZA.name: PIZZA}

_MAKERS: dict[str, Callable[[World, int, dict[str, float] | None], Demonstrator]] = {
    "pancake": PancakeDemonstrator,
    "pizza": PizzaDemonstrator,
}


def make_demonstrator(
    task: str, world: World, seed: int, overrides: dict[str, float] | None = None
) -> Demonstrator:
    """The task's demonstrator in `world`, with skill parameters drawn from `seed`."""
    if task not in _MAKERS:
        raise KeyError(f"unknown task {task!r}; known: {sorted(_MAKERS)}")
    return _MAKERS[task](world, seed, overrides)


__all__ = ["TASKS", "Demonstrator", "Task", "make_demonstrator"]
