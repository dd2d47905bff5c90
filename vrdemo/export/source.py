"""Which episodes an export reads: a dataset's complete episodes (vrdemo.kb.raw), selected.

Episodes come in a fixed order (scenario, then episode id), so the same dataset and selection
give the same export, byte for byte.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

from vrdemo.kb.errors import DatasetError
from vrdemo.kb.raw import Episode, discover_episodes


class ExportError(ValueError):
    """An export that cannot be made as asked (bad selection, output in the way)."""


def select_episodes(
    data: Path, scenario: str | None = None, episodes: Sequence[str] = ()
) -> list[Episode]:
    """The complete episodes of ``data`` (of one ``scenario`` and with the given ids, when
    asked: an id names that episode in every scenario that has it), in scenario then id
    order. An empty or unknown selection is an ExportError."""
    if not data.is_dir():
        raise DatasetError(data, "no such dataset folder")
    if not (data / "dataset.json").is_file() and not any(data.glob("scenario=*")):
        raise DatasetError(data, "not a vrdemo dataset (no dataset.json, no scenario=… folders)")
    found = sorted(discover_episodes(data).values(), key=lambda e: (e.scenario, e.id))
    if not found:
        raise ExportError(f"{data}: the dataset has no complete episode")
    scenarios = sorted({e.scenario for e in found})
    if scenario is not None:
        if scenario not in scenarios:
            raise ExportError(
                f"{data}: no scenario {scenario!r}; the dataset holds {', '.join(scenarios)}"
            )
        found = [e for e in found if e.scenario == scenario]
    if episodes:
        ids = sorted({e.id for e in found})
        unknown = [i for i in dict.fromkeys(episodes) if i not in ids]
        if unknown:
            raise ExportError(
                f"{data}: no episode {', '.join(unknown)}"
                + (f" in scenario {scenario!r}" if scenario else "")
                + f" (there are {len(ids)}, {ids[0]} … {ids[-1]})"
            )
        found = [e for e in found if e.id in set(episodes)]
    return found


def dataset_name(data: Path) -> str:
    """The name in dataset.json, else the folder's name."""
    try:
        info = json.loads((data / "dataset.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return data.resolve().name
    name = info.get("name") if isinstance(info, dict) else None
    return name if isinstance(name, str) else data.resolve().name


def meta_field(episode: Episode, *keys: str) -> object:
    """A nested field of an episode's meta.json; a missing one is a DatasetError naming it."""
    value: object = episode.meta
    for depth, key in enumerate(keys):
        if not isinstance(value, dict) or key not in value:
            name = ".".join(keys[: depth + 1])
            raise DatasetError(episode.folder / "meta.json", f'field "{name}": missing')
        value = value[key]
    return value
