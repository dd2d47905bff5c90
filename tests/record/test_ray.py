"""`--ray`: episodes as Ray tasks on a local cluster of two CPUs (vrdemo.record.executors).

One Ray cluster of two CPUs serves the module (`ray start --head`, as an existing cluster
would be started), and every Ray run is a driver script in its own process that joins it by
its address, as `vrdemo record --ray ADDRESS` does: the test process itself never starts Ray
(it forks the local pool's children, which a process with Ray's threads should not do).
Starting Ray costs seconds (tens on a loaded machine): the default tests start it once; the
slow ones start their own (`--ray` with no address) or restart workers (a crash is retried).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
from fake_scenes import FakeScenario

from vrdemo.record import RecordSettings, record_dataset

pytest.importorskip("ray", reason="Ray is an optional extra: pip install -e '.[ray]'")

HERE = Path(__file__).parent
COUNT, SEED, STEPS = 4, 3, 480
FILES = {"frames.parquet", "particles.parquet", "actions.parquet", "events.ttl", "meta.json"}
#: Seconds for Ray to start or to end what it ran (generous: the machine may be loaded).
RAY_WAIT_S = 180
#: The cluster's object store (Ray's default is 30 % of the memory): episodes of a few MB pass.
OBJECT_STORE_BYTES = 200_000_000

# A driver: joins the cluster at ADDRESS (when it is "-": the cluster of RAY_ADDRESS, else a
# Ray of two CPUs started here), then records into each folder given as OUT=MODE: "shared"
# (tasks write in place), "streamed" (every task sends its files back, as on a node without
# the shared storage) or "crashing" (two episodes; the first, of an odd seed, dies of a
# segfault).
DRIVER = """
import sys
sys.path.insert(0, {here!r})
from pathlib import Path
from fake_scenes import FakeScenario
from vrdemo.record import RecordSettings, record_dataset
from vrdemo.record.executors import RayCluster
address = None if sys.argv[1] == "-" else sys.argv[1]
RayCluster(address, workers=2).connect()
for argument in sys.argv[2:]:
    out, mode = argument.rsplit("=", 1)
    scenario = FakeScenario(max_steps={steps}, crash_odd_seeds=mode == "crashing")
    executor = RayCluster(address, workers=2, stream=True if mode == "streamed" else None)
    count = 2 if mode == "crashing" else {count}
    for result in record_dataset(scenario, Path(out), count, {seed}, RecordSettings(),
                                 executor=executor):
        print(mode, result.episode_id, result.skipped, result.error, flush=True)
"""


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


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


def _nice(pid: int) -> int:
    return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[16])


def _still_running(processes: dict[int, str]) -> dict[int, str]:
    return {pid: cmd for pid, cmd in processes.items() if cmd and _command(pid) == cmd}


def _end(processes: dict[int, str]) -> None:
    """Kill those of `processes` (started by this module) that still run, by their pid."""
    for pid in _still_running(processes):
        with contextlib.suppress(ProcessLookupError):  # ended meanwhile
            os.kill(pid, signal.SIGKILL)


def _env() -> dict[str, str]:
    """The environment of drivers and of the cluster: fake_scenes on the path (a driver's Ray
    started here hands it to its workers), no RAY_ADDRESS of the user's."""
    env = {k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"}
    env["PYTHONPATH"] = str(HERE)
    return env


@dataclass(frozen=True)
class Cluster:
    address: str
    head: int  # the pid of `ray start --head --block`: the cluster's processes are under it


@pytest.fixture(scope="module")
def cluster() -> Iterator[Cluster]:
    """A Ray cluster of two CPUs on this machine, started as an existing cluster is
    (`ray start --head`)."""
    if not Path("/proc/self/stat").exists():
        pytest.skip("the cluster's processes are found (and ended) through /proc")
    port = _free_port()
    temp = tempfile.mkdtemp(prefix="vrray-")  # short: Ray's socket paths must fit 107 bytes
    ray = Path(sys.executable).with_name("ray")  # the venv's, else the one on PATH
    if not ray.exists():
        ray = Path(shutil.which("ray") or "ray")
    start = [str(ray), "start", "--head", "--block", "--num-cpus", "2", "--port", str(port),
             "--node-ip-address", "127.0.0.1", "--temp-dir", temp,
             "--include-dashboard", "false", "--disable-usage-stats",
             "--object-store-memory", str(OBJECT_STORE_BYTES)]  # fmt: skip
    head = subprocess.Popen(
        start,
        env=_env(),  # the cluster's workers import fake_scenes, as every node imports vrdemo
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    started: dict[int, str] = {}
    try:
        assert head.stdout is not None
        deadline, output = time.monotonic() + RAY_WAIT_S, []
        while time.monotonic() < deadline:  # "Ray runtime started." once its node is up
            line = head.stdout.readline()
            output.append(line)
            if not line or "Ray runtime started" in line:
                break
        assert "Ray runtime started" in "".join(output), "".join(output)[-3000:]
        started = _descendants(head.pid)
        yield Cluster(f"127.0.0.1:{port}", head.pid)
    finally:
        started |= _descendants(head.pid)
        head.kill()
        head.wait(timeout=60)
        _end(started)
        _end(started | {p: c for p, c in _descendants(1).items() if temp in c})


def _driver(address: str | None, **outs: Path) -> tuple[list[str], dict[str, str]]:
    script = DRIVER.format(here=str(HERE), steps=STEPS, count=COUNT, seed=SEED)
    env = _env()
    folders = [f"{out}={mode}" for mode, out in outs.items()]
    return [sys.executable, "-c", script, address or "-", *folders], env


def _run_driver(
    address: str | None, ray_address: str | None = None, **outs: Path
) -> list[list[str]]:
    """Run a driver to its end; `ray_address`: RAY_ADDRESS in its environment."""
    command, env = _driver(address, **outs)
    if ray_address is not None:
        env["RAY_ADDRESS"] = ray_address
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


def _assert_the_pools(out: Path, pool_episodes: dict[str, dict[str, bytes]]) -> None:
    episodes = _episodes(out)
    assert set(episodes) == set(pool_episodes)
    for name, files in episodes.items():
        assert set(files) == FILES
        assert files == pool_episodes[name], f"{out.name} {name}"
    # No probe or temporary folder is left behind.
    assert sorted(p.name for p in (out / "scenario=pour").iterdir()) == sorted(episodes)


def test_ray_on_two_cpus_records_the_episodes_of_jobs_2_byte_for_byte(
    cluster: Cluster, pool_episodes: dict[str, dict[str, bytes]], tmp_path: Path
) -> None:
    folders = {mode: tmp_path / mode for mode in ("shared", "streamed")}
    lines = _run_driver(cluster.address, **folders)
    for mode, out in folders.items():
        ours = [line[1:] for line in lines if line[0] == mode]
        assert sorted(ours) == [[f"{i:06d}", "False", "None"] for i in range(COUNT)]
        _assert_the_pools(out, pool_episodes)


# Ray's agents (no part in recording) outlive a killed driver that started Ray for a minute.
AGENTS = ("ray::DashboardAgent", "ray::RuntimeEnvAgent")


@pytest.mark.parametrize(
    "ray_of", ["a cluster", pytest.param("the driver", marks=pytest.mark.slow)]
)  # slow: a Ray started twice more
def test_a_driver_killed_mid_run_leaves_whole_episodes_and_a_restart_completes_them(
    ray_of: str,
    pool_episodes: dict[str, dict[str, bytes]],
    tmp_path: Path,
    request: pytest.FixtureRequest,
) -> None:
    cluster: Cluster | None = request.getfixturevalue("cluster") if ray_of == "a cluster" else None
    out = tmp_path / "ray"
    command, env = _driver(cluster.address if cluster else None, shared=out)
    driver = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, text=True)
    assert driver.stdout is not None
    first = driver.stdout.readline()  # one episode is done, others are in flight
    assert first, "the driver ended before any episode"
    started_here = _descendants(driver.pid)  # a Ray the driver started runs under it
    if cluster is None:  # its episodes at the driver's priority (Ray's default: nice 15)
        tasks = [pid for pid, command in started_here.items() if command.startswith("ray::_ray")]
        assert tasks and {_nice(pid) for pid in tasks} == {_nice(driver.pid)}
    driver.send_signal(signal.SIGKILL)
    driver.wait(timeout=60)
    # Ray ends the tasks of a driver that is gone (a cluster that stays, or the Ray the
    # driver started, all of it but its agents): no episode runs any more.
    deadline = time.monotonic() + RAY_WAIT_S
    try:
        while time.monotonic() < deadline:
            if cluster is not None:
                running = _descendants(cluster.head).values()
                left = [command for command in running if command.startswith("ray::_ray_episode")]
            else:
                running = _still_running(started_here).values()
                left = [command for command in running if not command.startswith(AGENTS)]
            if not left:
                break
            time.sleep(0.5)
        else:
            pytest.fail(f"the killed driver's tasks still run: {left}")
    finally:
        _end(started_here)
    left_behind = _episodes(out)
    assert 1 <= len(left_behind) < COUNT
    for name, files in left_behind.items():  # what is there is whole, and the pool's episode
        assert files == pool_episodes[name], name
    # The same command again (a cluster named by RAY_ADDRESS this time).
    lines = _run_driver(None, ray_address=cluster.address if cluster else None, shared=out)
    skipped = [line[1] for line in lines if line[2] == "True"]
    assert sorted(skipped) == sorted(name.removeprefix("episode=") for name in left_behind)
    _assert_the_pools(out, pool_episodes)


@pytest.mark.slow  # a worker that dies is started again twice (seconds each)
def test_a_crash_costs_its_episode_only_as_in_the_pool(cluster: Cluster, tmp_path: Path) -> None:
    lines = _run_driver(cluster.address, crashing=tmp_path / "ray")
    pool_errors = _pool(tmp_path / "pool", crashing=True)
    ray_errors = {line[1]: line[3] for line in lines if line[0] == "crashing"}
    crashed = {name for name, error in pool_errors.items() if error is not None}
    assert crashed and crashed != set(pool_errors)
    assert {name for name, error in ray_errors.items() if error != "None"} == crashed
    # The pool's child dies of SIGSEGV; a Ray worker that dies is tried again first.
    assert all("WorkerCrashedError after 3 attempts" in ray_errors[name] for name in crashed)
    assert _episodes(tmp_path / "ray") == _episodes(tmp_path / "pool")


def _record_cli(out: Path, *options: str) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, "-m", "vrdemo", "record", "pancake", "-n", "2", "--seed", "5",
               "--out", str(out), *options]  # fmt: skip
    env = {**_env(), "COLUMNS": "120"}  # the progress bar's line whole
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=1800)
    assert done.returncode == 0, done.stderr[-3000:]
    return done


def _task_episodes(dataset: Path) -> dict[str, bytes]:
    return {
        str(f.relative_to(dataset)): f.read_bytes()
        for f in sorted(dataset.glob("scenario=pancake/episode=*/*"))
    }


@pytest.mark.slow  # four real pancake episodes and a Ray started by the command
@pytest.mark.parametrize("where", ["--ray", "--ray ADDRESS", "--ray=ADDRESS"])
def test_vrdemo_record_with_ray_shows_the_progress_of_jobs_and_records_its_episodes(
    where: str, tmp_path: Path, request: pytest.FixtureRequest
) -> None:
    options = ["--ray", "--jobs", "2"]
    if where != "--ray":
        address = request.getfixturevalue("cluster").address
        options = ["--ray", address] if " " in where else [f"--ray={address}"]
    pool = _record_cli(tmp_path / "pool", "--jobs", "2")
    ray = _record_cli(tmp_path / "ray", *options)
    assert _task_episodes(tmp_path / "ray") == _task_episodes(tmp_path / "pool")
    for done in (pool, ray):
        assert "recording" in done.stderr and "2/2 episodes" in done.stderr, done.stderr
        assert "measured outcomes" in done.stderr


def test_record_with_ray_address_of_no_cluster_is_an_error_not_a_traceback(
    tmp_path: Path,
) -> None:
    command = [sys.executable, "-m", "vrdemo", "record", "pancake", "-n", "1", "--out",
               str(tmp_path / "d"), "--ray", "127.0.0.1:1"]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert done.returncode == 2, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    assert "no Ray cluster to use at 127.0.0.1:1" in done.stderr
    assert not (tmp_path / "d").exists()  # nothing was written
