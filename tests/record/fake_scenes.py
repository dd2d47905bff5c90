"""Tiny PyBullet scenes that keep the sim-record contract, with physics the tests control.

Each scene has a static table, a hand (a static body with two finger links), and whatever
the scene is about. A scripted demonstrator moves kinematic bodies (mass 0, reset every
step) so that the tests know when contacts begin and end:

- "pour": a cup (open box) holding particles above the table turns over at 0.5 s;
- "spoon": particles rest on a spoon (a flat plate, a knowrob:Spoon) that tilts at 0.5 s;
- "grasp": the fingers close on a block on the table at 0.5 s and leave at 1.5 s;
- "flicker": like grasp, but the fingers open for 2 of every 6 samples in between.
"""

from __future__ import annotations

import math
import os
import signal
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet as p

from vrdemo.sim.surface import TopFace

DT = 1.0 / 240.0
BULLET_CONTACT_BREAKING = 0.02  # Bullet's default
TABLE_TOP = 0.0


@dataclass
class FakeModel:
    name: str
    body_id: int
    cls: str
    links: dict[str, int]
    fixed: bool = False


@dataclass
class FakeGroup:
    name: str
    cls: str
    body_ids: list[int]
    radius: float
    container: str | None
    client: int = 0

    def poses(self) -> tuple[np.ndarray, np.ndarray]:
        read = [p.getBasePositionAndOrientation(b, self.client) for b in self.body_ids]
        return np.array([r[0] for r in read]), np.array([r[1] for r in read])

    def pose_rows(self) -> np.ndarray:
        return np.hstack(self.poses())


@dataclass
class FakeHand:
    body_id: int
    model: str = "hand"
    finger_links: tuple[int, int] = (0, 1)
    holding: str | None = None
    target: tuple[Any, Any, float] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), 0.0)

    def set_target(self, position: Any, orientation_xyzw: Any, grip: float) -> None:
        self.target = (position, orientation_xyzw, grip)


@dataclass
class FakeWorld:
    client: int
    hand: FakeHand
    dt: float = DT
    step_index: int = 0
    models: dict[str, FakeModel] = field(default_factory=dict)
    particle_groups: dict[str, FakeGroup] = field(default_factory=dict)

    @property
    def time(self) -> float:
        return self.step_index * self.dt

    def step(self) -> None:
        p.stepSimulation(physicsClientId=self.client)
        self.step_index += 1

    def owner_of(self, body_id: int) -> str:
        for name, m in self.models.items():
            if m.body_id == body_id:
                return name
        for name, g in self.particle_groups.items():
            if body_id in g.body_ids:
                return name
        raise KeyError(body_id)

    def particle_positions(self, group: str) -> np.ndarray:
        return self.particle_groups[group].poses()[0]

    def particle_orientations(self, group: str) -> np.ndarray:
        return self.particle_groups[group].poses()[1]

    def top_faces(self) -> dict[str, TopFace]:
        # Fake objects are made here, not from a world file: the knowledge base falls back to
        # their bounding boxes.
        return {}

    def snapshot(self) -> None:
        return None  # not built from a world file

    def close(self) -> None:
        p.disconnect(self.client)


def _box(client: int, half: tuple[float, float, float], pos: tuple[float, ...]) -> int:
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
    return p.createMultiBody(0, shape, basePosition=pos, physicsClientId=client)


def _open_box(client: int, pos: tuple[float, ...], half: float, wall: float) -> int:
    """A cup: a floor and four walls, as one static compound body."""
    shapes, offsets = [], []
    parts = [((half, half, wall), (0, 0, -half))]
    parts += [((wall, half, half), (s * half, 0, 0)) for s in (-1, 1)]
    parts += [((half, wall, half), (0, s * half, 0)) for s in (-1, 1)]
    for extent, offset in parts:
        shapes.append(extent)
        offsets.append(offset)
    shape = p.createCollisionShapeArray(
        [p.GEOM_BOX] * len(parts),
        halfExtents=shapes,
        collisionFramePositions=offsets,
        physicsClientId=client,
    )
    return p.createMultiBody(0, shape, basePosition=pos, physicsClientId=client)


def _hand(client: int, pos: tuple[float, ...], gap: float) -> int:
    """A static palm with two finger links `gap` apart (inner faces), hanging below it."""
    palm = p.createCollisionShape(
        p.GEOM_BOX, halfExtents=(0.01, 0.05, 0.01), physicsClientId=client
    )
    finger = p.createCollisionShape(
        p.GEOM_BOX, halfExtents=(0.01, 0.01, 0.04), physicsClientId=client
    )
    return p.createMultiBody(
        0,
        palm,
        basePosition=pos,
        linkMasses=[0, 0],
        linkCollisionShapeIndices=[finger, finger],
        linkVisualShapeIndices=[-1, -1],
        linkPositions=[(0, -(gap / 2 + 0.01), -0.05), (0, gap / 2 + 0.01, -0.05)],
        linkOrientations=[(0, 0, 0, 1)] * 2,
        linkInertialFramePositions=[(0, 0, 0)] * 2,
        linkInertialFrameOrientations=[(0, 0, 0, 1)] * 2,
        linkParentIndices=[0, 0],
        linkJointTypes=[p.JOINT_FIXED] * 2,
        linkJointAxis=[(0, 0, 1)] * 2,
        physicsClientId=client,
    )


def _particles(
    client: int, centre: tuple[float, float, float], count: int, radius: float, rng: Any
) -> list[int]:
    shape = p.createCollisionShape(p.GEOM_SPHERE, radius=radius, physicsClientId=client)
    side = math.ceil(math.sqrt(count))
    ids = []
    for i in range(count):
        x = centre[0] + (i % side - (side - 1) / 2) * 2.2 * radius + rng.uniform(-1e-4, 1e-4)
        y = centre[1] + ((i // side) % side - (side - 1) / 2) * 2.2 * radius
        z = centre[2] + (i // (side * side)) * 2.2 * radius
        ids.append(p.createMultiBody(0.002, shape, basePosition=(x, y, z), physicsClientId=client))
    return ids


BLOCK_HALF = 0.03
HAND_AWAY = (0.5, 0.0, 0.3)
HAND_ON_BLOCK = (0.0, 0.0, BLOCK_HALF * 2 + 0.045)


def build_scene(kind: str, seed: int = 0, tilt_deg: float = 150.0) -> FakeWorld:
    client = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    # PyBullet's contact breaking threshold is one for the whole process (Bullet's
    # gContactBreakingThreshold), whichever client set it last: set, never inherited from a
    # world built before in the same process (a test's, or a Ray worker's previous episode).
    p.setPhysicsEngineParameter(
        fixedTimeStep=DT, contactBreakingThreshold=BULLET_CONTACT_BREAKING, physicsClientId=client
    )
    rng = np.random.default_rng(seed)
    table = _box(client, (0.6, 0.6, 0.02), (0, 0, TABLE_TOP - 0.02))
    # The fingers' inner faces touch the block's sides (0.2 mm overlap) when closed.
    hand_id = _hand(client, HAND_AWAY, gap=2 * BLOCK_HALF - 0.0004)
    world = FakeWorld(client, FakeHand(hand_id))
    world.models["table"] = FakeModel(
        "table", table, "knowrob:KitchenTable", {"base": -1}, fixed=True
    )
    world.models["hand"] = FakeModel(
        "hand", hand_id, "knowrob:Hand", {"base": -1, "finger_left": 0, "finger_right": 1}
    )
    if kind == "pour":
        cup = _open_box(client, (0, 0, 0.25), half=0.04, wall=0.004)
        world.models["cup"] = FakeModel("cup", cup, "knowrob:Cup", {"base": -1})
        ids = _particles(client, (0, 0, 0.22), 16, 0.008, rng)
        world.particle_groups["sauce"] = FakeGroup(
            "sauce", "knowrob:Sauce", ids, 0.008, "cup", client
        )
    elif kind == "spoon":
        spoon = _box(client, (0.06, 0.06, 0.004), (0, 0, 0.2))
        world.models["spoon"] = FakeModel("spoon", spoon, "knowrob:Spoon", {"base": -1})
        ids = _particles(client, (0, 0, 0.213), 9, 0.008, rng)
        world.particle_groups["cheese"] = FakeGroup(
            "cheese", "knowrob:Cheese", ids, 0.008, None, client
        )
    elif kind in ("grasp", "flicker"):
        shape = p.createCollisionShape(
            p.GEOM_BOX, halfExtents=(BLOCK_HALF,) * 3, physicsClientId=client
        )
        block = p.createMultiBody(
            0.2, shape, basePosition=(0, 0, BLOCK_HALF + 1e-4), physicsClientId=client
        )
        world.models["block"] = FakeModel("block", block, "knowrob:Cup", {"base": -1})
    else:
        raise ValueError(kind)
    return world


@dataclass
class FakeDemo:
    """Moves the scene's kinematic body along a fixed script, by simulation time."""

    world: FakeWorld
    kind: str
    tilt_deg: float = 150.0
    max_steps: int = 480
    instruction: str = "pour the sauce"
    params: dict[str, float] = field(default_factory=dict)
    crash_at_step: int | None = None  # die as PyBullet would on a fault (SIGSEGV)

    def __post_init__(self) -> None:
        self.params = {"tilt_deg": self.tilt_deg}

    def act(self) -> bool:
        if self.world.step_index == self.crash_at_step:
            os.kill(os.getpid(), signal.SIGSEGV)
        t = self.world.time
        if self.kind in ("pour", "spoon"):
            name = "cup" if self.kind == "pour" else "spoon"
            body = self.world.models[name].body_id
            angle = math.radians(self.tilt_deg) * min(1.0, max(0.0, (t - 0.5) / 0.5))
            pos, _ = p.getBasePositionAndOrientation(body, self.world.client)
            orn = p.getQuaternionFromEuler((angle, 0, 0))
            p.resetBasePositionAndOrientation(body, pos, orn, self.world.client)
        else:
            hand = self.world.hand.body_id
            closed = 0.5 <= t < 1.5
            if self.kind == "flicker" and closed:
                sample = round(t * 20)  # detection runs at 20 Hz
                closed = sample % 6 not in (2, 3)
            pos = HAND_ON_BLOCK if closed else HAND_AWAY
            p.resetBasePositionAndOrientation(hand, pos, (0, 0, 0, 1), self.world.client)
            self.world.hand.set_target(pos, (0.0, 0.0, 0.0, 1.0), 1.0 if closed else 0.0)
            self.world.hand.holding = "block" if closed else None
        return self.world.step_index < self.max_steps


@dataclass(frozen=True)
class FakeScenario:
    """A scenario over a fake scene; an even seed turns the cup far enough to pour, odd does not."""

    name: str = "pour"
    kind: str = "pour"
    max_steps: int = 480
    crash_odd_seeds: bool = False  # episodes with an odd seed die mid-episode

    def _tilt(self, seed: int) -> float:
        return 150.0 if seed % 2 == 0 else 20.0

    def build(self, seed: int) -> tuple[FakeWorld, FakeDemo]:
        tilt = self._tilt(seed)
        world = build_scene(self.kind, seed, tilt)
        crash = self.max_steps // 2 if self.crash_odd_seeds and seed % 2 else None
        return world, FakeDemo(world, self.kind, tilt, self.max_steps, crash_at_step=crash)

    def outcome(self, world: Any) -> dict[str, Any]:
        if self.kind != "pour":
            return {"success": True}
        z = world.particle_positions("sauce")[:, 2]
        on_table = int((z < 0.05).sum())
        return {"particles_on_table": on_table, "success": on_table > len(z) // 2}
