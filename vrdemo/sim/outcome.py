"""Outcome of an episode, measured from the final physics state only (never from the script).

Pancake: a particle is *spilled* when it lies neither over the pancake maker's top (up to
SURFACE_BAND above it) nor inside the bottle. The pancake is *turned over* when the set pancake
body's up axis (up when it set) now points down (z < -0.5), and *on the maker* when its centre
lies over the maker's top within SURFACE_BAND. Success: the batter set into a pancake, at most
SPILL_LIMIT (5%) of the batter spilled, turned over, on the maker. Roundness (reported, not part
of success) is the middle over the largest eigenvalue of the pancake particles' covariance.

Pizza: sauce is *on the dough* when it lies over the dough's top within SURFACE_BAND, *off* it
when it lies anywhere else outside the cup. Coverage is the fraction of the dough's top, cut
into COVERAGE_CELL squares (those wholly on the dough), with at least one sauce particle over
it. A topping counts when it lies on the pizza (over the dough's top). Success: at most
SAUCE_OFF_LIMIT (10%) of the poured sauce off the dough, coverage >= COVERAGE_MIN, and at least
one of each topping on the pizza.

Any other world declares its goals in its world file (`outcome:`, docs/worlds.md): an object
standing on another's top face (upright, let go of), or the share of a particle group over a
top face or inside a cavity, within bounds; `world_outcome` measures a world either way.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vrdemo.sim import portable
from vrdemo.sim.bullet import pb
from vrdemo.sim.spec import Cylinder, ObjectGoal, ParticleGoal, shape_parts
from vrdemo.sim.world import World

SURFACE_BAND = 0.06
SPILL_LIMIT = 0.05
SAUCE_OFF_LIMIT = 0.10
COVERAGE_MIN = 0.45
COVERAGE_CELL = 0.03


def roundness(points: np.ndarray) -> float:
    """Middle over largest eigenvalue of the points' covariance (1 for a disc)."""
    if len(points) < 3:
        return 0.0
    _, middle, largest = portable.symmetric_eigenvalues(portable.covariance(points))
    return middle / largest if largest > 0 else 0.0


def pancake_outcome(world: World) -> dict[str, Any]:
    group = world.particle_groups["batter"]
    positions = world.particle_positions("batter")
    on_maker = world.on_top_of("pancake_maker", positions, SURFACE_BAND)
    in_bottle = world.inside_container("batter", positions)
    spilled = int(np.count_nonzero(~on_maker & ~in_bottle))
    fusion = group.fusion
    turned_over = False
    pancake_on_maker = False
    pancake_particles = 0
    shape = 0.0
    if fusion is not None:
        centre, orientation = pb.getBasePositionAndOrientation(
            fusion.body_id, physicsClientId=world.client
        )
        up_z = pb.getMatrixFromQuaternion(orientation)[8]
        turned_over = up_z < -0.5
        centre_arr = np.asarray(centre)[None, :]
        pancake_on_maker = bool(world.on_top_of("pancake_maker", centre_arr, SURFACE_BAND)[0])
        pancake_particles = len(fusion.members)
        shape = roundness(positions[fusion.members])
    total = group.count
    success = (
        fusion is not None and spilled <= SPILL_LIMIT * total and turned_over and pancake_on_maker
    )
    return {
        "particles_total": total,
        "particles_spilled": spilled,
        "particles_in_bottle": int(np.count_nonzero(in_bottle)),
        "pancake_particles": pancake_particles,
        "roundness": round(shape, 4),
        "turned_over": bool(turned_over),
        "on_maker": pancake_on_maker,
        "success": bool(success),
    }


def _coverage(world: World, positions: np.ndarray) -> float:
    dough = shape_parts(world.spec.objects["pizza_dough"].shape)
    disc = next(iter(dough.values()))
    assert isinstance(disc, Cylinder)
    on = world.on_top_of("pizza_dough", positions, SURFACE_BAND)
    pos, orn = world.model_pose("pizza_dough")
    rotation = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
    local = portable.rows_times(positions[on] - np.asarray(pos), rotation) - np.asarray(disc.offset)
    n = int(2 * disc.radius // COVERAGE_CELL)
    edges = (np.arange(n + 1) - n / 2) * COVERAGE_CELL
    centres = (edges[:-1] + edges[1:]) / 2
    cx, cy = np.meshgrid(centres, centres, indexing="ij")
    corner_x, corner_y = np.abs(cx) + COVERAGE_CELL / 2, np.abs(cy) + COVERAGE_CELL / 2
    corner = np.sqrt(corner_x * corner_x + corner_y * corner_y)
    inside = corner <= disc.radius
    hits, _, _ = np.histogram2d(local[:, 0], local[:, 1], bins=[edges, edges])
    cells = int(np.count_nonzero(inside))
    return float(np.count_nonzero((hits > 0) & inside)) / max(1, cells)


def pizza_outcome(world: World) -> dict[str, Any]:
    sauce = world.particle_positions("sauce")
    on_dough = world.on_top_of("pizza_dough", sauce, SURFACE_BAND)
    in_cup = world.inside_container("sauce", sauce)
    off_dough = ~on_dough & ~in_cup
    poured = int(np.count_nonzero(~in_cup))
    toppings = {
        name: int(
            np.count_nonzero(
                world.on_top_of("pizza_dough", world.particle_positions(name), SURFACE_BAND)
            )
        )
        for name in world.particle_groups
        if name != "sauce"
    }
    coverage = _coverage(world, sauce)
    off = int(np.count_nonzero(off_dough))
    success = (
        poured > 0
        and off <= SAUCE_OFF_LIMIT * poured
        and coverage >= COVERAGE_MIN
        and all(n > 0 for n in toppings.values())
    )
    return {
        "sauce_total": len(sauce),
        "sauce_on_dough": int(np.count_nonzero(on_dough)),
        "sauce_off_dough": off,
        "sauce_in_cup": int(np.count_nonzero(in_cup)),
        "coverage": round(coverage, 4),
        "toppings": toppings,
        "success": bool(success),
    }


TASK_OUTCOMES = ("pancake", "pizza")


def measure_outcome(task: str, world: World) -> dict[str, Any]:
    """The task's outcome from the world's current (final) physics state; JSON-able."""
    if task == "pancake":
        return pancake_outcome(world)
    if task == "pizza":
        return pizza_outcome(world)
    raise KeyError(f"unknown task {task!r}; known: {list(TASK_OUTCOMES)}")


def _in_cavity(world: World, name: str, positions: np.ndarray, margin: float) -> np.ndarray:
    """Which positions lie in the object's cavity (plus `margin` around it)."""
    cavity = world.spec.objects[name].cavity
    assert cavity is not None  # checked by the spec
    pos, orn = world.model_pose(name)
    rotation = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
    local = (positions - np.asarray(pos)) @ rotation - np.asarray(cavity.offset)
    return np.all(np.abs(local) <= np.asarray(cavity.size) / 2 + margin, axis=1)


def _object_goal(world: World, goal: ObjectGoal) -> bool:
    position, orientation = world.model_pose(goal.object)
    centre = np.asarray(position)[None, :]
    on = bool(world.on_top_of(goal.on_top_of, centre, SURFACE_BAND)[0])
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, pb.getMatrixFromQuaternion(orientation)[8]))))
    upright = goal.upright_within_deg is None or tilt <= goal.upright_within_deg
    released = not goal.released or world.hand.holding != goal.object
    return on and upright and released


def _particle_share(world: World, goal: ParticleGoal) -> float:
    positions = world.particle_positions(goal.particles)
    if goal.on_top_of is not None:
        hits = world.on_top_of(goal.on_top_of, positions, SURFACE_BAND)
    else:
        assert goal.inside is not None
        radius = world.spec.particles[goal.particles].radius
        hits = _in_cavity(world, goal.inside, positions, radius)
    return float(np.count_nonzero(hits)) / max(1, len(positions))


def declared_outcome(world: World) -> dict[str, Any]:
    """The goals the world file declares (`outcome:`), each measured on the final state: an
    object goal is true or false, a particle goal the share of its group (rounded to 4
    places); success when every goal holds (a world that declares none never succeeds)."""
    outcome: dict[str, Any] = {}
    holds = []
    for name, goal in world.spec.outcome.items():
        if isinstance(goal, ObjectGoal):
            value: bool | float = _object_goal(world, goal)
            holds.append(bool(value))
        else:
            value = round(_particle_share(world, goal), 4)
            low = goal.at_least if goal.at_least is not None else 0.0
            high = goal.at_most if goal.at_most is not None else 1.0
            holds.append(low <= value <= high)
        outcome[name] = value
    outcome["success"] = bool(holds) and all(holds)
    return outcome


def world_outcome(world: World) -> dict[str, Any]:
    """The outcome of any world: its world file's declared goals, or, for the shipped tasks
    whose measures are code (the pancake's flip, the pizza's coverage), `measure_outcome`."""
    if world.spec.outcome:
        return declared_outcome(world)
    if world.spec.name in TASK_OUTCOMES:
        return measure_outcome(world.spec.name, world)
    return declared_outcome(world)
