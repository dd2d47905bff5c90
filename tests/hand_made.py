"""Datasets written by hand for tests: dataset.json, meta.json and the files the layout asks
for, without a simulation (importable from every test folder: pyproject's pythonpath)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from vrdemo import __version__
from vrdemo.dataset import EPISODE_FILES, SCHEMA_VERSION, Layout, world_digest
from vrdemo.dataset.layout import ACTIONS_FILE, META_FILE
from vrdemo.dataset.vocabulary import episode_iri

WORLD = {"name": "tiny", "objects": {"cup": {"class": "knowrob:Cup", "mass": 0.2}}}


def meta(scenario: str, episode_id: str, version: int = SCHEMA_VERSION, **fields: Any) -> dict:
    """A valid meta.json of ``version`` (2: as vrdemo recorded before schema 3), with
    ``fields`` replacing the made-up values."""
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
        "vrdemo_version": __version__,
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


def every_step(steps: int, dt: float = 1.0) -> dict[str, Any]:
    """meta.json's grid fields for files that log every step 0 … ``steps`` of ``dt``: the
    grid every reader compares a table's footer with."""
    rate = 1.0 / dt
    return {
        "steps": steps,
        "sim_seconds": steps * dt,
        "physics": {
            "dt": dt,
            "log_every_steps": 1,
            "log_rate_hz": rate,
            "particle_log_every_steps": 1,
            "particle_log_rate_hz": rate,
            "detect_every_steps": 1,
            "detect_rate_hz": rate,
            "solver": {"fixedTimeStep": dt},
        },
    }


def write_info(root: Path, scenarios: Sequence[str], version: int = SCHEMA_VERSION) -> None:
    """dataset.json of a dataset of ``scenarios``."""
    root.mkdir(parents=True, exist_ok=True)
    info = {"name": root.name, "schema_version": version, "vrdemo_version": __version__}
    Layout(root).info_path.write_text(json.dumps(info | {"scenarios": sorted(scenarios)}))


def write_meta(folder: Path, scenario: str, episode_id: str, **fields: Any) -> None:
    (folder / META_FILE).write_text(json.dumps(meta(scenario, episode_id, **fields), indent=2))


def write_actions(folder: Path, steps: Sequence[int], dt: float = 1.0) -> None:
    """An actions.parquet of the recorder's columns: the hand's target at rest, grip open."""
    steps_array = np.asarray(steps, np.int32)
    n = len(steps_array)
    columns = {c: np.zeros(n, np.float32) for c in ("x", "y", "z", "qx", "qy", "qz", "grip")}
    table = pa.table(
        {"step": steps_array, "t": steps_array * dt, **columns, "qw": np.ones(n, np.float32)}
    )
    pq.write_table(
        table.select(["step", "t", "x", "y", "z", "qx", "qy", "qz", "qw", "grip"]),
        folder / ACTIONS_FILE,
    )


def write_dataset(
    root: Path, episodes: list[tuple[str, str]], version: int = SCHEMA_VERSION
) -> Layout:
    """A dataset of the given (scenario, id) episodes; files other than meta.json are empty."""
    layout = Layout(root)
    write_info(root, {s for s, _ in episodes}, version)
    for scenario, episode_id in episodes:
        folder = layout.episode_dir(scenario, episode_id)
        folder.mkdir(parents=True)
        for name in EPISODE_FILES:
            (folder / name).write_bytes(b"")
        (folder / META_FILE).write_text(json.dumps(meta(scenario, episode_id, version)))
    return layout
