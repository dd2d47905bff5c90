"""Each episode as a NEEM (narrative-enabled episodic memory) for KnowRob 2 and openEASE.

    OUT/<scenario>_<id>/triples.json   the narrative: SOMA/DUL triples in KnowRob's JSON
                                       interchange format, one array of {"s", "p", "o"} with
                                       "since", "until" on the facts that hold for a while
    OUT/<scenario>_<id>/tf.json        the experience: one tf document per pose and frame
                                       (geometry_msgs/TransformStamped as KnowRob's tf logger
                                       stores it), one JSON document a line
    OUT/<scenario>_<id>/meta.json      the metadata a NEEM carries (the NEEM handbook's fields)

The narrative follows the NEEM handbook's checklist (ease-crc/soma, docs/NEEM-handbook) and
KnowRob's model predicates (knowrob/knowrob, src/model/DUL.pl and SOMA.pl), with the classes
of ease-crc/vr-neem-converter's mapping of KnowRob-1 VR events where it has one: the episode
is a soma:Episode that includes one top-level soma:PhysicalAction (the instruction, a
soma:PhysicalTask), whose constituents are the episode's actions; every event has a
dul:TimeInterval with soma:hasIntervalBegin/End (seconds of simulation time from the
episode's start, as the handbook's "since"/"until"); every participant of every event is
classified by a role of its own (``role dul:classifies participant``, the triple KnowRob's
``has_role/2`` reads); every physical object has a soma:Localization and tf poses.

    vrdemo event                        SOMA / DUL
    knowrob:GraspingSomething           soma:PhysicalAction executing soma:Holding; the
                                        hand (a soma:Hand and the dul:PhysicalAgent)
                                        soma:AgentRole, the object soma:Patient
    knowrob_sim:ParticleTranslation     soma:PhysicalAction executing soma:Pouring (from a
                                        container) or soma:Dropping (off a tool); the
                                        particle group soma:Patient, the container
                                        soma:Container or the tool soma:Instrument, the
                                        hand soma:AgentRole when it holds the source
    knowrob_sim:TouchingSituation       soma:State classified by a soma:ContactState; both
                                        objects soma:Patient
    knowrob_sim:SupportingSituation     soma:State classified by a soma:SupportState; the
                                        supported soma:SupportedObject, the other
                                        soma:Supporter; and ``X soma:isSupportedBy Y`` with
                                        the state's since/until

Roles hold without a time scope: KnowRob asks a query without a scope about what holds now,
and the validation rules ask so; each role belongs to one event, whose interval is its time.
OBJECT_CLASSES maps the world's classes to SOMA's (docs/export.md has the table).
"""

from __future__ import annotations

import json
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from vrdemo import __version__
from vrdemo.dataset import Episode
from vrdemo.dataset.layout import FRAMES_FILE, PARTICLES_FILE
from vrdemo.dataset.tables import read_episode_table
from vrdemo.export.annotations import GRASP, TRANSLATION, events_of, is_container
from vrdemo.export.atomic import atomic_output
from vrdemo.export.events import episode_events
from vrdemo.export.source import select_episodes
from vrdemo.export.summary import ExportSummary, Progress

RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
RDFS_LABEL = "http://www.w3.org/2000/01/rdf-schema#label"
RDFS_SUBCLASS = "http://www.w3.org/2000/01/rdf-schema#subClassOf"
DUL = "http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#"
SOMA = "http://www.ease-crc.org/ont/SOMA.owl#"
KNOWROB = "http://knowrob.org/kb/knowrob.owl#"
WORLD_FRAME = "world"
EPOCH = datetime(1970, 1, 1, tzinfo=UTC)

# The world's classes (meta.json "models", CURIEs) as SOMA's; others are dul:PhysicalObject.
OBJECT_CLASSES = {
    "knowrob:Mondamin": SOMA + "Bottle",
    "knowrob:Bottle": SOMA + "Bottle",
    "knowrob:Cup": SOMA + "Cup",
    "knowrob:Bowl": SOMA + "Bowl",
    "knowrob:Spatula": SOMA + "Spatula",
    "knowrob:Spoon": SOMA + "Spoon",
    "knowrob:Table": SOMA + "Table",
    "knowrob:Floor": SOMA + "Floor",
    "knowrob:Hand": SOMA + "Hand",
    "knowrob:PancakeMaker": SOMA + "Appliance",
    "knowrob:Pizza": DUL + "PhysicalBody",
}
PARTICLE_CLASS = DUL + "Substance"  # batter, sauce, cheese, champignons: stuff, not things
# The named superclasses, up to DUL's, of every class the narrative uses (from SOMA's and
# DUL's OWL files, ease-crc/soma owl/): a reader without SOMA loaded can still tell an action
# or a physical object, and KnowRob with SOMA loaded finds them twice, which changes nothing.
SUPERCLASSES = {
    SOMA + "Episode": [DUL + "Situation"],
    SOMA + "PhysicalAction": [DUL + "Action"],
    DUL + "Action": [DUL + "Event"],
    SOMA + "State": [DUL + "Event"],
    SOMA + "PhysicalTask": [DUL + "Task"],
    SOMA + "Holding": [SOMA + "Manipulating"],
    SOMA + "Manipulating": [SOMA + "PhysicalTask"],
    SOMA + "Pouring": [SOMA + "Actuating"],
    SOMA + "Dropping": [SOMA + "Actuating"],
    SOMA + "Actuating": [SOMA + "PhysicalTask"],
    DUL + "Task": [DUL + "EventType"],
    SOMA + "ContactState": [SOMA + "StateType"],
    SOMA + "SupportState": [SOMA + "StateType"],
    SOMA + "StateType": [DUL + "EventType"],
    DUL + "EventType": [DUL + "Concept"],
    SOMA + "AgentRole": [SOMA + "EventAdjacentRole"],
    SOMA + "Patient": [SOMA + "EventAdjacentRole"],
    SOMA + "SupportedObject": [SOMA + "Patient"],
    SOMA + "Supporter": [SOMA + "Instrument"],
    SOMA + "Container": [SOMA + "Instrument"],
    SOMA + "Instrument": [SOMA + "EventAdjacentRole"],
    SOMA + "EventAdjacentRole": [DUL + "Role"],
    DUL + "Role": [DUL + "Concept"],
    SOMA + "Bottle": [SOMA + "DesignedContainer"],
    SOMA + "Cup": [SOMA + "DesignedContainer"],
    SOMA + "Bowl": [SOMA + "DesignedContainer"],
    SOMA + "DesignedContainer": [DUL + "DesignedArtifact"],
    SOMA + "Spatula": [SOMA + "DesignedTool"],
    SOMA + "Spoon": [SOMA + "DesignedTool"],
    SOMA + "DesignedTool": [DUL + "DesignedArtifact"],
    SOMA + "Table": [SOMA + "DesignedFurniture"],
    SOMA + "DesignedFurniture": [DUL + "DesignedArtifact"],
    SOMA + "Appliance": [DUL + "DesignedArtifact"],
    DUL + "DesignedArtifact": [DUL + "PhysicalArtifact"],
    DUL + "PhysicalArtifact": [DUL + "PhysicalObject"],
    SOMA + "Floor": [SOMA + "RoomSurface"],
    SOMA + "RoomSurface": [SOMA + "Surface"],
    SOMA + "Surface": [DUL + "PhysicalPlace"],
    DUL + "PhysicalPlace": [DUL + "PhysicalObject"],
    SOMA + "Hand": [SOMA + "PhysicalEffector"],
    SOMA + "PhysicalEffector": [SOMA + "FunctionalPart"],
    SOMA + "FunctionalPart": [DUL + "PhysicalBody"],
    DUL + "Substance": [DUL + "PhysicalBody"],
    DUL + "PhysicalBody": [DUL + "PhysicalObject"],
    DUL + "PhysicalAgent": [DUL + "Agent", DUL + "PhysicalObject"],
    DUL + "Agent": [DUL + "Object"],
    DUL + "PhysicalObject": [DUL + "Object"],
    SOMA + "Localization": [SOMA + "Extrinsic"],
    SOMA + "Extrinsic": [SOMA + "PhysicalQuality"],
    SOMA + "PhysicalQuality": [DUL + "Quality"],
    DUL + "TimeInterval": [DUL + "Region"],
}


def export_neem(
    data: Path,
    out: Path,
    *,
    scenario: str | None = None,
    episodes: list[str] | None = None,
    force: bool = False,
    progress: Progress | None = None,
) -> ExportSummary:
    """One NEEM folder per episode under ``out`` (triples.json, tf.json, meta.json)."""
    selected = select_episodes(data, scenario, episodes or ())
    summary = ExportSummary(out)
    with atomic_output(out, reads=data, folder=True, force=force) as root:
        for episode in selected:
            folder = root / neem_name(episode)
            folder.mkdir()
            triples = narrative(episode)
            write_triples(folder / "triples.json", triples)
            with (folder / "tf.json").open("w", encoding="utf-8") as stream:
                poses = write_tf(stream, episode)
            write_json(folder / "meta.json", metadata(episode, len(triples), poses))
            summary.rows += len(triples)
            summary.count(episode)
            summary.succeeded += episode.meta.success
            summary.failed += not episode.meta.success
            if progress is not None:
                progress(episode)
        summary.bytes_written = sum(f.stat().st_size for f in root.rglob("*") if f.is_file())
    return summary


def neem_name(episode: Episode) -> str:
    return episode.name


class Narrative:
    """The triples of one episode, with a fresh IRI per individual made here."""

    def __init__(self, episode: Episode) -> None:
        self.base = episode.iri
        self.triples: list[dict[str, Any]] = []
        self.made: dict[str, int] = {}

    def add(
        self, s: str, p: str, o: object, since: float | None = None, until: float | None = None
    ) -> None:
        triple: dict[str, Any] = {"s": s, "p": p, "o": o}
        if since is not None and until is not None:
            triple |= {"since": since, "until": until}
        self.triples.append(triple)

    def new(self, cls: str, *more: str) -> str:
        """A new individual of ``cls`` (named after it and a counter)."""
        local = cls.rsplit("#", 1)[-1]
        self.made[local] = self.made.get(local, 0) + 1
        iri = f"{self.base}_{local}_{self.made[local]}"
        for c in (cls, *more):
            self.add(iri, RDF_TYPE, c)
        return iri

    def interval(self, event: str, start: float, end: float) -> None:
        interval = self.new(DUL + "TimeInterval")
        self.add(event, DUL + "hasTimeInterval", interval)
        self.add(interval, SOMA + "hasIntervalBegin", start)
        self.add(interval, SOMA + "hasIntervalEnd", end)

    def role(self, event: str, participant: str, cls: str, task: str | None = None) -> None:
        self.add(event, DUL + "hasParticipant", participant)
        role = self.new(cls)
        self.add(role, DUL + "classifies", participant)
        self.add(participant, DUL + "hasRole", role)
        if task is not None:
            self.add(task, DUL + "isTaskOf", role)


def individual(episode: Episode, name: str) -> str:
    """The IRI the event graph gives a model or particle group (vrdemo's vocabulary)."""
    return f"{episode.iri}_{name}"


def narrative(episode: Episode) -> list[dict[str, Any]]:
    """The SOMA/DUL triples of the episode's events (see the module's docstring)."""
    n = Narrative(episode)
    end = episode.meta.sim_seconds
    models = episode.meta.models
    groups = episode.meta.particle_groups
    neem = n.base  # the episode itself: the event graph's knowrob:RobotExperiment
    n.add(neem, RDF_TYPE, SOMA + "Episode")
    # The agent is the hand, as the event graph has it (knowrob:performedBy): the body
    # through which the demonstrator (meta.json's, in meta.json of the NEEM) acts.
    hands = [name for name, curie in models.items() if curie == "knowrob:Hand"]
    agent = individual(episode, hands[0] if hands else "hand")
    n.add(agent, RDF_TYPE, DUL + "PhysicalAgent")
    n.add(neem, DUL + "includesAgent", agent)
    for name, curie in sorted(models.items()):
        thing = individual(episode, name)
        n.add(thing, RDF_TYPE, OBJECT_CLASSES.get(curie, DUL + "PhysicalObject"))
        n.add(thing, RDF_TYPE, expand(curie))
        n.add(thing, RDFS_LABEL, name)
        n.add(neem, DUL + "includesObject", thing)
        n.add(thing, SOMA + "hasLocalization", n.new(SOMA + "Localization"))
    for name, group in sorted(groups.items()):
        stuff = individual(episode, name)
        n.add(stuff, RDF_TYPE, PARTICLE_CLASS)
        n.add(stuff, RDF_TYPE, expand(group.cls))
        n.add(stuff, RDFS_LABEL, name)
        n.add(neem, DUL + "includesObject", stuff)
        n.add(stuff, SOMA + "hasLocalization", n.new(SOMA + "Localization"))
    top = n.new(SOMA + "PhysicalAction")
    n.add(neem, DUL + "includesAction", top)
    task = n.new(SOMA + "PhysicalTask")
    n.add(task, RDFS_LABEL, episode.meta.instruction)
    n.add(top, DUL + "executesTask", task)
    n.interval(top, 0.0, end)
    n.role(top, agent, SOMA + "AgentRole", task)
    events = events_of(episode_events(episode))
    grasps = [e for e in events if e.kind == GRASP]
    for event in events:
        things = [individual(episode, o) for o in event.objects]
        if event.kind == GRASP:
            action, task = n.new(SOMA + "PhysicalAction"), n.new(SOMA + "Holding")
            n.add(top, DUL + "hasConstituent", action)
            n.add(action, DUL + "executesTask", task)
            n.interval(action, event.start, event.end)
            n.role(action, agent, SOMA + "AgentRole", task)
            n.role(action, things[0], SOMA + "Patient", task)
        elif event.kind == TRANSLATION:
            source, stuff = event.objects[0], things[-1]
            container = is_container(episode, source)
            action = n.new(SOMA + "PhysicalAction")
            task = n.new(SOMA + ("Pouring" if container else "Dropping"))
            n.add(top, DUL + "hasConstituent", action)
            n.add(action, DUL + "executesTask", task)
            n.interval(action, event.start, event.end)
            n.role(action, stuff, SOMA + "Patient", task)
            n.role(action, things[0], SOMA + ("Container" if container else "Instrument"), task)
            held = any(g.objects[0] == source and g.start <= event.start < g.end for g in grasps)
            if held:
                n.role(action, agent, SOMA + "AgentRole", task)
        else:
            supporting = event.kind.startswith("Support")
            state = n.new(SOMA + "State")
            kind = n.new(SOMA + ("SupportState" if supporting else "ContactState"))
            n.add(state, DUL + "isClassifiedBy", kind)
            n.add(kind, DUL + "classifies", state)
            n.add(neem, DUL + "includesEvent", state)
            n.interval(state, event.start, event.end)
            if supporting and len(things) == 2:
                n.role(state, things[0], SOMA + "SupportedObject")
                n.role(state, things[1], SOMA + "Supporter")
                n.add(things[0], SOMA + "isSupportedBy", things[1], event.start, event.end)
            else:
                for thing in things:
                    n.role(state, thing, SOMA + "Patient")
    used = {t["o"] for t in n.triples if t["p"] == RDF_TYPE}
    for cls in sorted(closure(used)):
        for parent in SUPERCLASSES.get(cls, []):
            n.add(cls, RDFS_SUBCLASS, parent)
    return n.triples


def closure(classes: set[Any]) -> set[str]:
    found: set[str] = set()
    todo = [c for c in classes if isinstance(c, str) and c in SUPERCLASSES]
    while todo:
        cls = todo.pop()
        if cls not in found:
            found.add(cls)
            todo += [p for p in SUPERCLASSES.get(cls, []) if p in SUPERCLASSES]
    return found


def expand(curie: str) -> str:
    prefixes = {"knowrob": KNOWROB, "knowrob_sim": "http://knowrob.org/kb/knowrob_sim.owl#"}
    prefix, _, local = curie.partition(":")
    return prefixes.get(prefix, prefix + ":") + local


def write_triples(path: Path, triples: list[dict[str, Any]]) -> None:
    """One JSON array, a triple a line, and nothing after the closing bracket: KnowRob's
    load_json_rdf/1 reads JSON documents until the stream's end, so whitespace after the
    last one makes it read an empty document and fail (checked with SWI-Prolog's
    json_read_dict/2, which it uses)."""
    with path.open("w", encoding="utf-8") as stream:
        stream.write("[\n")
        for k, triple in enumerate(triples):
            stream.write(json.dumps(triple) + (",\n" if k < len(triples) - 1 else "\n"))
        stream.write("]")


def stamp(seconds: float) -> dict[str, str]:
    """A Mongo extended-JSON date: simulated seconds from the Unix epoch (the recording has no
    wall clock; the narrative's times are the same seconds)."""
    moment = EPOCH + timedelta(seconds=round(seconds, 3))
    return {"$date": moment.strftime("%Y-%m-%dT%H:%M:%S.") + f"{moment.microsecond // 1000:03d}Z"}


def tf_document(seq: int, t: float, frame: str, pose: np.ndarray) -> dict[str, Any]:
    x, y, z, qx, qy, qz, qw = (float(v) for v in pose)
    return {
        "header": {"seq": seq, "stamp": stamp(t), "frame_id": WORLD_FRAME},
        "child_frame_id": frame,
        "transform": {
            "translation": {"x": x, "y": y, "z": z},
            "rotation": {"x": qx, "y": qy, "z": qz, "w": qw},
        },
    }


def frame_name(episode: Episode, model: str, link: str) -> str:
    """A tf frame is the local name of its object's IRI (KnowRob's is_at looks frames up by
    it); a link other than the base adds its name."""
    name = individual(episode, model).rsplit("#", 1)[-1]
    return name if link == "base" else f"{name}_{link}"


def write_tf(stream: TextIO, episode: Episode) -> int:
    """Every logged pose of every model link (frames.parquet) and the centroid of every
    particle group at each particle step (particles.parquet), in time order; the count."""
    table = read_episode_table(
        episode, FRAMES_FILE, ["step", "t", "model", "link", "x", "y", "z", "qx", "qy", "qz", "qw"]
    )
    documents: list[tuple[float, str, np.ndarray]] = []
    model = np.array(table.column("model").to_pylist(), dtype=object)
    link = np.array(table.column("link").to_pylist(), dtype=object)
    times = table.column("t").to_numpy()
    poses = np.column_stack(
        [table.column(c).to_numpy() for c in ("x", "y", "z", "qx", "qy", "qz", "qw")]
    )
    for k in range(len(times)):
        documents.append((float(times[k]), frame_name(episode, model[k], link[k]), poses[k]))
    particles = read_episode_table(episode, PARTICLES_FILE, ["t", "group", "x", "y", "z"])
    if particles.num_rows:
        groups = np.array(particles.column("group").to_pylist(), dtype=object)
        pt = particles.column("t").to_numpy()
        xyz = np.column_stack([particles.column(c).to_numpy() for c in "xyz"])
        for group in sorted(set(groups)):
            rows = groups == group
            steps, which = np.unique(pt[rows], return_inverse=True)
            counts = np.bincount(which)
            centres = np.column_stack(
                [np.bincount(which, weights=xyz[rows, c]) / counts for c in range(3)]
            )
            frame = frame_name(episode, group, "base")
            for t, centre in zip(steps, centres, strict=True):
                documents.append((float(t), frame, np.array([*centre, 0.0, 0.0, 0.0, 1.0])))
    documents.sort(key=lambda d: (d[0], d[1]))
    for seq, (t, frame, pose) in enumerate(documents):
        stream.write(json.dumps(tf_document(seq, t, frame, pose)) + "\n")
    return len(documents)


def metadata(episode: Episode, triples: int, poses: int) -> dict[str, Any]:
    """The NEEM handbook's metadata (its figure "The meta data structure"): what openEASE
    shows and searches by; ``created_at`` is left out (the recording keeps no wall clock,
    and an export is the same, byte for byte, each time)."""
    meta = episode.meta
    instruction = meta.instruction
    demonstrator = meta.demonstrator.model_dump(mode="json", exclude_none=True)
    kind = meta.demonstrator.kind
    return {
        "created_by": f"vrdemo {__version__}",
        "model_version": "SOMA 1.x (ease-crc/soma)",
        "name": f"vrdemo {episode.scenario} {episode.id}: {instruction}",
        "description": (
            f"{instruction!r} demonstrated in vrdemo's {episode.scenario} world (a simulated "
            f"two-finger hand in PyBullet), seed {meta.seed}; "
            f"{'succeeded' if meta.success else 'failed'} by the outcome "
            "measured on its final physics state."
        ),
        "keywords": sorted(
            {
                episode.scenario,
                "simulation",
                "vrdemo",
                *(w for w in instruction.split() if len(w) > 2),
            }
        ),
        "activity": {"name": instruction, "url": SOMA + "PhysicalTask"},
        "environment": "Kitchen (simulated table top)",
        "agent": {"human": "Human", "scripted": "Scripted demonstrator"}.get(str(kind), "Unknown"),
        "url": None,
        "image": None,
        "vrdemo": {
            "source_iri": episode.iri,
            "seed": meta.seed,
            "success": meta.success,
            "demonstrator": demonstrator,
            "outcome": meta.outcome,
            "triples": triples,
            "tf_documents": poses,
            "time": "seconds of simulation time from the episode's start",
        },
    }


def write_json(path: Path, value: Any) -> None:
    path.write_text(json.dumps(value, indent=2, sort_keys=True) + "\n", encoding="utf-8")


def check_neem(folder: Path) -> list[str]:
    """KnowRob's NEEM validation rules (knowrob/knowrob, src/utility/neem_validation.pl) over a
    NEEM folder written here, in Python; one line per problem, none for a valid NEEM:

    - every action (an individual whose type is dul:Action or below) has a time interval,
      with a begin and an end (get_actions_without_timeinterval);
    - every action executes a task whose type is dul:Task or below (get_actions_without_tasks);
    - every action has participants (get_actions_without_participants);
    - every participant of every event (dul:Event or below: actions and states) is
      classified by a role (get_actions_with_participants_without_role);
    - every physical object (dul:PhysicalObject or below) has a localization
      (get_objects_without_location) and a pose in tf.json (its frame is its IRI's local name).

    The class hierarchy is the rdfs:subClassOf triples the NEEM carries (SUPERCLASSES)."""
    triples = json.loads((folder / "triples.json").read_text(encoding="utf-8"))
    by_subject: dict[str, dict[str, list[Any]]] = {}
    classified: set[str] = set()
    parents: dict[str, set[str]] = {}
    for t in triples:
        by_subject.setdefault(t["s"], {}).setdefault(t["p"], []).append(t["o"])
        if t["p"] == DUL + "classifies":
            classified.add(t["o"])
        if t["p"] == RDFS_SUBCLASS:
            parents.setdefault(t["s"], set()).add(t["o"])

    def ancestors(cls: str) -> set[str]:
        seen, todo = {cls}, [cls]
        while todo:
            for parent in parents.get(todo.pop(), ()):
                if parent not in seen:
                    seen.add(parent)
                    todo.append(parent)
        return seen

    def is_a(subject: str, cls: str) -> bool:
        types = by_subject.get(subject, {}).get(RDF_TYPE, [])
        return any(cls in ancestors(t) for t in types)

    def values(subject: str, prop: str) -> list[Any]:
        return by_subject.get(subject, {}).get(prop, [])

    frames = set()
    with (folder / "tf.json").open(encoding="utf-8") as stream:
        for line in stream:
            frames.add(json.loads(line)["child_frame_id"])
    problems = []
    for subject in sorted(by_subject):
        if is_a(subject, DUL + "Action"):
            intervals = values(subject, DUL + "hasTimeInterval")
            if not any(
                values(i, SOMA + "hasIntervalBegin") and values(i, SOMA + "hasIntervalEnd")
                for i in intervals
            ):
                problems.append(f"action {subject} has no time interval")
            if not any(is_a(task, DUL + "Task") for task in values(subject, DUL + "executesTask")):
                problems.append(f"action {subject} executes no task")
            if not values(subject, DUL + "hasParticipant"):
                problems.append(f"action {subject} has no participants")
        if is_a(subject, DUL + "Event"):
            for participant in values(subject, DUL + "hasParticipant"):
                if participant not in classified:
                    problems.append(f"event {subject}: participant {participant} has no role")
        if is_a(subject, DUL + "PhysicalObject"):
            if not values(subject, SOMA + "hasLocalization"):
                problems.append(f"object {subject} has no localization")
            if subject.rsplit("#", 1)[-1] not in frames:
                problems.append(f"object {subject} has no pose in tf.json")
    return problems
