"""Recording one episode: drive the demonstrator, log frames, detect events, write atomically."""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from vrdemo import __version__
from vrdemo.dataset import Demonstrator, Disc, EpisodeMeta, Layout, Rectangle, dump, world_digest
from vrdemo.dataset.atomic import atomic_folder
from vrdemo.dataset.layout import EVENTS_FILE, META_FILE
from vrdemo.dataset.models import ParticleGroup, Physics, Platform, Surface
from vrdemo.dataset.stamps import sealed, stamp_files
from vrdemo.dataset.vocabulary import episode_iri
from vrdemo.record.actions import ActionLogger
from vrdemo.record.detect import EventDetector
from vrdemo.record.events import Event
from vrdemo.record.frames import FrameLogger, ParticleLogger
from vrdemo.record.machine import machine_facts
from vrdemo.record.rdf import event_graph, write_event_graph
from vrdemo.record.readout import Readout
from vrdemo.record.taxonomy import tool_models
from vrdemo.record.thresholds import DEFAULT_THRESHOLDS, Thresholds
from vrdemo.record.world_api import DemonstratorLike, WorldLike
from vrdemo.sim.bullet import pb as p
from vrdemo.sim.surface import TopFace

#: Frames (every link of every model) per simulated second: smooth trajectories of the hand,
#: the tools and what they carry.
DEFAULT_LOG_RATE_HZ = 30.0
#: Particle poses per simulated second. Each particle is one PyBullet call per logged step,
#: 190-250 of them, so particles at 30 Hz would cost about 6 % of the physics on their own
#: (docs/performance.md "Recording"); at the default detection rate, the one read of a step
#: serves both the log and the detector.
DEFAULT_PARTICLE_RATE_HZ = DEFAULT_THRESHOLDS.detect_rate_hz


@dataclass(frozen=True)
class RecordSettings:
    log_rate_hz: float = DEFAULT_LOG_RATE_HZ
    particle_rate_hz: float = DEFAULT_PARTICLE_RATE_HZ
    thresholds: Thresholds = field(default_factory=lambda: DEFAULT_THRESHOLDS)

    def with_rates(
        self, log_rate_hz: float | None = None, particle_rate_hz: float | None = None
    ) -> RecordSettings:
        """These settings with the rates that are given (a command's --rate options)."""
        return replace(
            self,
            log_rate_hz=self.log_rate_hz if log_rate_hz is None else log_rate_hz,
            particle_rate_hz=self.particle_rate_hz
            if particle_rate_hz is None
            else particle_rate_hz,
        )

    def log_every(self, dt: float) -> int:
        """Physics steps between logged frames."""
        return steps_between(self.log_rate_hz, dt, "log")

    def particle_every(self, dt: float) -> int:
        """Physics steps between logged particle poses."""
        return steps_between(self.particle_rate_hz, dt, "particle")


def steps_between(rate_hz: float, dt: float, what: str) -> int:
    """Physics steps between two samples at `rate_hz` (a rate above the physics rate samples
    every step)."""
    if rate_hz <= 0:
        raise ValueError(f"the {what} rate must be positive, not {rate_hz} Hz")
    return max(1, round(1.0 / (rate_hz * dt)))


@dataclass
class Recording:
    """What one run of a demonstration left: frames, particles and actions in memory, events,
    length."""

    frames: FrameLogger
    particles: ParticleLogger
    actions: ActionLogger
    events: list[Event]
    steps: int
    log_every: int
    particle_every: int
    detect_every: int
    # CPU seconds spent logging and detecting inside the physics loop (for bench/record.py).
    recorder_seconds: float


def run_demonstration(
    world: WorldLike, demo: DemonstratorLike, settings: RecordSettings
) -> Recording:
    """Step the world under the demonstrator until it is done, logging and detecting.

    The demonstrator acts and the world steps exactly as in `run_bare`; the frame of a logged
    step is read after the physics step that reached it, and its action (the hand's target)
    after the demonstrator has acted on it (vrdemo.record.actions). Frames, particles and
    detection each keep their own grid of steps; all three include step 0 and the last step.
    """
    readout = Readout(world)
    frames = FrameLogger(world)
    particles = ParticleLogger(world, readout)
    actions = ActionLogger(world)
    detector = EventDetector(world, readout, settings.thresholds, tool_models(world))
    log_every, particle_every = settings.log_every(world.dt), settings.particle_every(world.dt)
    clock = time.process_time
    began = clock()
    frames.log()
    particles.log()
    detector.sample()
    spent = clock() - began
    while world.step_index < demo.max_steps:
        acting = demo.act()
        if world.step_index % log_every == 0:
            actions.log()  # a few attribute reads: not worth two clock calls
        if not acting:
            break
        world.step()
        step = world.step_index
        framing, sampling = step % log_every == 0, step % particle_every == 0
        detecting = detector.due()
        if framing or sampling or detecting:
            began = clock()
            if framing:
                frames.log()
            if sampling:
                particles.log()
            if detecting:
                detector.sample()
            spent += clock() - began
    began = clock()
    # The final state, which the outcome is measured on, in both tables.
    if frames.last_step != world.step_index:
        frames.log()
    frames.check_fixed()
    if particles.last_step != world.step_index:
        particles.log()
    if actions.last_step != world.step_index:
        actions.log()  # the final step, where the demonstrator commands nothing more
    events = detector.events(world.step_index)
    spent += clock() - began
    return Recording(
        frames,
        particles,
        actions,
        events,
        world.step_index,
        log_every,
        particle_every,
        detector.period,
        spent,
    )


def run_bare(world: WorldLike, demo: DemonstratorLike) -> int:
    """The same loop without recording (the peer of the recording benchmark)."""
    while world.step_index < demo.max_steps and demo.act():
        world.step()
    return world.step_index


@dataclass(frozen=True)
class EpisodeInfo:
    """Who an episode is: where it goes, how it was seeded, who demonstrated it (by default
    the scripted demonstrator of the scenario's task)."""

    scenario: str
    episode_id: str
    index: int
    seed: int
    base_seed: int
    demonstrator: Demonstrator | None = None


def physics_settings(world: WorldLike, recording: Recording) -> Physics:
    engine = p.getPhysicsEngineParameters(physicsClientId=world.client)
    return Physics(
        dt=world.dt,
        log_every_steps=recording.log_every,
        log_rate_hz=1.0 / (recording.log_every * world.dt),
        particle_log_every_steps=recording.particle_every,
        particle_log_rate_hz=1.0 / (recording.particle_every * world.dt),
        detect_every_steps=recording.detect_every,
        detect_rate_hz=1.0 / (recording.detect_every * world.dt),
        solver={k: v for k, v in sorted(engine.items()) if isinstance(v, int | float)},
    )


def episode_meta(
    info: EpisodeInfo,
    world: WorldLike,
    demo: DemonstratorLike,
    recording: Recording,
    outcome: Mapping[str, Any],
    thresholds: Thresholds,
) -> EpisodeMeta:
    snapshot = world.snapshot()
    demonstrator = info.demonstrator or Demonstrator(kind="scripted", task=info.scenario)
    return EpisodeMeta(
        schema_version=3,
        iri=episode_iri(info.scenario, info.episode_id),
        scenario=info.scenario,
        episode=info.episode_id,
        index=info.index,
        seed=info.seed,
        base_seed=info.base_seed,
        instruction=demo.instruction,
        params=dict(demo.params),
        models={name: m.cls for name, m in sorted(world.models.items())},
        surfaces={name: surface(face) for name, face in sorted(world.top_faces().items())},
        particle_groups={
            name: ParticleGroup.model_validate({"class": g.cls, "count": len(g.body_ids)})
            for name, g in sorted(world.particle_groups.items())
        },
        vrdemo_version=__version__,
        # What else the numbers depend on (docs/reproducibility.md).
        platform=Platform(**machine_facts()),
        physics=physics_settings(world, recording),
        detection=asdict(thresholds),
        steps=recording.steps,
        sim_seconds=recording.steps * world.dt,
        events=dict(sorted(Counter(e.cls for e in recording.events).items())),
        outcome=dict(outcome),
        demonstrator=demonstrator,
        world=None if snapshot is None else dict(snapshot),
        world_sha256=None if snapshot is None else world_digest(snapshot),
    )


def surface(face: TopFace) -> Surface:
    """The simulation's top face as meta.json's support surface."""
    if face.radius is not None:
        return Disc(shape="disc", centre=face.centre, radius=face.radius)
    assert face.half_size is not None  # a TopFace is a disc or a rectangle
    return Rectangle(shape="rectangle", centre=face.centre, half_size=face.half_size)


def write_episode(
    dataset: Path,
    info: EpisodeInfo,
    world: WorldLike,
    recording: Recording,
    meta: EpisodeMeta,
) -> Path:
    """Write all files into a temporary folder, then rename it into place in one step."""
    final = Layout(dataset).episode_dir(info.scenario, info.episode_id)
    with atomic_folder(final) as temp:
        recording.frames.write(temp)
        recording.particles.write(temp)
        recording.actions.write(temp)
        objects = {name: m.cls for name, m in world.models.items()}
        objects.update({name: g.cls for name, g in world.particle_groups.items()})
        graph = event_graph(
            info.scenario,
            info.episode_id,
            meta.instruction,
            recording.steps * world.dt,
            objects,
            {name: len(g.body_ids) for name, g in world.particle_groups.items()},
            recording.events,
            world.dt,
        )
        write_event_graph(graph, temp / EVENTS_FILE)
        stamped = sealed(meta.model_copy(update={"files": stamp_files(temp)}))  # written last
        (temp / META_FILE).write_text(dump(stamped), encoding="utf-8")
    return final


def install_episode(
    dataset: Path, scenario: str, episode_id: str, files: Mapping[str, bytes]
) -> Path:
    """Put an episode recorded elsewhere (its files' bytes) into place, atomically as
    `write_episode` does; an episode already complete here is kept as it is."""
    final = Layout(dataset).episode_dir(scenario, episode_id)
    if final.exists():
        return final
    with atomic_folder(final) as temp:
        for name, data in files.items():
            if Path(name).name != name or name.startswith("."):
                raise ValueError(f"episode {episode_id}: not a file name: {name!r}")
            (temp / name).write_bytes(data)
    return final
