"""The grasp assist holds an object only while both fingers touch it."""

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

from vrdemo.demonstrators.motion import Mover, euler, rotate, vec
from vrdemo.sim import World, load_world_spec

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


@pytest.fixture
def world() -> Iterator[World]:
    spec = load_world_spec(WORLDS / "pancake.yaml").with_particle_counts(batter=4)
    with World.build(spec, seed=5) as built:
        yield built


def _run(world: World, motion: Iterator[None]) -> None:
    for _ in motion:
        world.step()


def _spatula_z(world: World) -> float:
    return world.model_pose("spatula")[0][2]


def test_closing_on_nothing_holds_nothing(world: World) -> None:
    move = Mover(world)
    _run(world, move.close(0.3))
    _run(world, move.wait(0.2))
    assert world.hand.holding is None


def test_holds_while_both_fingers_touch_and_lets_go_when_opened(world: World) -> None:
    move = Mover(world)
    _run(world, move.grasp_from_above("spatula"))
    assert world.hand.holding == "spatula"
    rest = _spatula_z(world)
    palm = move.palm()
    _run(world, move.move_palm((vec(np.asarray(palm[0]) + np.array((0, 0, 0.1))), palm[1]), 0.5))
    assert _spatula_z(world) > rest + 0.08
    assert world.hand.holding == "spatula"
    _run(world, move.open(0.3))
    _run(world, move.wait(0.5))
    assert world.hand.holding is None
    assert _spatula_z(world) < rest + 0.01


def test_one_finger_touching_is_not_a_grasp(world: World) -> None:
    move = Mover(world)
    pos, orn = world.model_pose("spatula")
    grasp = np.asarray(pos) + rotate(orn, world.spec.objects["spatula"].grasp or (0, 0, 0))
    x_axis = rotate(orn, (1, 0, 0))
    yaw = float(np.arctan2(x_axis[1], x_axis[0]))
    across = rotate(euler(0, 0, yaw), (0, 1, 0))
    # Shifted sideways: only one finger can reach the handle.
    palm_at = grasp + np.array((0, 0, 0.088)) + across * 0.03
    down = euler(0, 0, yaw)
    _run(world, move.move_palm((vec(palm_at + np.array((0, 0, 0.1))), down), 0.6))
    _run(world, move.move_palm((vec(palm_at), down), 0.3))
    # Closed far enough to count as closing (grip >= 0.5), not so far that the pushed handle
    # reaches the other finger.
    _run(world, move.move_palm(move.palm(), 0.4, grip=0.6))
    _run(world, move.wait(0.3))
    touching = [_touches(world, finger, "spatula") for finger in world.hand.finger_links]
    assert sorted(touching) == [False, True]
    assert world.hand.holding is None


def _touches(world: World, finger: int, name: str) -> bool:
    contacts = pb.getContactPoints(
        bodyA=world.hand.body_id, linkIndexA=finger, physicsClientId=world.client
    )
    return any(world.owner_of(c[2]) == name for c in contacts)
