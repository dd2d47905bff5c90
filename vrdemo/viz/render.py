"""Render a recorded episode from a camera, from its logged poses (no simulation).

The scene is re-created in a PyBullet DIRECT client from the world file (shapes, sizes, colours:
the same bodies vrdemo.sim builds) and posed, frame by frame, with the poses and particle
positions of the episode's raw data; PyBullet's TinyRenderer (``ER_TINY_RENDERER``, software,
no display) draws each frame. Nothing is stepped: what is drawn is what was recorded.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vrdemo.dataset import Episode
from vrdemo.kb.raw import RawStore
from vrdemo.outputs import refuse_overlap
from vrdemo.recorded_world import episode_world
from vrdemo.sim.bullet import pb
from vrdemo.sim.scene import build_object, build_table
from vrdemo.sim.spec import WorldSpec
from vrdemo.viz.movie import check_movie_path, write_movie

HAND_LINKS = ("base", "finger_left", "finger_right")
HIDDEN = (0.0, 0.0, -10.0)  # where a particle without a logged position waits, out of view


@dataclass(frozen=True)
class Camera:
    """A camera looking at the table top: distance (m), yaw and pitch (degrees)."""

    width: int = 320
    height: int = 240
    distance: float = 0.9
    yaw: float = 50.0
    pitch: float = -35.0
    fov: float = 55.0


@dataclass(frozen=True)
class Timed:
    """Logged poses of one body (or link) over the episode: times (K,) and rows (K, 7)."""

    t: np.ndarray
    poses: np.ndarray

    def at(self, time: float) -> np.ndarray | None:
        """The last logged pose with t <= time (the raw store's meaning of "at")."""
        k = int(np.searchsorted(self.t, time, side="right")) - 1
        return self.poses[k] if k >= 0 else None


def frame_times(
    episode: Episode, fps: float, start: float = 0.0, end: float | None = None
) -> list[float]:
    """Instants of the frames: start, start + 1/fps, ... up to the episode's end (or ``end``)."""
    length = episode.meta.sim_seconds if end is None else end
    count = max(1, math.floor((length - start) * fps + 1e-9) + 1)
    return [start + k / fps for k in range(count)]


class Scene:
    """Visual bodies of one episode's world in a DIRECT client, to be posed and drawn."""

    def __init__(self, spec: WorldSpec, camera: Camera) -> None:
        self.spec = spec
        self.camera = camera
        self.client = pb.connect(pb.DIRECT)
        self.bodies: dict[tuple[str, str], int] = {}
        self.particles: dict[str, list[int]] = {}
        table = build_table(self.client, spec.table)
        self.bodies[("table", "base")] = table.body_id
        for name, obj in spec.objects.items():
            model = build_object(self.client, name, obj, ((0.0, 0.0, -5.0), (0.0, 0.0, 0.0, 1.0)))
            self.bodies[(name, "base")] = model.body_id
        self.add_hand()
        for name, group in spec.particles.items():
            self.particles[name] = self.add_spheres(group.radius, group.color, group.count)
        top = spec.table.size[2]
        self.view = pb.computeViewMatrixFromYawPitchRoll(
            (0.0, 0.0, top + 0.05),
            camera.distance,
            camera.yaw,
            camera.pitch,
            0.0,
            2,
            physicsClientId=self.client,
        )
        self.projection = pb.computeProjectionMatrixFOV(
            camera.fov, camera.width / camera.height, 0.02, 6.0, physicsClientId=self.client
        )

    def add_hand(self) -> None:
        """The palm and the two fingers as separate boxes, each posed by its logged link."""
        hand = self.spec.hand
        for link, size, colour in (
            ("base", hand.palm_size, (0.9, 0.7, 0.6, 1.0)),
            ("finger_left", hand.finger_size, (0.8, 0.6, 0.5, 1.0)),
            ("finger_right", hand.finger_size, (0.8, 0.6, 0.5, 1.0)),
        ):
            shape = pb.createVisualShape(
                pb.GEOM_BOX,
                halfExtents=[s / 2 for s in size],
                rgbaColor=colour,
                physicsClientId=self.client,
            )
            self.bodies[("hand", link)] = pb.createMultiBody(
                baseVisualShapeIndex=shape, basePosition=HIDDEN, physicsClientId=self.client
            )

    def add_spheres(self, radius: float, colour: tuple[float, ...], count: int) -> list[int]:
        shape = pb.createVisualShape(
            pb.GEOM_SPHERE, radius=radius, rgbaColor=colour, physicsClientId=self.client
        )
        created = pb.createMultiBody(
            baseVisualShapeIndex=shape,
            batchPositions=[HIDDEN] * count,
            physicsClientId=self.client,
        )
        return list(created) if isinstance(created, list | tuple) else [created]

    def pose(self, key: tuple[str, str], row: np.ndarray) -> None:
        pb.resetBasePositionAndOrientation(
            self.bodies[key], row[:3].tolist(), row[3:7].tolist(), physicsClientId=self.client
        )

    def place_particles(self, group: str, cloud: np.ndarray) -> None:
        bodies = self.particles[group]
        seen = np.zeros(len(bodies), bool)
        for particle, x, y, z in cloud:
            k = int(particle)
            if 0 <= k < len(bodies):
                seen[k] = True
                pb.resetBasePositionAndOrientation(
                    bodies[k], (x, y, z), (0.0, 0.0, 0.0, 1.0), physicsClientId=self.client
                )
        for missing in np.flatnonzero(~seen):
            pb.resetBasePositionAndOrientation(
                bodies[missing], HIDDEN, (0.0, 0.0, 0.0, 1.0), physicsClientId=self.client
            )

    def draw(self) -> np.ndarray:
        """The camera's picture: an (height, width, 3) uint8 array."""
        c = self.camera
        _, _, rgba, _, _ = pb.getCameraImage(
            c.width,
            c.height,
            self.view,
            self.projection,
            renderer=pb.ER_TINY_RENDERER,
            physicsClientId=self.client,
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(c.height, c.width, 4)[:, :, :3]

    def close(self) -> None:
        pb.disconnect(self.client)


def logged_poses(raw: RawStore, episode: Episode, keys: list[tuple[str, str]]) -> dict:
    """Every logged pose of the given (model, link)s over the whole episode (one query)."""
    end = episode.meta.sim_seconds
    reads = raw.trajectories([(episode, model, link, 0.0, end) for model, link in keys])
    return {key: Timed(rows[:, 0], rows[:, 1:8]) for key, rows in zip(keys, reads, strict=True)}


def render_frames(
    raw: RawStore,
    episode: Episode,
    spec: WorldSpec,
    times: list[float],
    camera: Camera = Camera(),
) -> list[np.ndarray]:
    """The episode drawn at each of ``times``."""
    scene = Scene(spec, camera)
    try:
        keys = [k for k in scene.bodies if k != ("table", "base")]
        poses = logged_poses(raw, episode, [*keys, ("table", "base")])
        groups = list(scene.particles)
        clouds = raw.particles_at([(episode, g, t) for t in times for g in groups])
        images = []
        for n, t in enumerate(times):
            for key, timed in poses.items():
                row = timed.at(t)
                if row is not None:
                    scene.pose(key, row)
            for g, group in enumerate(groups):
                scene.place_particles(group, clouds[n * len(groups) + g])
            images.append(scene.draw())
        return images
    finally:
        scene.close()


def render_episode(
    data: Path,
    episode_id: str,
    out: Path,
    fps: float = 10.0,
    camera: Camera = Camera(),
    world: Path | None = None,
    start: float = 0.0,
    end: float | None = None,
    scenario: str | None = None,
) -> list[Path]:
    """Render episode ``episode_id`` of the dataset at ``data`` to ``out`` (.gif, .mp4 or a
    folder of PNG frames) at ``fps`` frames per simulated second, from ``start`` to ``end``
    seconds (default: the whole episode). A GIF keeps identical consecutive frames as one
    frame shown longer (Pillow merges them); MP4 and PNG frames keep every frame."""
    check_movie_path(out)
    refuse_overlap(out, data)
    raw = RawStore.open(data)
    episode = raw.dataset.episode(episode_id, scenario)
    spec = episode_world(episode, world)
    frames = render_frames(raw, episode, spec, frame_times(episode, fps, start, end), camera)
    return write_movie(frames, out, fps)
