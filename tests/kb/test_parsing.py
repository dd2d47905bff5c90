"""pyoxigraph reads every file as rdflib does: the same triples, in the same order.

rdflib was the parser until pyoxigraph took over (it is six to forty times faster); it stays
the reference here, and where users meet RDF (writing, an rdflib Graph handed back).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest
from rdflib import Graph
from rdflib.plugins.stores.memory import Memory
from rdflib_keys import node_key

from vrdemo.dataset import DatasetError
from vrdemo.kb.encoding import Key
from vrdemo.kb.sources import discover, double_quoted_entities, parse_file

ROOT = Path(__file__).resolve().parents[2]
SOURCES = [
    ROOT / "tests" / "fixtures" / "knowrob",
    ROOT / "data" / "sample",
    ROOT / "vrdemo" / "ontology",
]
RDFLIB_FORMATS = {".ttl": "turtle", ".nt": "nt", ".owl": "xml"}


class Recorder(Memory):
    """The triples rdflib's parser adds, in document order."""

    def __init__(self) -> None:
        super().__init__()
        self.added: list = []

    def add(self, triple, context, quoted=False) -> None:  # type: ignore[no-untyped-def]
        self.added.append(triple)


def rdflib_triples(path: Path) -> list[tuple[Key, Key, Key]]:
    recorder = Recorder()
    Graph(store=recorder).parse(str(path), format=RDFLIB_FORMATS[path.suffix])
    names: dict = {}
    tag = hashlib.sha1(str(path).encode()).hexdigest()[:8]
    return [tuple(node_key(n, names, tag) for n in t) for t in dict.fromkeys(recorder.added)]


FILES = [f for source in SOURCES for f in discover(source)]


@pytest.mark.parametrize("path", FILES, ids=lambda f: str(f.relative_to(ROOT)))
def test_the_same_triples_in_the_same_order_as_rdflib(path: Path) -> None:
    parsed = parse_file(path)
    ours = [tuple(parsed.keys[i] for i in row) for row in parsed.triples.tolist()]
    assert ours == rdflib_triples(path)


def test_every_source_is_covered() -> None:
    assert len(FILES) >= 25 and {f.suffix for f in FILES} == {".owl", ".ttl"}


def test_single_quoted_entities_are_read() -> None:
    dtd = (
        b"<?xml version='1.0'?>\n<!DOCTYPE rdf:RDF [\n  <!ENTITY a 'http://x/#'>\n]>\n<r a='&a;'/>"
    )
    assert b'<!ENTITY a "http://x/#">' in double_quoted_entities(dtd)
    assert b"<r a='&a;'/>" in double_quoted_entities(dtd)  # the document itself untouched


@pytest.mark.parametrize(
    ("suffix", "text", "message"),
    [
        (".ttl", "<a> <b> .", "not valid Turtle"),
        (".nt", "<a> <b> <c>", "not valid N-Triples"),
        (".owl", "<rdf:RDF", "not valid RDF/XML"),
        (".ttl", "", "empty file"),
    ],
)
def test_a_bad_file_is_named(tmp_path: Path, suffix: str, text: str, message: str) -> None:
    path = tmp_path / f"bad{suffix}"
    path.write_text(text)
    with pytest.raises(DatasetError, match=message) as caught:
        parse_file(path)
    assert str(path) in str(caught.value)


def test_a_triple_stated_twice_is_kept_once_where_it_came_first(tmp_path: Path) -> None:
    path = tmp_path / "twice.ttl"
    path.write_text(
        "@prefix : <http://x.org/#> .\n"
        ":a :p :b . :c :p [ :q 1 ] . :a :p :b . :d :p 2 . :c :p 2 . :d :p 2 .\n"
    )
    parsed = parse_file(path)
    ours = [tuple(parsed.keys[i] for i in row) for row in parsed.triples.tolist()]
    assert ours == rdflib_triples(path)
    assert len(ours) == 5 and len(set(ours)) == 5
