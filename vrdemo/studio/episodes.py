"""What the studio shows of a dataset: its episodes, an episode's replay, its events.

Everything is read from the dataset's own files: the episodes and their meta.json through
vrdemo.dataset, the frames and particles with pyarrow, the events through the knowledge
base's graphs. An episode is named by its key ``scenario/id`` or by any of its names
(vrdemo.dataset's resolver: the folder id with its scenario, ``pancake_000003``, the CURIE
``vrlog:pancake_000003``, the IRI), looked up among the episodes found, never joined into a
path. The replay draws the world the episode recorded (meta.json's
``world``); an episode recorded before episodes carried their world is drawn in its
scenario's world file of this checkout, and says so.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
from pydantic import ValidationError

from vrdemo.dataset import Dataset, DatasetError, Episode, EpisodeNameError
from vrdemo.dataset.layout import FRAMES_FILE, PARTICLES_FILE
from vrdemo.dataset.tables import read_episode_table
from vrdemo.kb import KnowledgeBase
from vrdemo.kb.vocabulary import RDF_TYPE
from vrdemo.logic.terms import IRI
from vrdemo.recorded_world import episode_world
from vrdemo.sim.spec import WorldFileError, WorldSpec
from vrdemo.web.poses import pack_frame
from vrdemo.web.scene import body_layout, scene_description

LINK_COLUMNS = ["x", "y", "z", "qx", "qy", "qz", "qw"]
PARTICLE_COLUMNS = ["x", "y", "z"]
KNOWROB = "http://knowrob.org/kb/knowrob.owl#"
SUB_ACTION = IRI(KNOWROB + "subAction")
OBJECT_ACTED_ON = IRI(KNOWROB + "objectActedOn")
IN_CONTACT = IRI("http://knowrob.org/kb/knowrob_sim.owl#inContact")
PARTICLE_TYPE = IRI(KNOWROB + "particleType")
MODEL_NAME = IRI("http://vrdemo.org/kb/vrdemo.owl#modelName")


class UnknownEpisode(LookupError):
    """No episode of the dataset has this name (the message lists close matches), or more
    than one has it."""


class ReplayError(Exception):
    """An episode whose world or tables cannot be read into a replay."""


def episode_key(episode: Episode) -> str:
    return f"{episode.scenario}/{episode.id}"


@dataclass
class Replay:
    """An episode's scene description and its pose frames, one per logged frame step (the
    particles only in the frames where they were logged: the page keeps the latest)."""

    scene: dict[str, Any]
    frames: bytes
    count: int
    world: str  # where the world drawn comes from: "recorded" or the world file's path


class StudioData:
    """A dataset as the studio reads it: opened once, its episodes by key."""

    def __init__(self, root: Path, kb: KnowledgeBase) -> None:
        self.root = root
        self.kb = kb
        self.dataset = Dataset.open(root)
        self.episodes: dict[str, Episode] = {
            episode_key(e): e for e in self.dataset.episodes.values()
        }
        for episode in self.episodes.values():
            episode.meta  # noqa: B018  read now: a bad meta.json stops the studio before it serves

    def episode(self, name: str, scenario: str | None = None) -> Episode:
        """The episode ``name`` denotes: its key ``scenario/id``, or any of its names."""
        found = self.episodes.get(name) if scenario is None else None
        if found is not None:
            return found
        try:
            return self.dataset.episode(name, scenario)
        except EpisodeNameError as error:
            raise UnknownEpisode(error.message) from None

    # -- the list ---------------------------------------------------------------------------
    def listing(self) -> list[dict[str, Any]]:
        """Every episode: its key, scenario, IRI, demonstrator, length, measured outcome."""
        return [self.summary(key, episode) for key, episode in self.episodes.items()]

    def summary(self, key: str, episode: Episode) -> dict[str, Any]:
        meta = episode.meta
        who = meta.demonstrator
        detail = who.device if who.kind == "human" else who.task
        return {
            "key": key,
            "scenario": episode.scenario,
            "id": episode.id,
            "iri": episode.iri,
            "name": str(IRI(episode.iri)),  # a CURIE where a prefix is known
            "instruction": meta.instruction,
            "demonstrator": f"{who.kind} ({detail})" if detail else who.kind,
            "seconds": meta.sim_seconds,
            "success": meta.outcome.get("success"),
            "outcome": meta.outcome,
        }

    # -- the replay -------------------------------------------------------------------------
    def world(self, episode: Episode) -> tuple[WorldSpec, str]:
        """The world the episode was recorded in, and where it comes from."""
        spec = episode_world(episode)  # the recorded world, checked, or the checkout's
        if episode.world is not None:
            return spec, "recorded"
        counts = {
            name: group.count
            for name, group in episode.meta.particle_groups.items()
            if name in spec.particles
        }
        return spec.with_particle_counts(**counts), f"worlds/{episode.scenario}.yaml"

    def replay(self, key: str) -> Replay:
        """The replay of the episode of ``key``; a world or a table that cannot be read is a
        ReplayError naming the episode and what is wrong (the page shows it)."""
        episode = self.episodes[key]
        try:
            return self.build_replay(episode)
        except (
            DatasetError,
            WorldFileError,
            ValidationError,
            pa.ArrowException,
            OSError,
            ValueError,
        ) as error:
            raise ReplayError(f"episode {key} cannot be replayed: {error}") from None

    def build_replay(self, episode: Episode) -> Replay:
        spec, source = self.world(episode)
        scene = scene_description(spec, episode.meta.instruction)
        layout = body_layout(spec)
        slots = {(ref.model, ref.link): i for i, ref in enumerate(layout)}
        frames = read_episode_table(
            episode, FRAMES_FILE, ["step", "t", "model", "link", *LINK_COLUMNS]
        )
        steps = frames.column("step").to_numpy()
        times = frames.column("t").to_numpy()
        values = np.stack([frames.column(c).to_numpy() for c in LINK_COLUMNS], axis=1)
        models, model_names = codes(frames.column("model"))
        links, link_names = codes(frames.column("link"))
        slot_of = np.full((len(model_names), len(link_names)), -1)
        for (m, model), (k, link) in product(enumerate(model_names), enumerate(link_names)):
            slot_of[m, k] = slots.get((model, link), -1)
        row_slot = slot_of[models, links]
        unique, first = np.unique(steps, return_index=True)
        row_frame = np.searchsorted(unique, steps)
        poses = np.zeros((len(unique), len(layout), 7), dtype=np.float32)
        poses[:, :, 6] = 1.0  # a link the frames never name stays unrotated at the origin
        named = row_slot >= 0  # rows of models the world does not draw are left out
        poses[row_frame[named], row_slot[named]] = values[named]
        clouds = self.particle_frames(episode, spec, unique)
        empty = np.empty((0, 3), dtype=np.float32)
        blob = b"".join(
            pack_frame(int(step), float(times[first[f]]), poses[f], clouds.get(f, empty))
            for f, step in enumerate(unique)
        )
        return Replay(scene, blob, len(unique), source)

    def particle_frames(
        self, episode: Episode, spec: WorldSpec, frame_steps: np.ndarray
    ) -> dict[int, np.ndarray]:
        """The particles of each logged particle step, in the scene's order (groups by name,
        particles by id), by the index of the frame step they belong to (the frame at or
        after them: particles are logged on frame steps)."""
        if not spec.particles:
            return {}
        table = read_episode_table(
            episode, PARTICLES_FILE, ["step", "group", "particle", *PARTICLE_COLUMNS]
        )
        if table.num_rows == 0:
            return {}
        steps = table.column("step").to_numpy()
        groups, group_names = codes(table.column("group"))
        ids = table.column("particle").to_numpy()
        xyz = np.stack([table.column(c).to_numpy() for c in PARTICLE_COLUMNS], axis=1)
        names = sorted(spec.particles)
        rank = np.array([names.index(g) if g in names else len(names) for g in group_names])
        group_rank = rank[groups] if len(rank) else np.zeros(len(groups), dtype=int)
        order = np.lexsort((ids, group_rank, steps))
        steps, group_rank, xyz = steps[order], group_rank[order], xyz[order]
        keep = group_rank < len(names)
        steps, xyz = steps[keep], xyz[keep].astype(np.float32)
        out: dict[int, np.ndarray] = {}
        cuts = np.flatnonzero(np.diff(steps)) + 1
        for chunk_steps, chunk in zip(np.split(steps, cuts), np.split(xyz, cuts), strict=True):
            index = int(np.searchsorted(frame_steps, chunk_steps[0]))
            if index < len(frame_steps):
                out[index] = chunk
        return out

    # -- the timeline -----------------------------------------------------------------------
    def events(self, key: str) -> list[dict[str, Any]]:
        """The episode's events, by start: IRI, class, interval, what they act on."""
        episode = self.episode(key)
        store = self.kb.store
        out = []
        for event in store.objects(IRI(episode.iri), SUB_ACTION):
            interval = store.interval_of(event)
            if interval is None:
                continue
            classes = [str(c) for c in store.objects(event, RDF_TYPE)]
            involved = [
                self.object_name(o)
                for p in (OBJECT_ACTED_ON, IN_CONTACT, PARTICLE_TYPE)
                for o in store.objects(event, p)
            ]
            out.append(
                {
                    "iri": str.__str__(event),
                    "name": str(event),
                    "class": classes[0] if classes else "",
                    "start": interval[0],
                    "end": interval[1],
                    "objects": list(dict.fromkeys(involved)),
                }
            )
        out.sort(key=lambda e: (e["start"], e["end"], e["name"]))
        return out

    def object_name(self, individual: Any) -> str:
        names = self.kb.store.objects(individual, MODEL_NAME)
        return str.__str__(names[0]) if names else str(individual)


def codes(column: Any) -> tuple[np.ndarray, list[str]]:
    """A string column as integer codes and the names they stand for (dictionary-encoded
    columns as they are, plain ones encoded here)."""
    array = column.combine_chunks()
    if not pa.types.is_dictionary(array.type):
        array = array.dictionary_encode()
    return array.indices.to_numpy(zero_copy_only=False), array.dictionary.to_pylist()
