"""Where an exported episode came from: what the exports carry beside the frames (LeRobot
as ``vrdemo/<key>`` columns of meta/episodes, robomimic as attributes of each demo)."""

from __future__ import annotations

import json
from typing import Any

from vrdemo.dataset import Episode


def provenance(episode: Episode) -> dict[str, Any]:
    """The source episode, its seed and outcome, the demonstrator (meta.json's
    ``demonstrator``: scripted, with its task, or human, with its device) and the rest of what
    was recorded about it, nested values as JSON text."""
    meta = episode.meta.model_dump(mode="json", by_alias=True, exclude_none=True)

    def as_json(value: object) -> str | None:
        return None if value is None else json.dumps(value, sort_keys=True)

    return {
        "source_iri": episode.iri,
        "scenario": episode.scenario,
        "source_episode": episode.id,
        "seed": meta["seed"],
        "base_seed": meta["base_seed"],
        "success": episode.meta.success,
        "demonstrator": as_json(meta["demonstrator"]),
        "params": as_json(meta["params"]),
        "outcome": as_json(meta["outcome"]),
        "physics": as_json(meta["physics"]),
        "event_counts": as_json(meta["events"]),
        "vrdemo_version": meta["vrdemo_version"],
    }
