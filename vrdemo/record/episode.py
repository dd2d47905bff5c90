"""Recording one episode: drive the demonstrator, log frames, detect events, write atomically."""

from __future__ import annotations

import json
import os
import shutil
import time
from collections import Counter
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from vrdemo import __version__
from vrdemo.record.actions import ActionLogger
from vrdemo.record.detect import EventDetector
from vrdemo.record.events import Event
from vrdemo.record.frames import FrameLogger
from vrdemo.record.rdf import episode_iri, event_graph, write_event_graph
from vrdemo.record.readout import Readout
from vrdemo.record.taxonomy import tool_models
from vrdemo.record.thresholds import DEFAULT_THRESHOLDS, Thresholds
from vrdemo.record.world_api import DemonstratorLike, WorldLike
from vrdemo.sim.bullet import pb as p
from vrdemo.tempfiles import temp_name

DEFAULT_LOG_RATE_HZ = 30.0


@dataclass(frozen=True)
class RecordSettings:
    log_rate_hz: float = DEFAULT_LOG_RATE_HZ
    thresholds: Thresholds = field(default_factory=lambda: DEFAULT_THRESHOLDS)

    def log_every(self, dt: float) -> int:
        """Physics steps between logged frames (a rate above the physics rate logs every step)."""
        if self.log_rate_hz <= 0:
            raise ValueError(f"the log rate must be positive, not {self.log_rate_hz} Hz")
        return max(1, round(1.0 / (self.log_rate_hz * dt)))


@dataclass
class Recording:
    """What one run of a demonstration left: frames and actions in memory, events, length."""

    logger: FrameLogger
    actions: ActionLogger
    events: list[Event]
    steps: int
    log_every: int
    detect_every: int
    # CPU seconds spent logging and detecting inside the physics loop (for bench/record.py).
    recorder_seconds: float


def run_demonstration(
    world: WorldLike, demo: DemonstratorLike, settings: RecordSettings
) -> Recording:
    """Step the world under the demonstrator until it is done, logging and detecting.

    The demonstrator acts and the world steps exactly as in `run_bare`; the frame of a logged
    step is read after the physics step that reached it, and its action (the hand's target)
    after the demonstrator has acted on it (vrdemo.record.actions).
    """
    readout = Readout(world)
    logger = FrameLogger(world, readout)
    actions = ActionLogger(world)
    detector = EventDetector(world, readout, settings.thresholds, tool_models(world))
    log_every = settings.log_every(world.dt)
    clock = time.process_time
    began = clock()
    logger.log()
    detector.sample()
    spent = clock() - began
    while world.step_index < demo.max_steps:
        acting = demo.act()
        if world.step_index % log_every == 0:
            actions.log()  # a few attribute reads: not worth two clock calls
        if not acting:
            break
        world.step()
        logging, detecting = world.step_index % log_every == 0, detector.due()
        if logging or detecting:
            began = clock()
            if logging:
                logger.log()
            if detecting:
                detector.sample()
            spent += clock() - began
    began = clock()
    if world.step_index % log_every != 0:
        logger.log()  # the final state, which the outcome is measured on
    if actions.last_step != world.step_index:
        actions.log()  # the final step, where the demonstrator commands nothing more
    events = detector.events(world.step_index)
    spent += clock() - began
    return Recording(logger, actions, events, world.step_index, log_every, detector.period, spent)


def run_bare(world: WorldLike, demo: DemonstratorLike) -> int:
    """The same loop without recording (the peer of the recording benchmark)."""
    while world.step_index < demo.max_steps and demo.act():
        world.step()
    return world.step_index


@dataclass(frozen=True)
class EpisodeInfo:
    """Who an episode is: where it goes, how it was seeded, what it was told."""

    scenario: str
    episode_id: str
    index: int
    seed: int
    base_seed: int


def episode_dir(dataset: Path, scenario: str, episode_id: str) -> Path:
    return dataset / f"scenario={scenario}" / f"episode={episode_id}"


def temp_dir(dataset: Path, scenario: str, episode_id: str) -> Path:
    # Hidden, so that neither the `episode=*` glob nor pyarrow's discovery sees it.
    name = temp_name(f"episode={episode_id}")
    return dataset / f"scenario={scenario}" / name


def physics_settings(world: WorldLike, recording: Recording) -> dict[str, Any]:
    engine = p.getPhysicsEngineParameters(physicsClientId=world.client)
    return {
        "dt": world.dt,
        "log_every_steps": recording.log_every,
        "log_rate_hz": 1.0 / (recording.log_every * world.dt),
        "detect_every_steps": recording.detect_every,
        "detect_rate_hz": 1.0 / (recording.detect_every * world.dt),
        "solver": {k: v for k, v in sorted(engine.items()) if isinstance(v, int | float)},
    }


def episode_meta(
    info: EpisodeInfo,
    world: WorldLike,
    demo: DemonstratorLike,
    recording: Recording,
    outcome: Mapping[str, Any],
    thresholds: Thresholds,
) -> dict[str, Any]:
    return {
        "iri": str(episode_iri(info.scenario, info.episode_id)),
        "scenario": info.scenario,
        "episode": info.episode_id,
        "index": info.index,
        "seed": info.seed,
        "base_seed": info.base_seed,
        "instruction": demo.instruction,
        "params": dict(demo.params),
        "models": {name: m.cls for name, m in sorted(world.models.items())},
        "particle_groups": {
            name: {"class": g.cls, "count": len(g.body_ids)}
            for name, g in sorted(world.particle_groups.items())
        },
        "vrdemo_version": __version__,
        "physics": physics_settings(world, recording),
        "detection": asdict(thresholds),
        "steps": recording.steps,
        "sim_seconds": recording.steps * world.dt,
        "events": dict(sorted(Counter(e.cls for e in recording.events).items())),
        "outcome": dict(outcome),
    }


def write_episode(
    dataset: Path,
    info: EpisodeInfo,
    world: WorldLike,
    recording: Recording,
    meta: Mapping[str, Any],
) -> Path:
    """Write all files into a temporary folder, then rename it into place in one step."""
    final = episode_dir(dataset, info.scenario, info.episode_id)
    temp = temp_dir(dataset, info.scenario, info.episode_id)
    temp.mkdir(parents=True)
    try:
        recording.logger.write(temp)
        recording.actions.write(temp)
        objects = {name: m.cls for name, m in world.models.items()}
        objects.update({name: g.cls for name, g in world.particle_groups.items()})
        graph = event_graph(
            info.scenario,
            info.episode_id,
            str(meta["instruction"]),
            recording.steps * world.dt,
            objects,
            {name: len(g.body_ids) for name, g in world.particle_groups.items()},
            recording.events,
            world.dt,
        )
        write_event_graph(graph, temp / "events.ttl")
        (temp / "meta.json").write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")
        os.rename(temp, final)
    except BaseException:
        shutil.rmtree(temp, ignore_errors=True)
        raise
    return final
