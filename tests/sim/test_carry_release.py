"""Letting go of a tool that carries something: the carry is dropped first, so PyBullet's
removeConstraint never deletes a carry constraint along with the grasp (vrdemo/sim/assists.py
explains the flaw; it used to crash pizza episode seed 3987980942 when the spoon slipped out of
the hand while carrying cheese)."""

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

from vrdemo.demonstrators.motion import Mover
from vrdemo.sim import World, load_world_spec

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


@pytest.fixture
def world() -> Iterator[World]:
    spec = load_world_spec(WORLDS / "pizza.yaml").with_particle_counts(
        sauce=2, cheese=3, champignon=1
    )
    with World.build(spec, seed=4) as built:
        yield built


def _run(world: World, motion: Iterator[None]) -> None:
    for _ in motion:
        world.step()


def _lift_spoon_with_cheese(world: World) -> Mover:
    """Grasp the spoon, lift it, and drop the cheese onto its head until the assist carries it."""
    move = Mover(world)
    _run(world, move.grasp_from_above("spoon"))
    palm = move.palm()
    _run(world, move.move_palm(((palm[0][0], palm[0][1], palm[0][2] + 0.1), palm[1]), 0.5))
    head, _ = world.part_pose("spoon", "head")
    cheese = world.particle_groups["cheese"]
    for i, body in enumerate(cheese.body_ids):
        above = np.asarray(head) + np.array((0.01 * (i - 1), 0.0, 0.01))
        pb.resetBasePositionAndOrientation(body, above.tolist(), (0, 0, 0, 1), world.client)
    _run(world, move.wait(0.4))
    assert world.hand.holding == "spoon"
    assert world.spoon is not None and world.spoon.carried == cheese.count
    return move


def _constraint_ids(world: World) -> list[int]:
    count = pb.getNumConstraints(physicsClientId=world.client)
    return [pb.getConstraintUniqueId(i, physicsClientId=world.client) for i in range(count)]


def test_opening_the_hand_drops_the_carried_particles_first(world: World) -> None:
    move = _lift_spoon_with_cheese(world)
    _run(world, move.open(0.3))
    _run(world, move.wait(0.3))
    assert world.hand.holding is None
    assert world.spoon is not None and world.spoon.carried == 0
    assert len(_constraint_ids(world)) == 1  # only the hand's drive is left
    # Grasp and carry again: the constraint ids PyBullet hands out are reused safely.
    _lift_spoon_with_cheese(world)


def test_a_carry_left_behind_is_refused_instead_of_crashing(world: World) -> None:
    move = _lift_spoon_with_cheese(world)
    spoon = world.models["spoon"].body_id
    champignon = world.particle_groups["champignon"].body_ids[0]
    # A rigid-body constraint the assists do not know of, made after the grasp: removing the
    # grasp would make PyBullet delete it too.
    pb.createConstraint(
        spoon, -1, champignon, -1, pb.JOINT_FIXED, (0, 0, 0), (0, 0, 0.3), (0, 0, 0),
        physicsClientId=world.client,
    )  # fmt: skip
    with pytest.raises(RuntimeError, match="would make PyBullet delete constraint"):
        _run(world, move.open(0.3))


def test_the_episode_that_crashed_runs_to_its_end() -> None:
    """The whole pizza episode in a child process (a segfault would take pytest down)."""
    script = (
        "from vrdemo.demonstrators import TASKS, make_demonstrator\n"
        "from vrdemo.sim import World, load_world_spec\n"
        "spec = load_world_spec(TASKS['pizza'].world_file)\n"
        "with World.build(spec, seed=3987980942) as world:\n"
        "    demo = make_demonstrator('pizza', world, 3987980942)\n"
        "    demo.run()\n"
        "    print('steps', world.step_index)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "steps" in done.stdout
