"""Particle groups: batter, sauce and toppings as small spheres, one PyBullet body each.

Particles do not collide with each other (docs/architecture.md "Physics facts": contacts
among hundreds of spheres are what makes PyBullet slow): every particle sits in the collision
group `PARTICLE_GROUP`, a custom bit (not Bullet's static bit 2), and its mask leaves that bit
out. They collide with everything else. Particles (and objects, but not the hand) may sleep
when at rest, as Bullet lets bodies do: batter resting in a bottle on the table then costs
nothing; a touch wakes it. A group may be *fused* (the pancake): then its particles' bodies
are frozen and stop colliding, and their poses follow the fused body through their fixed
offsets in it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import chain, repeat

import numpy as np

from vrdemo.sim import portable
from vrdemo.sim.bullet import pb
from vrdemo.sim.scene import Pose
from vrdemo.sim.spec import Cavity, ParticleGroupSpec

PARTICLE_GROUP = 1 << 6
PARTICLE_MASK = -1 ^ PARTICLE_GROUP
#: Batter that has landed on the maker flows: it collides with other batter (see assists).
LANDED_GROUP = 1 << 7
LANDED_MASK = -1


@dataclass
class Fusion:
    """Particles `members` rigidly attached to `body_id` at `offsets` / `orientations` (local)."""

    body_id: int
    members: np.ndarray
    offsets: np.ndarray
    orientations: np.ndarray


@dataclass
class ParticleGroup:
    """Particle id i is `body_ids[i]`; `container` is the model holding them at the start."""

    name: str
    cls: str
    body_ids: list[int]
    radius: float
    container: str | None
    mass: float
    client: int = -1
    fusion: Fusion | None = None
    _free: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    _free_bodies: list[int] = field(default_factory=list)  # the free particles' bodies

    def __post_init__(self) -> None:
        self.set_free(np.arange(len(self.body_ids)))

    def set_free(self, particles: np.ndarray) -> None:
        """The particles that are their own bodies (not fused): ids, and their body ids as
        plain ints, so that reading their poses is one tight loop of PyBullet calls."""
        self._free = particles
        self._free_bodies = [int(self.body_ids[int(i)]) for i in particles]

    @property
    def count(self) -> int:
        return len(self.body_ids)

    def land(self, particle: int) -> None:
        """Let a particle collide with the other particles from now on (landed batter)."""
        pb.setCollisionFilterGroupMask(
            self.body_ids[particle], -1, LANDED_GROUP, LANDED_MASK, physicsClientId=self.client
        )

    def fuse(self, fusion: Fusion) -> None:
        """Freeze the members' bodies (static, colliding with nothing) and follow `fusion`."""
        for i in fusion.members:
            body = self.body_ids[int(i)]
            pb.setCollisionFilterGroupMask(body, -1, 0, 0, physicsClientId=self.client)
            pb.changeDynamics(body, -1, mass=0.0, physicsClientId=self.client)
        self.fusion = fusion
        self.set_free(np.setdiff1d(np.arange(self.count), fusion.members))

    def poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions (N, 3) and orientations (N, 4, xyzw) in particle id order."""
        rows = self.pose_rows()
        return np.ascontiguousarray(rows[:, :3]), np.ascontiguousarray(rows[:, 3:])

    def pose_rows(self) -> np.ndarray:
        """(N, 7): x y z qx qy qz qw of each particle in particle id order, as one array (what
        a recorder logs; `poses` splits it)."""
        if self.fusion is None:
            return self._free_rows()  # every particle is its own body, in id order
        rows = np.empty((self.count, 7))
        if self._free_bodies:
            rows[self._free] = self._free_rows()
        pos, orn = pb.getBasePositionAndOrientation(
            self.fusion.body_id, physicsClientId=self.client
        )
        rotation = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
        members = self.fusion.members
        rows[members, :3] = portable.rows_times(self.fusion.offsets, rotation.T) + np.asarray(pos)
        rows[members, 3:] = quaternion_products(np.asarray(orn), self.fusion.orientations)
        return rows

    def _free_rows(self) -> np.ndarray:
        """(F, 7) poses of the free particles' bodies. One PyBullet call per particle (there is
        no batched read across bodies), with the client id passed by position and the values
        streamed into one array: a keyword argument and a tuple per particle would cost about
        as much as the calls."""
        reads = map(pb.getBasePositionAndOrientation, self._free_bodies, repeat(self.client))
        values = chain.from_iterable(chain.from_iterable(reads))
        return np.fromiter(values, np.float64, 7 * len(self._free_bodies)).reshape(-1, 7)

    def velocities(self) -> np.ndarray:
        """Linear velocities (N, 3) of the free particles; fused ones report the fused body's."""
        velocities = np.zeros((self.count, 3))
        for i in self._free:
            velocities[i] = pb.getBaseVelocity(self.body_ids[i], physicsClientId=self.client)[0]
        if self.fusion is not None:
            velocities[self.fusion.members] = pb.getBaseVelocity(
                self.fusion.body_id, physicsClientId=self.client
            )[0]
        return velocities


def quaternion_products(q: np.ndarray, many: np.ndarray) -> np.ndarray:
    """q * many[i] for xyzw quaternions."""
    x1, y1, z1, w1 = q
    x2, y2, z2, w2 = many[:, 0], many[:, 1], many[:, 2], many[:, 3]
    return np.stack(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ],
        axis=1,
    )


def cavity_points(cavity: Cavity, count: int, radius: float) -> np.ndarray:
    """`count` start positions in the cavity (object frame), filled layer by layer from the
    bottom on a grid of one diameter (particles may overlap: they do not collide)."""
    spacing = 2 * radius
    sx, sy, _ = cavity.size
    nx = max(1, int((sx - spacing) // spacing) + 1)
    ny = max(1, int((sy - spacing) // spacing) + 1)
    per_layer = nx * ny
    ids = np.arange(count)
    layer, rest = np.divmod(ids, per_layer)
    iy, ix = np.divmod(rest, nx)
    x = (ix - (nx - 1) / 2) * spacing
    y = (iy - (ny - 1) / 2) * spacing
    z = -cavity.size[2] / 2 + radius + layer * spacing
    return np.stack([x, y, z], axis=1) + np.asarray(cavity.offset)


def spawn_group(
    client: int, name: str, spec: ParticleGroupSpec, points: np.ndarray
) -> ParticleGroup:
    """One sphere body per point (world frame), in the particle collision group."""
    shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=spec.radius, physicsClientId=client)
    visual = pb.createVisualShape(
        pb.GEOM_SPHERE, radius=spec.radius, rgbaColor=spec.color, physicsClientId=client
    )
    bodies = []
    for point in points:
        body = pb.createMultiBody(
            baseMass=spec.mass,
            baseCollisionShapeIndex=shape,
            baseVisualShapeIndex=visual,
            basePosition=point.tolist(),
            useMaximalCoordinates=True,
            physicsClientId=client,
        )
        pb.setCollisionFilterGroupMask(
            body, -1, PARTICLE_GROUP, PARTICLE_MASK, physicsClientId=client
        )
        pb.changeDynamics(
            body,
            -1,
            lateralFriction=spec.friction,
            rollingFriction=spec.rolling_friction,
            activationState=pb.ACTIVATION_STATE_ENABLE_SLEEPING,
            spinningFriction=spec.rolling_friction,
            physicsClientId=client,
        )
        bodies.append(body)
    return ParticleGroup(
        name=name,
        cls=spec.cls,
        body_ids=bodies,
        radius=spec.radius,
        container=spec.container,
        mass=spec.mass,
        client=client,
    )


def transform_points(points: np.ndarray, pose: Pose) -> np.ndarray:
    rotation = np.array(pb.getMatrixFromQuaternion(pose[1])).reshape(3, 3)
    return portable.rows_times(points, rotation.T) + np.asarray(pose[0])
