"""Synthetic raw data for a synthetic pancake dataset: frames and particles Parquet files.

    python bench/synthetic_raw.py OUT_DIR -n 50 [--particles 300] [--steps 300] [--seed 7]

writes the event graphs of bench/synthetic.py and, beside each ``events.ttl``, the
``frames.parquet``, ``actions.parquet`` and ``particles.parquet`` of docs/dataset.md
(columns, types, rows sorted by step, zstd, row groups of whole steps of about 32,768 rows),
for benchmarks of the computed predicates while no recorded dataset is at hand. Logged steps
are evenly spread over the episode's time line.

The batter is a flat elliptic disc of ``--particles`` particles on the pancake maker, with
axes drawn per episode, jittered a little at every step. Where the events show the spatula
under the batter (a ``TouchingSituation`` of spatula and batter), the disc is turned over
about the x axis during that contact, and the spatula with it; elsewhere it stays put. So
``check_model_flip`` between t = 0 and the end is true exactly in those episodes, and the
roundness (middle over largest eigenvalue of the positions' covariance) is about the square
of the axis ratio; meta.json records both (``expected``).

The batter's ``vrdemo:particleCount`` in events.ttl (by which vrdemo.kb tells a particle group
from a rigid model) is set to ``--particles``, and meta.json gets the recorder's ``models``
(name to class) and ``particle_groups`` (name to class and count).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from synthetic import BATTER_PARTICLES, MODELS, episode_plan, write_dataset

from vrdemo.dataset import EpisodeMeta, dump, read_meta
from vrdemo.dataset.layout import (
    ACTIONS_FILE,
    EVENTS_FILE,
    FRAMES_FILE,
    META_FILE,
    PARTICLES_FILE,
)

ROW_GROUP_TARGET_ROWS = 32_768
RIGID = {m: c for m, c in MODELS.items() if m != "batter"}
HAND_LINKS = ("base", "finger_left", "finger_right")
REST = {  # base positions (m)
    "table": (0.0, 0.0, 0.4),
    "pancake_maker": (0.0, 0.0, 0.8),
    "bottle": (0.3, 0.2, 0.9),
    "spatula": (-0.3, 0.2, 0.82),
    "hand": (0.0, 0.4, 1.1),
}
MAKER_TOP = np.array([0.0, 0.0, 0.83])


def flip_interval(events: list[tuple[str, float, float, dict]]) -> tuple[float, float] | None:
    """When the spatula is under the batter, if ever."""
    for cls, start, end, links in events:
        if cls == "TouchingSituation" and set(links.get("contact", ())) == {"spatula", "batter"}:
            return start, end
    return None


def turn_angles(times: np.ndarray, flip: tuple[float, float] | None) -> np.ndarray:
    """Rotation about x (radians) at each time: 0 before the flip, pi after, smooth between."""
    if flip is None:
        return np.zeros(len(times))
    share = np.clip((times - flip[0]) / (flip[1] - flip[0]), 0.0, 1.0)
    return math.pi * share


def quaternions_x(angles: np.ndarray) -> np.ndarray:
    """xyzw quaternions of rotations about x."""
    half = angles / 2
    zeros = np.zeros(len(angles))
    return np.column_stack([np.sin(half), zeros, zeros, np.cos(half)])


def batter_states(
    rng: np.random.Generator, angles: np.ndarray, count: int, axes: tuple[float, float]
) -> np.ndarray:
    """(steps, count, 3) positions: the disc turned by each angle, jittered."""
    r = np.sqrt(rng.random(count))
    a = 2 * math.pi * rng.random(count)
    disc = np.column_stack(
        [axes[0] * r * np.cos(a), axes[1] * r * np.sin(a), 0.004 * rng.random(count)]
    )
    c, s = np.cos(angles), np.sin(angles)
    y = disc[None, :, 1] * c[:, None] - disc[None, :, 2] * s[:, None]
    z = disc[None, :, 1] * s[:, None] + disc[None, :, 2] * c[:, None]
    x = np.broadcast_to(disc[None, :, 0], y.shape)
    states = np.stack([x, y, z], axis=-1) + MAKER_TOP
    return states + rng.normal(0.0, 0.0003, states.shape)


def label_column(values: list[str]) -> pa.Array:
    return pa.array(values).dictionary_encode().cast(pa.dictionary(pa.int32(), pa.string()))


def write_parquet(table: pa.Table, path: Path, rows_per_step: int) -> None:
    steps_per_group = max(1, ROW_GROUP_TARGET_ROWS // rows_per_step)
    pq.write_table(table, path, compression="zstd", row_group_size=steps_per_group * rows_per_step)


def particles_table(steps: np.ndarray, times: np.ndarray, states: np.ndarray) -> pa.Table:
    n_steps, count, _ = states.shape
    flat = states.reshape(-1, 3).astype(np.float32)
    rows = n_steps * count
    return pa.table(
        {
            "step": np.repeat(steps, count),
            "t": np.repeat(times, count),
            "group": label_column(["batter"] * rows),
            "particle": np.tile(np.arange(count, dtype=np.int32), n_steps),
            "x": flat[:, 0],
            "y": flat[:, 1],
            "z": flat[:, 2],
            **{q: np.zeros(rows, np.float32) for q in ("qx", "qy", "qz")},
            "qw": np.ones(rows, np.float32),
        }
    )


def frames_table(steps: np.ndarray, times: np.ndarray, angles: np.ndarray) -> pa.Table:
    """Every link of every rigid model at each step, sorted by step, model, link."""
    links = [
        (m, link) for m in sorted(RIGID) for link in (HAND_LINKS if m == "hand" else ("base",))
    ]
    n_steps, per_step = len(steps), len(links)
    turned = quaternions_x(angles)
    rest = np.tile([0.0, 0.0, 0.0, 1.0], (n_steps, 1))
    position = np.array([REST[m] for m, _ in links])
    pose = np.empty((n_steps, per_step, 7))
    for k, (model, _) in enumerate(links):
        pose[:, k, :3] = position[k]
        pose[:, k, 3:] = turned if model == "spatula" else rest
    flat = pose.reshape(-1, 7).astype(np.float32)
    half = np.float32(0.05)
    columns = {c: flat[:, i] for i, c in enumerate(("x", "y", "z", "qx", "qy", "qz", "qw"))}
    for bound, sign in (("min", -1), ("max", 1)):  # the recorder's order: min x y z, max x y z
        for axis in "xyz":
            columns[f"aabb_{bound}_{axis}"] = columns[axis] + sign * half
    return pa.table(
        {
            "step": np.repeat(steps, per_step),
            "t": np.repeat(times, per_step),
            "model": label_column([m for m, _ in links] * n_steps),
            "link": label_column([link for _, link in links] * n_steps),
            **columns,
        }
    )


def actions_table(steps: np.ndarray, times: np.ndarray) -> pa.Table:
    """The hand's commanded target at each step: where the hand rests, the grip open."""
    n = len(steps)
    x, y, z = (np.full(n, v, np.float32) for v in REST["hand"])
    rest = {"qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0, "grip": 0.0}
    columns = {"x": x, "y": y, "z": z} | {c: np.full(n, v, np.float32) for c, v in rest.items()}
    return pa.table({"step": steps.astype(np.int32), "t": times.astype(np.float64), **columns})


def write_raw_dataset(
    out: Path, episodes: int, particles: int = 300, steps: int = 300, seed: int = 7
) -> list[Path]:
    """A synthetic dataset (bench/synthetic.py) with raw data in every episode."""
    folders = write_dataset(out, episodes, seed)
    for index, folder in enumerate(folders):
        _, events = episode_plan(seed, index)
        end = max(event[2] for event in events)
        rng = np.random.default_rng([seed, index])
        step_ids = np.arange(steps, dtype=np.int32) * 4
        times = step_ids * (end / int(step_ids[-1]))
        flip = flip_interval(events)
        angles = turn_angles(times, flip)
        axes = (0.06, 0.06 * float(rng.uniform(0.6, 1.0)))
        states = batter_states(rng, angles, particles, axes)
        write_parquet(particles_table(step_ids, times, states), folder / PARTICLES_FILE, particles)
        frames = frames_table(step_ids, times, angles)
        write_parquet(frames, folder / FRAMES_FILE, frames.num_rows // steps)
        pq.write_table(actions_table(step_ids, times), folder / ACTIONS_FILE, compression="zstd")
        events_ttl = folder / EVENTS_FILE  # the group's size: that of its raw data
        events_ttl.write_text(
            events_ttl.read_text().replace(
                f"vrdemo:particleCount {BATTER_PARTICLES} .", f"vrdemo:particleCount {particles} ."
            )
        )
        meta_path = folder / META_FILE
        meta = read_meta(meta_path).model_dump(mode="json", by_alias=True, exclude_none=True)
        dt = end / int(step_ids[-1])  # meta.json's grid is that of the files: t = step × dt
        meta |= {
            "steps": int(step_ids[-1]),
            "sim_seconds": end,
            "physics": meta["physics"] | {"dt": dt, "log_rate_hz": 1 / (4 * dt)},
            "models": dict(RIGID),
            "particle_groups": {"batter": {"class": MODELS["batter"], "count": particles}},
            "expected": {"flipped": flip is not None, "axis_ratio": axes[1] / axes[0]},
        }
        meta_path.write_text(dump(EpisodeMeta.model_validate(meta)))
    return folders


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("-n", "--episodes", type=int, default=50)
    parser.add_argument("--particles", type=int, default=300)
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    write_raw_dataset(args.out, args.episodes, args.particles, args.steps, args.seed)
    print(f"{args.episodes} episodes with raw data in {args.out}")


if __name__ == "__main__":
    main()
