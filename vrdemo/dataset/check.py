"""``vrdemo check``: every episode of a dataset verified against what its recorder wrote.

For each episode folder, in this order; a file's first fault is reported (with the file) and
the check goes on with the next file and the next episode, so that one run names every bad
file of the dataset:

1. the folder holds exactly the five files (the layout's rule, vrdemo.dataset.layout);
2. meta.json reads and validates (vrdemo.dataset.models), names the episode its folder is,
   its world snapshot matches its ``world_sha256`` (and, for `vrdemo check`, parses as a
   world file), and its fields are those its ``meta_sha256`` was taken of;
3. the stamps: each data file's size and, with ``hashes``, its SHA-256 are those meta.json's
   ``files`` records (vrdemo.dataset.stamps; an episode recorded before vrdemo stamped its
   files has none: it is counted as unstamped, not as bad);
4. each table: its footer, its schema exactly the recorder's, its rows as stamped
   (vrdemo.dataset.tables), then every page decoded, with its CRC verified where the recorder
   wrote one (a flipped byte inside a page otherwise decodes as another value);
5. events.ttl parses and describes its episode: meta.json's IRI is its one
   knowrob:RobotExperiment, and it holds the events meta.json counts;
6. the step grids: frames and actions on the same steps, 0, every ``log_every_steps``-th and
   the final one (meta.json's ``steps``); particles on 0, every
   ``particle_log_every_steps``-th and the final one; rows sorted by step, ``t`` = step × dt,
   every frame step the same rows, every particle step each group's count of particles;
   the frames log exactly meta.json's models.

A dataset-wide fault (no dataset.json, a folder that cannot be listed) is reported like a file's.
"""

from __future__ import annotations

import os
import time
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
from rdflib import RDF, Graph, URIRef

from vrdemo.dataset.episodes import Episode
from vrdemo.dataset.errors import DatasetError
from vrdemo.dataset.layout import (
    ACTIONS_FILE,
    EPISODE_FILES,
    EPISODE_KEY,
    FRAMES_FILE,
    META_FILE,
    PARTICLES_FILE,
    Layout,
    partition_value,
)
from vrdemo.dataset.models import EpisodeMeta, read_info
from vrdemo.dataset.stamps import (
    STAMPED_FILES,
    TABLES,
    check_hash,
    check_sealed,
    check_size,
    check_stamped_names,
)
from vrdemo.dataset.tables import check_table, expected_rows, read_pages
from vrdemo.dataset.vocabulary import ROBOT_EXPERIMENT, SUB_ACTION, expand


@dataclass
class CheckReport:
    """What a check found: the bad files (one DatasetError each), how many episodes it read,
    how many had no stamps, how many bytes it hashed."""

    root: Path
    episodes: int = 0
    unstamped: int = 0
    bytes_hashed: int = 0
    seconds: float = 0.0
    problems: list[DatasetError] = field(default_factory=list)


WorldCheck = Callable[[Episode, dict[str, Any]], object]
"""Validates an episode's world snapshot as a world file (vrdemo.recorded_world, which this
package may not import), raising DatasetError naming meta.json and the field."""


def check_dataset(
    root: Path, *, hashes: bool = True, world: WorldCheck | None = None
) -> CheckReport:
    """Check every episode of the dataset at ``root`` (see the module's doc); ``world``, when
    given, also parses each world snapshot."""
    started = time.perf_counter()
    report = CheckReport(root)
    layout = Layout(root)
    try:
        layout.check_root()
        info = read_info(layout.info_path)
        scenarios = layout.scenario_dirs()
    except DatasetError as error:
        report.problems.append(error)
        report.seconds = time.perf_counter() - started
        return report
    for scenario, folder in scenarios:
        if scenario not in info.scenarios:
            report.problems.append(
                DatasetError(layout.info_path, f"does not list {scenario!r}", "scenarios")
            )
        for path, episode_id in episode_folders(folder, report):
            report.episodes += 1
            episode = Episode(scenario, episode_id, str(path), info.schema_version)
            report.problems += check_episode(episode, hashes, report, world)
    report.problems.sort(key=lambda problem: str(problem.path))
    report.seconds = time.perf_counter() - started
    return report


def verify_episodes(episodes: Iterable[Episode]) -> None:
    """Check the episodes a reader is about to read, hashes included (``--verify``): raise the
    first problem found, with how many more files are bad."""
    report = CheckReport(Path())
    for episode in episodes:
        report.problems += check_episode(episode, True, report)
    if report.problems:
        first, more = report.problems[0], len(report.problems) - 1
        also = f" (and {more} more bad files: vrdemo check names them all)" if more else ""
        raise DatasetError(first.path, first.message + also, first.field)


def episode_folders(scenario: Path, report: CheckReport) -> list[tuple[Path, str]]:
    """The episode folders of a scenario folder; anything else visible in it is a problem."""
    try:
        names = sorted(os.listdir(scenario))
    except OSError as error:
        report.problems.append(DatasetError(scenario, f"cannot list: {error.strerror or error}"))
        return []
    found = []
    for name in names:
        if name.startswith("."):
            continue
        episode_id = partition_value(EPISODE_KEY, name)
        if episode_id is None or not (scenario / name).is_dir():
            report.problems.append(
                DatasetError(scenario / name, "not an episode folder (episode=<id>)")
            )
            continue
        found.append((scenario / name, episode_id))
    return found


def check_episode(
    episode: Episode, hashes: bool, report: CheckReport, world: WorldCheck | None = None
) -> list[DatasetError]:
    """The problems of one episode, at most one per file."""
    folder = episode.folder
    try:
        entries = sorted(os.listdir(folder))
    except OSError as error:
        return [DatasetError(folder, f"cannot list: {error.strerror or error}")]
    problems = [
        DatasetError(
            folder / name, f"not an episode file (an episode holds {', '.join(EPISODE_FILES)})"
        )
        for name in entries
        if name not in EPISODE_FILES and not name.startswith(".")
    ]
    problems += [
        DatasetError(folder / name, "missing (the episode is incomplete)")
        for name in EPISODE_FILES
        if name not in entries
    ]
    if META_FILE not in entries:
        return problems
    try:
        meta = episode.meta
        check_sealed(episode.meta_path)
        if meta.files is not None:
            check_stamped_names(episode.meta_path, meta.files)
    except DatasetError as error:
        return [*problems, error]
    try:  # the data files are checked whatever the world
        snapshot = episode.world  # checked against its world_sha256
        if snapshot is not None and world is not None:
            world(episode, snapshot)
    except DatasetError as error:
        problems.append(error)
    if meta.files is None:
        report.unstamped += 1
    tables: dict[str, pa.Table] = {}
    for name in STAMPED_FILES:
        if name not in entries:
            continue
        path = folder / name
        stamp = meta.files[name] if meta.files is not None else None
        try:
            if stamp is not None and hashes:
                check_hash(path, stamp)
                report.bytes_hashed += stamp.size
            else:
                check_size(path, stamp.size if stamp is not None else None)
            if name in TABLES:
                table = read_whole(path, expected_rows(name, stamp, meta), meta)
                check_grid(path, table, meta)
                if name == FRAMES_FILE:
                    check_models(path, table, meta)
                tables[name] = table
            else:
                check_events(path, episode.iri, meta)
        except DatasetError as error:
            problems.append(error)
    if FRAMES_FILE in tables and ACTIONS_FILE in tables:
        try:
            same_steps(folder / ACTIONS_FILE, tables[ACTIONS_FILE], tables[FRAMES_FILE])
        except DatasetError as error:
            problems.append(error)
    return problems


def read_whole(path: Path, rows: int | None, meta: EpisodeMeta) -> pa.Table:
    """A table's footer checked (its step grid as a reader checks it too), then every page
    read, CRCs verified where written."""
    check_table(path, rows, meta=meta)
    return read_pages(path)


def check_events(path: Path, iri: str, meta: EpisodeMeta) -> None:
    """events.ttl parses, types the episode's IRI (and nothing else) as a
    knowrob:RobotExperiment, and holds the events meta.json counts."""
    graph = Graph()
    try:
        graph.parse(str(path), format="turtle")
    except Exception as error:  # rdflib raises many kinds; each means this file is bad
        reason = " ".join(str(error).split())[:300] or type(error).__name__
        raise DatasetError(path, f"not valid Turtle: {reason}") from None
    experiments = sorted(str(s) for s in graph.subjects(RDF.type, URIRef(expand(ROBOT_EXPERIMENT))))
    if iri not in experiments:
        raise foreign_graph(path, iri)
    if len(experiments) > 1:
        others = ", ".join(e for e in experiments if e != iri)
        raise DatasetError(path, f"describes other episodes too: {others}")
    counts = Counter(
        str(cls)
        for event in graph.objects(URIRef(iri), URIRef(expand(SUB_ACTION)))
        for cls in graph.objects(event, RDF.type)
    )
    for curie, count in meta.events.items():
        if counts[expand(curie)] != count:
            raise DatasetError(
                path, f"{counts[expand(curie)]} events of {curie}, meta.json counts {count}"
            )


def foreign_graph(path: Path, iri: str) -> DatasetError:
    """The error of an event graph that does not type its episode's IRI as a
    knowrob:RobotExperiment, in the words every reader of event graphs uses."""
    return DatasetError(
        path,
        f"no knowrob:RobotExperiment {iri} (the iri of meta.json beside it): the event graph "
        "is another episode's or damaged",
    )


def check_grid(path: Path, table: pa.Table, meta: EpisodeMeta) -> None:
    """A table's steps and times are the grid meta.json's physics describes."""
    physics = meta.physics
    groups = {name: group.count for name, group in meta.particle_groups.items()}
    if path.name == PARTICLES_FILE:
        every = physics.particle_log_every_steps or physics.log_every_steps
        expected = grid(meta.steps, every) if groups else np.empty(0, np.int64)
    else:
        expected = grid(meta.steps, physics.log_every_steps)
    steps = table.column("step").to_numpy()
    if len(steps) and np.any(np.diff(steps) < 0):
        raise DatasetError(path, "rows not sorted by step")
    starts = np.flatnonzero(np.diff(steps, prepend=-1))  # sorted: each step's first row
    logged, per_step = steps[starts], np.diff(starts, append=len(steps))
    if not np.array_equal(logged, expected):
        raise DatasetError(path, grid_fault(logged, expected))
    times = table.column("t").to_numpy()
    off = np.flatnonzero(np.abs(times - steps * physics.dt) > 1e-9 + physics.dt * 1e-6)
    if len(off):
        step, t = int(steps[off[0]]), float(times[off[0]])
        raise DatasetError(path, f"step {step} at t = {t}, not step × dt = {step * physics.dt}")
    if path.name == FRAMES_FILE and len(set(per_step.tolist())) > 1:
        short = int(logged[np.argmin(per_step)])
        raise DatasetError(path, f"step {short} has {per_step.min()} rows, others {per_step.max()}")
    if path.name == ACTIONS_FILE and per_step.max(initial=1) > 1:
        raise DatasetError(path, f"step {int(logged[np.argmax(per_step)])} has more than one row")
    if path.name == PARTICLES_FILE:
        check_particle_counts(path, table, groups, len(logged))


def check_models(path: Path, table: pa.Table, meta: EpisodeMeta) -> None:
    """frames.parquet logs exactly the models meta.json lists (the recorder logs every link of
    every model of the world): a model's rows removed at every step keep the step grid."""
    logged = set(pc.unique(table.column("model")).to_pylist())
    missing, extra = sorted(set(meta.models) - logged), sorted(logged - set(meta.models))
    if missing:
        raise DatasetError(path, f"model {missing[0]} not logged (meta.json lists it)")
    if extra:
        raise DatasetError(path, f"model {extra[0]} logged, but meta.json does not list it")


def same_steps(path: Path, actions: pa.Table, frames: pa.Table) -> None:
    """actions.parquet has a row for exactly the steps of frames.parquet."""
    logged = np.unique(frames.column("step").to_numpy())
    if not np.array_equal(actions.column("step").to_numpy(), logged):
        raise DatasetError(path, "not the steps of frames.parquet")


def grid(steps: int, every: int) -> np.ndarray:
    """Step 0, every ``every``-th step, and the final step ``steps``."""
    return np.unique(np.append(np.arange(0, steps + 1, every), steps))


def grid_fault(logged: np.ndarray, expected: np.ndarray) -> str:
    missing = np.setdiff1d(expected, logged)
    extra = np.setdiff1d(logged, expected)
    if len(missing):
        return (
            f"step {missing[0]} not logged ({len(missing)} of the grid's {len(expected)} missing)"
        )
    return f"step {extra[0]} logged off the grid ({len(extra)} such steps)"


def check_particle_counts(path: Path, table: pa.Table, groups: dict[str, int], steps: int) -> None:
    """Every logged step holds each group's particles 0 … count − 1, each once."""
    column = table.column("group").combine_chunks()  # dictionary-encoded, as recorded
    names = column.dictionary.to_pylist()
    codes = column.indices.to_numpy(zero_copy_only=False)
    unknown = sorted(set(names) - set(groups))
    if unknown:
        raise DatasetError(path, f"group {unknown[0]}: not a group meta.json lists")
    rows = np.bincount(codes, minlength=len(names))
    for code, name in enumerate(names):
        if rows[code] != groups[name] * steps:
            raise DatasetError(
                path, f"group {name}: {rows[code]} rows, {groups[name]} particles × {steps} steps"
            )
    sizes = np.array([groups[name] for name in names], np.int64)
    particle = table.column("particle").to_numpy().astype(np.int64)
    if np.any(particle < 0) or np.any(particle >= sizes[codes]):
        raise DatasetError(path, "a particle id outside its group's 0 … count − 1")
    step = table.column("step").to_numpy().astype(np.int64)
    keys = (step * len(names) + codes) * max(1, int(sizes.max(initial=1))) + particle
    if np.any(np.diff(np.sort(keys)) == 0):
        raise DatasetError(path, "a particle appears twice in one step")
