"""Reading the world's state from PyBullet, at most once per step for all who need it.

Frame logging and event detection both want particle poses and model bounding boxes at
some steps; PyBullet has no batched pose read across bodies, so each read costs one call
per particle. A `Readout` caches what was read for the current step.
"""

from __future__ import annotations

import numpy as np

from vrdemo.record.world_api import WorldLike
from vrdemo.sim.bullet import pb as p


class Readout:
    def __init__(self, world: WorldLike) -> None:
        self._world = world
        self._step = -1
        self._particle_poses: dict[str, np.ndarray] = {}
        self._aabbs: dict[str, np.ndarray] = {}

    def _fresh(self) -> None:
        if self._world.step_index != self._step:
            self._step = self._world.step_index
            self._particle_poses.clear()
            self._aabbs.clear()

    def particle_poses(self, group: str) -> np.ndarray:
        """(N, 7) float64: x y z qx qy qz qw of each particle, in particle id order."""
        self._fresh()
        poses = self._particle_poses.get(group)
        if poses is None:
            # The group's own read: fused particles (the set pancake) follow their fused body,
            # so their bodies' PyBullet poses are stale (contract-changes.md, sim 13:26).
            poses = self._world.particle_groups[group].pose_rows()
            self._particle_poses[group] = poses
        return poses

    def model_aabb(self, model: str) -> np.ndarray:
        """(2, 3): the world-axis bounding box over all links of a model."""
        self._fresh()
        box = self._aabbs.get(model)
        if box is None:
            m, client = self._world.models[model], self._world.client
            boxes = np.array([p.getAABB(m.body_id, link, client) for link in m.links.values()])
            if len(boxes) > 1:
                boxes = np.stack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])[None]
            box = boxes[0]
            self._aabbs[model] = box
        return box
