"""A killed recording leaves complete episodes only; a re-run completes the rest."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import duckdb
from fake_scenes import FakeScenario

from vrdemo.record import RecordSettings, episode_seed, record_dataset

HERE = Path(__file__).parent
LONG = 12_000  # steps per episode: long enough to kill the second one in flight

SCRIPT = f"""
import sys
sys.path.insert(0, {str(HERE)!r})
from fake_scenes import FakeScenario
from vrdemo.record import RecordSettings, episode_seed, record_dataset
for _ in record_dataset(FakeScenario(max_steps={LONG}), __import__("pathlib").Path(sys.argv[1]),
                        3, 9, RecordSettings()):
    pass
"""


def _stamps(out: Path) -> dict[str, tuple[int, int]]:
    return {
        str(f.relative_to(out)): (f.stat().st_ino, f.stat().st_mtime_ns)
        for f in out.glob("scenario=*/episode=*/*")
    }


def test_kill_mid_episode_then_rerun(tmp_path: Path) -> None:
    process = subprocess.Popen([sys.executable, "-c", SCRIPT, str(tmp_path)])
    first = tmp_path / "scenario=pour" / "episode=000000"
    deadline = time.monotonic() + 60
    while not first.exists() and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.01)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    assert first.exists(), "the first episode never completed"
    episodes = sorted(p.name for p in tmp_path.glob("scenario=pour/episode=*"))
    assert episodes == ["episode=000000"]  # the one in flight left nothing visible
    before = _stamps(tmp_path)

    results = list(record_dataset(FakeScenario(max_steps=LONG), tmp_path, 3, 9, RecordSettings()))
    assert [r.skipped for r in results] == [True, False, False]
    after = _stamps(tmp_path)
    assert {k: after[k] for k in before} == before  # nothing complete was rewritten
    assert len(list(tmp_path.glob("scenario=pour/episode=*"))) == 3


def _dead_pid() -> int:
    done = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        check=True,
        capture_output=True,
        text=True,
    )
    return int(done.stdout)


def test_leftover_temporary_folder_is_invisible_and_cleaned(tmp_path: Path) -> None:
    list(record_dataset(FakeScenario(max_steps=240), tmp_path, 1, 9, RecordSettings()))
    complete = tmp_path / "scenario=pour" / "episode=000000"
    leftover = tmp_path / "scenario=pour" / f".episode=000001.{_dead_pid()}.vrdemo-tmp"
    leftover.mkdir()
    (leftover / "frames.parquet").write_bytes((complete / "frames.parquet").read_bytes())
    # Readers that follow the layout (docs/dataset.md) see one episode.
    glob = str(tmp_path / "scenario=*" / "episode=*" / "frames.parquet")
    episodes = duckdb.sql(
        "SELECT DISTINCT CAST(episode AS INTEGER) FROM read_parquet(?, hive_partitioning = true)",
        params=[glob],
    ).fetchall()
    assert episodes == [(0,)]
    assert [p.name for p in tmp_path.glob("scenario=*/episode=*")] == ["episode=000000"]

    list(record_dataset(FakeScenario(max_steps=240), tmp_path, 2, 9, RecordSettings()))
    assert not leftover.exists()
    assert (tmp_path / "scenario=pour" / "episode=000001" / "meta.json").exists()


def test_an_episode_whose_process_dies_is_an_error_result(tmp_path: Path) -> None:
    # Base seed 9: episode 1 has an odd seed and dies of SIGSEGV; 0 and 2 are recorded.
    scenario = FakeScenario(max_steps=240, crash_odd_seeds=True)
    results = {r.episode_id: r for r in record_dataset(scenario, tmp_path, 3, 9, RecordSettings())}
    crashed = results["000001"]
    assert crashed.error is not None and "signal 11" in crashed.error
    assert str(episode_seed(9, 1)) in crashed.error
    assert results["000000"].error is None and results["000002"].error is None
    episodes = sorted(p.name for p in tmp_path.glob("scenario=pour/episode=*"))
    assert episodes == ["episode=000000", "episode=000002"]
