"""The episode's event graph in RDF (DESIGN.md §5, naming of the sim-record contract)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from pathlib import Path

from rdflib import RDF, XSD, Graph, Literal, URIRef

from vrdemo.record.events import Event
from vrdemo.record.namespaces import KNOWROB, PREFIXES, VRDEMO, VRLOG, expand


def episode_iri(scenario: str, episode_id: str) -> URIRef:
    return VRLOG[f"{scenario}_{episode_id}"]


def object_iri(scenario: str, episode_id: str, name: str) -> URIRef:
    return VRLOG[f"{scenario}_{episode_id}_{name}"]


def _seconds(value: float) -> Literal:
    return Literal(value, datatype=XSD.double)


def _integer(value: int) -> Literal:
    return Literal(value, datatype=XSD.integer)


def event_graph(
    scenario: str,
    episode_id: str,
    instruction: str,
    duration_s: float,
    objects: Mapping[str, str],
    group_sizes: Mapping[str, int],
    events: list[Event],
    dt: float,
) -> Graph:
    """objects: model or particle group name -> class CURIE; group_sizes: particles per group;
    events in the order to number them."""
    graph = Graph()
    for prefix, namespace in PREFIXES.items():
        graph.bind(prefix, namespace)
    episode = episode_iri(scenario, episode_id)
    graph.add((episode, RDF.type, KNOWROB["RobotExperiment"]))
    graph.add((episode, KNOWROB["startTime"], _seconds(0.0)))
    graph.add((episode, KNOWROB["endTime"], _seconds(duration_s)))
    graph.add((episode, KNOWROB["taskContext"], Literal(instruction)))
    for name, cls in sorted(objects.items()):
        individual = object_iri(scenario, episode_id, name)
        graph.add((individual, RDF.type, expand(cls)))
        graph.add((individual, VRDEMO["modelName"], Literal(name)))
        if name in group_sizes:
            graph.add((individual, VRDEMO["particleCount"], _integer(group_sizes[name])))
    numbers: Counter[str] = Counter()
    for event in events:
        local = event.cls.partition(":")[2]
        numbers[local] += 1
        node = VRLOG[f"{scenario}_{episode_id}_{local}_{numbers[local]}"]
        graph.add((episode, KNOWROB["subAction"], node))
        graph.add((node, RDF.type, expand(event.cls)))
        graph.add((node, KNOWROB["startTime"], _seconds(event.start * dt)))
        graph.add((node, KNOWROB["endTime"], _seconds(event.end * dt)))
        for prop, name in event.roles:
            graph.add((node, expand(prop), object_iri(scenario, episode_id, name)))
        for prop, value in event.counts:
            graph.add((node, expand(prop), _integer(value)))
    return graph


def write_event_graph(graph: Graph, path: Path) -> None:
    path.write_text(graph.serialize(format="turtle"), encoding="utf-8")
