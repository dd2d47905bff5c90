"""Pancake physics: batter lands on the maker and sets; a careful demonstration succeeds and a
sloppy one fails, by the outcome measured from the physics."""

import numpy as np
import pytest

from vrdemo.demonstrators import TASKS, make_demonstrator
from vrdemo.sim import World, load_world_spec
from vrdemo.sim.outcome import measure_outcome

CAREFUL = {
    "pour_height": 0.1,
    "aim_error": 0.0,
    "drift_speed": 0.0,
    "tilt_speed": 1.8,
    "tilt_max": 2.5,
    "pour_hold": 1.4,
    "set_wait": 0.5,
    "approach_yaw": 0.0,
    "approach_pitch": 0.12,
    "approach_depth": 0.04,
    "flip_height": 0.15,
    "flip_offset": 0.0,
    "flip_speed": 8.5,
}
#: The same hand, but it pours 11 cm off the maker's centre and wanders 8 cm/s while pouring.
SLOPPY = CAREFUL | {
    "aim_error": 0.11,
    "aim_direction": 0.5,
    "drift_speed": 0.08,
    "drift_direction": 0.5,
}


def _spec(batter: int | None = None):  # type: ignore[no-untyped-def]
    spec = load_world_spec(TASKS["pancake"].world_file)
    return spec if batter is None else spec.with_particle_counts(batter=batter)


def test_batter_lands_on_the_maker_and_sets() -> None:
    with World.build(_spec(batter=40), seed=4) as world:
        demo = make_demonstrator("pancake", world, seed=4, overrides=CAREFUL)
        while demo.phase != "flip the pancake" and demo.act():
            world.step()
        positions = world.particle_positions("batter")
        poured = ~world.inside_container("batter", positions)
        on_maker = world.on_top_of("pancake_maker", positions, 0.06)
        assert poured.sum() >= 20
        assert on_maker[poured].mean() > 0.9
        assert world.pancake is not None and world.pancake.pancake_body is not None
        fused = world.particle_groups["batter"].fusion
        assert fused is not None and len(fused.members) >= 20
        # Every particle keeps its own pose: the fused ones lie apart, not on one point.
        assert np.ptp(positions[fused.members][:, 0]) > 0.02


def _episode(overrides: dict[str, float], seed: int, batter: int | None = None) -> dict:  # type: ignore[type-arg]
    with World.build(_spec(batter), seed=seed) as world:
        demo = make_demonstrator("pancake", world, seed=seed, overrides=overrides)
        demo.run()
        return measure_outcome("pancake", world)


@pytest.mark.slow
def test_careful_pancake_succeeds() -> None:
    outcome = _episode(CAREFUL, seed=4)
    assert outcome["success"], outcome
    assert outcome["turned_over"] and outcome["on_maker"]


@pytest.mark.slow
def test_sloppy_pour_spills_or_elongates() -> None:
    careful = _episode(CAREFUL, seed=4)
    sloppy = _episode(SLOPPY, seed=4)
    assert not sloppy["success"], sloppy
    spilled_more = sloppy["particles_spilled"] > careful["particles_spilled"] + 10
    longer = sloppy["roundness"] < careful["roundness"]
    assert spilled_more or longer


def test_careful_small_pancake_flips_and_sloppy_one_spills() -> None:
    careful = _episode(CAREFUL, seed=4, batter=100)
    assert careful["success"], careful
    sloppy = _episode(SLOPPY, seed=4, batter=100)
    assert not sloppy["success"], sloppy
