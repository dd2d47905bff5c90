"""Reading one RDF file with rdflib; any failure is a DatasetError naming the file."""

from __future__ import annotations

from pathlib import Path

from rdflib import Graph

from vrdemo.kb.errors import DatasetError

FORMATS = {".ttl": "turtle", ".nt": "nt", ".owl": "xml"}


def read_graph(path: Path) -> Graph:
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
    return graph
