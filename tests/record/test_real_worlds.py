"""The recorder on the real worlds of vrdemo.sim (slow: whole demonstrations)."""

from __future__ import annotations

import pytest

from vrdemo.dataset import vocabulary as vocab
from vrdemo.record import RecordSettings, TaskScenario, episode_seed, run_demonstration
from vrdemo.record import events as ev

pytestmark = pytest.mark.slow


def _events(task: str) -> list[ev.Event]:
    world, demo = TaskScenario(task).build(episode_seed(1, 0))
    try:
        return run_demonstration(world, demo, RecordSettings()).events
    finally:
        world.close()


def _has(events: list[ev.Event], cls: str, prop: str, name: str) -> bool:
    return any(e.cls == cls and name in e.objects(prop) for e in events)


def test_a_pancake_demonstration_grasps_pours_and_flips() -> None:
    events = _events("pancake")
    assert _has(events, vocab.GRASPING, vocab.OBJECT_ACTED_ON, "batter_bottle")
    assert _has(events, vocab.GRASPING, vocab.OBJECT_ACTED_ON, "spatula")
    assert _has(events, vocab.PARTICLE_TRANSLATION, vocab.OBJECT_ACTED_ON, "batter_bottle")
    assert _has(events, vocab.SUPPORTING, vocab.IS_SUPPORTING, "pancake_maker")


def test_a_pizza_demonstration_pours_sauce_and_scoops_toppings() -> None:
    events = _events("pizza")
    assert _has(events, vocab.GRASPING, vocab.OBJECT_ACTED_ON, "sauce_cup")
    assert _has(events, vocab.PARTICLE_TRANSLATION, vocab.OBJECT_ACTED_ON, "sauce_cup")
    assert _has(events, vocab.PARTICLE_TRANSLATION, vocab.OBJECT_ACTED_ON, "spoon")
    assert _has(events, vocab.TOUCHING, vocab.IN_CONTACT, "pizza_dough")
