"""Helpers of the devices tests: tiny worlds and a scripted fake device."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from vrdemo.devices.base import Control, Status, Take
from vrdemo.sim import WorldSpec, load_world_spec

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
RULES = Path(__file__).resolve().parents[2] / "rules"
TINY = {"pancake": {"batter": 20}, "pizza": {"sauce": 12, "cheese": 4, "champignon": 4}}


def world_spec(name: str) -> WorldSpec:
    """A shipped world with few particles (tests stay fast)."""
    spec = load_world_spec(WORLDS / f"{name}.yaml")
    return spec.with_particle_counts(**TINY.get(name, {}))


class FakeDevice:
    """A device that answers each read with the next of `script(step)`'s controls."""

    name = "fake"

    def __init__(self, script: Callable[[int], Control]) -> None:
        self.script = script
        self.take: Take | None = None
        self.reads = 0
        self.shown: list[Status] = []
        self.ends: list[str] = []

    def begin(self, take: Take) -> None:
        self.take = take

    def read(self) -> Control:
        assert self.take is not None
        self.reads += 1
        return self.script(self.take.world.step_index)

    def show(self, status: Status) -> None:
        self.shown.append(status)

    def end(self, outcome: str) -> None:
        self.ends.append(outcome)

    def close(self) -> None:
        pass
