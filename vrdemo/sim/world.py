"""`World`: one PyBullet scene built from a world spec and a seed, stepped with its assists.

The same spec and seed give the same world and, stepped with the same commands, the same
states: every episode is built from scratch in a fresh physics client (never restored from a
saved state, which can break determinism in PyBullet).
"""

from __future__ import annotations

from types import TracebackType
from typing import Any

import numpy as np

from vrdemo.sim import portable
from vrdemo.sim.assists import (
    FlowAssist,
    GraspAssist,
    PancakeAssist,
    PourAssist,
    SpoonAssist,
)
from vrdemo.sim.bullet import pb
from vrdemo.sim.hand import Hand
from vrdemo.sim.particles import ParticleGroup, cavity_points, spawn_group, transform_points
from vrdemo.sim.scene import Model, Pose, build_floor, build_object, build_table
from vrdemo.sim.spec import WorldSpec, shape_bottom, shape_parts
from vrdemo.sim.surface import TopFace, top_face

#: Objects stand at least this far apart (metres) at the start: a placement drawn closer to an
#: object already placed is drawn again (an overlapping spawn would be shoved aside by the
#: first physics step, and a tool touching the maker could be grasped with it).
PLACEMENT_CLEARANCE = 0.005
#: Draws per object before the world gives up (its placement ranges leave no room).
PLACEMENT_DRAWS = 100


class World:
    """A built world. Build it with `World.build(spec, seed)`; close it when done."""

    def __init__(self, spec: WorldSpec, seed: int, client: int, gui: bool = False) -> None:
        self.spec = spec
        self.gui = gui
        self.seed = seed
        self.client = client
        self.dt = spec.physics.dt
        self.step_index = 0
        self.table_top = spec.table.size[2]
        self.models: dict[str, Model] = {}
        self.particle_groups: dict[str, ParticleGroup] = {}
        self._owners: dict[int, str] = {}
        self._closed = False
        rng = np.random.default_rng(seed)
        self._configure_physics()
        for model in (build_floor(client), build_table(client, spec.table)):
            self._add_model(model)
        for name, obj in spec.objects.items():
            model = build_object(client, name, obj, self._draw_pose(name, rng))
            self._place_clear(model, rng)
            self._add_model(model)
        start = spec.hand.start
        hand_pose: Pose = ((start[0], start[1], self.table_top + start[2]), (0.0, 0.0, 0.0, 1.0))
        self.hand = Hand(client, spec.hand, hand_pose)
        self._add_model(self.hand.model_entry())
        for name, group in spec.particles.items():
            points = self._start_points(name)
            self.particle_groups[name] = spawn_group(client, name, group, points)
            for body in self.particle_groups[name].body_ids:
                self._owners[body] = name
        self.grasp = GraspAssist(self, spec.assists.grasp)
        self.flows = [FlowAssist(self, flow) for flow in spec.assists.flow]
        self.pours = [PourAssist(self, pour) for pour in spec.assists.pour]
        self.pancake = PancakeAssist(self, spec.assists.pancake) if spec.assists.pancake else None
        self.spoon = SpoonAssist(self, spec.assists.spoon) if spec.assists.spoon else None
        for tool in (self.pancake, self.spoon):
            if tool is not None:
                self.grasp.before_release(tool.drop)

    @classmethod
    def build(cls, spec: WorldSpec, seed: int, gui: bool = False) -> World:
        client = pb.connect(pb.GUI if gui else pb.DIRECT)
        try:
            return cls(spec, seed, client, gui)
        except BaseException:
            pb.disconnect(physicsClientId=client)
            raise

    # -- building --------------------------------------------------------------------------

    def _configure_physics(self) -> None:
        physics = self.spec.physics
        pb.setGravity(0, 0, physics.gravity, physicsClientId=self.client)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=physics.dt,
            numSolverIterations=physics.solver_iterations,
            # One value for the whole process in PyBullet (the last client's): set by every
            # world, so that a process recording many (a Ray worker) gives each its own.
            contactBreakingThreshold=physics.particle_contact_threshold,
            deterministicOverlappingPairs=1,
            physicsClientId=self.client,
        )

    def _draw_pose(self, name: str, rng: np.random.Generator) -> Pose:
        obj = self.spec.objects[name]
        place = obj.placement
        x = float(rng.uniform(*place.x))
        y = float(rng.uniform(*place.y))
        yaw = float(rng.uniform(*place.yaw))
        z = self.table_top - shape_bottom(obj.shape)
        return (x, y, z), pb.getQuaternionFromEuler((0.0, 0.0, yaw))

    def _place_clear(self, model: Model, rng: np.random.Generator) -> None:
        """Redraw the model's placement until it keeps PLACEMENT_CLEARANCE from every object
        placed before it (the draws of a world where nothing overlaps are the first ones)."""
        placed = [m.body_id for m in self.models.values() if m.name not in ("floor", "table")]
        for _ in range(PLACEMENT_DRAWS):
            if not any(self._closer_than(model.body_id, other) for other in placed):
                return
            position, orientation = self._draw_pose(model.name, rng)
            pb.resetBasePositionAndOrientation(
                model.body_id, position, orientation, physicsClientId=self.client
            )
        raise ValueError(
            f"objects.{model.name}.placement: no spot {PLACEMENT_CLEARANCE} m clear of the "
            f"other objects in {PLACEMENT_DRAWS} draws"
        )

    def _closer_than(self, body: int, other: int) -> bool:
        points = pb.getClosestPoints(body, other, PLACEMENT_CLEARANCE, physicsClientId=self.client)
        return len(points) > 0

    def _start_points(self, group_name: str) -> np.ndarray:
        group = self.spec.particles[group_name]
        if group.container is None:
            raise ValueError(f"particles.{group_name}.container: a container is required")
        cavity = self.spec.objects[group.container].cavity
        assert cavity is not None  # checked by the spec
        local = cavity_points(cavity, group.count, group.radius)
        return transform_points(local, self.model_pose(group.container))

    def _add_model(self, model: Model) -> None:
        self.models[model.name] = model
        self._owners[model.body_id] = model.name

    def register_body(self, body_id: int, owner: str) -> None:
        """A body made during the episode (the set pancake) and the name it belongs to."""
        self._owners[body_id] = owner

    # -- stepping --------------------------------------------------------------------------

    @property
    def time(self) -> float:
        return self.step_index * self.dt

    def step(self) -> None:
        """The pour assist, one physics step, then the other assists (grasp, flow, pancake
        setting and carrying, spoon)."""
        self.hand.apply()
        # The pour acts before the step: changing a collision filter drops the container's
        # contact points until the next step, and the grasp and the recorder read them after it.
        for pour in self.pours:
            pour.update(self.step_index)
        pb.stepSimulation(physicsClientId=self.client)
        self.step_index += 1
        self.grasp.update(self.step_index)
        for flow in self.flows:
            flow.update(self.step_index)
        if self.pancake is not None:
            self.pancake.update(self.step_index)
        if self.spoon is not None:
            self.spoon.update(self.step_index)
        if self.gui:
            self._show_fused_particles()

    def _show_fused_particles(self) -> None:
        """In the GUI, move the frozen bodies of fused particles to where they are (headless
        runs skip this: nothing reads those bodies' poses)."""
        for group in self.particle_groups.values():
            if group.fusion is None:
                continue
            positions, orientations = group.poses()
            for i in group.fusion.members:
                pb.resetBasePositionAndOrientation(
                    group.body_ids[int(i)],
                    positions[i].tolist(),
                    orientations[i].tolist(),
                    physicsClientId=self.client,
                )

    # -- reading ---------------------------------------------------------------------------

    def owner_of(self, body_id: int) -> str:
        """The model or particle group a body belongs to."""
        return self._owners[body_id]

    def is_graspable(self, body_id: int) -> bool:
        name = self._owners.get(body_id)
        model = self.models.get(name) if name is not None else None
        return model is not None and not model.fixed and name != "hand"

    def model_pose(self, name: str) -> Pose:
        pos, orn = pb.getBasePositionAndOrientation(
            self.models[name].body_id, physicsClientId=self.client
        )
        return tuple(pos), tuple(orn)

    def part_pose(self, name: str, part: str) -> Pose:
        """World pose of one part of a compound object (its box's centre and axes)."""
        spec = shape_parts(self.spec.objects[name].shape)[part]
        pos, orn = self.model_pose(name)
        world_pos, world_orn = pb.multiplyTransforms(
            pos, orn, spec.offset, pb.getQuaternionFromEuler(spec.rpy)
        )
        return tuple(world_pos), tuple(world_orn)

    def particle_positions(self, group: str) -> np.ndarray:
        """(N, 3) float64 positions in particle id order."""
        return self.particle_groups[group].poses()[0]

    def particle_orientations(self, group: str) -> np.ndarray:
        """(N, 4) xyzw orientations in particle id order."""
        return self.particle_groups[group].poses()[1]

    def _to_local(self, name: str, positions: np.ndarray) -> np.ndarray:
        pos, orn = self.model_pose(name)
        rotation = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return portable.rows_times(positions - np.asarray(pos), rotation)

    def inside_container(self, group: str, positions: np.ndarray) -> np.ndarray:
        """Which positions lie in the cavity of the group's start container (a margin of one
        radius around it)."""
        spec = self.spec.particles[group]
        if spec.container is None:
            return np.zeros(len(positions), dtype=bool)
        cavity = self.spec.objects[spec.container].cavity
        assert cavity is not None
        local = self._to_local(spec.container, positions) - np.asarray(cavity.offset)
        half = np.asarray(cavity.size) / 2 + spec.radius
        return np.all(np.abs(local) <= half, axis=1)

    def on_top_of(self, name: str, positions: np.ndarray, height: float) -> np.ndarray:
        """Which positions lie over the model's top face (vrdemo.sim.surface), at most
        `height` above it."""
        face = top_face(self.spec.objects[name].shape)
        local = self._to_local(name, positions)
        top = face.centre[2]
        return face.covers(local) & (local[:, 2] >= top - 1e-3) & (local[:, 2] <= top + height)

    def top_faces(self) -> dict[str, TopFace]:
        """The top face of every object (not the floor, the table or the hand)."""
        return {name: top_face(obj.shape) for name, obj in self.spec.objects.items()}

    def snapshot(self) -> dict[str, Any]:
        """The world file this world was built from, with every default filled in, as JSON
        (the recorder keeps it in meta.json: plots and renders draw what was recorded)."""
        return self.spec.model_dump(mode="json", by_alias=True)

    # -- lifetime --------------------------------------------------------------------------

    def close(self) -> None:
        if not self._closed:
            pb.disconnect(physicsClientId=self.client)
            self._closed = True

    def __enter__(self) -> World:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()
