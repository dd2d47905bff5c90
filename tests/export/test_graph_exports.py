"""The event graphs as one RDF file and as an events table, read back and compared with the
episodes' own event graphs."""

from __future__ import annotations

from pathlib import Path

import pyarrow.parquet as pq
import pytest
from rdflib import RDF, Graph, URIRef

from vrdemo.dataset import Dataset
from vrdemo.export import ExportError, export_events, export_triples
from vrdemo.export.events import END, MODEL_NAME, START, SUB_ACTION
from vrdemo.ontology import ONTOLOGY_PATH


def source_graph(dataset: Path, ontology: bool) -> Graph:
    graph = Graph()
    if ontology:
        graph.parse(ONTOLOGY_PATH, format="turtle")
    for episode in Dataset.open(dataset).episodes.values():
        graph.parse(episode.folder / "events.ttl", format="turtle")
    return graph


@pytest.mark.parametrize("suffix, rdf_format", [(".nt", "nt"), (".ttl", "turtle")])
def test_triples_reparse_to_the_sources(
    dataset: Path, tmp_path: Path, suffix: str, rdf_format: str
) -> None:
    out = tmp_path / f"events{suffix}"
    summary = export_triples(dataset, out)
    exported = Graph().parse(out, format=rdf_format)
    expected = source_graph(dataset, ontology=True)
    assert len(exported) == len(expected)
    assert set(exported) == set(expected)
    assert summary.episodes == len(Dataset.open(dataset).episodes)


def test_triples_without_the_ontology(dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "events.nt"
    export_triples(dataset, out, ontology=False)
    assert set(Graph().parse(out, format="nt")) == set(source_graph(dataset, ontology=False))


def test_triples_need_a_known_suffix(dataset: Path, tmp_path: Path) -> None:
    with pytest.raises(ExportError, match=r"\.nt .*\.ttl"):
        export_triples(dataset, tmp_path / "events.rdf")
    assert not list(tmp_path.iterdir())


def test_events_table_matches_the_event_graphs(dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "events.parquet"
    summary = export_events(dataset, out)
    rows = pq.read_table(out).to_pylist()
    assert summary.rows == len(rows)
    episodes = Dataset.open(dataset).episodes
    assert {r["episode"] for r in rows} <= set(episodes)
    for iri, episode in episodes.items():
        graph = Graph().parse(episode.folder / "events.ttl", format="turtle")
        events = set(graph.objects(URIRef(iri), SUB_ACTION))
        mine = [r for r in rows if r["episode"] == iri]
        assert {URIRef(r["event"]) for r in mine} == events
        assert [(r["start"], r["end"]) for r in mine] == sorted(
            (r["start"], r["end"]) for r in mine
        )
        for row in mine:
            event = URIRef(row["event"])
            assert row["scenario"] == episode.scenario and row["episode_id"] == episode.id
            assert URIRef(row["type"]) in set(graph.objects(event, RDF.type))
            assert row["type"].endswith("#" + row["type_name"])
            assert row["start"] == graph.value(event, START).toPython()
            assert row["end"] == graph.value(event, END).toPython()
            involved = {
                str(graph.value(o, MODEL_NAME))
                for _, o in graph.predicate_objects(event)
                if graph.value(o, MODEL_NAME) is not None
            }
            assert set(row["objects"]) == involved
            assert len(row["objects"]) == len(involved)


def test_events_of_one_episode(dataset: Path, tmp_path: Path) -> None:
    episode = min(Dataset.open(dataset).episodes.values(), key=lambda e: (e.scenario, e.id))
    out = tmp_path / "one.parquet"
    export_events(dataset, out, scenario=episode.scenario, episodes=[episode.id])
    assert {r["episode"] for r in pq.read_table(out).to_pylist()} == {episode.iri}
