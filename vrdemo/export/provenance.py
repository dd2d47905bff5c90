"""Where an exported episode came from: what the exports carry beside the frames (LeRobot
as ``vrdemo/<key>`` columns of meta/episodes, robomimic as attributes of each demo)."""

from __future__ import annotations

import json
from typing import Any

from vrdemo.export.source import meta_field
from vrdemo.kb.errors import DatasetError
from vrdemo.kb.raw import Episode


def episode_success(episode: Episode) -> bool:
    value = meta_field(episode, "outcome", "success")
    if not isinstance(value, bool):
        raise DatasetError(episode.folder / "meta.json", 'field "outcome.success": not a boolean')
    return value


def provenance(episode: Episode) -> dict[str, Any]:
    """The source episode, its seed and outcome, the demonstrator (meta.json's
    ``demonstrator``: human or scripted; null for recordings without one) and the rest of
    what was recorded about it, nested values as JSON text."""
    meta = episode.meta

    def as_json(value: object) -> str | None:
        return None if value is None else json.dumps(value, sort_keys=True)

    return {
        "source_iri": episode.iri,
        "scenario": episode.scenario,
        "source_episode": episode.id,
        "seed": meta_field(episode, "seed"),
        "base_seed": meta.get("base_seed"),
        "success": episode_success(episode),
        "demonstrator": as_json(meta.get("demonstrator")),
        "params": as_json(meta_field(episode, "params")),
        "outcome": as_json(meta_field(episode, "outcome")),
        "physics": as_json(meta.get("physics")),
        "event_counts": as_json(meta.get("events")),
        "vrdemo_version": meta.get("vrdemo_version"),
    }
