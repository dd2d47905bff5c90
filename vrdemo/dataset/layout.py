"""Where everything of a dataset is: its files, its Hive partitions, and which folders are
episodes (docs/dataset.md).

    <root>/dataset.json
    <root>/scenario=<s>/episode=<id>/{meta.json, frames.parquet, actions.parquet,
                                      particles.parquet, events.ttl}

:class:`Layout` is the one place that spells these names; every reader finds episodes through
:meth:`Layout.episode_folders`, whose rule is: a folder ``episode=<id>`` inside a folder
``scenario=<s>`` of the root, where neither value is empty nor holds a dot, a space or a slash.
So the recorder's hidden ``.episode=<id>.<pid>.vrdemo-tmp`` folders, and copies such as
``episode=000003.bak``, are not episodes; another visible entry in a scenario folder is an
error (a Hive reader such as DuckDB's ``scenario=*/episode=*`` would read it as an episode),
and so is an episode folder without exactly the five files (hidden entries aside).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Final

from vrdemo.dataset.errors import DatasetError

INFO_FILE: Final = "dataset.json"
META_FILE: Final = "meta.json"
FRAMES_FILE: Final = "frames.parquet"
ACTIONS_FILE: Final = "actions.parquet"
PARTICLES_FILE: Final = "particles.parquet"
EVENTS_FILE: Final = "events.ttl"
EPISODE_FILES: Final = (META_FILE, FRAMES_FILE, ACTIONS_FILE, PARTICLES_FILE, EVENTS_FILE)

SCENARIO_KEY: Final = "scenario"
EPISODE_KEY: Final = "episode"
_VALUE: Final = re.compile(r"[^.\s/=]+")


def partition(key: str, value: str) -> str:
    """A Hive partition folder's name, ``scenario=pancake``."""
    return f"{key}={value}"


def partition_value(key: str, name: str) -> str | None:
    """The value of a folder named ``<key>=<value>``, or None when the name is not one."""
    head, sep, value = name.partition("=")
    return value if sep and head == key and _VALUE.fullmatch(value) else None


def scenario_of(path: Path, is_dir: bool) -> str | None:
    """The scenario of a folder ``scenario=<s>``; None for an entry not named so; an error for
    one named so that breaks the rule (a Hive reader would still read it)."""
    if not path.name.startswith(partition(SCENARIO_KEY, "")):
        return None
    scenario = partition_value(SCENARIO_KEY, path.name)
    if scenario is None or not is_dir:
        raise DatasetError(
            path, "not a scenario folder (scenario=<name>, the name without dots or spaces)"
        )
    return scenario


@dataclass(frozen=True)
class EpisodeFolder:
    """An episode as the layout finds it: its scenario, its id, its folder (as a string)."""

    scenario: str
    id: str
    location: str


@dataclass(frozen=True)
class Layout:
    """The paths of the dataset at ``root``."""

    root: Path

    @property
    def info_path(self) -> Path:
        return self.root / INFO_FILE

    def scenario_dir(self, scenario: str) -> Path:
        return self.root / partition(SCENARIO_KEY, scenario)

    def episode_dir(self, scenario: str, episode_id: str) -> Path:
        return self.scenario_dir(scenario) / partition(EPISODE_KEY, episode_id)

    def file_glob(self, file: str) -> str:
        """A glob of one file of every episode, for DuckDB and pyarrow (never ``**``, which
        would also find the recorder's temporary folders)."""
        return str(self.root / partition(SCENARIO_KEY, "*") / partition(EPISODE_KEY, "*") / file)

    def check_root(self) -> None:
        """Raise DatasetError unless ``root`` is a dataset's folder with its dataset.json."""
        if not self.root.is_dir():
            where = "not a folder" if self.root.exists() else "no such dataset folder"
            raise DatasetError(self.root, where)
        if not self.info_path.is_file():
            if self.looks_like_dataset():
                raise DatasetError(self.info_path, "missing (every dataset has one)")
            raise DatasetError(
                self.root, "not a vrdemo dataset (no dataset.json, no scenario=<name> folders)"
            )

    def looks_like_dataset(self) -> bool:
        """Whether ``root`` has a dataset.json or a scenario folder."""
        if self.info_path.is_file():
            return True
        prefix = partition(SCENARIO_KEY, "")
        return any(name.startswith(prefix) for name, _ in _entries(self.root))

    def scenario_dirs(self) -> list[tuple[str, Path]]:
        """The scenario folders, by name."""
        return [
            (scenario, self.root / name)
            for name, is_dir in _entries(self.root)
            if (scenario := scenario_of(self.root / name, is_dir)) is not None
        ]

    def episode_folders(self, files: tuple[str, ...] = EPISODE_FILES) -> list[EpisodeFolder]:
        """Every episode folder, in scenario then id order; each must hold the ``files`` (an
        RDF-only reader asks for events.ttl alone) and, when all five are asked for, nothing
        else. Raises DatasetError naming the entry at fault."""
        return [
            episode
            for scenario, _ in self.scenario_dirs()
            for episode in self.scenario_episodes(scenario, files)
        ]

    def scenario_episodes(
        self, scenario: str, files: tuple[str, ...] = EPISODE_FILES
    ) -> list[EpisodeFolder]:
        """The episode folders of one scenario folder, in id order (as episode_folders)."""
        folder = self.scenario_dir(scenario)
        base, exact = str(folder), files == EPISODE_FILES
        found = []
        for name, is_dir in _entries(folder):
            if name.startswith("."):  # temporaries of recordings, .DS_Store and the like
                continue
            episode_id = partition_value(EPISODE_KEY, name)
            if episode_id is None or not is_dir:
                raise DatasetError(
                    folder / name,
                    "not an episode folder (episode=<id>, the id without dots or spaces); "
                    "move it out of the dataset",
                )
            path = os.path.join(base, name)  # strings: this loop runs once per episode
            check_files(path, files, exact)
            found.append(EpisodeFolder(scenario, episode_id, path))
        return found


def check_files(folder: str, files: tuple[str, ...], exact: bool) -> None:
    """An episode folder holds ``files`` (and, when ``exact``, no other visible entry)."""
    if not exact:  # one stat a file: the RDF loader's check, on its hot path
        for name in files:
            if not os.path.isfile(os.path.join(folder, name)):
                raise DatasetError(Path(folder, name), "missing (the episode is incomplete)")
        return
    try:
        with os.scandir(folder) as entries:
            listed = [(entry.name, entry.is_file()) for entry in entries]
    except OSError as error:
        raise DatasetError(folder, f"cannot list: {error.strerror or error}") from None
    present = {name for name, is_file in listed if is_file}
    for name in files:
        if name not in present:
            raise DatasetError(Path(folder, name), "missing (the episode is incomplete)")
    extra = sorted(name for name, _ in listed if name not in files and not name.startswith("."))
    if extra:
        raise DatasetError(
            Path(folder, extra[0]),
            f"not an episode file (an episode holds {', '.join(EPISODE_FILES)})",
        )


def _entries(folder: Path) -> list[tuple[str, bool]]:
    """(name, is a folder) of each entry, in name order."""
    try:
        with os.scandir(folder) as entries:
            return sorted((entry.name, entry.is_dir()) for entry in entries)
    except FileNotFoundError:
        raise DatasetError(folder, "no such folder") from None
    except NotADirectoryError:
        raise DatasetError(folder, "not a folder") from None
    except OSError as error:
        raise DatasetError(folder, f"cannot list: {error.strerror or error}") from None
