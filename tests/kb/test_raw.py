"""The raw store's "state at instant T" against pyarrow reading the same recorded files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest

from vrdemo.kb.raw import RawStore

SAMPLE = Path(__file__).resolve().parents[2] / "data" / "sample"


@pytest.fixture(scope="module")
def store() -> RawStore:
    return RawStore.open(SAMPLE)


def expected_step(path: Path, t: float) -> int | None:
    """The last logged step with t <= T, by brute force."""
    table = pq.read_table(path, columns=["step", "t"])
    steps = table["step"].filter(pc.less_equal(table["t"], t))
    return None if len(steps) == 0 else pc.max(steps).as_py()


def instants(path: Path) -> list[float]:
    """Before the first step, on a logged step's time, between two steps, after the end."""
    times = np.unique(pq.read_table(path, columns=["t"])["t"].to_numpy())
    return [-1.0, float(times[0]), float(times[3]), float(times[3] + times[4]) / 2, 1e9]


def test_poses_at_instants_match_a_brute_force_read(store: RawStore) -> None:
    episodes = list(store.episodes.values())[:3]
    requests = [(e, "spatula", "base", t) for e in episodes for t in instants(e.frames)]
    got = store.poses_at(requests)
    for (episode, _, _, t), pose in zip(requests, got, strict=True):
        step = expected_step(episode.frames, t)
        if step is None:
            assert pose is None
            continue
        frames = pq.read_table(episode.frames)
        row = frames.filter(
            pc.and_(
                pc.equal(frames["step"], step),
                pc.and_(pc.equal(frames["model"], "spatula"), pc.equal(frames["link"], "base")),
            )
        )
        want = [row[c][0].as_py() for c in ("x", "y", "z", "qx", "qy", "qz", "qw")]
        assert pose is not None and pose.tolist() == pytest.approx(want)


def test_particles_at_instants_match_a_brute_force_read(store: RawStore) -> None:
    [episode] = [e for e in store.episodes.values() if e.scenario == "pancake"][:1]
    times = instants(episode.particles)
    got = store.particles_at([(episode, "batter", t) for t in times])
    particles = pq.read_table(episode.particles)
    for t, points in zip(times, got, strict=True):
        step = expected_step(episode.particles, t)
        rows = particles.filter(
            pc.and_(
                pc.equal(particles["step"], -1 if step is None else step),
                pc.equal(particles["group"], "batter"),
            )
        ).sort_by("particle")
        assert len(points) == rows.num_rows
        if rows.num_rows:
            assert points[:, 0].tolist() == rows["particle"].to_pylist()
            assert points[:, 1].tolist() == pytest.approx(rows["x"].to_pylist())


def test_timelines_are_read_once_per_file(store: RawStore) -> None:
    episode = next(iter(store.episodes.values()))
    store.boxes_at([(episode, "table", 0.5)])
    before = store.round_trips
    store.boxes_at([(episode, "table", 1.5), (episode, "table", 2.5)])
    assert store.round_trips - before == 1
