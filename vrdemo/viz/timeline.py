"""The event timeline of one episode (the paper's Fig. 3): one row per event class and the
objects it involves, a bar from each event's start to its end.

The events come from the episode's event graph through a rule query, so the figure shows what
a rule sees. A goal that binds ``Start`` and ``End`` has that interval shaded.
"""

from __future__ import annotations

from dataclasses import dataclass

from vrdemo.kb import KnowledgeBase
from vrdemo.logic import IRI
from vrdemo.viz.figures import Plot, new_figure
from vrdemo.viz.selection import Selected, constant

#: The objects of an event, in the order they are named on its row.
OBJECT_PROPERTIES = (
    "knowrob:objectActedOn",
    "knowrob:particleType",
    "knowrob_sim:isSupported",
    "knowrob_sim:isSupporting",
    "knowrob_sim:inContact",
)
EVENTS_GOAL = """
    rdf_has(Ep, knowrob:subAction, Ev), rdf_has(Ev, rdf:type, Type),
    rdf_has(Ev, knowrob:startTime, Start), rdf_has(Ev, knowrob:endTime, End),
    findall(Name, (member(P, [{properties}]), rdf_has(Ev, P, O),
                     rdf_has(O, vrdemo:modelName, Name)), Objects)
""".format(properties=", ".join(OBJECT_PROPERTIES))


@dataclass(frozen=True)
class Event:
    kind: str  # the class's local name, e.g. GraspingSomething
    objects: tuple[str, ...]
    start: float
    end: float

    @property
    def row(self) -> str:
        return f"{self.kind}: {' – '.join(self.objects)}" if self.objects else self.kind


def episode_events(kb: KnowledgeBase, episode_iri: str) -> list[Event]:
    """The episode's events, in the order of the event graph."""
    goal = f"Ep = {constant(IRI(episode_iri))}, {EVENTS_GOAL}"
    events = []
    for answer in kb.ask(goal):
        names: list[str] = []
        for name in map(str, answer["Objects"]):
            if name not in names:
                names.append(name)
        kind = local_name(str(answer["Type"]))
        objects = tuple(sorted(names)) if kind == "TouchingSituation" else tuple(names)
        events.append(Event(kind, objects, float(answer["Start"]), float(answer["End"])))
    return events


def local_name(iri: str) -> str:
    return iri.rsplit("#", 1)[-1].rsplit("/", 1)[-1].rsplit(":", 1)[-1]


def plot_timeline(kb: KnowledgeBase, selected: Selected) -> Plot:
    episode = selected.episode
    events = episode_events(kb, episode.iri)
    rows: dict[str, list[Event]] = {}
    for event in sorted(events, key=lambda e: (e.kind, e.start)):
        rows.setdefault(event.row, []).append(event)
    kinds = sorted({e.kind for e in events})
    colours = {k: f"C{i % 10}" for i, k in enumerate(kinds)}
    figure = new_figure(10, 1.2 + 0.28 * max(1, len(rows)))
    axes = figure.add_subplot()
    labelled: set[str] = set()
    for y, bars in enumerate(rows.values()):
        kind = bars[0].kind
        axes.broken_barh(
            [(e.start, max(e.end - e.start, 1e-3)) for e in bars],
            (y - 0.35, 0.7),
            facecolors=colours[kind],
            label=None if kind in labelled else kind,
        )
        labelled.add(kind)
    if "Start" in selected.values and "End" in selected.values:
        axes.axvspan(
            selected.number("Start"),
            selected.number("End"),
            color="0.5",
            alpha=0.15,
            label="selected interval",
        )
    axes.set_yticks(range(len(rows)), list(rows), fontsize=7)
    axes.invert_yaxis()
    axes.set_xlabel("simulation time (s)")
    axes.set_ylabel("event class: objects")
    axes.set_xlim(0.0, episode.meta.sim_seconds or max((e.end for e in events), default=1))
    axes.grid(axis="x", alpha=0.3)
    axes.set_title(f"Events of {episode.scenario} episode {episode.id} ({len(events)} events)")
    if events:
        axes.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, title="event class")
    return Plot(figure, notes=[f"{len(events)} events in {len(rows)} rows"])
