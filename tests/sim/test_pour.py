"""The pour assist lets the batter out of the bottle as a stream: nothing while the bottle
stands, a share growing with the tilt, at most flow_rate particles per second."""

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

from vrdemo.sim import World, WorldFileError, load_world_spec

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
BATTER = 60


@pytest.fixture
def world() -> Iterator[World]:
    spec = load_world_spec(WORLDS / "pancake.yaml").with_particle_counts(batter=BATTER)
    with World.build(spec, seed=2) as built:
        yield built


def _hold_tilted(world: World, tilt_deg: float, seconds: float) -> list[int]:
    """Hold the bottle turned about x by `tilt_deg` around its opening, high over the table;
    the number of particles still held back after each step."""
    bottle = world.models["batter_bottle"].body_id
    opening = np.asarray(world.spec.objects["batter_bottle"].opening or (0, 0, 0))
    point = np.array((0.3, -0.2, world.table_top + 0.35))
    orn = pb.getQuaternionFromEuler((math.radians(tilt_deg), 0, 0))
    at = point - np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3) @ opening
    held = []
    for _ in range(round(seconds / world.dt)):
        pb.resetBasePositionAndOrientation(bottle, at.tolist(), orn, physicsClientId=world.client)
        pb.resetBaseVelocity(bottle, (0, 0, 0), (0, 0, 0), physicsClientId=world.client)
        world.step()
        held.append(world.pours[0].held)
    return held


def test_the_batter_runs_out_as_a_stream_as_far_as_the_tilt_lets_it(world: World) -> None:
    spec = world.spec.assists.pour[0]
    assert _hold_tilted(world, 0.0, 0.3)[-1] == BATTER
    assert _hold_tilted(world, spec.start_tilt_deg - 5, 0.3)[-1] == BATTER
    # Half-way between the start and the full tilt: half of the batter, no more.
    half = (spec.start_tilt_deg + spec.full_tilt_deg) / 2
    held_at_half = _hold_tilted(world, half, 1.0)[-1]
    assert abs(held_at_half - BATTER / 2) <= 1
    held = _hold_tilted(world, spec.full_tilt_deg + 10, 1.0)
    assert held[-1] == 0
    per_step = -np.diff([held_at_half, *held])
    assert per_step.max() <= math.ceil(spec.flow_rate * world.dt)
    assert np.count_nonzero(per_step) > 5  # a stream over many steps
    world.step()
    positions = world.particle_positions("batter")
    assert not world.inside_container("batter", positions).any()
    bottle_z = world.model_pose("batter_bottle")[0][2]
    assert (positions[:, 2] < bottle_z).all()  # it fell out (the bottle is upside down)


def test_a_pour_needs_a_container_with_an_opening(tmp_path: Path) -> None:
    text = (WORLDS / "pancake.yaml").read_text()
    broken = tmp_path / "pancake.yaml"
    broken.write_text(text.replace("    opening: [0, -0.025, 0.182]\n", ""))
    with pytest.raises(WorldFileError, match=r"assists\.pour\.0\.group: .* has no opening"):
        load_world_spec(broken)
    broken.write_text(text.replace("start_tilt_deg: 80", "start_tilt_deg: 140"))
    with pytest.raises(WorldFileError, match=r"full_tilt_deg: must be above start_tilt_deg"):
        load_world_spec(broken)
