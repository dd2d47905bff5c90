"""Demonstration outcomes and speed: N episodes per task with the default parameter ranges.

No recording: world + demonstrator + measured outcome. Prints, per task, successes and
failures by the measured outcome, the failure reasons, and the speed of an episode on one
core: steps/s and real-time factor (simulated seconds per second), both per CPU second of the
episode's process (what one core does, whatever else shares the machine) and per wall second,
and the share of the wall time spent inside PyBullet's stepSimulation (the peer: the bare
physics of the same episodes; the rest is assists, demonstrator and Python).

    .venv/bin/python bench/outcomes.py -n 50 --jobs 2
"""

from __future__ import annotations

import argparse
import time
from collections import Counter
from multiprocessing import Pool
from typing import Any

import numpy as np

from vrdemo.demonstrators import TASKS, make_demonstrator
from vrdemo.sim import World, load_world_spec
from vrdemo.sim.bullet import pb
from vrdemo.sim.outcome import COVERAGE_MIN, SAUCE_OFF_LIMIT, SPILL_LIMIT, measure_outcome

#: Roundness (middle over largest covariance eigenvalue) below which a pancake counts as long.
LONG_PANCAKE = 0.6

_physics_seconds = 0.0
_bare_step = pb.stepSimulation


def _timed_step(*args: Any, **kwargs: Any) -> Any:
    global _physics_seconds
    start = time.perf_counter()
    result = _bare_step(*args, **kwargs)
    _physics_seconds += time.perf_counter() - start
    return result


pb.stepSimulation = _timed_step


def failure_reasons(task: str, outcome: dict[str, Any]) -> list[str]:
    if outcome["success"]:
        return []
    reasons = []
    if task == "pancake":
        if outcome["pancake_particles"] == 0:
            reasons.append("no pancake set")
        if outcome["particles_spilled"] > SPILL_LIMIT * outcome["particles_total"]:
            reasons.append("batter spilled")
        if outcome["pancake_particles"] and not outcome["turned_over"]:
            reasons.append("not turned over")
        if outcome["pancake_particles"] and not outcome["on_maker"]:
            reasons.append("off the maker")
    else:
        poured = outcome["sauce_total"] - outcome["sauce_in_cup"]
        if outcome["sauce_off_dough"] > SAUCE_OFF_LIMIT * poured:
            reasons.append("sauce off the dough")
        if outcome["coverage"] < COVERAGE_MIN:
            reasons.append("low sauce coverage")
        for name, n in outcome["toppings"].items():
            if n == 0:
                reasons.append(f"no {name} on the pizza")
    return reasons


def pancake_shapes(rows: list[dict[str, Any]]) -> str:
    """How round the set pancakes came out, and how much the hand's drift while pouring
    decides it (Pearson correlation of roundness with drift_speed)."""
    shaped = [r for r in rows if r["outcome"]["pancake_particles"]]
    if len(shaped) < 3:
        return "roundness: fewer than 3 pancakes set"
    roundness = np.array([r["outcome"]["roundness"] for r in shaped])
    drift = np.array([r["params"]["drift_speed"] for r in shaped])
    correlation = float(np.corrcoef(roundness, drift)[0, 1])
    long = int(np.count_nonzero(roundness < LONG_PANCAKE))
    return (
        f"roundness: mean {roundness.mean():.2f}, below {LONG_PANCAKE} (long) {long} of "
        f"{len(shaped)}, correlation with drift_speed {correlation:+.2f}"
    )


def episode(job: tuple[str, int]) -> dict[str, Any]:
    global _physics_seconds
    task, seed = job
    spec = load_world_spec(TASKS[task].world_file)
    _physics_seconds = 0.0
    start = time.perf_counter()
    cpu_start = time.process_time()
    with World.build(spec, seed=seed) as world:
        demo = make_demonstrator(task, world, seed)
        demo.run()
        wall = time.perf_counter() - start
        cpu = time.process_time() - cpu_start
        outcome = measure_outcome(task, world)
        return {
            "task": task,
            "seed": seed,
            "steps": world.step_index,
            "sim_seconds": world.time,
            "wall": wall,
            "cpu": cpu,
            "physics": _physics_seconds,
            "outcome": outcome,
            "params": demo.params,
            "reasons": failure_reasons(task, outcome),
        }


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("-n", type=int, default=50, help="episodes per task")
    parser.add_argument("--seed", type=int, default=0, help="first seed")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--tasks", nargs="*", default=sorted(TASKS))
    parser.add_argument("-v", "--verbose", action="store_true", help="one line per episode")
    args = parser.parse_args()
    jobs = [(task, args.seed + i) for task in args.tasks for i in range(args.n)]
    with Pool(args.jobs) as pool:
        results = pool.map(episode, jobs, chunksize=1)
    header = ("task", "episodes", "success", "failure", "steps/s", "x real time", "physics")
    print("{:8} {:>8} {:>7} {:>7} {:>17} {:>17} {:>7}".format(*header))
    print(
        "{:8} {:>8} {:>7} {:>7} {:>8} {:>8} {:>8} {:>8} {:>7}".format(
            *[""] * 4, *["cpu", "wall"] * 2, "share"
        )
    )
    for task in args.tasks:
        rows = [r for r in results if r["task"] == task]
        wins = sum(r["outcome"]["success"] for r in rows)
        steps = sum(r["steps"] for r in rows)
        wall = sum(r["wall"] for r in rows)
        sim = sum(r["sim_seconds"] for r in rows)
        cpu = sum(r["cpu"] for r in rows)
        physics = sum(r["physics"] for r in rows)
        rates = (steps / cpu, steps / wall, sim / cpu, sim / wall, physics / wall)
        cells = (task, len(rows), wins, len(rows) - wins, *rates)
        print("{:8} {:8d} {:7d} {:7d} {:8.0f} {:8.0f} {:8.2f} {:8.2f} {:7.2f}".format(*cells))
        reasons = Counter(reason for r in rows for reason in r["reasons"])
        for reason, count in reasons.most_common():
            print(f"    {reason}: {count}")
        if task == "pancake":
            print(f"    {pancake_shapes(rows)}")
        if args.verbose:
            for r in rows:
                timing = f"{r['sim_seconds']:5.1f}s sim {r['wall']:5.2f}s wall"
                print(f"    seed {r['seed']:3d} {timing} {r['outcome']}")


if __name__ == "__main__":
    main()
