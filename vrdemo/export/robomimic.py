"""Export to robomimic's HDF5 layout, with MimicGen's ``datagen_info`` (subtask boundaries).

    OUT.hdf5
      data                         attrs: total (frames), env_args (JSON: env_name, type,
                                   env_kwargs), vrdemo (JSON: the exporting vrdemo, layout)
        demo_0                     attrs: num_samples, source_iri, seed, success,
                                   demonstrator, instruction, scenario, source_episode
          obs/<key>                (N, ...) per frame: OBS_KEYS, events_active, camera images
          next_obs/<key>           the same, one frame later (the last frame repeated)
          actions                  (N, 8) the hand's commanded target (export/frames.py)
          states                   (N, D) the world's recorded state: the hand, every
                                   object's pose, every particle slot and its mask
          rewards                  (N,) 1.0 on the last frame of a successful episode
          dones                    (N,) 1 on the last frame
          datagen_info/            MimicGen's DatagenInfo: eef_pose (N, 4, 4), target_pose
                                   (N, 4, 4), gripper_action (N, 1), object_poses/<model>
                                   (N, 4, 4), subtask_term_signals/<label> (N,)
      mask/success, mask/failed    robomimic filter keys: the demos of each outcome

The frames are those of the LeRobot export (the same log grid, layout, continuous
quaternions: vrdemo.export.frames), read and written one episode at a time. The subtask
signals are the episode's actions as active-event indicators (vrdemo.export.annotations):
``GraspingSomething(spatula, hand)`` is 1 while the hand holds the spatula, so its first
0 -> 1 step ends the subtask "reach for and grasp the spatula", which is how MimicGen reads
a signal (the first frame it is 1). robomimic has no environment wrapper for vrdemo:
training reads the demos, rollouts cannot be made (env_args says which world to rebuild).
"""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from vrdemo import __version__
from vrdemo.dataset import Episode
from vrdemo.export.annotations import ACTIONS, Annotations, active
from vrdemo.export.atomic import atomic_output
from vrdemo.export.cameras import CameraSpec, EpisodeScene, parse_cameras
from vrdemo.export.events import episode_events
from vrdemo.export.frames import ACTION_NAMES, EpisodeFrames, Layout, episode_frames, plan_frames
from vrdemo.export.provenance import provenance
from vrdemo.export.source import ExportError
from vrdemo.export.summary import ExportSummary, Progress
from vrdemo.recorded_world import episode_world

SUFFIXES = (".hdf5", ".h5")
# robomimic's conventional names where they fit (robot0_eef_*), our own where they do not.
OBS_KEYS = (
    "robot0_eef_pos",
    "robot0_eef_quat",
    "robot0_gripper_opening",
    "object",
    "particles",
    "particles_mask",
)
COMPRESSION = {"compression": "gzip", "compression_opts": 4}


def require_h5py() -> ModuleType:
    try:
        import h5py
    except ImportError:
        raise ExportError(
            "the robomimic export writes HDF5 with h5py (pip install 'vrdemo[hdf5]')"
        ) from None
    return h5py


def export_robomimic(
    data: Path,
    out: Path,
    *,
    scenario: str | None = None,
    episodes: list[str] | None = None,
    force: bool = False,
    progress: Progress | None = None,
    cameras: list[str] | None = None,
) -> ExportSummary:
    """Export a dataset's episodes (of one scenario: one layout per file) as robomimic HDF5."""
    if out.suffix not in SUFFIXES:
        raise ExportError(f"{out}: the robomimic file must end in .hdf5 or .h5")
    h5py = require_h5py()
    views = parse_cameras(cameras or [])
    plan = plan_frames(data, scenario, episodes)
    selected, every, rate, layout = plan.episodes, plan.every, plan.rate, plan.layout
    annotations = Annotations(selected, episode_events)
    signals = [label for label in annotations.labels if label.split("(")[0] in ACTIONS]
    summary = ExportSummary(out)
    with atomic_output(out, reads=data, folder=False, force=force) as temp:
        with h5py.File(temp, "w", track_order=True) as f:
            group = f.create_group("data", track_order=True)
            outcomes: dict[str, list[str]] = {"success": [], "failed": []}
            for n, episode in enumerate(selected):
                frames = episode_frames(episode, layout, every)
                name = f"demo_{n}"
                write_demo(
                    group.create_group(name), episode, frames, layout, views, annotations, signals
                )
                outcomes["success" if episode.meta.success else "failed"].append(name)
                summary.count(episode)
                summary.frames += len(frames)
                summary.succeeded += episode.meta.success
                summary.failed += not episode.meta.success
                if progress is not None:
                    progress(episode)
            group.attrs["total"] = summary.frames
            group.attrs["env_args"] = json.dumps(env_args(selected[0], rate, views))
            group.attrs["vrdemo"] = json.dumps(
                {
                    "exported_by": f"vrdemo {__version__}",
                    "log_every_steps": every,
                    "fps": rate,
                    "actions": list(ACTION_NAMES),
                    "states": state_names(layout),
                    "events_active": annotations.labels,
                    "subtask_term_signals": signals,
                }
            )
            masks = f.create_group("mask")
            for key, names in outcomes.items():
                masks.create_dataset(key, data=np.array(names, dtype="S"))
        summary.bytes_written = temp.stat().st_size
    return summary


def env_args(episode: Episode, rate: float, cameras: list[CameraSpec]) -> dict[str, Any]:
    """robomimic's env metadata. There is no robomimic environment type for vrdemo: ``type``
    names vrdemo, and env_kwargs say which world and rates the demos were recorded in."""
    return {
        "env_name": f"vrdemo_{episode.scenario}",
        "type": "vrdemo",
        "env_version": episode.meta.vrdemo_version,
        "env_kwargs": {
            "scenario": episode.scenario,
            "fps": rate,
            "physics": episode.meta.physics.model_dump(mode="json", exclude_none=True),
            "cameras": [c.name for c in cameras],
        },
    }


def state_names(layout: Layout) -> list[str]:
    return [
        *("hand.x", "hand.y", "hand.z", "hand.qx", "hand.qy", "hand.qz", "hand.qw"),
        "hand.grip_opening",
        *layout.environment_names,
        *layout.particle_names,
        *(f"{slot}.present" for slot in layout.slot_names),
    ]


def matrices(poses: np.ndarray) -> np.ndarray:
    """(N, 7) poses ``x y z qx qy qz qw`` as (N, 4, 4) homogeneous matrices."""
    x, y, z, w = (poses[:, k].astype(np.float64) for k in (3, 4, 5, 6))
    norm = np.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    m = np.zeros((len(poses), 4, 4))
    m[:, 0, 0] = 1 - 2 * (y * y + z * z)
    m[:, 0, 1] = 2 * (x * y - z * w)
    m[:, 0, 2] = 2 * (x * z + y * w)
    m[:, 1, 0] = 2 * (x * y + z * w)
    m[:, 1, 1] = 1 - 2 * (x * x + z * z)
    m[:, 1, 2] = 2 * (y * z - x * w)
    m[:, 2, 0] = 2 * (x * z - y * w)
    m[:, 2, 1] = 2 * (y * z + x * w)
    m[:, 2, 2] = 1 - 2 * (x * x + y * y)
    m[:, :3, 3] = poses[:, :3]
    m[:, 3, 3] = 1.0
    return m


def write_demo(
    demo: Any,
    episode: Episode,
    frames: EpisodeFrames,
    layout: Layout,
    cameras: list[CameraSpec],
    annotations: Annotations,
    signals: list[str],
) -> None:
    n = len(frames)
    success = episode.meta.success
    origin = provenance(episode)
    demo.attrs["num_samples"] = n
    demo.attrs["instruction"] = episode.meta.instruction
    for key in ("source_iri", "scenario", "source_episode", "seed", "success"):
        demo.attrs[key] = origin[key]
    demo.attrs["demonstrator"] = origin["demonstrator"] or "null"
    events = annotations.events[episode.iri]
    obs = {
        "robot0_eef_pos": frames.state[:, :3],
        "robot0_eef_quat": frames.state[:, 3:7],
        "robot0_gripper_opening": frames.state[:, 7:8],
        "object": frames.environment,
        "particles": frames.particles,
        "particles_mask": frames.mask,
        "events_active": active(events, annotations.labels, frames.timestamp),
    }
    following = np.minimum(np.arange(n) + 1, n - 1)
    for group, rows in (("obs", slice(None)), ("next_obs", following)):
        target = demo.create_group(group, track_order=True)
        for key, values in obs.items():
            target.create_dataset(key, data=values[rows], track_times=False, **COMPRESSION)
    if cameras:
        film(demo, episode, frames, layout, cameras)
    demo.create_dataset("actions", data=frames.action, track_times=False, **COMPRESSION)
    states = np.column_stack([frames.state, frames.environment, frames.particles, frames.mask])
    demo.create_dataset("states", data=states, track_times=False, **COMPRESSION)
    rewards = np.zeros(n, dtype=np.float64)
    rewards[-1] = float(success)
    dones = np.zeros(n, dtype=np.int64)
    dones[-1] = 1
    demo.create_dataset("rewards", data=rewards, track_times=False)
    demo.create_dataset("dones", data=dones, track_times=False)
    info = demo.create_group("datagen_info", track_order=True)
    info.create_dataset("eef_pose", data=matrices(frames.state[:, :7]), track_times=False)
    info.create_dataset("target_pose", data=matrices(frames.action[:, :7]), track_times=False)
    info.create_dataset("gripper_action", data=frames.action[:, 7:8], track_times=False)
    objects = info.create_group("object_poses", track_order=True)
    for k, name in enumerate(layout.objects):
        poses = frames.environment[:, 7 * k : 7 * k + 7]
        objects.create_dataset(name, data=matrices(poses), track_times=False)
    terms = info.create_group("subtask_term_signals", track_order=True)
    indicators = active(events, signals, frames.timestamp).astype(np.int64)
    for k, label in enumerate(signals):
        terms.create_dataset(label, data=indicators[:, k], track_times=False)


def film(
    demo: Any, episode: Episode, frames: EpisodeFrames, layout: Layout, cameras: list[CameraSpec]
) -> None:
    """Each camera's pictures as ``obs/<name>_image`` (N, H, W, 3) uint8, drawn frame by frame
    into the file (and one frame later into ``next_obs``)."""
    n = len(frames)
    datasets = {}
    for c in cameras:
        shape = (n, c.camera.height, c.camera.width, 3)
        chunks = (1, c.camera.height, c.camera.width, 3)
        datasets[c.name] = [
            demo[group].create_dataset(
                f"{c.name}_image",
                shape=shape,
                dtype=np.uint8,
                chunks=chunks,
                track_times=False,
                **COMPRESSION,
            )
            for group in ("obs", "next_obs")
        ]
    scene = EpisodeScene(episode_world(episode), layout, cameras)
    try:
        for k in range(n):
            for name, picture in scene.draw(frames, k).items():
                current, following = datasets[name]
                current[k] = picture
                if k > 0:
                    following[k - 1] = picture
                if k == n - 1:
                    following[k] = picture
    finally:
        scene.close()
