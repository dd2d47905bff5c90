"""Where a recording's episodes run: in local child processes, or as the tasks of a Ray cluster.

Both executors run the same episode function, `EpisodeJob.record` (vrdemo.record.dataset's
`record_one`: build, run, measure and write one episode atomically), and yield each episode's
`EpisodeResult` as it ends, in the order they end; the same seeds give byte-identical episodes
whichever runs them (tests/record/test_ray.py).

- `LocalProcesses(workers)`: `--jobs N`. Each episode in its own forked child
  (vrdemo.record.isolation): a crash in PyBullet costs that episode only.
- `RayCluster(address, workers)`: `--ray`. Each episode is a Ray task of one CPU, on this
  machine (`ray.init()`) or on the cluster at `address`. A task writes its episode into the
  dataset folder itself when it sees that folder (shared storage: the driver leaves a probe
  folder for it to find); a task on a node that does not see it records into a folder of its
  own and sends the five files back, and the driver writes them into place, atomically as
  always. A task whose worker dies (a fault in PyBullet, a lost node) is retried
  `RAY_RETRIES` times, then reported as a crash, as the local pool reports one. Ray is an
  optional extra (`pip install -e '.[ray]'`).

A killed driver leaves only complete episodes: a task's episode is renamed into place whole or
not at all, and Ray ends the tasks of a driver that is gone (as the local pool's children die
with their parent); the next run of the same command skips what is complete.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import socket
import tempfile
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from vrdemo.dataset import Layout
from vrdemo.dataset.atomic import temp_name
from vrdemo.record.episode import RecordSettings, install_episode
from vrdemo.record.isolation import run_isolated
from vrdemo.record.scenarios import Scenario

if TYPE_CHECKING:
    from vrdemo.record.dataset import EpisodeResult

#: A Ray started here: its workers at the driver's priority (Ray's own default is nice 15).
WORKER_NICENESS = {"worker_niceness": 0}
#: Attempts after the first for a task whose worker died (not for an episode that failed:
#: that is an error result, reported).
RAY_RETRIES = 2


@dataclass(frozen=True)
class EpisodeJob:
    """One episode to record: everything the episode function needs, picklable."""

    scenario: Scenario
    dataset: Path
    index: int
    base_seed: int
    settings: RecordSettings

    def record(self) -> EpisodeResult:
        from vrdemo.record.dataset import record_one

        return record_one(self.scenario, self.dataset, self.index, self.base_seed, self.settings)

    def crashed(self, how: str) -> EpisodeResult:
        """The result of an episode whose process died (`how`: a signal, an exit code)."""
        from vrdemo.record.dataset import EpisodeResult, episode_id, episode_seed

        seed = episode_seed(self.base_seed, self.index)
        message = f"the episode's process died ({how}) recording seed {seed} (index {self.index})"
        return EpisodeResult(
            self.scenario.name, episode_id(self.index), False, None, 0.0, 0.0, message
        )


class Executor(Protocol):
    def run(self, jobs: Sequence[EpisodeJob]) -> Iterator[EpisodeResult]:
        """Record every job; yield each result as its episode ends."""
        ...


@dataclass(frozen=True)
class LocalProcesses:
    """Episodes in forked child processes, at most `workers` at once."""

    workers: int = 1

    def run(self, jobs: Sequence[EpisodeJob]) -> Iterator[EpisodeResult]:
        yield from run_isolated(((job.record, _on_exit(job)) for job in jobs), self.workers)


def _on_exit(job: EpisodeJob) -> Callable[[int | None], EpisodeResult]:
    def result(exit_code: int | None) -> EpisodeResult:
        if exit_code is not None and exit_code < 0:
            return job.crashed(f"signal {-exit_code}")
        return job.crashed(f"exit code {exit_code}")

    return result


class RayUnavailable(RuntimeError):
    """`--ray` without Ray installed, or with no cluster to reach."""


@dataclass(frozen=True)
class RayCluster:
    """Episodes as Ray tasks: on a Ray started here (`address` None: `ray.init()`, which
    joins the cluster of RAY_ADDRESS if that is set) or on the cluster at `address`. At most
    `workers` tasks are in flight (None: two per CPU of the cluster); a Ray started here gets
    `workers` CPUs (None: all of this machine's)."""

    address: str | None = None
    workers: int | None = None
    #: None: a task writes in place when it sees the dataset folder; True: every task sends
    #: its files back (as a node without the shared storage does).
    stream: bool | None = None

    def connect(self) -> bool:
        """Start or join Ray unless this process has already; True if it did so now."""
        ray = _import_ray()
        if ray.is_initialized():
            return False
        cluster = self.address or os.environ.get("RAY_ADDRESS")
        if cluster:
            _check_reachable(cluster)  # Ray itself would retry for ever
        where = cluster or "this machine"
        # Ray's workers run at nice 15 by default, below everything else on the machine: a
        # Ray started here runs its episodes at this process's priority, as the pool does.
        here = {} if cluster else {"num_cpus": self.workers, "_system_config": WORKER_NICENESS}
        try:
            ray.init(
                address=self.address,
                include_dashboard=False,
                log_to_driver=False,
                configure_logging=False,
                **here,
            )
        except ConnectionError as error:
            raise RayUnavailable(f"no Ray cluster to use at {where}: {error}") from None
        return True

    def run(self, jobs: Sequence[EpisodeJob]) -> Iterator[EpisodeResult]:
        if not jobs:
            return
        ray = _import_ray()
        started = self.connect()
        probe = _leave_probe(jobs[0])
        task = ray.remote(num_cpus=1, max_retries=RAY_RETRIES)(_ray_episode)
        # Two per CPU keep every worker busy while results come back.
        limit = self.workers or 2 * max(1, int(ray.cluster_resources().get("CPU", 1)))
        queue = list(reversed(jobs))
        running: dict[Any, EpisodeJob] = {}
        try:
            while queue or running:
                while queue and len(running) < limit:
                    job = queue.pop()
                    running[task.remote(job, None if self.stream else probe.name)] = job
                done, _ = ray.wait(list(running), num_returns=1)
                job = running.pop(done[0])
                _keep_alive(probe)
                yield _collect(ray, done[0], job)
        finally:
            for ref in running:
                ray.cancel(ref, force=True)
            shutil.rmtree(probe, ignore_errors=True)
            if started:
                ray.shutdown()


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise RayUnavailable(
            "--ray needs Ray, an optional extra: pip install -e '.[ray]'"
        ) from None
    return ray


#: Seconds to wait for a cluster's address to answer.
CONNECT_TIMEOUT_S = 5.0
#: The port of a `ray://` address without one (Ray Client's default).
RAY_CLIENT_PORT = 10001


def _check_reachable(address: str) -> None:
    """Fail fast when nothing listens at a cluster address ("host:port", "ray://host[:port]";
    "auto" and "local" are left to Ray)."""
    if address in ("auto", "local"):
        return
    client = address.startswith("ray://")
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        host, port = address.removeprefix("ray://"), str(RAY_CLIENT_PORT) if client else ""
    if not port.isdigit():
        raise RayUnavailable(f"--ray {address}: expected HOST:PORT or ray://HOST[:PORT]")
    try:
        socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT_S).close()
    except OSError as error:
        raise RayUnavailable(f"no Ray cluster to use at {address}: {error}") from None


def _leave_probe(job: EpisodeJob) -> Path:
    """A hidden folder in the dataset that a task finds if it sees the same storage (named as
    a temporary of this process, so that a killed driver's probe is removed by the next run:
    vrdemo.dataset.atomic)."""
    probe = Layout(job.dataset).scenario_dir(job.scenario.name) / temp_name(
        f"probe-{uuid.uuid4().hex}"
    )
    probe.mkdir()
    return probe


def _keep_alive(probe: Path) -> None:
    """Touch the probe: another machine's run leaves a temporary that changes be
    (vrdemo.dataset.atomic.abandoned); one removed meanwhile only makes tasks send files."""
    with contextlib.suppress(OSError):
        os.utime(probe)


def _ray_episode(
    job: EpisodeJob, probe: str | None
) -> tuple[EpisodeResult, dict[str, bytes] | None]:
    """The Ray task: record in place on shared storage (where `probe` is found), or record
    here and send the files."""
    if probe is not None and (Layout(job.dataset).scenario_dir(job.scenario.name) / probe).is_dir():
        return job.record(), None
    from vrdemo.record.dataset import episode_id, prepare_dataset

    with tempfile.TemporaryDirectory() as local:
        here = replace(job, dataset=Path(local))
        prepare_dataset(here.dataset, job.scenario.name)
        result = here.record()
        folder = Layout(here.dataset).episode_dir(job.scenario.name, episode_id(job.index))
        if not folder.is_dir():
            return result, None
        return result, {path.name: path.read_bytes() for path in sorted(folder.iterdir())}


def _collect(ray: Any, ref: Any, job: EpisodeJob) -> EpisodeResult:
    """The result of a finished task, its files written into place when it sent them."""
    from ray import exceptions

    try:
        result, files = ray.get(ref)
    except (exceptions.WorkerCrashedError, exceptions.NodeDiedError) as error:
        return job.crashed(f"Ray: {type(error).__name__} after {RAY_RETRIES + 1} attempts")
    except exceptions.RayError as error:  # its last line says what (the rest is a traceback)
        return job.crashed(f"Ray: {str(error).strip().splitlines()[-1]}")
    if files is not None:
        install_episode(job.dataset, result.scenario, result.episode_id, files)
    return result
