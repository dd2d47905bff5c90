"""The episode's event graph in RDF: the vocabulary of vrdemo.dataset.vocabulary, written as
docs/events.md describes it."""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from pathlib import Path

from rdflib import RDF, XSD, Graph, Literal, URIRef

from vrdemo.dataset import vocabulary as vocab
from vrdemo.record.events import Event


def term(curie: str) -> URIRef:
    return URIRef(vocab.expand(curie))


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
    for prefix, namespace in vocab.PREFIXES.items():
        graph.bind(prefix, namespace)
    episode = URIRef(vocab.episode_iri(scenario, episode_id))
    graph.add((episode, RDF.type, term(vocab.ROBOT_EXPERIMENT)))
    graph.add((episode, term(vocab.START_TIME), _seconds(0.0)))
    graph.add((episode, term(vocab.END_TIME), _seconds(duration_s)))
    graph.add((episode, term(vocab.TASK_CONTEXT), Literal(instruction)))
    for name, cls in sorted(objects.items()):
        individual = URIRef(vocab.individual_iri(scenario, episode_id, name))
        graph.add((individual, RDF.type, term(cls)))
        graph.add((individual, term(vocab.MODEL_NAME), Literal(name)))
        if name in group_sizes:
            graph.add((individual, term(vocab.PARTICLE_COUNT), _integer(group_sizes[name])))
    numbers: Counter[str] = Counter()
    for event in events:
        local = event.cls.partition(":")[2]
        numbers[local] += 1
        node = URIRef(vocab.individual_iri(scenario, episode_id, f"{local}_{numbers[local]}"))
        graph.add((episode, term(vocab.SUB_ACTION), node))
        graph.add((node, RDF.type, term(event.cls)))
        graph.add((node, term(vocab.START_TIME), _seconds(event.start * dt)))
        graph.add((node, term(vocab.END_TIME), _seconds(event.end * dt)))
        for prop, name in event.roles:
            graph.add((node, term(prop), URIRef(vocab.individual_iri(scenario, episode_id, name))))
        for prop, value in event.counts:
            graph.add((node, term(prop), _integer(value)))
    return graph


def write_event_graph(graph: Graph, path: Path) -> None:
    path.write_text(graph.serialize(format="turtle"), encoding="utf-8")
