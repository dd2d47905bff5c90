"""The events of a dataset's event graphs as one Parquet table, for dataframe users.

One row per event (docs/export.md lists the columns), episodes in order, each episode's
events by start, end, type and IRI. ``objects`` are the raw-data names (``vrdemo:modelName``)
of the models and particle groups the event involves, in the order of ROLE_ORDER (then by
name), each once: a grasp is [object, hand], a support [supported, supporting], a particle
translation [container or tool, particle group], a touch the two objects in name order.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
from rdflib import RDF, Graph, Literal, URIRef

from vrdemo.dataset import DatasetError, Episode
from vrdemo.dataset import vocabulary as vocab
from vrdemo.dataset.layout import EVENTS_FILE
from vrdemo.dataset.stamps import check_episode_file
from vrdemo.export.atomic import atomic_output
from vrdemo.export.graphs import read_graph
from vrdemo.export.source import ExportError, select_episodes
from vrdemo.export.summary import ExportSummary, Progress

SUB_ACTION = URIRef(vocab.expand(vocab.SUB_ACTION))
START = URIRef(vocab.expand(vocab.START_TIME))
END = URIRef(vocab.expand(vocab.END_TIME))
MODEL_NAME = URIRef(vocab.expand(vocab.MODEL_NAME))
PARTICLE_COUNT = URIRef(vocab.expand(vocab.PARTICLE_COUNT))
ROLE_ORDER = [URIRef(vocab.expand(role)) for role in vocab.ROLES]
ROWS_PER_GROUP = 65_536

SCHEMA = pa.schema(
    [
        ("episode", pa.string()),
        ("scenario", pa.string()),
        ("episode_id", pa.string()),
        ("event", pa.string()),
        ("type", pa.string()),
        ("type_name", pa.string()),
        ("start", pa.float64()),
        ("end", pa.float64()),
        ("objects", pa.list_(pa.string())),
        ("particle_count", pa.int64()),
    ]
)


def export_events(
    data: Path,
    out: Path,
    *,
    scenario: str | None = None,
    episodes: list[str] | None = None,
    force: bool = False,
    progress: Progress | None = None,
) -> ExportSummary:
    if out.suffix != ".parquet":
        raise ExportError(f"{out}: the events table must end in .parquet")
    selected = select_episodes(data, scenario, episodes or ())
    summary = ExportSummary(out)
    with atomic_output(out, reads=data, folder=False, force=force) as temp:
        writer = pq.ParquetWriter(temp, SCHEMA, compression="zstd")
        try:
            rows: list[dict[str, Any]] = []
            for episode in selected:
                rows += episode_events(episode)
                summary.count(episode)
                if len(rows) >= ROWS_PER_GROUP:
                    writer.write_table(pa.Table.from_pylist(rows, schema=SCHEMA))
                    summary.rows += len(rows)
                    rows = []
                if progress is not None:
                    progress(episode)
            writer.write_table(pa.Table.from_pylist(rows, schema=SCHEMA))
            summary.rows += len(rows)
        finally:
            writer.close()
        summary.bytes_written = temp.stat().st_size
    return summary


def episode_events(episode: Episode) -> list[dict[str, Any]]:
    """The rows of one episode's event graph."""
    path = check_episode_file(episode, EVENTS_FILE)  # its stamp's size, before it is parsed
    graph = read_graph(path, episode.iri)
    subject = URIRef(episode.iri)
    rows = [event_row(graph, path, episode, event) for event in graph.objects(subject, SUB_ACTION)]
    return sorted(rows, key=lambda r: (r["start"], r["end"], r["type"], r["event"]))


def event_row(graph: Graph, path: Path, episode: Episode, event: Any) -> dict[str, Any]:
    types = sorted(str(t) for t in graph.objects(event, RDF.type))
    if not types:
        raise DatasetError(path, f"event {event} has no rdf:type")
    start, end = graph.value(event, START), graph.value(event, END)
    if not isinstance(start, Literal) or not isinstance(end, Literal):
        raise DatasetError(path, f"event {event}: startTime or endTime missing")
    count = graph.value(event, PARTICLE_COUNT)
    return {
        "episode": episode.iri,
        "scenario": episode.scenario,
        "episode_id": episode.id,
        "event": str(event),
        "type": types[0],
        "type_name": local_name(types[0]),
        "start": float(start.toPython()),
        "end": float(end.toPython()),
        "objects": objects_of(graph, event),
        "particle_count": int(count.toPython()) if isinstance(count, Literal) else None,
    }


def objects_of(graph: Graph, event: Any) -> list[str]:
    ranked: list[tuple[int, str, str]] = []
    for prop, value in graph.predicate_objects(event):
        if prop == RDF.type or not isinstance(value, URIRef):
            continue
        name = graph.value(value, MODEL_NAME)
        if name is None:
            continue
        rank = ROLE_ORDER.index(URIRef(str(prop))) if prop in ROLE_ORDER else len(ROLE_ORDER)
        ranked.append((rank, str(prop), str(name)))
    names: dict[str, None] = {}
    for _, _, text in sorted(ranked):
        names.setdefault(text, None)
    return list(names)


def local_name(iri: str) -> str:
    return iri.rsplit("#", 1)[-1].rsplit("/", 1)[-1]
