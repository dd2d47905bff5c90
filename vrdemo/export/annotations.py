"""An episode's events as annotations a learning tool reads: which events are active at each
frame, and the sequence of subtasks ("reach for the spatula", "grasp the spatula", "pour the
batter out of the batter bottle") with when each begins and ends.

The events are those of the episode's event graph (vrdemo.export.events.episode_events: one
row per event, with its class, the names of what it involves and its interval). Every
event is a **label** ``Class(object, ...)`` (``GraspingSomething(spatula, hand)``); a frame's
label is active when ``start <= t <= end``. The labels of an export are those of all its
episodes, in name order, so that every episode has the same columns. The event graph gives
times to 7 significant digits, so an instant within TIME_TOLERANCE of an end point counts as
inside (a frame period is 33 ms at 30 Hz).

**Subtasks** cover the episode, one after another, from the actions the demonstrator takes
(grasps and particle translations; touching and support situations are states, not steps):
the episode is cut at every start and end of an action, each piece described by the action
that began last among those active in it: a grasp is "grasp the X" in its first piece and
"hold the X" after an action inside it ended; a particle translation is "pour the G out of
the X" when the container X is held, "take the G out of the X" when it is not, and "drop the
G off the X" from a tool; a piece with no action is "reach for the X" when a grasp of X
comes next, else "move the hand". Consecutive pieces with the same text are one subtask.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
import pyarrow as pa
from rdflib import RDFS, Graph, URIRef

from vrdemo.dataset import Episode
from vrdemo.kb.vocabulary import KNOWROB
from vrdemo.ontology import ONTOLOGY_PATH

GRASP = "GraspingSomething"
TRANSLATION = "ParticleTranslation"
ACTIONS = (GRASP, TRANSLATION)
CONTAINER = URIRef(KNOWROB + "Container")
TIME_TOLERANCE = 1e-4  # s
PREFIXES = {"knowrob": KNOWROB, "knowrob_sim": "http://knowrob.org/kb/knowrob_sim.owl#"}


@dataclass(frozen=True)
class Event:
    kind: str  # the class's local name
    objects: tuple[str, ...]  # raw-data names, by role (vrdemo.export.events.objects_of)
    start: float
    end: float
    iri: str

    @property
    def label(self) -> str:
        return f"{self.kind}({', '.join(self.objects)})"


@dataclass(frozen=True)
class Subtask:
    start: float
    end: float
    text: str


def events_of(rows: list[dict[str, Any]]) -> list[Event]:
    """Events from vrdemo.export.events.episode_events rows."""
    return [
        Event(r["type_name"], tuple(r["objects"]), r["start"], r["end"], r["event"]) for r in rows
    ]


def active(events: list[Event], labels: list[str], times: np.ndarray) -> np.ndarray:
    """(frames, labels) float32: 1 where an event with that label is active at the frame
    (events of other labels are left out)."""
    column = {label: k for k, label in enumerate(labels)}
    matrix = np.zeros((len(times), len(labels)), dtype=np.float32)
    for event in events:
        if event.label not in column:
            continue
        inside = (times >= event.start - TIME_TOLERANCE) & (times <= event.end + TIME_TOLERANCE)
        matrix[inside, column[event.label]] = 1.0
    return matrix


def spoken(name: str) -> str:
    return name.replace("_", " ")


@cache
def _ontology() -> Graph:
    graph = Graph()
    graph.parse(ONTOLOGY_PATH, format="turtle")
    return graph


def is_container(episode: Episode, model: str) -> bool:
    """Whether the model's class (meta.json ``models``) is a knowrob:Container."""
    curie = episode.meta.models.get(model)
    if not isinstance(curie, str) or ":" not in curie:
        return False
    prefix, local = curie.split(":", 1)
    if prefix not in PREFIXES:
        return False
    cls = URIRef(PREFIXES[prefix] + local)
    return CONTAINER in set(_ontology().transitive_objects(cls, RDFS.subClassOf))


def subtasks(episode: Episode, events: list[Event], end: float) -> list[Subtask]:
    """The episode's subtasks, covering [0, end] (see the module's docstring)."""
    actions = sorted((e for e in events if e.kind in ACTIONS), key=lambda e: (e.start, e.end))
    cuts = sorted({0.0, end, *(t for a in actions for t in (a.start, a.end) if 0.0 < t < end)})
    pieces: list[Subtask] = []
    for start, stop in itertools.pairwise(cuts):
        text = describe(episode, actions, start)
        if pieces and pieces[-1].text == text:
            pieces[-1] = Subtask(pieces[-1].start, stop, text)
        else:
            pieces.append(Subtask(start, stop, text))
    return pieces


def describe(episode: Episode, actions: list[Event], t: float) -> str:
    """What the demonstrator is doing from ``t`` until the next cut."""
    running = [a for a in actions if a.start <= t < a.end]
    if not running:
        grasp = next((a for a in actions if a.kind == GRASP and a.start > t), None)
        return f"reach for the {spoken(grasp.objects[0])}" if grasp else "move the hand"
    latest = max(running, key=lambda a: (a.start, -a.end))
    if latest.kind == GRASP:
        verb = "grasp" if latest.start == t else "hold"
        return f"{verb} the {spoken(latest.objects[0])}"
    source, group = latest.objects[0], latest.objects[-1]
    if not is_container(episode, source):
        return f"drop the {spoken(group)} off the {spoken(source)}"
    held = any(a.kind == GRASP and a.objects[0] == source for a in running)
    verb = "pour" if held else "take"
    return f"{verb} the {spoken(group)} out of the {spoken(source)}"


def subtask_at(pieces: list[Subtask], times: np.ndarray) -> np.ndarray:
    """For each frame time, the index (in ``pieces``) of the subtask in progress."""
    starts = np.array([p.start for p in pieces]) - TIME_TOLERANCE
    return np.maximum(np.searchsorted(starts, times, side="right") - 1, 0)


LANGUAGE_PERSISTENT = "language_persistent"
LANGUAGE_EVENTS = "language_events"
# The row types of LeRobot's language columns (lerobot 0.6 and later: lerobot.datasets.language,
# ``language_persistent_row_arrow_type`` and ``language_event_row_arrow_type``).
PERSISTENT_ROW = pa.struct(
    [
        pa.field("role", pa.string(), nullable=False),
        pa.field("content", pa.string()),
        pa.field("style", pa.string()),
        pa.field("timestamp", pa.float32(), nullable=False),
        pa.field("camera", pa.string()),
        pa.field("tool_calls", pa.list_(pa.json_())),
    ]
)
EVENT_ROW = pa.struct(
    [
        pa.field("role", pa.string(), nullable=False),
        pa.field("content", pa.string()),
        pa.field("style", pa.string()),
        pa.field("camera", pa.string()),
        pa.field("tool_calls", pa.list_(pa.json_())),
    ]
)
LANGUAGE_TYPES = {
    LANGUAGE_PERSISTENT: pa.list_(PERSISTENT_ROW),
    LANGUAGE_EVENTS: pa.list_(EVENT_ROW),
}


def language_array(rows: list[list[dict[str, Any]]], target: pa.DataType) -> pa.Array:
    """A language column from its rows. pyarrow cannot build JSON extension values from
    Python objects (LeRobot's writer notes the same), so ``tool_calls`` (always null here) is
    built as strings and cast."""
    row_type = target.value_type
    plain = pa.struct(
        [
            pa.field(f.name, pa.list_(pa.string()), f.nullable) if f.name == "tool_calls" else f
            for f in row_type
        ]
    )
    return pa.array(rows, pa.list_(plain)).cast(target)


def language_rows(pieces: list[Subtask]) -> list[dict[str, Any]]:
    """The subtasks as LeRobot's persistent language rows: style "subtask", said by the
    "assistant" (as LeRobot's annotation pipeline writes them), each from its start."""
    return [
        {
            "role": "assistant",
            "content": p.text,
            "style": "subtask",
            "timestamp": p.start,
            "camera": None,
            "tool_calls": None,
        }
        for p in pieces
    ]


class Annotations:
    """The events and subtasks of every exported episode, read before the frames are (the
    labels and subtask texts are the export's, over all its episodes)."""

    def __init__(self, episodes: list[Episode], reader: Callable[[Episode], list[dict[str, Any]]]):
        self.events = {e.iri: events_of(reader(e)) for e in episodes}
        self.subtasks = {
            e.iri: subtasks(e, self.events[e.iri], e.meta.sim_seconds) for e in episodes
        }
        self.labels = sorted({ev.label for evs in self.events.values() for ev in evs})
        self.texts: dict[str, int] = {}
        for pieces in self.subtasks.values():
            for piece in pieces:
                self.texts.setdefault(piece.text, len(self.texts))

    def columns(self, episode: Episode, times: np.ndarray) -> dict[str, Any]:
        """The episode's annotation columns, one value per frame."""
        pieces = self.subtasks[episode.iri]
        at = subtask_at(pieces, times)
        index = np.array([self.texts[p.text] for p in pieces], dtype=np.int64)
        return {
            "events.active": active(self.events[episode.iri], self.labels, times),
            "subtask_index": index[at],
            LANGUAGE_PERSISTENT: [language_rows(pieces)] * len(times),
            LANGUAGE_EVENTS: [[] for _ in times],
        }

    def episode_fields(self, episode: Episode) -> dict[str, str]:
        """The episode row's JSON of its subtasks and events, from when to when."""
        pieces = [
            {"start": p.start, "end": p.end, "text": p.text} for p in self.subtasks[episode.iri]
        ]
        events = [
            {
                "event": e.iri,
                "type": e.kind,
                "objects": list(e.objects),
                "start": e.start,
                "end": e.end,
            }
            for e in self.events[episode.iri]
        ]
        return {"vrdemo/subtasks": json.dumps(pieces), "vrdemo/events": json.dumps(events)}
