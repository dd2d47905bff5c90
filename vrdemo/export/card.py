"""The dataset card (README.md) of a LeRobot export: counts, outcomes, schema, provenance."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

from vrdemo import __version__
from vrdemo.dataset import Episode

FRONT_MATTER = """---
license: mit
task_categories:
- robotics
tags:
- LeRobot
- vrdemo
- simulation
configs:
- config_name: default
  data_files: data/*/*.parquet
---
"""

FEATURE_MEANINGS = {
    "observation.state": "the hand: base position (m), orientation quaternion, grip opening "
    "(m, distance between the finger links)",
    "observation.environment_state": "every other model's base pose (position, quaternion), "
    "by model name",
    "observation.particles": "particle positions (m), one slot per group and particle id; "
    "zero where the mask is false",
    "observation.particles_mask": "1.0 where the slot's particle exists in the episode, else 0.0",
    "action": "the hand's commanded target, as the demonstrator set it on seeing the frame: "
    "position (m), orientation quaternion, grip command (0 open .. 1 closed)",
    "next.success": "true on the last frame of an episode whose measured outcome is a success",
    "next.done": "true on the last frame of every episode",
    "timestamp": "seconds of simulation time since the episode's start",
    "frame_index": "frame number within the episode",
    "episode_index": "episode number in this export (meta/episodes names the source episode)",
    "index": "frame number in the whole export",
    "task_index": "row of meta/tasks.parquet",
    "vrdemo.source_iri": "the IRI of the source episode in vrdemo's dataset (kept by every edit)",
    "events.active": "1.0 while an event of each label (`Class(object, …)`) is active",
    "subtask_index": "the subtask in progress: a row of meta/subtasks.parquet",
    "language_persistent": "the episode's subtasks as LeRobot 0.6+ language rows",
    "language_events": "LeRobot 0.6+ language rows firing at the frame (none)",
}


def write_card(
    path: Path,
    info: dict[str, Any],
    source: str,
    episodes: list[Episode],
    succeeded: int,
    log_every: int,
) -> None:
    path.write_text(card_text(info, source, episodes, succeeded, log_every), encoding="utf-8")


def card_text(
    info: dict[str, Any], source: str, episodes: list[Episode], succeeded: int, log_every: int
) -> str:
    scenarios = Counter(e.scenario for e in episodes)
    tasks = Counter(e.meta.instruction for e in episodes)
    failed = len(episodes) - succeeded
    lines = [
        FRONT_MATTER,
        f"# {source}: vrdemo demonstrations in LeRobot format",
        "",
        "Demonstrations of everyday manipulation (" + ", ".join(sorted(scenarios)) + ") by "
        f"{demonstrators(episodes)} driving a simulated two-finger hand in a PyBullet world, "
        f"recorded by vrdemo and exported with `vrdemo export lerobot` (vrdemo {__version__}).",
        "Load it with `lerobot.datasets.lerobot_dataset.LeRobotDataset(repo_id, root=<this "
        "folder>)`, or read `data/*/*.parquet` with any Parquet reader.",
        "",
        "## Counts",
        "",
        "| | |",
        "|---|---|",
        f"| episodes | {info['total_episodes']} |",
        f"| frames | {info['total_frames']} |",
        f"| frame rate | {info['fps']} Hz (the recording's log rate) |",
        f"| tasks | {info['total_tasks']} |",
        f"| succeeded | {succeeded} |",
        f"| failed | {failed} |",
        "",
        "Failed episodes are kept: a policy learns from them only if it reads the labels. Each "
        "episode's `next.success` is true on its last frame when the outcome measured on the "
        "final physics state is a success.",
        "",
        "## Outcomes",
        "",
        *outcome_table(episodes),
        "",
        "Per episode, the `vrdemo/…` columns of `meta/episodes` keep the source episode, its "
        "seed, the demonstrator, its skill parameters and the full measured outcome (JSON).",
        "",
        "## Tasks",
        "",
        *[f"- {task!r}: {count} episodes" for task, count in sorted(tasks.items())],
        "",
        "## Features",
        "",
        "| feature | dtype | shape | meaning |",
        "|---|---|---|---|",
        *[
            f"| `{name}` | {f['dtype']} | {f['shape']} | {FEATURE_MEANINGS.get(name, '')} |"
            for name, f in info["features"].items()
        ],
        "",
        "The names of every dimension are in `meta/info.json` (`features.<name>.names`).",
        "",
        "## How it was made",
        "",
        f"- Source dataset: `{source}` (vrdemo's raw format: Parquet frames and particles, RDF "
        "event graphs, meta.json per episode).",
        f"- Frames are the recorder's logged steps on its log grid (every {log_every} physics "
        "steps); a final step logged between two grid steps is left out, so frames are exactly "
        "1/fps apart.",
        "- The action is the hand's commanded target that the recorder logged at each frame's "
        "step (actions.parquet): the pose and grip the demonstrator commanded once it had "
        "acted on that step's state, i.e. the command that drives the hand to the next step. "
        "Its grip is the command (0 open .. 1 closed), not the opening the state measures.",
        particle_identity(info),
        "- Quaternions are continuous: each series takes the sign (q or -q, the same rotation) "
        "nearest its previous frame.",
        "- Statistics (`meta/stats.json`, and per episode in `meta/episodes`) are computed as "
        "LeRobot v3.0 does, with exact per-episode quantiles.",
        "",
    ]
    return "\n".join(lines)


def demonstrators(episodes: list[Episode]) -> str:
    """Who demonstrated, by meta.json's ``demonstrator`` (recordings without one: unknown)."""
    kinds = Counter(e.meta.demonstrator.kind for e in episodes)
    names = {
        "scripted": "a scripted demonstrator",
        "human": "a person",
        "unknown": "an unnamed demonstrator",
    }
    parts = [
        f"{names.get(kind, kind)} ({count} episodes)" if len(kinds) > 1 else names.get(kind, kind)
        for kind, count in sorted(kinds.items())
    ]
    return " and ".join(parts)


def particle_identity(info: dict[str, Any]) -> str:
    mask = info["features"].get("observation.particles_mask")
    slots = mask["names"] if mask else []
    if not slots:
        return "- The episodes have no particles."
    example = slots[min(17, len(slots) - 1)]
    return (
        f"- Particles keep their ids: slot `{example}` is the same particle in every frame. "
        "The recorder logs particles on a coarser grid than frames: a frame holds the "
        "positions of the latest particle step at or before it."
    )


def outcome_table(episodes: list[Episode]) -> list[str]:
    """Success counts per scenario and the means of the numeric outcome fields."""
    rows = [
        "| scenario | episodes | succeeded | mean of the measured values |",
        "|---|---|---|---|",
    ]
    for scenario in sorted({e.scenario for e in episodes}):
        outcomes = [e.meta.outcome for e in episodes if e.scenario == scenario]
        good = sum(1 for o in outcomes if o.get("success") is True)
        numbers: dict[str, list[float]] = {}
        for outcome in outcomes:
            for key, value in outcome.items():
                if isinstance(value, int | float) and not isinstance(value, bool):
                    numbers.setdefault(key, []).append(float(value))
        means = ", ".join(f"{k} {sum(v) / len(v):.3g}" for k, v in numbers.items())
        rows.append(f"| {scenario} | {len(outcomes)} | {good} | {means} |")
    return rows
