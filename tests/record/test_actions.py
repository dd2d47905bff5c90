"""The logged action on a real world: the vrdemo.sim Hand's target once the demonstrator acted."""

from __future__ import annotations

import numpy as np

from vrdemo.dataset.tables import ACTION_COLUMNS
from vrdemo.record import RecordSettings, TaskScenario, episode_seed, run_demonstration

STEPS = 181  # the pancake demonstration's first 1.5 s: the hand moves towards the bottle


def test_the_action_of_a_logged_step_is_the_target_commanded_on_it() -> None:
    world, demo = TaskScenario("pancake").build(episode_seed(1, 0))
    demo.max_steps = STEPS  # type: ignore[misc]
    commanded: dict[int, tuple[float, ...]] = {}
    act = demo.act

    def spied_act() -> bool:
        going = act()
        position, orientation, grip = world.hand.target  # type: ignore[attr-defined]
        commanded[world.step_index] = (*position, *orientation, grip)
        return going

    demo.act = spied_act  # type: ignore[method-assign]
    try:
        recording = run_demonstration(world, demo, RecordSettings())
        every = recording.log_every
        table = recording.actions.table()
    finally:
        world.close()
    steps = table.column("step").to_pylist()
    assert steps == [*range(0, STEPS, every), STEPS]  # the final step is off the grid
    values = np.column_stack([table.column(c).to_numpy() for c in ACTION_COLUMNS])
    # No act at the final step (max_steps reached): the target commanded one step before.
    expected = [commanded[step] if step in commanded else commanded[step - 1] for step in steps]
    np.testing.assert_array_equal(values, np.array(expected, dtype=np.float32))
    assert len({tuple(row) for row in values[:, :3]}) > len(steps) // 2  # the hand is driven
