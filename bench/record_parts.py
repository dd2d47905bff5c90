"""Where the recorder's time goes: each of its parts timed inside recorded runs.

The recorder's methods are wrapped with a CPU clock (the wrapper's own cost lands in the
figures, a few µs a call), episodes recorded at the default rates, and each part printed as a
share of the rest of the loop (physics, demonstrator, assists), which is what bench/record.py's
in-loop share measures as a whole. Detection's total includes its contacts and containment.

    .venv/bin/python bench/record_parts.py [--episodes 3] [--seed 0]
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

from record import clocked  # bench scripts are not a package

from vrdemo.record import RecordSettings, TaskScenario, episode_seed, run_demonstration
from vrdemo.record.detect import EventDetector
from vrdemo.record.frames import FrameLogger, ParticleLogger
from vrdemo.record.scenarios import task_names

PARTS: list[tuple[type, str, str]] = [
    (EventDetector, "sample", "detection, all of it"),
    (EventDetector, "_sample_contacts", "detection: contact points"),
    (EventDetector, "_sample_particles", "detection: containment of particles"),
    (ParticleLogger, "log", "particle reads and their log"),
    (FrameLogger, "log", "frames"),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    spent: dict[str, float] = defaultdict(float)
    for cls, name, label in PARTS:
        setattr(cls, name, clocked(getattr(cls, name), label, spent))
    print("| world | part | CPU s | share of the rest of the loop |")
    print("|---|---|---|---|")
    for task in task_names():
        spent.clear()
        scenario = TaskScenario(task)
        loop = recorder = 0.0
        for index in range(args.episodes):
            world, demo = scenario.build(episode_seed(args.seed, index))
            try:
                began = time.process_time()
                recording = run_demonstration(world, demo, RecordSettings())
                loop += time.process_time() - began
                recorder += recording.recorder_seconds
            finally:
                world.close()
        rest = loop - recorder
        print(f"| {task} | all of the loop's recording | {recorder:.3f} | {recorder / rest:.1%} |")
        for _, _, label in PARTS:
            print(f"| {task} | {label} | {spent[label]:.3f} | {spent[label] / rest:.1%} |")


if __name__ == "__main__":
    main()
