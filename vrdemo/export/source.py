"""Which episodes an export reads: a dataset's episodes (vrdemo.dataset), selected.

Episodes come in a fixed order (scenario, then episode id), so the same dataset and selection
give the same export, byte for byte. An episode is named as everywhere (vrdemo.dataset's
resolver): its folder id (with the scenario when ids repeat), ``pancake_000003``, the CURIE or
the IRI.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from vrdemo.dataset import Dataset, Episode, Layout, read_info


class ExportError(ValueError):
    """An export that cannot be made as asked (bad selection, output in the way)."""


def select_episodes(
    data: Path, scenario: str | None = None, episodes: Sequence[str] = ()
) -> list[Episode]:
    """The episodes of ``data`` (of one ``scenario``, and those ``episodes`` name, when asked),
    in scenario then id order. An unknown scenario or episode is an EpisodeNameError (a
    DatasetError) listing close matches; a dataset without episodes is an ExportError."""
    dataset = Dataset.open(data)
    if not dataset.episodes:
        raise ExportError(f"{data}: the dataset has no complete episode")
    return dataset.select(scenario, episodes)


def dataset_name(data: Path) -> str:
    """The name in dataset.json."""
    return read_info(Layout(data).info_path).name
