"""People demonstrating: takes driven live by a device, each recorded like any episode.

`demonstrate(session)` runs takes until `session.takes` are saved or the person quits. Each
take builds its world afresh from a seed (take attempt i is seeded `episode_seed(base, i)`,
as `vrdemo record` seeds episode i; a restart keeps the seed, a discard draws the next), lets
the device drive the hand through `vrdemo.devices.teleop.Teleop` inside the recorder's own
loop (`run_demonstration`), and on save measures the outcome from the physics and writes the
episode atomically (`write_episode`) as `episode=<i>`: the same five files as a scripted
episode, with meta.json's `demonstrator` saying who drove it and `realtime_factor` how fast
the take ran against the wall clock. A discarded, restarted or interrupted take writes
nothing; the takes saved before it stay as they are.

`replay_episode` re-simulates a recorded episode from its seed and its commands into another
dataset: a person's take from its actions.parquet (through the replay device), a scripted
episode by running its script again with its recorded seed and parameters (the script
commands every physics step, actions.parquet samples it at the frame rate).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vrdemo.dataset import Dataset, DatasetError, Demonstrator, EpisodeMeta, Layout
from vrdemo.dataset.episodes import Episode
from vrdemo.devices.base import Device, DeviceError, Take, TakeEvent
from vrdemo.devices.pacing import Pacer
from vrdemo.devices.replay import ReplayDevice, Targets
from vrdemo.devices.teleop import Teleop
from vrdemo.record.dataset import episode_id, episode_seed, prepare_dataset
from vrdemo.record.episode import (
    EpisodeInfo,
    Recording,
    RecordSettings,
    episode_meta,
    run_demonstration,
    write_episode,
)
from vrdemo.record.thresholds import Thresholds
from vrdemo.record.world_api import DemonstratorLike
from vrdemo.sim.outcome import world_outcome
from vrdemo.sim.spec import WORLDS, WorldSpec, load_world_spec
from vrdemo.sim.world import World


class UnknownWorld(ValueError):
    pass


def known_worlds() -> list[str]:
    """The names of the shipped world files (worlds/*.yaml)."""
    return sorted(path.stem for path in WORLDS.glob("*.yaml"))


def resolve_world(world: str) -> WorldSpec:
    """A world name (`pancake`: worlds/pancake.yaml) or a world file's path, loaded; raises
    UnknownWorld listing the known names, or WorldFileError for a file that does not load."""
    path = Path(world)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return load_world_spec(path)
    names = known_worlds()
    if world not in names:
        raise UnknownWorld(
            f"unknown world {world!r}; the worlds are: {', '.join(names)} "
            "(or give the path of a world file)"
        )
    return load_world_spec(WORLDS / f"{world}.yaml")


@dataclass(frozen=True)
class Session:
    spec: WorldSpec
    out: Path
    device: Device
    base_seed: int = 0
    takes: int = 1  # takes to save; 0: until the person quits
    max_seconds: float = 120.0  # 0: no limit
    settings: RecordSettings = field(default_factory=RecordSettings)
    pace: bool = True

    @property
    def scenario(self) -> str:
        return self.spec.name

    @property
    def instruction(self) -> str:
        return self.spec.instruction or f"demonstrate in the {self.spec.name} world"


@dataclass(frozen=True)
class TakeReport:
    number: int
    seed: int
    end: str  # "saved", "discarded", "restarted", "quit"
    episode: str | None  # the saved episode's id
    sim_seconds: float
    realtime_factor: float
    success: bool | None


def _free_attempt(session: Session, attempt: int) -> int:
    """The first attempt from `attempt` on whose episode id is not taken in the dataset."""
    layout = Layout(session.out)
    while layout.episode_dir(session.scenario, episode_id(attempt)).exists():
        attempt += 1
    return attempt


def demonstrate(
    session: Session,
    on_take: Callable[[TakeReport], None] | None = None,
    on_start: Callable[[Take], None] | None = None,
) -> list[TakeReport]:
    """Run takes until enough are saved or the person quits; Ctrl-C discards the take in
    progress and propagates (the saved ones are complete on disk). `on_start` hears of each
    take as it starts, `on_take` of each as it ends."""
    prepare_dataset(session.out, session.scenario)
    reports: list[TakeReport] = []
    attempt = _free_attempt(session, 0)
    saved = 0
    while session.takes == 0 or saved < session.takes:
        report = _take(session, len(reports) + 1, attempt, on_start)
        reports.append(report)
        session.device.end(report.end if report.episode is None else f"saved as {report.episode}")
        if on_take is not None:
            on_take(report)
        if report.end == "quit":
            break
        if report.end == "saved":
            saved += 1
        if report.end != "restarted":
            attempt = _free_attempt(session, attempt + 1)
    return reports


def _take(
    session: Session, number: int, attempt: int, on_start: Callable[[Take], None] | None
) -> TakeReport:
    seed = episode_seed(session.base_seed, attempt)
    world = World.build(session.spec, seed)
    try:
        take = Take(world, number, seed, session.instruction, session.max_seconds)
        session.device.begin(take)
        control_every = session.settings.log_every(world.dt)
        pacer = None if session.pace else Pacer(world.dt, sleep=_no_sleep)
        teleop = Teleop(take, session.device, control_every, pacer, on_start=on_start)
        recording = run_demonstration(world, teleop, session.settings)
        end = teleop.ended
        rtf = round(teleop.realtime_factor(), 4)
        if end is not TakeEvent.SAVE:
            how = {TakeEvent.DISCARD: "discarded", TakeEvent.RESTART: "restarted"}
            ending = how.get(end, "quit") if end is not None else "quit"
            return TakeReport(number, seed, ending, None, world.time, rtf, None)
        info = EpisodeInfo(
            session.scenario,
            episode_id(attempt),
            attempt,
            seed,
            session.base_seed,
            Demonstrator.model_validate(teleop.provenance),
        )
        # A take saved before its first step has no real-time factor.
        meta = _write(
            session.out, info, world, teleop, recording, session.settings, rtf if rtf > 0 else None
        )
        return TakeReport(
            number,
            seed,
            "saved",
            info.episode_id,
            world.time,
            rtf,
            meta.success,
        )
    finally:
        world.close()


def _no_sleep(seconds: float) -> None:
    """An unpaced loop: steps as fast as the machine can."""


def _write(
    dataset: Path,
    info: EpisodeInfo,
    world: World,
    demo: DemonstratorLike,
    recording: Recording,
    settings: RecordSettings,
    realtime_factor: float | None = None,
) -> EpisodeMeta:
    """Measure the outcome and write the episode (meta.json says who demonstrated it)."""
    outcome = world_outcome(world)
    meta = episode_meta(info, world, demo, recording, outcome, settings.thresholds)
    if realtime_factor is not None:
        meta = meta.model_copy(update={"realtime_factor": realtime_factor})
    write_episode(dataset, info, world, recording, meta)
    return meta


def find_episode(dataset: Path, name: str, scenario: str | None = None) -> Episode:
    """An episode of a dataset by any of its names (vrdemo.dataset's resolver)."""
    return Dataset.open(dataset).episode(name, scenario)


def source_settings(
    episode: Episode, frame_rate: float | None, particle_rate: float | None
) -> RecordSettings:
    """The episode's own frame and particle rates and detection thresholds, unless other
    rates are asked for."""
    meta = episode.meta
    known = set(Thresholds.__dataclass_fields__)
    detection = {k: v for k, v in meta.detection.items() if k in known}
    return RecordSettings(
        log_rate_hz=frame_rate or meta.physics.log_rate_hz,
        # episodes that predate a particle rate logged particles with the frames
        particle_rate_hz=particle_rate
        or meta.physics.particle_log_rate_hz
        or meta.physics.log_rate_hz,
        thresholds=Thresholds(**detection),
    )


def replay_episode(
    episode: Episode, spec: WorldSpec, out: Path, settings: RecordSettings
) -> EpisodeMeta:
    """Re-simulate `episode` in `spec` (the world it was recorded in:
    `vrdemo.recorded_world.episode_world`) from its seed and commands, record it into `out`
    under the same scenario and id; returns the new meta.json."""
    meta = episode.meta
    replayed = meta.demonstrator.model_copy(update={"replay_of": meta.iri})
    info = EpisodeInfo(meta.scenario, meta.episode, meta.index, meta.seed, meta.base_seed, replayed)
    target = Layout(out).episode_dir(info.scenario, info.episode_id)
    if target.exists():
        raise DatasetError(
            target, "exists: recorded data is never rewritten; replay into another folder"
        )
    prepare_dataset(out, info.scenario)
    world = World.build(spec, info.seed)
    try:
        demo = _Until(_replayer(episode, world, info), meta.steps)
        recording = run_demonstration(world, demo, settings)
        return _write(out, info, world, demo, recording, settings)
    finally:
        world.close()


class _Until:
    """A demonstrator stopped where its source episode stopped."""

    def __init__(self, demo: DemonstratorLike, steps: int) -> None:
        self.demo = demo
        self.max_steps = min(demo.max_steps, steps)
        self.instruction = demo.instruction
        self.params = demo.params

    def act(self) -> bool:
        return self.demo.act()


def _replayer(episode: Episode, world: World, info: EpisodeInfo) -> DemonstratorLike:
    meta = episode.meta
    if meta.demonstrator.kind == "scripted":
        from vrdemo.demonstrators import make_demonstrator

        task = str(meta.demonstrator.task)
        params = {k: float(v) for k, v in meta.params.items()}
        return make_demonstrator(task, world, info.seed, overrides=params)
    control_every = meta.demonstrator.control_every_steps or 0
    targets = Targets.of_episode(episode)  # checked as every reader checks it
    ticks = np.arange(0, targets.last_step, max(control_every, 1))
    if control_every <= 0 or not np.isin(ticks, targets.steps).all():
        raise DeviceError(
            f"{episode.actions}: not every command of the take is logged (commands every "
            f"{control_every or '?'} steps, actions at steps {targets.steps[:3].tolist()}...): "
            "it cannot be replayed"
        )
    take = Take(world, 1, info.seed, meta.instruction, 0.0)
    device = ReplayDevice(targets)
    device.begin(take)
    return Teleop(take, device, control_every, Pacer(world.dt, sleep=_no_sleep))
