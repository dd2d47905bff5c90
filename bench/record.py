"""What recording costs: bare stepping against stepping with the recorder, same run, same scenes.

For each world at its default particle count, episodes with the same seeds are run twice,
interleaved (bare, recorded, bare, recorded, ...): once with the demonstrator alone stepping
the world (no logging, no detection), once through the recorder, including writing the
episode's files. Printed: the overhead as a ratio of wall times, the real-time factor of the
recorded runs (simulated seconds per wall second, one core) and the bytes written per
simulated second.

    .venv/bin/python bench/record.py [--episodes 3] [--seed 0] [--rate 60]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from vrdemo.record import RecordSettings, TaskScenario, episode_seed, run_bare
from vrdemo.record.dataset import record_one
from vrdemo.record.scenarios import task_names


def bare_run(scenario: TaskScenario, seed: int) -> tuple[float, float, int]:
    """(wall seconds, simulated seconds, particles) of the demonstration without recording."""
    world, demo = scenario.build(seed)
    try:
        began = time.perf_counter()
        steps = run_bare(world, demo)
        wall = time.perf_counter() - began
        particles = sum(len(g.body_ids) for g in world.particle_groups.values())
        return wall, steps * world.dt, particles
    finally:
        world.close()


def recorded_run(
    scenario: TaskScenario, base_seed: int, index: int, settings: RecordSettings, out: Path
) -> tuple[float, float, int]:
    """(wall seconds, simulated seconds, bytes written) of the same demonstration, recorded.

    The world is built outside the timed part, as in bare_run."""
    world, demo = scenario.build(episode_seed(base_seed, index))

    class Prebuilt:
        name = scenario.name

        def build(self, seed: int) -> tuple[object, object]:
            return world, demo

        def outcome(self, w: object) -> dict[str, object]:
            return scenario.outcome(world)

    began = time.perf_counter()
    result = record_one(Prebuilt(), out, index, base_seed, settings)  # type: ignore[arg-type]
    wall = time.perf_counter() - began
    if result.error:
        raise RuntimeError(f"{scenario.name} episode {index}: {result.error}")
    folder = out / f"scenario={scenario.name}" / f"episode={result.episode_id}"
    written = sum(f.stat().st_size for f in folder.iterdir())
    return wall, result.sim_seconds, written


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rate", type=float, default=60.0, help="frame log rate (Hz)")
    args = parser.parse_args()
    settings = RecordSettings(log_rate_hz=args.rate)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for task in task_names():
            scenario = TaskScenario(task)
            bare_wall = rec_wall = sim = written = 0.0
            particles = 0
            for index in range(args.episodes):
                seed = episode_seed(args.seed, index)
                wall, bare_sim, particles = bare_run(scenario, seed)
                bare_wall += wall
                out = Path(tmp) / task
                out.mkdir(exist_ok=True)
                wall, rec_sim, size = recorded_run(scenario, args.seed, index, settings, out)
                if abs(rec_sim - bare_sim) > 1e-9:
                    raise RuntimeError(f"{task} {index}: bare and recorded runs differ in length")
                rec_wall += wall
                sim += rec_sim
                written += size
            rows.append((task, particles, sim, bare_wall, rec_wall, written))
    print(f"recording cost, {args.episodes} episodes per world, log rate {args.rate:g} Hz")
    header = (
        "world",
        "particles",
        "sim s",
        "bare s",
        "recorded s",
        "overhead",
        "RTF",
        "bytes/sim s",
    )
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for task, particles, sim, bare_wall, rec_wall, written in rows:
        print(
            f"| {task} | {particles} | {sim:.1f} | {bare_wall:.2f} | {rec_wall:.2f} | "
            f"{rec_wall / bare_wall:.3f} | {sim / rec_wall:.2f}x | {written / sim:,.0f} |"
        )


if __name__ == "__main__":
    main()
