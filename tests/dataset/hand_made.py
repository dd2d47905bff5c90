"""Small datasets written by hand: the layout and meta.json without a simulation."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from vrdemo.dataset import EPISODE_FILES, SCHEMA_VERSION, Layout, world_digest
from vrdemo.dataset.vocabulary import episode_iri

WORLD = {"name": "tiny", "objects": {"cup": {"class": "knowrob:Cup", "mass": 0.2}}}


def meta(scenario: str, episode_id: str, version: int = SCHEMA_VERSION, **fields: Any) -> dict:
    """A valid meta.json of ``version`` (2: as vrdemo recorded before schema 3)."""
    data: dict[str, Any] = {
        "schema_version": version,
        "iri": episode_iri(scenario, episode_id),
        "scenario": scenario,
        "episode": episode_id,
        "index": int(episode_id) if episode_id.isdigit() else 0,
        "seed": 11,
        "base_seed": 1,
        "instruction": "make a pancake",
        "params": {"pour_height": 0.12, "passes": 3},
        "models": {"cup": "knowrob:Cup"},
        "surfaces": {"cup": {"shape": "disc", "centre": [0.0, 0.0, 0.05], "radius": 0.04}},
        "particle_groups": {"batter": {"class": "knowrob:LiquidTangibleThing", "count": 10}},
        "vrdemo_version": "0.1.0",
        "physics": {
            "dt": 0.01,
            "log_every_steps": 4,
            "log_rate_hz": 25.0,
            "detect_every_steps": 10,
            "detect_rate_hz": 10.0,
            "solver": {"numSolverIterations": 10, "fixedTimeStep": 0.01},
        },
        "detection": {"merge_gap_s": 0.25},
        "steps": 100,
        "sim_seconds": 1.0,
        "events": {"knowrob:GraspingSomething": 1},
        "outcome": {"success": True, "roundness": 0.9},
        "demonstrator": {"kind": "scripted", "task": scenario},
        "world": WORLD,
        "world_sha256": world_digest(WORLD),
    }
    if version == 2:
        for key in ("schema_version", "demonstrator", "world", "world_sha256"):
            del data[key]
    data.update(fields)
    return data


def write_dataset(
    root: Path, episodes: list[tuple[str, str]], version: int = SCHEMA_VERSION
) -> Layout:
    """A dataset of the given (scenario, id) episodes; files other than meta.json are empty."""
    layout = Layout(root)
    root.mkdir(parents=True, exist_ok=True)
    scenarios = sorted({s for s, _ in episodes})
    info = {"name": root.name, "schema_version": version, "vrdemo_version": "0.1.0"}
    layout.info_path.write_text(json.dumps(info | {"scenarios": scenarios}))
    for scenario, episode_id in episodes:
        folder = layout.episode_dir(scenario, episode_id)
        folder.mkdir(parents=True)
        for name in EPISODE_FILES:
            (folder / name).write_bytes(b"")
        (folder / "meta.json").write_text(json.dumps(meta(scenario, episode_id, version)))
    return layout
