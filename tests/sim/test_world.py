"""World building and stepping: contract names, determinism, closing."""

from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

from vrdemo.sim import World, load_world_spec
from vrdemo.sim.world import PLACEMENT_CLEARANCE

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


@pytest.fixture(scope="module")
def tiny_pancake_spec():  # type: ignore[no-untyped-def]
    return load_world_spec(WORLDS / "pancake.yaml").with_particle_counts(batter=12)


def test_contract_names(tiny_pancake_spec) -> None:  # type: ignore[no-untyped-def]
    with World.build(tiny_pancake_spec, seed=3) as world:
        assert {"hand", "pancake_maker", "batter_bottle", "spatula"} <= set(world.models)
        assert world.models["spatula"].cls == "knowrob:Spatula"
        assert world.models["hand"].links["base"] == -1
        group = world.particle_groups["batter"]
        assert group.cls == "knowrob:LiquidTangibleThing"
        assert group.container == "batter_bottle"
        assert world.owner_of(group.body_ids[5]) == "batter"
        assert world.owner_of(world.models["spatula"].body_id) == "spatula"
        world.step()
        assert world.step_index == 1
        assert world.time == pytest.approx(world.dt)
        assert world.particle_positions("batter").shape == (12, 3)
        assert world.particle_orientations("batter").shape == (12, 4)
        # batter starts inside the bottle
        assert world.inside_container("batter", world.particle_positions("batter")).all()


def _run(spec, seed: int, steps: int) -> np.ndarray:  # type: ignore[no-untyped-def]
    with World.build(spec, seed=seed) as world:
        pos, _ = world.model_pose("batter_bottle")
        world.hand.set_target((pos[0], pos[1], pos[2] + 0.4), (0, 0, 0, 1), 0.0)
        for _ in range(steps):
            world.step()
        models = [world.model_pose(name)[0] for name in sorted(world.models)]
        return np.concatenate([np.ravel(models), world.particle_positions("batter").ravel()])


def test_same_seed_same_states_other_seed_other_arrangement(tiny_pancake_spec) -> None:  # type: ignore[no-untyped-def]
    first = _run(tiny_pancake_spec, seed=11, steps=60)
    again = _run(tiny_pancake_spec, seed=11, steps=60)
    other = _run(tiny_pancake_spec, seed=12, steps=60)
    assert np.array_equal(first, again)
    assert not np.allclose(first, other)


def test_close_disconnects(tiny_pancake_spec) -> None:  # type: ignore[no-untyped-def]
    world = World.build(tiny_pancake_spec, seed=1)
    client = world.client
    world.close()
    world.close()
    assert not pb.isConnected(physicsClientId=client)


def _with_spatula_placement(spec, x, y):  # type: ignore[no-untyped-def]
    spatula = spec.objects["spatula"]
    placement = spatula.placement.model_copy(update={"x": x, "y": y})
    objects = spec.objects | {"spatula": spatula.model_copy(update={"placement": placement})}
    return spec.model_copy(update={"objects": objects})


def _first_spatula_x(seed: int, x: tuple[float, float]) -> float:
    """The spatula's first x draw: maker and bottle each draw x, y, yaw before it."""
    rng = np.random.default_rng(seed)
    rng.uniform(size=6)
    return float(rng.uniform(*x))


def test_objects_are_placed_clear_of_each_other(tiny_pancake_spec) -> None:  # type: ignore[no-untyped-def]
    # A spatula range that reaches over the maker: many first draws overlap it.
    x_range = (-0.2, 0.05)
    spec = _with_spatula_placement(tiny_pancake_spec, x_range, (-0.1, 0.25))
    redrawn = 0
    for seed in range(8):
        with World.build(spec, seed=seed) as world:
            spatula, maker = (world.models[n].body_id for n in ("spatula", "pancake_maker"))
            gap = pb.getClosestPoints(spatula, maker, 0.05, physicsClientId=world.client)
            assert min((p[8] for p in gap), default=0.05) >= PLACEMENT_CLEARANCE - 1e-6
            x = world.model_pose("spatula")[0][0]
            assert x_range[0] <= x <= x_range[1]
            redrawn += x != pytest.approx(_first_spatula_x(seed, x_range), abs=1e-9)
    assert 0 < redrawn < 8


def test_a_placement_with_no_room_names_the_object(tiny_pancake_spec) -> None:  # type: ignore[no-untyped-def]
    maker = tiny_pancake_spec.objects["pancake_maker"].placement
    spec = _with_spatula_placement(tiny_pancake_spec, maker.x, maker.y)
    with pytest.raises(ValueError, match=r"objects\.spatula\.placement: no spot"):
        World.build(spec, seed=0)
