"""The demonstrator registry: parameters from the seed, instructions, bad names."""

import json

import pytest

from vrdemo.demonstrators import TASKS, make_demonstrator
from vrdemo.demonstrators.base import draw_parameters
from vrdemo.sim import World, load_world_spec
from vrdemo.sim.outcome import measure_outcome


def test_tasks_name_their_world_and_instructions() -> None:
    assert set(TASKS) == {"pancake", "pizza"}
    assert TASKS["pancake"].instructions[0] == "make a pancake"
    assert "flip the pancake" in TASKS["pancake"].instructions
    assert "add cheese topping to the pizza" in TASKS["pizza"].instructions
    for task in TASKS.values():
        assert load_world_spec(task.world_file).name == task.name


def test_parameters_come_from_the_seed_within_their_ranges() -> None:
    ranges = TASKS["pancake"].parameter_ranges
    first = draw_parameters(ranges, seed=3)
    assert first == draw_parameters(ranges, seed=3)
    assert first != draw_parameters(ranges, seed=4)
    for name, (lo, hi) in ranges.items():
        assert lo <= first[name] <= hi
    assert draw_parameters(ranges, 3, {"drift_speed": 0.5})["drift_speed"] == 0.5


def test_unknown_names_are_refused() -> None:
    with pytest.raises(KeyError, match="unknown skill parameter 'drift'"):
        draw_parameters(TASKS["pancake"].parameter_ranges, 1, {"drift": 1.0})
    spec = load_world_spec(TASKS["pancake"].world_file).with_particle_counts(batter=3)
    with World.build(spec, seed=1) as world, pytest.raises(KeyError, match="unknown task"):
        make_demonstrator("omelette", world, seed=1)


def test_a_few_steps_and_a_json_outcome() -> None:
    spec = load_world_spec(TASKS["pizza"].world_file).with_particle_counts(
        sauce=6, cheese=4, champignon=4
    )
    with World.build(spec, seed=2) as world:
        demo = make_demonstrator("pizza", world, seed=2)
        assert demo.instruction == "make a pizza"
        for _ in range(30):
            assert demo.act()
            world.step()
        before = world.hand.target
        assert demo.act()
        assert world.hand.target != before  # the demonstrator moves the hand
        outcome = measure_outcome("pizza", world)
        json.dumps(outcome)
        assert outcome["success"] is False  # nothing poured yet
        assert demo.max_steps > world.step_index


def _pour_positions(seed: int) -> list[float]:
    spec = load_world_spec(TASKS["pancake"].world_file).with_particle_counts(batter=30)
    with World.build(spec, seed=seed) as world:
        demo = make_demonstrator("pancake", world, seed=seed)
        for _ in range(500):  # into the pour
            demo.act()
            world.step()
        return world.particle_positions("batter").ravel().tolist() + list(world.hand.target[0])


def test_same_seed_same_demonstration() -> None:
    assert _pour_positions(8) == _pour_positions(8)
