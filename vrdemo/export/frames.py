"""One episode's raw tables as LeRobot frames: fixed-layout state, environment, particles.

The layout is fixed for the whole export (a LeRobot feature has one shape), from the models,
links and particle groups of the exported episodes:

- ``observation.state`` (8): the hand's base pose ``x y z qx qy qz qw`` and its grip opening,
  the distance (m) between its two finger links' frames;
- ``observation.environment_state`` (7 per object): the pose of every other model's base, by
  model name;
- ``observation.particles`` (3 per slot): the positions of the particles, one slot per
  (group, particle id), groups by name, ids in order; a group has as many slots as the most
  particles it has in any exported episode, and slots an episode lacks are zero, with
  ``observation.particles_mask`` 0 (float32 0 or 1, not bool: LeRobot's normalisers subtract
  a mean from every observation, which bool tensors do not allow). Particles are logged on
  their own, coarser grid (``particle_log_every_steps``): a frame holds the latest particle
  poses logged at or before its step;
- ``action`` (8): the hand's commanded target at the frame, as the recorder logged it in
  actions.parquet: position, orientation and the grip command (0 open .. 1 closed), the
  command the demonstrator gave on seeing that frame's state. Every episode has one (the
  datasets of schema 1, recorded before the recorder logged targets, are refused by
  vrdemo.dataset): the next frame's pose is not the command.

Quaternions are kept continuous: q and -q are the same rotation, and the recorder logs
whichever PyBullet gives, so a series can flip sign from one frame to the next (components
jump by up to 2, which a policy sees as a discontinuity). Each series (the hand's pose, its
target, every object's pose) takes the sign nearest its previous frame; its first frame has
qw >= 0, but the target's first frame takes the sign nearest the hand's first orientation.

Frames are the logged steps on the log grid (every ``log_every_steps``-th step from 0): the
recorder also logs an episode's final step when it falls between two grid steps, and that
frame is left out, so that frames are exactly 1/fps apart as LeRobot requires.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import duckdb
import numpy as np
import pyarrow as pa

from vrdemo.dataset import DatasetError, Episode
from vrdemo.dataset.layout import ACTIONS_FILE, FRAMES_FILE, PARTICLES_FILE
from vrdemo.dataset.tables import READ_COLUMNS, check_episode_table, read_episode_table
from vrdemo.export.source import ExportError, select_episodes
from vrdemo.kb.raw import literal_paths

HAND = "hand"
FINGERS = ("finger_left", "finger_right")
POSE = ("x", "y", "z", "qx", "qy", "qz", "qw")
STATE_NAMES = (*(f"{HAND}.{c}" for c in POSE), f"{HAND}.grip_opening")
ACTION_COLUMNS = (*POSE, "grip")  # the recorder's columns (vrdemo.record.actions)
ACTION_NAMES = tuple(f"{HAND}.target.{c}" for c in ACTION_COLUMNS)


@dataclass(frozen=True)
class Layout:
    objects: tuple[str, ...]
    groups: tuple[tuple[str, int], ...]  # (group, slots)

    @property
    def environment_names(self) -> list[str]:
        return [f"{name}.{c}" for name in self.objects for c in POSE]

    @property
    def slot_names(self) -> list[str]:
        return [f"{group}.{i}" for group, count in self.groups for i in range(count)]

    @property
    def particle_names(self) -> list[str]:
        return [f"{slot}.{c}" for slot in self.slot_names for c in "xyz"]

    @property
    def slots(self) -> int:
        return sum(count for _, count in self.groups)

    def group_offsets(self) -> dict[str, int]:
        offsets, start = {}, 0
        for group, count in self.groups:
            offsets[group] = start
            start += count
        return offsets


def read_layout(episodes: list[Episode]) -> Layout:
    """The models and particle slots of the exported episodes (two columns of each file)."""
    for episode in episodes:  # their stamps and footers first, as every reader checks them
        for name in (FRAMES_FILE, PARTICLES_FILE):
            check_episode_table(episode, name, READ_COLUMNS[name])
    frames = [str(e.frames) for e in episodes]
    particles = [str(e.particles) for e in episodes]
    connection = duckdb.connect()
    try:
        links = connection.execute(
            "SELECT DISTINCT model, link FROM read_parquet($files)",
            {"files": literal_paths(frames)},
        ).fetchall()
        groups = connection.execute(
            'SELECT "group", max(particle) + 1 FROM read_parquet($files) GROUP BY 1 ORDER BY 1',
            {"files": literal_paths(particles)},
        ).fetchall()
    except duckdb.Error as error:
        text = str(error)
        culprit = next((f for f in frames + particles if f in text), frames[0])
        raise DatasetError(culprit, f"cannot be read: {text.strip().splitlines()[0]}") from None
    finally:
        connection.close()
    hand_links = {link for model, link in links if model == HAND}
    if not {"base", *FINGERS} <= hand_links:
        raise DatasetError(
            episodes[0].frames, f"no {HAND} with links base, {', '.join(FINGERS)} in the frames"
        )
    objects = tuple(sorted({m for m, link in links if m != HAND and link == "base"}))
    return Layout(objects, tuple((str(g), int(n)) for g, n in groups))


def log_every(episodes: list[Episode]) -> tuple[int, float]:
    """The log grid (steps between frames) and rate (Hz) that all episodes share."""
    grids: dict[tuple[int, float], Episode] = {}
    for episode in episodes:
        physics = episode.meta.physics
        grids.setdefault((physics.log_every_steps, physics.log_rate_hz), episode)
    if len(grids) > 1:
        rates = ", ".join(f"{r:g} Hz ({e.folder})" for (_, r), e in grids.items())
        raise ExportError(f"the episodes were logged at different rates: {rates}; export each")
    return next(iter(grids))


@dataclass(frozen=True)
class FramePlan:
    """What an export of frames reads: the episodes, their shared log grid, their layout."""

    episodes: list[Episode]
    every: int  # physics steps between frames
    rate: float  # frames per simulated second
    layout: Layout


def plan_frames(data: Path, scenario: str | None, episodes: list[str] | None) -> FramePlan:
    """The selected episodes of one scenario (an export of frames has one layout), checked
    to share a log rate; a bad selection is an ExportError."""
    selected = select_episodes(data, scenario, episodes or ())
    scenarios = sorted({e.scenario for e in selected})
    if len(scenarios) > 1:
        raise ExportError(
            f"{data}: holds the scenarios {', '.join(scenarios)}, whose states differ; "
            "choose one with --scenario"
        )
    every, rate = log_every(selected)
    return FramePlan(selected, every, rate, read_layout(selected))


@dataclass
class EpisodeFrames:
    timestamp: np.ndarray  # (n,) seconds
    state: np.ndarray  # (n, 8)
    environment: np.ndarray  # (n, 7 * objects)
    particles: np.ndarray  # (n, 3 * slots)
    mask: np.ndarray  # (n, slots) float32, 1 where the slot's particle exists
    action: np.ndarray  # (n, 8)
    fingers: np.ndarray  # (n, 2, 7) the finger links' poses (drawn by cameras, not exported)

    def __len__(self) -> int:
        return len(self.timestamp)


def episode_frames(episode: Episode, layout: Layout, log_every: int) -> EpisodeFrames:
    table = read_episode_table(episode, FRAMES_FILE, ["step", "t", "model", "link", *POSE])
    steps_all = table.column("step").to_numpy()
    on_grid = steps_all % log_every == 0
    steps = np.unique(steps_all[on_grid])
    if len(steps) < 2:
        raise DatasetError(episode.frames, f"fewer than two frames on the log grid ({log_every})")
    model = _labels(table.column("model"))[on_grid]
    link = _labels(table.column("link"))[on_grid]
    poses = np.column_stack([table.column(c).to_numpy() for c in POSE])[on_grid]
    t = table.column("t").to_numpy()[on_grid]

    def pose_of(name: str, link_name: str) -> np.ndarray:
        rows = (model == name) & (link == link_name)
        if rows.sum() != len(steps):
            raise DatasetError(
                episode.frames, f"{name}/{link_name}: {rows.sum()} rows for {len(steps)} steps"
            )
        return poses[rows]

    hand = pose_of(HAND, "base")
    fingers = np.stack([pose_of(HAND, finger) for finger in FINGERS], axis=1)
    opening = np.linalg.norm(fingers[:, 0, :3] - fingers[:, 1, :3], axis=1)
    state = np.column_stack([continuous_pose(hand), opening]).astype(np.float32)
    environment = (
        np.column_stack([continuous_pose(pose_of(name, "base")) for name in layout.objects])
        if layout.objects
        else np.empty((len(steps), 0))
    ).astype(np.float32)
    timestamp = t[(model == HAND) & (link == "base")]
    particles, mask = _particles(episode, layout, steps)
    action = _actions(episode, steps)
    action[:, 3:7] = continuous_quaternions(action[:, 3:7], reference=state[0, 3:7])
    return EpisodeFrames(timestamp, state, environment, particles, mask, action, fingers)


def continuous_quaternions(q: np.ndarray, reference: np.ndarray | None = None) -> np.ndarray:
    """The (n, 4) xyzw quaternions ``q`` with each sign chosen nearest the frame before: no
    two consecutive rows have a negative dot product. The first row has qw >= 0, or with a
    ``reference``, the sign nearest it."""
    if not len(q):
        return q
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    first = q[0] @ reference if reference is not None else q[0, 3]
    flips = np.concatenate([[first < 0], dots < 0])
    signs = np.where(np.cumsum(flips) % 2 == 1, -1.0, 1.0).astype(q.dtype)
    return q * signs[:, None]


def continuous_pose(poses: np.ndarray) -> np.ndarray:
    """(n, 7) poses ``x y z qx qy qz qw`` with continuous quaternions."""
    return np.column_stack([poses[:, :3], continuous_quaternions(poses[:, 3:7])])


def _actions(episode: Episode, steps: np.ndarray) -> np.ndarray:
    """The logged target of each frame's step (actions.parquet has one row per logged step)."""
    path = episode.actions
    table = read_episode_table(episode, ACTIONS_FILE, ["step", *ACTION_COLUMNS])
    logged = table.column("step").to_numpy()
    rows = np.searchsorted(logged, steps)
    found = (rows < len(logged)) & (logged[np.minimum(rows, len(logged) - 1)] == steps)
    if not found.all():
        lacking = steps[~found]
        raise DatasetError(
            path, f"no row for step {lacking[0]} ({len(lacking)} logged frames lack an action)"
        )
    values = np.column_stack([table.column(c).to_numpy() for c in ACTION_COLUMNS])
    return values[rows].astype(np.float32)


def _particles(
    episode: Episode, layout: Layout, steps: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Each frame's particle positions: those of the latest particle step at or before it."""
    positions = np.zeros((len(steps), layout.slots, 3), dtype=np.float32)
    mask = np.zeros((len(steps), layout.slots), dtype=np.float32)
    if layout.slots:
        table = read_episode_table(
            episode, PARTICLES_FILE, ["step", "group", "particle", "x", "y", "z"]
        )
        step = table.column("step").to_numpy()
        logged = np.unique(step)
        slot = _mapped(table.column("group"), layout.group_offsets())
        slot += table.column("particle").to_numpy()
        xyz = np.column_stack([table.column(c).to_numpy() for c in "xyz"])
        clouds = np.zeros((len(logged), layout.slots, 3), dtype=np.float32)
        present = np.zeros((len(logged), layout.slots), dtype=bool)
        at = np.searchsorted(logged, step)
        clouds[at, slot] = xyz
        present[at, slot] = True
        latest = np.searchsorted(logged, steps, side="right") - 1
        held = latest >= 0  # a frame before the first particle step has none (never so)
        positions[held] = clouds[latest[held]]
        mask[held] = present[latest[held]]  # bool to 0.0 / 1.0
    return positions.reshape(len(steps), -1), mask


def _mapped(column: pa.ChunkedArray, values: dict[str, int]) -> np.ndarray:
    """A string column's values mapped through ``values`` (one lookup per distinct label)."""
    array = column.combine_chunks()
    if not pa.types.is_dictionary(array.type):
        array = array.dictionary_encode()
    table = np.array([values[label] for label in array.dictionary.to_pylist()], dtype=np.int64)
    return (
        table[array.indices.to_numpy(zero_copy_only=False)] if len(table) else np.zeros(0, np.int64)
    )


def _labels(column: pa.ChunkedArray) -> np.ndarray:
    """A dictionary (or plain) string column as a numpy array of str."""
    array = column.combine_chunks()
    if pa.types.is_dictionary(array.type):
        dictionary = np.array(array.dictionary.to_pylist(), dtype=object)
        return dictionary[array.indices.to_numpy(zero_copy_only=False)]
    return np.array(array.to_pylist(), dtype=object)
