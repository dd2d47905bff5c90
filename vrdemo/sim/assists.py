"""Assists: where a rigid-body engine cannot hold or carry by friction alone, a constraint does,
but only while a physics condition holds (docs/worlds.md "Assists"). Each assist runs after
every physics step (some check every few steps; the pour runs before it) and reads contacts
and poses only.

- GraspAssist: the hand holds an object (a fixed constraint palm→object) while the grip is
  closing (grip >= min_grip) and *both* finger links touch that object. It lets go when the
  grip opens below min_grip, or when either finger has not touched it for
  release_after_steps consecutive steps. While it holds, the fingers stay where they closed
  (squeezing a rigidly attached object would push them through it).
- FlowAssist: particles of a liquid (batter, sauce) that touch the surface they were poured on
  (the maker, the dough) collide with the other landed particles of their group from then on,
  so that what lands spreads like a liquid instead of piling up inside itself; particles in
  flight or still in their container do not (that is what keeps pouring cheap).
- PourAssist: a liquid leaves its (closed) container through the opening as a stream, not all
  at once (particles that do not collide with each other would otherwise all run out together):
  while the container tilts more than start_tilt_deg, a share of the particles growing with the
  tilt (all of them at full_tilt_deg) may leave, at most flow_rate per second. A particle let
  out is the one nearest the opening; it stops colliding with the container and starts at the
  opening with the opening's velocity. So a hand that drifts while pouring draws a long
  pancake, and one that tilts fast pours faster. It runs before the physics step (World.step):
  changing a collision filter drops the container's contact points until the next step.
- PancakeAssist, setting: batter particles that have settled on the surface (the pancake maker)
  set into one rigid pancake once the batter has come to rest: at least min_particles lie on
  the surface slower than settle_speed, and at most QUIET_FRACTION (2%) of the batter outside
  its container has moved faster than settle_speed, for settle_time. The pancake body's collision
  shape is the convex hull of the settled particles' spheres; each particle keeps its identity
  and its pose in the pancake. It happens once; batter that lands later stays loose.
- PancakeAssist, carrying: the pancake rides on the tool part (the spatula's blade) while the
  blade is under it: the blade touches the pancake from below (contact normal within
  carry_max_tilt_deg of straight up), the pancake's centre of mass lies over the blade's
  outline, and the blade's top face tilts less than carry_max_tilt_deg. It drops (constraint
  removed) as soon as the blade tilts past that angle or its top face no longer faces the
  pancake; a blade that misses the centre of mass never picks it up.
- SpoonAssist: particles of the listed groups resting on the spoon head's upper face (contact
  normal within release_tilt_deg of up) ride along with the head, at most max_particles at
  once, while the head tilts less than release_tilt_deg; tilting it further drops them all.

The tools carry (pancake on the blade, toppings on the spoon) only while the hand holds the
tool, and the grasp drops what its tool carries before it lets go. That order is not only
physics (a tool lying on the table needs no help to hold what rests on it): it keeps clear of
a flaw in PyBullet's removeConstraint (3.2.7, still in Bullet's PhysicsServerCommandProcessor).
Its handler looks the constraint's entry up in a hash map, removes it from the map, and then
reads the entry again to see whether it also holds a rigid-body constraint. btHashMap::remove
moves the map's last entry into the freed slot, so after removing a multibody constraint (the
grasp: the hand is a multibody) the handler finds the *last* entry there; if that is a
rigid-body constraint (a carry: tool and particles are rigid bodies), it takes it out of the
world and deletes it, but its id stays listed, and removing that id later frees it twice (a
segfault). Removing a rigid-body constraint is safe (the handler checks the multibody case
first). So no carry constraint may exist when a grasp constraint is removed; `GraspAssist`
checks that before it removes one (`_check_safe_to_remove`) and raises instead of crashing.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from vrdemo.sim.bullet import pb
from vrdemo.sim.particles import Fusion, ParticleGroup
from vrdemo.sim.spec import (
    Box,
    FlowAssistSpec,
    GraspAssistSpec,
    PancakeAssistSpec,
    PourAssistSpec,
    SpoonAssistSpec,
    shape_parts,
)

#: Fraction of the batter outside its container that may still move when it counts as at rest.
QUIET_FRACTION = 0.02

if TYPE_CHECKING:
    from vrdemo.sim.world import World


def _up_tilt(orientation: tuple[float, ...]) -> float:
    """Angle (radians) between a frame's z axis and the world's up."""
    z_axis_z = pb.getMatrixFromQuaternion(orientation)[8]
    return math.acos(max(-1.0, min(1.0, z_axis_z)))


def _link_pose(client: int, body: int, link: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    if link == -1:
        return pb.getBasePositionAndOrientation(body, physicsClientId=client)
    state = pb.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=client)
    return state[4], state[5]


def _within(
    point: tuple[float, ...],
    frame_pos: tuple[float, ...],
    frame_orn: tuple[float, ...],
    half: np.ndarray,
    margin: float = 0.003,
) -> bool:
    """Does a world point lie in the box of half extents `half` at the frame (plus margin)?"""
    inv_pos, inv_orn = pb.invertTransform(frame_pos, frame_orn)
    local, _ = pb.multiplyTransforms(inv_pos, inv_orn, point, (0, 0, 0, 1))
    return bool(np.all(np.abs(local) <= half + margin))


def _fix(client: int, parent: int, parent_link: int, child: int, child_link: int = -1) -> int:
    """A fixed constraint keeping child where it is now relative to parent's link."""
    p_pos, p_orn = _link_pose(client, parent, parent_link)
    c_pos, c_orn = _link_pose(client, child, child_link)
    inv_pos, inv_orn = pb.invertTransform(p_pos, p_orn)
    rel_pos, rel_orn = pb.multiplyTransforms(inv_pos, inv_orn, c_pos, c_orn)
    constraint = pb.createConstraint(
        parent,
        parent_link,
        child,
        child_link,
        pb.JOINT_FIXED,
        (0.0, 0.0, 0.0),
        rel_pos,
        (0.0, 0.0, 0.0),
        parentFrameOrientation=rel_orn,
        physicsClientId=client,
    )
    pb.changeConstraint(constraint, maxForce=1000.0, physicsClientId=client)
    return constraint


def _check_safe_to_remove(client: int, hand: int, constraint: int) -> None:
    """Refuse to remove a multibody constraint (parent: the hand) while the last constraint in
    PyBullet's map is another one between rigid bodies: PyBullet would delete that one too and
    crash when it is removed later (see module doc)."""
    count = pb.getNumConstraints(physicsClientId=client)
    last = pb.getConstraintUniqueId(count - 1, physicsClientId=client)
    if last != constraint and pb.getConstraintInfo(last, physicsClientId=client)[0] != hand:
        raise RuntimeError(
            f"removing constraint {constraint} would make PyBullet delete constraint {last} "
            "as well (a carry constraint still exists while the grasp lets go)"
        )


class GraspAssist:
    """Holds the object that both fingers touch while the grip is closed (see module doc)."""

    def __init__(self, world: World, spec: GraspAssistSpec) -> None:
        self._world = world
        self._spec = spec
        self._constraint: int | None = None
        self._held_body = -1
        self._missed = 0
        self._before_release: list[Callable[[], None]] = []

    def before_release(self, drop: Callable[[], None]) -> None:
        """Call `drop` before letting go (a tool assist drops what its tool carries)."""
        self._before_release.append(drop)

    def _touched(self, finger: int) -> set[int]:
        world = self._world
        contacts = pb.getContactPoints(
            bodyA=world.hand.body_id, linkIndexA=finger, physicsClientId=world.client
        )
        return {c[2] for c in contacts if world.is_graspable(c[2])}

    def update(self, step: int) -> None:
        hand = self._world.hand
        closing = hand.grip >= self._spec.min_grip
        left, right = (self._touched(f) for f in hand.finger_links)
        if self._constraint is None:
            both = sorted(left & right)
            if closing and both:
                self._attach(both[0])
            return
        if self._held_body in left and self._held_body in right:
            self._missed = 0
        else:
            self._missed += 1
        if not closing or self._missed >= self._spec.release_after_steps:
            self._release()

    def _attach(self, body: int) -> None:
        world = self._world
        self._constraint = _fix(world.client, world.hand.body_id, -1, body)
        self._held_body = body
        self._missed = 0
        world.hand.holding = world.owner_of(body)
        world.hand.clamp_fingers(True)

    def _release(self) -> None:
        assert self._constraint is not None
        world = self._world
        for drop in self._before_release:
            drop()
        _check_safe_to_remove(world.client, world.hand.body_id, self._constraint)
        pb.removeConstraint(self._constraint, physicsClientId=world.client)
        self._constraint = None
        self._held_body = -1
        self._world.hand.holding = None
        self._world.hand.clamp_fingers(False)


class FlowAssist:
    """Particles touching the surface collide with each other from then on (see module doc)."""

    def __init__(self, world: World, spec: FlowAssistSpec) -> None:
        self._world = world
        self._spec = spec
        self._group = world.particle_groups[spec.group]
        self._surface = world.models[spec.surface].body_id
        self._index = {body: i for i, body in enumerate(self._group.body_ids)}
        self._landed: set[int] = set()

    def update(self, step: int) -> None:
        if step % self._spec.check_every_steps:
            return
        contacts = pb.getContactPoints(bodyA=self._surface, physicsClientId=self._world.client)
        for contact in contacts:
            index = self._index.get(contact[2])
            if index is not None and index not in self._landed:
                self._landed.add(index)
                self._group.land(index)


class PourAssist:
    """Meters particles out of their container through its opening (see module doc)."""

    def __init__(self, world: World, spec: PourAssistSpec) -> None:
        self._world = world
        self._spec = spec
        self._group = world.particle_groups[spec.group]
        container = self._group.container
        assert container is not None  # checked by the spec
        self._container = world.models[container]
        opening = world.spec.objects[container].opening
        assert opening is not None  # checked by the spec
        self._opening = opening
        self._held = list(range(self._group.count))
        self._budget = 0.0

    def _allowed_out(self, orientation: tuple[float, ...]) -> int:
        """How many particles the container's tilt lets run out in all."""
        spec = self._spec
        tilt = math.degrees(_up_tilt(orientation))
        share = (tilt - spec.start_tilt_deg) / (spec.full_tilt_deg - spec.start_tilt_deg)
        return math.floor(self._group.count * min(1.0, max(0.0, share)))

    def update(self, step: int) -> None:
        if not self._held:
            return
        pos, orn = self._world.model_pose(self._container.name)
        due = self._allowed_out(orn) - (self._group.count - len(self._held))
        if due <= 0:
            self._budget = 0.0
            return
        self._budget = min(self._budget + self._spec.flow_rate * self._world.dt, float(due))
        if self._budget >= 1.0:
            release = int(self._budget)
            self._budget -= release
            opening = pb.multiplyTransforms(pos, orn, self._opening, (0, 0, 0, 1))[0]
            self._release_nearest(release, opening)

    def _release_nearest(self, count: int, opening: tuple[float, ...]) -> None:
        """Let the `count` held particles nearest the opening out: each stops colliding with
        the container and leaves from the opening with the opening's velocity."""
        client, container = self._world.client, self._container.body_id
        positions, _ = self._group.poses()
        held = np.asarray(self._held)
        nearest = np.argsort(np.linalg.norm(positions[held] - opening, axis=1), kind="stable")
        chosen = held[nearest[:count]]
        linear, angular = pb.getBaseVelocity(container, physicsClientId=client)
        centre, _ = pb.getBasePositionAndOrientation(container, physicsClientId=client)
        # The opening's own velocity (the wrist turns the bottle about it: it barely moves).
        velocity = np.asarray(linear) + np.cross(angular, np.subtract(opening, centre))
        for particle in chosen:
            body = self._group.body_ids[int(particle)]
            pb.setCollisionFilterPair(body, container, -1, -1, 0, physicsClientId=client)
            pb.resetBasePositionAndOrientation(body, opening, (0, 0, 0, 1), physicsClientId=client)
            pb.resetBaseVelocity(body, velocity.tolist(), (0, 0, 0), physicsClientId=client)
        released = set(chosen.tolist())
        self._held = [i for i in self._held if i not in released]

    @property
    def held(self) -> int:
        """Particles still held back in the container."""
        return len(self._held)


class PancakeAssist:
    """Sets settled batter into one pancake and lets it ride on the blade (see module doc)."""

    def __init__(self, world: World, spec: PancakeAssistSpec) -> None:
        self._world = world
        self._spec = spec
        self._group: ParticleGroup = world.particle_groups[spec.group]
        self._surface = world.models[spec.surface]
        self._tool = world.models[spec.tool]
        blade = shape_parts(world.spec.objects[spec.tool].shape)[spec.tool_part]
        if not isinstance(blade, Box):
            raise ValueError(f"assists.pancake.tool_part: {spec.tool_part!r} must be a box")
        self._blade_half = np.asarray(blade.size) / 2
        self._quiet_since: float | None = None
        self._carry: int | None = None
        self.pancake_body: int | None = None

    def update(self, step: int) -> None:
        if self.pancake_body is None:
            if step % self._spec.check_every_steps == 0:
                self._try_to_set()
            return
        self._update_carry()

    # -- setting ---------------------------------------------------------------------------

    def _try_to_set(self) -> None:
        world = self._world
        positions, _ = self._group.poses()
        speeds = np.linalg.norm(self._group.velocities(), axis=1)
        outside = ~world.inside_container(self._group.name, positions)
        on_surface = world.on_top_of(self._spec.surface, positions, self._group.radius * 8)
        slow = speeds < self._spec.settle_speed
        # A pile of spheres always jitters a little: "at rest" allows 2% of stragglers.
        restless = np.count_nonzero(outside & ~slow) > QUIET_FRACTION * np.count_nonzero(outside)
        settled = on_surface & outside & (speeds < 4 * self._spec.settle_speed)
        if restless or np.count_nonzero(on_surface & outside & slow) < self._spec.min_particles:
            self._quiet_since = None
            return
        if self._quiet_since is None:
            self._quiet_since = world.time
        if world.time - self._quiet_since >= self._spec.settle_time:
            self._set(np.flatnonzero(settled))

    def _set(self, members: np.ndarray) -> None:
        world, group = self._world, self._group
        positions, orientations = group.poses()
        centres = positions[members]
        centroid = centres.mean(axis=0)
        local = centres - centroid
        r = group.radius
        # Hull of the spheres: each centre pushed out by the radius along the six axes.
        offsets = np.array([[r, 0, 0], [-r, 0, 0], [0, r, 0], [0, -r, 0], [0, 0, r], [0, 0, -r]])
        hull = (local[:, None, :] + offsets[None, :, :]).reshape(-1, 3)
        shape = pb.createCollisionShape(
            pb.GEOM_MESH, vertices=hull.tolist(), physicsClientId=world.client
        )
        body = pb.createMultiBody(
            baseMass=group.mass * len(members),
            baseCollisionShapeIndex=shape,
            basePosition=centroid.tolist(),
            useMaximalCoordinates=True,
            physicsClientId=world.client,
        )
        spec = world.spec.particles[group.name]
        pb.changeDynamics(
            body,
            -1,
            lateralFriction=spec.friction,
            rollingFriction=spec.rolling_friction,
            activationState=pb.ACTIVATION_STATE_ENABLE_SLEEPING,
            physicsClientId=world.client,
        )
        group.fuse(Fusion(body, members, local, orientations[members]))
        world.register_body(body, group.name)
        self.pancake_body = body

    # -- carrying --------------------------------------------------------------------------

    def _blade_supports(self) -> bool:
        """Is the blade under the pancake: touching it from below, under its centre of mass,
        and tilted less than the carry limit?"""
        client = self._world.client
        assert self.pancake_body is not None
        blade_pos, blade_orn = self._world.part_pose(self._spec.tool, self._spec.tool_part)
        limit = math.radians(self._spec.carry_max_tilt_deg)
        if _up_tilt(blade_orn) > limit:
            return False
        pancake_pos, _ = pb.getBasePositionAndOrientation(self.pancake_body, physicsClientId=client)
        inv_pos, inv_orn = pb.invertTransform(blade_pos, blade_orn)
        local, _ = pb.multiplyTransforms(inv_pos, inv_orn, pancake_pos, (0, 0, 0, 1))
        if abs(local[0]) > self._blade_half[0] or abs(local[1]) > self._blade_half[1]:
            return False
        if local[2] <= self._blade_half[2]:
            return False
        if self._carry is not None:
            return True
        contacts = pb.getContactPoints(
            bodyA=self.pancake_body, bodyB=self._tool.body_id, physicsClientId=client
        )
        # contactNormalOnB points from the spatula towards the pancake: up when it is under.
        return any(
            c[7][2] >= math.cos(limit) and _within(c[6], blade_pos, blade_orn, self._blade_half)
            for c in contacts
        )

    def _update_carry(self) -> None:
        assert self.pancake_body is not None
        held = self._world.hand.holding == self._tool.name
        supports = held and self._blade_supports()
        if supports and self._carry is None:
            self._carry = _fix(self._world.client, self._tool.body_id, -1, self.pancake_body)
        elif not supports:
            self.drop()

    def drop(self) -> None:
        """Let the pancake go (the blade no longer holds it up, or the hand lets go)."""
        if self._carry is not None:
            pb.removeConstraint(self._carry, physicsClientId=self._world.client)
            self._carry = None

    @property
    def carrying(self) -> bool:
        return self._carry is not None


class SpoonAssist:
    """Carries particles resting on the spoon head's upper face (see module doc)."""

    def __init__(self, world: World, spec: SpoonAssistSpec) -> None:
        self._world = world
        self._spec = spec
        self._tool = world.models[spec.tool]
        head = shape_parts(world.spec.objects[spec.tool].shape)[spec.tool_part]
        if not isinstance(head, Box):
            raise ValueError(f"assists.spoon.tool_part: {spec.tool_part!r} must be a box")
        self._head_half = np.asarray(head.size) / 2
        self._groups = {
            body: name for name in spec.groups for body in world.particle_groups[name].body_ids
        }
        self._carried: dict[int, int] = {}

    def update(self, step: int) -> None:
        if step % self._spec.check_every_steps:
            return
        client = self._world.client
        head_pos, head_orn = self._world.part_pose(self._spec.tool, self._spec.tool_part)
        limit = math.radians(self._spec.release_tilt_deg)
        if self._world.hand.holding != self._tool.name or _up_tilt(head_orn) > limit:
            self.drop()
            return
        contacts = pb.getContactPoints(bodyA=self._tool.body_id, physicsClientId=client)
        for contact in contacts:
            particle = contact[2]
            if particle not in self._groups or particle in self._carried:
                continue
            if len(self._carried) >= self._spec.max_particles:
                break
            # contactNormalOnB points from the particle towards the head: down when it rests on top.
            on_head = _within(contact[5], head_pos, head_orn, self._head_half)
            if on_head and -contact[7][2] >= math.cos(limit):
                self._carried[particle] = _fix(client, self._tool.body_id, -1, particle)

    def drop(self) -> None:
        """Let every carried particle go (the head tilts too far, or the hand lets go)."""
        for constraint in self._carried.values():
            pb.removeConstraint(constraint, physicsClientId=self._world.client)
        self._carried.clear()

    @property
    def carried(self) -> int:
        return len(self._carried)
