"""`--ray`: episodes as Ray tasks on a local cluster of two CPUs (vrdemo.record.executors).

Each Ray run is a driver script in its own process, as `vrdemo record --ray` is: the test
process itself never starts Ray (it forks the local pool's children, which a process with
Ray's threads should not do).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from fake_scenes import FakeScenario

from vrdemo.record import RecordSettings, record_dataset

pytest.importorskip("ray", reason="Ray is an optional extra: pip install -e '.[ray]'")

HERE = Path(__file__).parent
COUNT, SEED, STEPS = 6, 3, 1200
FILES = {"frames.parquet", "particles.parquet", "actions.parquet", "events.ttl", "meta.json"}

# A driver: one Ray on two CPUs started here, recording into each folder given as OUT=MODE:
# "shared" (tasks write in place), "streamed" (every task sends its files back, as on a node
# without the shared storage) or "crashing" (two episodes; the first, of an odd seed, dies of
# a segfault).
DRIVER = """
import sys
sys.path.insert(0, {here!r})
from pathlib import Path
from fake_scenes import FakeScenario
from vrdemo.record import RecordSettings, record_dataset
from vrdemo.record.executors import RayCluster
RayCluster(workers=2).connect()
for argument in sys.argv[1:]:
    out, mode = argument.rsplit("=", 1)
    scenario = FakeScenario(max_steps={steps}, crash_odd_seeds=mode == "crashing")
    executor = RayCluster(workers=2, stream=True if mode == "streamed" else None)
    count = 2 if mode == "crashing" else {count}
    for result in record_dataset(scenario, Path(out), count, {seed}, RecordSettings(),
                                 executor=executor):
        print(mode, result.episode_id, result.skipped, result.error, flush=True)
"""


def _driver(**outs: Path) -> tuple[list[str], dict[str, str]]:
    script = DRIVER.format(here=str(HERE), steps=STEPS, count=COUNT, seed=SEED)
    env = {**os.environ, "PYTHONPATH": str(HERE)}  # Ray's workers import fake_scenes too
    folders = [f"{out}={mode}" for mode, out in outs.items()]
    return [sys.executable, "-c", script, *folders], env


def _run_driver(**outs: Path) -> list[list[str]]:
    command, env = _driver(**outs)
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    return [line.split(maxsplit=3) for line in done.stdout.splitlines()]


def _episodes(dataset: Path) -> dict[str, dict[str, bytes]]:
    return {
        folder.name: {f.name: f.read_bytes() for f in folder.iterdir()}
        for folder in sorted((dataset / "scenario=pour").glob("episode=*"))
    }


def _pool(out: Path, crashing: bool = False) -> dict[str, str | None]:
    """The same seeds recorded by the local pool, `--jobs 2`: each episode's error."""
    scenario = FakeScenario(max_steps=STEPS, crash_odd_seeds=crashing)
    count = 2 if crashing else COUNT
    results = record_dataset(scenario, out, count, SEED, RecordSettings(), jobs=2)
    return {r.episode_id: r.error for r in results}


@pytest.fixture(scope="module")
def pool_episodes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, bytes]]:
    out = tmp_path_factory.mktemp("pool")
    assert set(_pool(out).values()) == {None}
    return _episodes(out)


def test_ray_on_two_cpus_records_the_episodes_of_jobs_2_byte_for_byte(
    pool_episodes: dict[str, dict[str, bytes]], tmp_path: Path
) -> None:
    folders = {mode: tmp_path / mode for mode in ("shared", "streamed", "crashing")}
    lines = _run_driver(**folders)
    for mode in ("shared", "streamed"):
        ours = [line[1:] for line in lines if line[0] == mode]
        assert sorted(ours) == [[f"{i:06d}", "False", "None"] for i in range(COUNT)]
        out = folders[mode]
        episodes = _episodes(out)
        assert set(episodes) == set(pool_episodes)
        for name, files in episodes.items():
            assert set(files) == FILES
            assert files == pool_episodes[name], f"{out.name} {name}"
        # No probe or temporary folder is left behind.
        assert sorted(p.name for p in (out / "scenario=pour").iterdir()) == sorted(episodes)
    # A crash costs its episode only, as in the pool (where the child dies of SIGSEGV; a Ray
    # worker that dies is tried again first).
    pool_errors = _pool(tmp_path / "pool-crashing", crashing=True)
    ray_errors = {line[1]: line[3] for line in lines if line[0] == "crashing"}
    crashed = {name for name, error in pool_errors.items() if error is not None}
    assert crashed and crashed != set(pool_errors)
    assert {name for name, error in ray_errors.items() if error != "None"} == crashed
    assert all("WorkerCrashedError after 3 attempts" in ray_errors[name] for name in crashed)
    assert _episodes(folders["crashing"]) == _episodes(tmp_path / "pool-crashing")


def _descendants(pid: int) -> dict[int, str]:
    """The processes under `pid` (Linux /proc): pid -> command line."""
    parents: dict[int, int] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # ended meanwhile
            continue
        parents[int(stat.parent.name)] = int(fields[1])
    found, frontier = {}, [pid]
    while frontier:
        parent = frontier.pop()
        for child, its_parent in parents.items():
            if its_parent == parent and child not in found:
                found[child] = _command(child)
                frontier.append(child)
    return found


def _command(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def _still_running(processes: dict[int, str]) -> dict[int, str]:
    return {pid: cmd for pid, cmd in processes.items() if cmd and _command(pid) == cmd}


# Ray's agents (no part in recording) outlive a killed driver for a minute or two.
AGENTS = ("ray::DashboardAgent", "ray::RuntimeEnvAgent")


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads processes from /proc")
def test_a_driver_killed_mid_run_leaves_whole_episodes_and_a_restart_completes_them(
    pool_episodes: dict[str, dict[str, bytes]], tmp_path: Path
) -> None:
    out = tmp_path / "ray"
    command, env = _driver(shared=out)
    driver = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, text=True)
    ray_processes: dict[int, str] = {}
    try:
        assert driver.stdout is not None
        first = driver.stdout.readline()  # one episode is done, others are in flight
        assert first, "the driver ended before any episode"
        ray_processes = _descendants(driver.pid)
        driver.send_signal(signal.SIGKILL)
        driver.wait(timeout=60)
        deadline = time.monotonic() + 60  # Ray ends the tasks of a driver that is gone
        while time.monotonic() < deadline:
            left = _still_running(ray_processes)
            if all(cmd.startswith(AGENTS) for cmd in left.values()):
                break
            time.sleep(0.5)
        assert all(cmd.startswith(AGENTS) for cmd in _still_running(ray_processes).values())
    finally:
        for pid in _still_running(ray_processes):
            os.kill(pid, signal.SIGKILL)
    left_behind = _episodes(out)
    assert 1 <= len(left_behind) < COUNT
    for name, files in left_behind.items():  # what is there is whole, and the pool's episode
        assert files == pool_episodes[name], name
    lines = _run_driver(shared=out)
    skipped = [line[1] for line in lines if line[2] == "True"]
    assert sorted(skipped) == sorted(name.removeprefix("episode=") for name in left_behind)
    assert _episodes(out) == pool_episodes
    assert not [p for p in (out / "scenario=pour").iterdir() if p.name.startswith(".")]


def test_record_with_ray_address_of_no_cluster_is_an_error_not_a_traceback(
    tmp_path: Path,
) -> None:
    command = [sys.executable, "-m", "vrdemo", "record", "pancake", "-n", "1", "--out",
               str(tmp_path / "d"), "--ray-address", "127.0.0.1:1"]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert done.returncode == 2, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    assert "no Ray cluster to use at 127.0.0.1:1" in done.stderr
    assert not (tmp_path / "d").exists()  # nothing was written
