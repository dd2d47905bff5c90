"""Short real episodes with a digest of the physics state after every step: what the
reproducibility tests compare between machines (docs/reproducibility.md).

Each case is the first steps of a task's episode 0 at base seed 1: the grasp, the lift and
the start of the pour, where machines that round differently part first. Recorded through the
recorder's own functions (run_demonstration, the outcome, episode_meta, write_episode), with
every physics step followed by `state_digest`.

    python tests/record/short_episode.py OUT.json "how and where it was recorded"

writes the fixture of the machine it runs on (tests/fixtures/reproducibility/).
"""

from __future__ import annotations

import hashlib
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq

from vrdemo.record import RecordSettings, TaskScenario, episode_seed, run_demonstration
from vrdemo.record.episode import EpisodeInfo, episode_meta, write_episode
from vrdemo.sim.digest import state_digest

#: Steps recorded per task: past the first parting step seen between machines (step 217,
#: docs/reproducibility.md) and into the pour, where a last-bit difference grows to millimetres.
CASES = {"pancake": 480, "pizza": 480}
BASE_SEED = 1


def table_digest(path: Path) -> str:
    """A digest of a Parquet file's column values (not of its bytes, which name the writer's
    pyarrow version)."""
    digest = hashlib.sha256()
    table = pq.ParquetFile(path).read()  # the file alone: no columns from its folder names
    for name in table.column_names:
        values = table.column(name).to_numpy(zero_copy_only=False)
        digest.update(name.encode())
        if values.dtype == object:
            digest.update("\0".join(map(str, values)).encode())
        else:
            digest.update(values.tobytes())
    return digest.hexdigest()[:16]


def record_short(task: str, steps: int, out: Path) -> dict[str, Any]:
    """Record the first `steps` of the task's episode 0 into `out`; what a machine's run of
    it comes to: the state digest of every step, the tables' values, events and outcome."""
    scenario = TaskScenario(task)
    info = EpisodeInfo(task, "000000", 0, episode_seed(BASE_SEED, 0), BASE_SEED)
    world, demo = scenario.build(info.seed)
    demo.max_steps = steps
    digests = [state_digest(world.client)]
    physics_step = world.step

    def step_and_digest() -> None:
        physics_step()
        digests.append(state_digest(world.client))

    world.step = step_and_digest  # type: ignore[method-assign]
    try:
        recording = run_demonstration(world, demo, RecordSettings())
        outcome = scenario.outcome(world)
        meta = episode_meta(info, world, demo, recording, outcome, RecordSettings().thresholds)
        folder = write_episode(out, info, world, recording, meta)
    finally:
        world.close()
    events = "\n".join(map(repr, recording.events))
    return {
        "platform": meta.platform.model_dump() if meta.platform else None,
        "state": digests,
        "tables": {
            name: table_digest(folder / f"{name}.parquet")
            for name in ("frames", "particles", "actions")
        },
        "events": hashlib.sha256(events.encode()).hexdigest()[:16],
        "outcome": outcome,
    }


def first_difference(ours: list[str], theirs: list[str]) -> int | None:
    """The first step whose state digests differ (or where one run ends), or None."""
    for step, (a, b) in enumerate(zip(ours, theirs, strict=False)):
        if a != b:
            return step
    return None if len(ours) == len(theirs) else min(len(ours), len(theirs))


def main() -> None:
    target, how = Path(sys.argv[1]), sys.argv[2]
    cases = {}
    with tempfile.TemporaryDirectory() as temp:
        for task, steps in CASES.items():
            (Path(temp) / f"scenario={task}").mkdir()
            cases[task] = record_short(task, steps, Path(temp))
    platform = cases["pancake"].pop("platform")
    cases["pizza"].pop("platform")
    fixture = {"recorded_on": how, "platform": platform, "base_seed": BASE_SEED, "cases": cases}
    target.write_text(json.dumps(fixture, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
