"""Same seed and version: the same frame values, byte for byte, and the same events."""

from __future__ import annotations

import os
import subprocess
import sys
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
    for name in ("frames.parquet", "actions.parquet", "particles.parquet"):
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


RECORD_ONE = """
import sys
sys.path.insert(0, {here!r})
from pathlib import Path
from fake_scenes import FakeScenario
from vrdemo.record import RecordSettings, record_dataset
list(record_dataset(FakeScenario(max_steps=300), Path(sys.argv[1]), 1, 9, RecordSettings()))
"""


def test_same_files_from_processes_with_different_hash_seeds(tmp_path: Path) -> None:
    # Sets and dicts iterate in hash order, which differs between processes: none of it
    # may leak into the files.
    script = RECORD_ONE.format(here=str(Path(__file__).parent))
    for name, hash_seed in (("a", "1"), ("b", "2")):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        subprocess.run([sys.executable, "-c", script, str(tmp_path / name)], env=env, check=True)
    episode = Path("scenario=pour/episode=000000")
    for name in ("frames.parquet", "particles.parquet", "events.ttl"):
        assert (tmp_path / "a" / episode / name).read_bytes() == (
            tmp_path / "b" / episode / name
        ).read_bytes()
