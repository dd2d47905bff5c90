"""What recording costs: bare stepping against stepping with the recorder, same run, same scenes.

For each world at its default particle count, episodes with the same seeds are run both
ways, interleaved and repeated in alternating order (bare, recorded, recorded, bare, ...; the
fastest of each counts): with the demonstrator alone stepping the world (no logging, no
detection), and through the recorder, including measuring the outcome and writing the
episode's files. Both arms build the same world from the same seed (untimed) and step it with
the same demonstrator and assists. Times are CPU seconds of this process (PyBullet DIRECT
runs in it), which other load on a shared machine disturbs far less than wall time. Printed
per world:

- overhead: recorded time over bare time (all of it: physics, logging, detection, writing);
- physics rec/bare: the time both arms spent stepping the world and in the demonstrator, the
  same work in both: its distance from 1.00 is how far the machine's load moved the overhead
  column between the runs (on this shared machine, by up to 15 % per episode);
- in-loop share: 1 + (frame logging and detection time) / (the rest of the same run's loop),
  a ratio measured within one run; writing excluded, and so is the logging of the hand's
  target (a tuple of eight floats per logged step, not worth two clock reads);
- within-run overhead: the same with the writing added, 1 + (logging, detection and writing)
  / (the rest of the loop): the overhead as one run sees it, steadier than `overhead` under
  load that changes between runs, but blind to any slowing of the physics by the recorder
  (caches), which `overhead` includes;
- writing s: the time to measure the outcome and write the files at the end;
- RTF: simulated seconds per CPU second of the recorded runs (one core);
- bytes/sim s: bytes written per simulated second.

With `--executor pool|ray` it measures instead how fast whole recordings go: `record_dataset`
of the same episodes (pancake, base seed `--seed`) into a fresh dataset, by the local process
pool (`--jobs`) or by Ray tasks (`--ray`, a Ray started here with as many CPUs as workers), with
1 and 2 workers, in episodes per minute of wall time (this is parallelism, so wall time: the
load of other processes shows, and the load average is printed). `ray` measures the pool too,
as its peer in the same run; arms alternate, repeated `--repeat` times, the fastest kept. Ray's
start and its workers' first import are left out (a warm-up round); every arm's episodes are
checked to be the pool's, byte for byte. Beside the wall time, the CPU seconds an episode
cost (this process, the pool's children, Ray's daemons and workers: all the work the
recording made the machine do), which the load of other processes disturbs far less: the
executor's own overhead, where wall time under load measures mostly the load.

    .venv/bin/python bench/record.py [--episodes 3] [--repeat 5] [--seed 0] [--rate 60]
        [--particle-rate 30] [--detect-rate 20]
    .venv/bin/python bench/record.py --executor ray [--episodes 6] [--repeat 2]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from vrdemo.record import (
    DEFAULT_THRESHOLDS,
    RecordSettings,
    TaskScenario,
    episode_seed,
    record_dataset,
    run_bare,
)
from vrdemo.record.dataset import episode_id
from vrdemo.record.episode import (
    DEFAULT_LOG_RATE_HZ,
    DEFAULT_PARTICLE_RATE_HZ,
    EpisodeInfo,
    episode_meta,
    run_demonstration,
    write_episode,
)
from vrdemo.record.executors import Executor, LocalProcesses, RayCluster
from vrdemo.record.scenarios import task_names
from vrdemo.record.world_api import DemonstratorLike, WorldLike


def clocked(
    function: Callable[..., Any], label: str, spent: dict[str, float]
) -> Callable[..., Any]:
    """`function` with the CPU seconds of each call added to ``spent[label]``."""

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        began = time.process_time()
        try:
            return function(*args, **kwargs)
        finally:
            spent[label] += time.process_time() - began

    return wrapper


def timed_physics(world: WorldLike, demo: DemonstratorLike) -> dict[str, float]:
    """Clock the world's step and the demonstrator's act. Returns where the seconds spent in
    them accumulate (``["physics"]``): the same work in both arms (the same episode, stepped
    the same way), so their ratio shows how much the machine's load moved between the runs."""
    spent = {"physics": 0.0}
    world.step = clocked(world.step, "physics", spent)  # type: ignore[method-assign]
    demo.act = clocked(demo.act, "physics", spent)  # type: ignore[method-assign]
    return spent


@dataclass
class Bare:
    cpu: float
    physics: float  # of which stepping and acting
    sim: float
    particles: int


def bare_run(scenario: TaskScenario, seed: int) -> Bare:
    """The demonstration without recording."""
    world, demo = scenario.build(seed)
    physics = timed_physics(world, demo)
    try:
        began = time.process_time()
        steps = run_bare(world, demo)
        cpu = time.process_time() - began
        particles = sum(len(g.body_ids) for g in world.particle_groups.values())
        return Bare(cpu, physics["physics"], steps * world.dt, particles)
    finally:
        world.close()


@dataclass
class Recorded:
    cpu: float  # the whole recorded run: physics, logging, detection, writing
    physics: float  # of which stepping and acting
    inside: float  # of which logging and detection inside the loop
    writing: float  # of which writing the episode's files
    sim: float
    written: int  # bytes


def recorded_run(
    scenario: TaskScenario, base_seed: int, index: int, settings: RecordSettings, out: Path
) -> Recorded:
    """The same demonstration through the recorder, files written (world built untimed)."""
    info = EpisodeInfo(scenario.name, episode_id(index), index, episode_seed(base_seed, index), 0)
    world, demo = scenario.build(info.seed)
    physics = timed_physics(world, demo)
    try:
        began = time.process_time()
        recording = run_demonstration(world, demo, settings)
        written_from = time.process_time()
        outcome = scenario.outcome(world)
        meta = episode_meta(info, world, demo, recording, outcome, settings.thresholds)
        folder = write_episode(out, info, world, recording, meta)
        ended = time.process_time()
    finally:
        world.close()
    size = sum(f.stat().st_size for f in folder.iterdir())
    shutil.rmtree(folder)
    return Recorded(
        ended - began,
        physics["physics"],
        recording.recorder_seconds,
        ended - written_from,
        recording.steps * world.dt,
        size,
    )


def tree_cpu_seconds() -> float:
    """CPU seconds of this process, of its children that ended (the pool's), and of the
    processes under it that still run (Ray's: its daemons and workers)."""
    ended = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + ended.ru_utime + ended.ru_stime + _live_descendants_cpu()


def _live_descendants_cpu() -> float:
    parents: dict[int, tuple[int, float]] = {}
    tick = os.sysconf("SC_CLK_TCK")
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # ended meanwhile
            continue
        # After the command: state, ppid, ... utime and stime are fields 14 and 15 of stat.
        parents[int(stat.parent.name)] = (
            int(fields[1]),
            (int(fields[11]) + int(fields[12])) / tick,
        )
    total, frontier, seen = 0.0, [os.getpid()], set()
    while frontier:
        parent = frontier.pop()
        for pid, (ppid, cpu) in parents.items():
            if ppid == parent and pid not in seen:
                seen.add(pid)
                total += cpu
                frontier.append(pid)
    return total


def timed_recording(executor: Executor, episodes: int, seed: int, out: Path) -> tuple[float, float]:
    """Wall and CPU seconds (tree_cpu_seconds) to record `episodes` pancake episodes into the
    fresh folder `out`."""
    began, began_cpu = time.perf_counter(), tree_cpu_seconds()
    results = list(
        record_dataset(TaskScenario("pancake"), out, episodes, seed, RecordSettings(),
                       executor=executor)
    )  # fmt: skip
    spent, spent_cpu = time.perf_counter() - began, tree_cpu_seconds() - began_cpu
    if errors := [r.error for r in results if r.error]:
        raise RuntimeError(f"episodes failed: {errors}")
    return spent, spent_cpu


def episode_bytes(dataset: Path) -> dict[str, bytes]:
    return {
        str(f.relative_to(dataset)): f.read_bytes()
        for f in sorted(dataset.glob("scenario=*/episode=*/*"))
    }


def throughput(kind: str, episodes: int, seed: int, repeat: int) -> None:
    """Episodes per minute of `record_dataset` with 1 and 2 workers (see the module doc)."""
    arms: list[tuple[str, int]] = [("pool", 1), ("pool", 2)]
    if kind == "ray":
        import ray

        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        arms += [("ray", 1), ("ray", 2)]
    print("load average at the start: {:.1f} {:.1f} {:.1f}".format(*os.getloadavg()))
    best: dict[tuple[str, int], float] = {}
    best_cpu: dict[tuple[str, int], float] = {}
    reference: dict[str, bytes] | None = None
    with tempfile.TemporaryDirectory() as temp:
        if kind == "ray":  # Ray's workers start and import vrdemo.sim: not part of the rate
            timed_recording(RayCluster(workers=2), 2, seed + 1, Path(temp) / "warm-up")
        for round_ in range(repeat):
            order = arms if round_ % 2 == 0 else arms[::-1]
            for name, workers in order:
                out = Path(temp) / f"{name}-{workers}-{round_}"
                runner: Executor = (
                    LocalProcesses(workers) if name == "pool" else RayCluster(workers=workers)
                )
                spent, cpu = timed_recording(runner, episodes, seed, out)
                best[(name, workers)] = min(best.get((name, workers), spent), spent)
                best_cpu[(name, workers)] = min(best_cpu.get((name, workers), cpu), cpu)
                load = os.getloadavg()[0]
                print(f"{name} {workers}: {spent:.1f} s wall, {cpu:.1f} s CPU, load {load:.1f}")
                files = episode_bytes(out)
                if reference is None:
                    reference = files
                elif files != reference:
                    raise RuntimeError(f"{name} with {workers} workers recorded other episodes")
                shutil.rmtree(out)
    print("load average at the end: {:.1f} {:.1f} {:.1f}".format(*os.getloadavg()))
    print(f"\nrecording {episodes} pancake episodes, fastest of {repeat}")
    print("| executor | workers | wall s | episodes/min | vs 1 worker | vs pool "
          "| CPU s/episode | CPU vs pool |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for name, workers in arms:
        spent, cpu = best[(name, workers)], best_cpu[(name, workers)] / episodes
        rate = 60.0 * episodes / spent
        scaling = best[(name, 1)] / spent
        peer = best[("pool", workers)] / spent
        cpu_peer = cpu / (best_cpu[("pool", workers)] / episodes)
        print(f"| {name} | {workers} | {spent:.1f} | {rate:.2f} | {scaling:.2f}x | {peer:.2f} "
              f"| {cpu:.2f} | {cpu_peer:.2f} |")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=5, help="interleaved runs per episode")
    parser.add_argument("--rate", type=float, default=DEFAULT_LOG_RATE_HZ, help="frames (Hz)")
    parser.add_argument(
        "--particle-rate", type=float, default=DEFAULT_PARTICLE_RATE_HZ, help="particles (Hz)"
    )
    parser.add_argument(
        "--detect-rate", type=float, default=DEFAULT_THRESHOLDS.detect_rate_hz, help="(Hz)"
    )
    parser.add_argument(
        "--executor", choices=("pool", "ray"), help="measure whole recordings' throughput"
    )
    args = parser.parse_args()
    if args.executor is not None:
        throughput(args.executor, args.episodes, args.seed, args.repeat)
        return
    thresholds = replace(DEFAULT_THRESHOLDS, detect_rate_hz=args.detect_rate)
    settings = RecordSettings(args.rate, args.particle_rate, thresholds)
    rows = []
    with tempfile.TemporaryDirectory() as temp:
        tmp = Path(temp)
        for task in task_names():
            scenario = TaskScenario(task)
            (tmp / f"scenario={task}").mkdir()
            bares: list[Bare] = []
            runs: list[Recorded] = []
            for index in range(args.episodes):
                seed = episode_seed(args.seed, index)
                # Interleaved repeats, in alternating order (so that neither arm always runs
                # first); the fastest of each is the least disturbed by other load.
                bare, recorded = [], []
                for repeat in range(args.repeat):
                    if repeat % 2:
                        recorded.append(recorded_run(scenario, args.seed, index, settings, tmp))
                    bare.append(bare_run(scenario, seed))
                    if not repeat % 2:
                        recorded.append(recorded_run(scenario, args.seed, index, settings, tmp))
                best = min(recorded, key=lambda r: r.cpu)
                fastest = min(bare, key=lambda b: b.cpu)
                if abs(best.sim - fastest.sim) > 1e-9:
                    raise RuntimeError(f"{task} {index}: bare and recorded runs differ in length")
                bares.append(fastest)
                runs.append(best)
            rows.append((task, bares, runs))
    print(
        f"recording cost, {args.episodes} episodes per world, frames {args.rate:g} Hz, "
        f"particles {args.particle_rate:g} Hz, detection {args.detect_rate:g} Hz"
    )
    header = (
        "world", "particles", "sim s", "bare CPU s", "recorded CPU s", "overhead",
        "physics rec/bare", "in-loop share", "within-run overhead", "writing s", "RTF",
        "bytes/sim s",
    )  # fmt: skip
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for task, bares, runs in rows:
        bare_cpu = sum(b.cpu for b in bares)
        sim = sum(r.sim for r in runs)
        cpu = sum(r.cpu for r in runs)
        inside = sum(r.inside for r in runs)
        writing = sum(r.writing for r in runs)
        written = sum(r.written for r in runs)
        # The same stepping and acting in both arms: away from 1.00, the machine's load
        # changed between the runs, and the overhead column moves with it.
        drift = sum(r.physics for r in runs) / sum(b.physics for b in bares)
        # In-loop share: logging+detection time over the rest of the same run's loop time,
        # a ratio measured within one run (robust to load that changes between runs).
        loop = cpu - writing
        print(
            f"| {task} | {bares[0].particles} | {sim:.1f} | {bare_cpu:.2f} | {cpu:.2f} | "
            f"{cpu / bare_cpu:.3f} | {drift:.3f} | {1 + inside / (loop - inside):.3f} | "
            f"{1 + (inside + writing) / (loop - inside):.3f} | {writing:.2f} | "
            f"{sim / cpu:.2f}x | {written / sim:,.0f} |"
        )


if __name__ == "__main__":
    main()
