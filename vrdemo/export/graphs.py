"""Reading one RDF file with rdflib; any failure is a DatasetError naming the file, and so is
an episode's event graph that does not describe its episode."""

from __future__ import annotations

from pathlib import Path

from rdflib import RDF, Graph, URIRef

from vrdemo.dataset import DatasetError
from vrdemo.dataset.check import foreign_graph

FORMATS = {".ttl": "turtle", ".nt": "nt", ".owl": "xml"}
EXPERIMENT = URIRef("http://knowrob.org/kb/knowrob.owl#RobotExperiment")


def read_graph(path: Path, experiment: str | None = None) -> Graph:
    """The graph in ``path``; with ``experiment`` (an episode's IRI, from its meta.json), the
    graph must type it as a knowrob:RobotExperiment: an events.ttl copied from another episode
    is refused, not exported under the wrong episode."""
    graph = Graph()
    try:
        if path.stat().st_size == 0:
            raise DatasetError(path, "empty file")
        graph.parse(str(path), format=FORMATS.get(path.suffix, "turtle"))
    except DatasetError:
        raise
    except OSError as error:
        raise DatasetError(path, f"cannot read: {error.strerror or error}") from None
    except Exception as error:  # rdflib raises many kinds; each means this file is bad
        text = " ".join(str(error).split())[:300] or type(error).__name__
        raise DatasetError(path, f"not valid RDF: {text}") from None
    if experiment is not None and (URIRef(experiment), RDF.type, EXPERIMENT) not in graph:
        raise foreign_graph(path, experiment)
    return graph
