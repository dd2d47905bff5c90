"""A dataset's episodes: opened once, found by any of their names.

:meth:`Dataset.open` reads dataset.json (its schema version checked), lists the episode
folders (the layout's one rule; each holds exactly its five files) and checks the schema
version each meta.json states in its first bytes (and the file sizes its stamps record, in its
last bytes: what the readers compare each file's size with). It parses no meta.json: an episode's
meta.json is read, migrated and validated the first time :attr:`Episode.meta` is asked for,
so that opening a dataset of 50,000 episodes does not parse 50,000 world snapshots
(docs/performance.md "Opening a dataset"). An episode's IRI is its layout's:
``vrlog:<scenario>_<id>``, what the recorder writes into events.ttl and meta.json.

One resolver, :meth:`Dataset.episode`, takes every name of an episode: the folder id
(``000003``, or ``3``; with ``scenario`` when several scenarios have it), ``pancake_000003``,
the CURIE ``vrlog:pancake_000003`` and the full IRI that answers print.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from dataclasses import field as dataclass_field
from functools import cached_property
from pathlib import Path
from typing import Any

from vrdemo.dataset.errors import DatasetError, EpisodeNameError
from vrdemo.dataset.layout import (
    ACTIONS_FILE,
    EPISODE_FILES,
    EPISODE_KEY,
    EVENTS_FILE,
    FRAMES_FILE,
    META_FILE,
    PARTICLES_FILE,
    SCENARIO_KEY,
    Layout,
    partition_value,
)
from vrdemo.dataset.models import (
    SCHEMA_VERSION,
    DatasetInfo,
    EpisodeMeta,
    check_version,
    read_info,
    read_meta,
    world_digest,
)
from vrdemo.dataset.vocabulary import VRLOG, episode_iri, episode_name

CURIE_PREFIX = "vrlog:"


@dataclass(frozen=True)
class Episode:
    """One recorded episode: who it is (scenario, id), where its files are, its meta.json."""

    scenario: str
    id: str
    location: str  # the folder; a string, as a Path costs more to make than the listing
    dataset_version: int = SCHEMA_VERSION  # dataset.json's: the version of a meta.json without
    # The sizes meta.json's stamps record, as Dataset.open read them from its last bytes
    # (None: not read there, they come from `meta`; an empty mapping: it stamps none).
    stamp_sizes: Mapping[str, int] | None = dataclass_field(default=None, compare=False)

    @cached_property
    def folder(self) -> Path:
        return Path(self.location)

    @property
    def name(self) -> str:
        """``pancake_000003``."""
        return episode_name(self.scenario, self.id)

    @property
    def iri(self) -> str:
        return episode_iri(self.scenario, self.id)

    @property
    def meta_path(self) -> Path:
        return self.folder / META_FILE

    @property
    def frames(self) -> Path:
        return self.folder / FRAMES_FILE

    @property
    def actions(self) -> Path:
        return self.folder / ACTIONS_FILE

    @property
    def particles(self) -> Path:
        return self.folder / PARTICLES_FILE

    @property
    def events(self) -> Path:
        return self.folder / EVENTS_FILE

    def recorded_size(self, name: str) -> int | None:
        """The size meta.json's stamp records for the episode's file ``name`` (None: it has
        no stamp), without parsing meta.json when the dataset's opening read it."""
        if self.stamp_sizes is not None:
            return self.stamp_sizes.get(name)
        files = self.meta.files
        return files[name].size if files is not None and name in files else None

    @cached_property
    def world(self) -> dict[str, Any] | None:
        """The world snapshot of meta.json, checked against its ``world_sha256`` and with the
        ``physics.dt`` meta.json's grids are of; None when the episode keeps none (schema 2,
        or a scene not built from a world file)."""
        world = self.meta.world
        if world is not None and world_digest(world) != self.meta.world_sha256:
            raise DatasetError(
                self.meta_path, "does not match the world snapshot (was it edited?)", "world_sha256"
            )
        physics = world.get("physics") if world is not None else None
        dt = physics.get("dt") if isinstance(physics, dict) else None
        if dt is not None and dt != self.meta.physics.dt:  # the grids' steps are of one dt
            raise DatasetError(
                self.meta_path,
                f"{self.meta.physics.dt}, but the world snapshot's physics.dt is {dt}",
                "physics.dt",
            )
        return world

    @cached_property
    def meta(self) -> EpisodeMeta:
        """meta.json, read on first use; it must name the episode its folder is."""
        meta = read_meta(self.meta_path, self.dataset_version)
        for field, ours in (("iri", self.iri), ("scenario", self.scenario), ("episode", self.id)):
            if getattr(meta, field) != ours:
                found = getattr(meta, field)
                raise DatasetError(
                    self.meta_path, f"{found!r}, but the episode's folder says {ours!r}", field
                )
        return meta


class Dataset:
    """A recorded dataset: its dataset.json and its episodes, by IRI, in scenario then id
    order."""

    def __init__(self, root: Path, info: DatasetInfo, episodes: Iterable[Episode]) -> None:
        self.root = root
        self.layout = Layout(root)
        self.info = info
        self.episodes: dict[str, Episode] = {}
        self._by_name: dict[str, Episode] = {}
        for episode in episodes:
            name = episode.name
            other = self._by_name.get(name)
            if other is not None:  # pancake_x_1 and pancake/x_1 would share an IRI
                raise DatasetError(episode.folder, f"has the IRI of {other.folder} ({episode.iri})")
            self._by_name[name] = episode
            self.episodes[VRLOG + name] = episode

    @classmethod
    def open(cls, root: str | Path, files: tuple[str, ...] = EPISODE_FILES) -> Dataset:
        """The dataset at ``root``. ``files``: what each episode folder must hold (all five
        by default, and nothing else). Raises DatasetError naming the file at fault."""
        root = Path(root)
        layout = Layout(root)
        layout.check_root()
        info = read_info(layout.info_path)
        folders = layout.episode_folders(files)
        for scenario in sorted({f.scenario for f in folders} - set(info.scenarios)):
            raise DatasetError(
                layout.info_path, f"does not list {scenario!r}, which has a folder", "scenarios"
            )
        version = info.schema_version
        episodes = []
        for f in folders:
            sizes = check_version(Path(f.location, META_FILE), version)
            episodes.append(Episode(f.scenario, f.id, f.location, version, sizes or {}))
        return cls(root, info, episodes)

    @property
    def scenarios(self) -> list[str]:
        return sorted({e.scenario for e in self.episodes.values()})

    def of_scenario(self, scenario: str | None) -> list[Episode]:
        """The episodes of one scenario (all when None); an unknown scenario is an error."""
        if scenario is not None and scenario not in self.info.scenarios:
            known = ", ".join(self.info.scenarios) or "none"
            raise EpisodeNameError(self.root, f"no scenario {scenario!r} (the dataset has {known})")
        return [e for e in self.episodes.values() if scenario is None or e.scenario == scenario]

    def episode(self, name: str, scenario: str | None = None) -> Episode:
        """The episode that ``name`` denotes (any of its names; see the module's doc)."""
        text, local = _local_name(name)
        if local is None and text in self._by_name:
            local = text
        named = self._by_name.get(local) if local is not None else None
        if named is not None and scenario in (None, named.scenario):
            return named  # one lookup: computed predicates resolve names per call
        candidates = self.of_scenario(scenario)
        if local is not None:
            found = [e for e in candidates if e.name == local]
        else:
            wanted = {text, text.zfill(6)} if text.isdigit() else {text}
            found = [e for e in candidates if e.id in wanted]
        if len(found) == 1:
            return found[0]
        if found:
            scenarios = ", ".join(e.scenario for e in found)
            raise EpisodeNameError(
                self.root,
                f"episode {name} is in several scenarios ({scenarios}): name it "
                f"{found[0].name} or give its scenario",
            )
        raise EpisodeNameError(self.root, self._unknown(name, scenario, candidates))

    def _unknown(self, name: str, scenario: str | None, candidates: list[Episode]) -> str:
        where = f" in scenario {scenario}" if scenario else ""
        if not candidates:
            return f"no episode {name}{where}: the dataset has none"
        text, local = _local_name(name)
        other = self._by_name.get(local or text)
        if scenario is not None and other is not None:
            return f"no episode {name}{where}: it is an episode of scenario {other.scenario}"
        words = [e.name for e in candidates] + sorted({e.id for e in candidates})
        close = difflib.get_close_matches(local or text, words, n=5)
        first, last = candidates[0].name, candidates[-1].name
        hint = f"close matches: {', '.join(close)}" if close else f"there are {first} … {last}"
        return f"no episode {name}{where} ({len(candidates)} episodes; {hint})"

    def select(self, scenario: str | None = None, names: Iterable[str] = ()) -> list[Episode]:
        """The episodes of ``scenario`` (all when None) or, when ``names`` are given, those
        they denote, each once, in dataset order."""
        chosen = self.of_scenario(scenario)
        wanted = list(dict.fromkeys(names))
        if wanted:
            picked = {self.episode(name, scenario).iri for name in wanted}
            chosen = [e for e in chosen if e.iri in picked]
        return chosen


def episode_at(folder: Path) -> Episode | None:
    """The episode ``folder`` is when it is an episode folder of a dataset (named by the
    layout, ``scenario=<s>/episode=<id>`` in a folder with dataset.json), for a reader given a
    folder rather than a dataset and a name; None for any other folder."""
    scenario = partition_value(SCENARIO_KEY, folder.parent.name)
    episode_id = partition_value(EPISODE_KEY, folder.name)
    info_path = Layout(folder.parent.parent).info_path
    if scenario is None or episode_id is None or not info_path.is_file():
        return None
    version = read_info(info_path).schema_version
    return Episode(scenario, episode_id, str(folder), version)


def _local_name(name: str) -> tuple[str, str | None]:
    """A name as given (stripped, without the angle brackets of an IRI) and, for the IRI or
    the CURIE of an episode, its local name (``pancake_000003``)."""
    text = name.strip()
    if text.startswith("<") and text.endswith(">"):
        text = text[1:-1]
    for prefix in (VRLOG, CURIE_PREFIX):
        if text.startswith(prefix):
            return text, text.removeprefix(prefix)
    return text, None
