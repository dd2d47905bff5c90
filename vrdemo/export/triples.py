"""The event graphs of a dataset (and the shipped ontology) as one N-Triples or Turtle file.

The format follows OUT's suffix: ``.nt`` (N-Triples: one triple a line, sorted within each
source file) or ``.ttl`` (Turtle: each source's statements as rdflib writes them, a prefix
declared once, before its first use). Sources are read and written one at a time. The
ontology comes first, so that a triple store loading the file has the classes
(``rdfs:subClassOf``) that rules such as "any knowrob:Container" need.
"""

from __future__ import annotations

from pathlib import Path
from typing import TextIO

from vrdemo.dataset.layout import EVENTS_FILE
from vrdemo.dataset.stamps import check_episode_file
from vrdemo.export.atomic import atomic_output
from vrdemo.export.graphs import read_graph
from vrdemo.export.source import ExportError, select_episodes
from vrdemo.export.summary import ExportSummary, Progress
from vrdemo.ontology import ONTOLOGY_PATH

SUFFIXES = {".nt": "nt", ".ttl": "turtle"}


def export_triples(
    data: Path,
    out: Path,
    *,
    scenario: str | None = None,
    episodes: list[str] | None = None,
    ontology: bool = True,
    force: bool = False,
    progress: Progress | None = None,
) -> ExportSummary:
    rdf_format = SUFFIXES.get(out.suffix)
    if rdf_format is None:
        raise ExportError(f"{out}: the triples file must end in .nt (N-Triples) or .ttl (Turtle)")
    selected = select_episodes(data, scenario, episodes or ())
    summary = ExportSummary(out)
    output = atomic_output(out, reads=data, folder=False, force=force)
    with output as temp, temp.open("w") as stream:
        writer = TurtleWriter(stream) if rdf_format == "turtle" else NTriplesWriter(stream)
        if ontology:
            summary.rows += writer.add(ONTOLOGY_PATH)
        for episode in selected:
            summary.rows += writer.add(check_episode_file(episode, EVENTS_FILE), episode.iri)
            summary.count(episode)
            if progress is not None:
                progress(episode)
        stream.flush()
        summary.bytes_written = stream.tell()
    return summary


class NTriplesWriter:
    def __init__(self, stream: TextIO) -> None:
        self.stream = stream

    def add(self, path: Path, experiment: str | None = None) -> int:
        graph = read_graph(path, experiment)
        lines = sorted(line for line in graph.serialize(format="nt").splitlines() if line)
        self.stream.write("".join(line + "\n" for line in lines))
        return len(graph)


class TurtleWriter:
    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.declared: set[str] = set()

    def add(self, path: Path, experiment: str | None = None) -> int:
        graph = read_graph(path, experiment)
        lines = graph.serialize(format="turtle").splitlines()
        body = 0
        while body < len(lines) and lines[body].startswith("@prefix"):
            body += 1
        # A prefix declared with the same IRI before is not repeated; a new one (or one bound
        # to another IRI, which Turtle allows) is declared here, before the statements.
        fresh = [line for line in lines[:body] if line not in self.declared]
        self.declared.update(fresh)
        text = "\n".join(fresh + lines[body:]).strip("\n")
        self.stream.write(f"# {path.parent.name}/{path.name}\n{text}\n\n")
        return len(graph)
