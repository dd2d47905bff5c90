"""Same seed and version: the same frame values, byte for byte, and the same events."""

from __future__ import annotations

from pathlib import Path

import pyarrow.parquet as pq
from fake_scenes import FakeScenario

from vrdemo.record import RecordSettings, episode_seed, record_dataset


def _record(out: Path, seed: int) -> Path:
    scenario = FakeScenario(max_steps=240)
    list(record_dataset(scenario, out, 1, seed, RecordSettings()))
    return out / "scenario=pour/episode=000000"


def _column_bytes(path: Path) -> dict[str, bytes]:
    table = pq.read_table(path)
    columns = {}
    for name in table.column_names:
        column = table.column(name).combine_chunks()
        if hasattr(column, "dictionary_decode"):
            column = column.dictionary_decode()
        columns[name] = b"".join(bytes(b) for b in column.buffers() if b is not None)
    return columns


def test_same_seed_same_frames_particles_and_events(tmp_path: Path) -> None:
    first, second = _record(tmp_path / "a", 5), _record(tmp_path / "b", 5)
    for name in ("frames.parquet", "particles.parquet"):
        assert _column_bytes(first / name) == _column_bytes(second / name)
    events_a = (first / "events.ttl").read_bytes()
    assert events_a == (second / "events.ttl").read_bytes()


def test_episode_seeds_differ_and_do_not_depend_on_the_count() -> None:
    seeds = [episode_seed(7, i) for i in range(20)]
    assert len(set(seeds)) == 20
    assert seeds[:10] == [episode_seed(7, i) for i in range(10)]
    assert episode_seed(8, 0) != episode_seed(7, 0)


def test_different_seeds_give_different_particles(tmp_path: Path) -> None:
    # Base seeds 4 and 6 both give episode 0 an even seed (it pours); the start jitter differs.
    a = pq.read_table(_record(tmp_path / "a", 4) / "particles.parquet").column("x")
    b = pq.read_table(_record(tmp_path / "b", 6) / "particles.parquet").column("x")
    assert a != b
