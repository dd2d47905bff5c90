"""Pizza physics: a careful demonstration covers the dough and tops it; a pour aimed at the
crust puts sauce off the dough."""

import pytest

from vrdemo.demonstrators import TASKS, make_demonstrator
from vrdemo.sim import World, load_world_spec
from vrdemo.sim.outcome import measure_outcome

CAREFUL = {
    "pour_height": 0.09,
    "aim_error": 0.0,
    "pour_radius": 0.04,
    "tilt_speed": 1.6,
    "tilt_max": 2.3,
    "pour_time": 2.0,
    "spread_passes": 3.0,
    "spread_reach": 0.7,
    "scoop_depth": 0.002,
    "scatter_error": 0.03,
    "scatter_tilt": 1.1,
}


def _episode(overrides: dict[str, float], seed: int) -> dict:  # type: ignore[type-arg]
    spec = load_world_spec(TASKS["pizza"].world_file)
    with World.build(spec, seed=seed) as world:
        demo = make_demonstrator("pizza", world, seed=seed, overrides=overrides)
        demo.run()
        return measure_outcome("pizza", world)


@pytest.mark.slow
def test_careful_pizza_succeeds_and_a_pour_at_the_crust_spills() -> None:
    careful = _episode(CAREFUL, seed=3)
    assert careful["success"], careful
    assert all(n > 0 for n in careful["toppings"].values())
    off_centre = _episode(CAREFUL | {"aim_error": 0.15, "aim_direction": 0.0}, seed=3)
    assert off_centre["sauce_off_dough"] > careful["sauce_off_dough"] + 10, off_centre
    assert not off_centre["success"]
