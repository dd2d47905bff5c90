"""The world an episode was recorded in, as a world spec: what every reader that rebuilds a
scene draws or simulates (figures, renders, camera exports, the studio, `vrdemo replay`).

An episode of schema 3 keeps its resolved world in meta.json (``world``, checked against its
``world_sha256``; docs/dataset.md); the checkout's ``worlds/`` is for recording only. An
episode of schema 2 keeps none: it falls back to the checkout's ``worlds/<scenario>.yaml``,
with a note on stderr that it may differ from the world it was recorded in.

It imports only vrdemo.sim and vrdemo.dataset (docs/architecture.md), so that the recorder and
the readers share it.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable
from pathlib import Path

from vrdemo.dataset import DatasetError, Episode
from vrdemo.sim.spec import WORLDS, WorldFileError, WorldSpec, load_world_spec, world_spec_from


def episode_worlds(
    episodes: Iterable[Episode], override: Path | None = None
) -> dict[str, WorldSpec]:
    """The world each episode was recorded in, by IRI: the snapshot its meta.json keeps
    (checked against its hash; one that does not parse is a DatasetError naming meta.json and
    the field), else (schema 2) the checkout's world file of its scenario, with a note.
    ``override`` (``--world FILE``) gives every episode that world file instead."""
    if override is not None:
        spec = load_world_spec(override)
        return {e.iri: spec for e in episodes}
    parsed: dict[str, WorldSpec] = {}  # by hash, or by the checkout's file
    found = {}
    for episode in episodes:
        snapshot = episode.world
        if snapshot is not None:
            key = str(episode.meta.world_sha256)
            if key not in parsed:
                parsed[key] = snapshot_spec(episode, snapshot)
        else:
            key = str(WORLDS / f"{episode.scenario}.yaml")
            if key not in parsed:
                parsed[key] = load_world_spec(key)
                print(
                    f"note: {episode.meta_path} keeps no world snapshot (episodes of schema 2 "
                    f"have none): using this checkout's {key}, which may differ from the "
                    "world it was recorded in",
                    file=sys.stderr,
                )
        found[episode.iri] = parsed[key]
    return found


def episode_world(episode: Episode, override: Path | None = None) -> WorldSpec:
    """The world one episode was recorded in (as episode_worlds)."""
    return episode_worlds([episode], override)[episode.iri]


def snapshot_spec(episode: Episode, snapshot: dict[str, object]) -> WorldSpec:
    """An episode's world snapshot validated as a world file is, its errors naming meta.json
    and the field under ``world``."""
    try:
        return world_spec_from(snapshot, str(episode.meta_path))
    except WorldFileError as error:
        field = ".".join(part for part in ("world", error.field) if part)
        raise DatasetError(episode.meta_path, error.message, field) from None
