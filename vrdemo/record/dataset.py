"""Recording a dataset: many episodes, resumable, in parallel processes.

Episode i of a run with base seed S is named `f"{i:06d}"` and seeded by `episode_seed(S, i)`,
so `-n 10` then `-n 20` records the same first ten. An episode folder exists only when it
is complete (vrdemo.record.episode.write_episode); re-running skips complete episodes and
removes temporary folders that dead recordings left behind. The episodes run on an executor
(vrdemo.record.executors): local child processes (`--jobs`), where a crash in PyBullet costs
that episode only, or the tasks of a Ray cluster (`--ray`).
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vrdemo import __version__
from vrdemo.dataset import SCHEMA_VERSION, DatasetError, DatasetInfo, EpisodeMeta, Layout, dump
from vrdemo.dataset.atomic import remove_abandoned, write_text_atomic
from vrdemo.dataset.layout import META_FILE
from vrdemo.dataset.models import read_json_object, read_meta, validate
from vrdemo.dataset.vocabulary import episode_name
from vrdemo.record.episode import (
    EpisodeInfo,
    RecordSettings,
    episode_meta,
    run_demonstration,
    write_episode,
)
from vrdemo.record.executors import EpisodeJob, Executor, LocalProcesses
from vrdemo.record.machine import differences, machine_facts
from vrdemo.record.scenarios import Scenario


def episode_seed(base_seed: int, index: int) -> int:
    """A seed for episode `index`, derived deterministically and independently of the count."""
    return int(np.random.SeedSequence([base_seed, index]).generate_state(1)[0])


def episode_id(index: int) -> str:
    return f"{index:06d}"


@dataclass(frozen=True)
class EpisodeResult:
    scenario: str
    episode_id: str
    skipped: bool  # already complete on disk; nothing was recorded
    success: bool | None
    sim_seconds: float
    wall_seconds: float
    error: str | None = None
    platform: dict[str, str] | None = None  # meta.json's, where the episode was recorded


def prepare_dataset(dataset: Path, scenario: str) -> None:
    """Create or check dataset.json and remove temporary folders of dead recordings."""
    layout = Layout(dataset)
    dataset.mkdir(parents=True, exist_ok=True)
    path = layout.info_path
    if path.exists():
        info = recordable_info(path)
    else:
        name = dataset.resolve().name
        info = DatasetInfo(
            name=name, schema_version=SCHEMA_VERSION, vrdemo_version=__version__, scenarios=[]
        )
    if scenario not in info.scenarios or not path.exists():
        scenarios = sorted({*info.scenarios, scenario})
        write_text_atomic(path, dump(info.model_copy(update={"scenarios": scenarios})))
    layout.scenario_dir(scenario).mkdir(exist_ok=True)
    remove_stale_temps(dataset)


def recordable_info(path: Path) -> DatasetInfo:
    """dataset.json of a dataset this vrdemo may record into: its schema and its version."""
    data = read_json_object(path)
    for key, ours in (("vrdemo_version", __version__), ("schema_version", SCHEMA_VERSION)):
        if data.get(key) != ours:
            raise DatasetError(
                path,
                f"{data.get(key)!r}, but this vrdemo records {ours!r}; record into a new folder",
                key,
            )
    return validate(DatasetInfo, path, data)


def remove_stale_temps(dataset: Path) -> list[Path]:
    """Delete temporary folders whose recording process is gone; return what was removed."""
    return [
        temp for _, folder in Layout(dataset).scenario_dirs() for temp in remove_abandoned(folder)
    ]


def check_episode(dataset: Path, scenario: str, index: int, base_seed: int) -> bool:
    """True if the episode is complete on disk; an episode from another seed is an error."""
    meta_path = Layout(dataset).episode_dir(scenario, episode_id(index)) / META_FILE
    if not meta_path.exists():
        return False
    meta = read_meta(meta_path)
    if meta.base_seed != base_seed:
        raise DatasetError(
            meta_path,
            f"{meta.base_seed}, not --seed {base_seed}; record other seeds into another folder",
            "base_seed",
        )
    return True


def record_one(
    scenario: Scenario, dataset: Path, index: int, base_seed: int, settings: RecordSettings
) -> EpisodeResult:
    """Record episode `index` unless it is complete; errors come back in the result."""
    ident = episode_id(index)
    if check_episode(dataset, scenario.name, index, base_seed):
        return EpisodeResult(scenario.name, ident, True, None, 0.0, 0.0)
    info = EpisodeInfo(scenario.name, ident, index, episode_seed(base_seed, index), base_seed)
    began = time.perf_counter()
    try:
        meta = _record(scenario, dataset, info, settings)
    except Exception as error:  # reported per episode; the others still get recorded
        return EpisodeResult(
            scenario.name, ident, False, None, 0.0, time.perf_counter() - began, repr(error)
        )
    return EpisodeResult(
        scenario.name,
        ident,
        False,
        meta.success,
        meta.sim_seconds,
        time.perf_counter() - began,
        platform=meta.platform.model_dump() if meta.platform is not None else None,
    )


def _record(
    scenario: Scenario, dataset: Path, info: EpisodeInfo, settings: RecordSettings
) -> EpisodeMeta:
    """Build, run, measure and write one episode; returns its meta.json content."""
    world, demo = scenario.build(info.seed)
    try:
        recording = run_demonstration(world, demo, settings)
        outcome = scenario.outcome(world)
        meta = episode_meta(info, world, demo, recording, outcome, settings.thresholds)
        write_episode(dataset, info, world, recording, meta)
    finally:
        world.close()
    return meta


def record_dataset(
    scenario: Scenario,
    dataset: Path,
    count: int,
    base_seed: int,
    settings: RecordSettings,
    jobs: int = 1,
    executor: Executor | None = None,
) -> Iterator[EpisodeResult]:
    """Record episodes 0..count-1 (skipping complete ones), yielding each result as it ends;
    the episodes run on `executor` (default: `jobs` local processes)."""
    dataset = dataset.resolve()  # the same folder for every worker, whatever its directory
    prepare_dataset(dataset, scenario.name)
    todo = [i for i in range(count) if not check_episode(dataset, scenario.name, i, base_seed)]
    for i in range(count):
        if i not in todo:
            yield EpisodeResult(scenario.name, episode_id(i), True, None, 0.0, 0.0)
    machine_facts()  # measured once here, inherited by the forked episodes
    runner = executor if executor is not None else LocalProcesses(jobs)
    yield from runner.run([EpisodeJob(scenario, dataset, i, base_seed, settings) for i in todo])


def platform_notes(dataset: Path, results: Iterable[EpisodeResult]) -> list[str]:
    """A line for each set of episodes just recorded (``results``) on a machine whose
    platform facts (vrdemo.record.machine.REQUIRED) are not those of the dataset's first
    episode: there the same seed gives another episode than the first's machine records
    (docs/reproducibility.md), which a cluster of mixed nodes does silently otherwise."""
    first = first_platform(dataset)
    if first is None:
        return []
    name, reference = first
    unlike: dict[tuple[str, ...], list[str]] = {}
    for result in results:
        if result.platform is not None and (found := differences(reference, result.platform)):
            episode = episode_name(result.scenario, result.episode_id)
            unlike.setdefault(tuple(found), []).append(episode)
    return [
        f"{len(names)} episode{'s' if len(names) > 1 else ''} ({', '.join(sorted(names)[:5])}"
        f"{', …' if len(names) > 5 else ''}) recorded on another platform than the dataset's"
        f" first episode, {name} ({'; '.join(found)}): the same seed gives other episodes"
        " there (docs/reproducibility.md)"
        for found, names in unlike.items()
    ]


def first_platform(dataset: Path) -> tuple[str, dict[str, str]] | None:
    """The dataset's first episode (scenario, then id) whose meta.json names its platform."""
    for folder in Layout(dataset).episode_folders():
        meta = read_meta(Path(folder.location, META_FILE))
        if meta.platform is not None:
            return episode_name(folder.scenario, folder.id), meta.platform.model_dump()
    return None
