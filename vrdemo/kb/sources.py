"""Which files a path holds, and parsing one file into encoded triples with pyoxigraph.

A directory is walked in name order. Hidden entries (``.vrdemo-cache``, ``.git``) are skipped.
A dataset's scenario folders hold episodes, found by the layout's one rule
(vrdemo.dataset.Layout: the recorder's temporary folders are not episodes, another entry is
an error), and of an episode only its event graph is read; an episode folder without one is an
error. Everywhere else every ``.ttl`` (Turtle), ``.nt`` (N-Triples) and ``.owl`` (RDF/XML,
DTD entities included) file is read.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections.abc import Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Final

import numpy as np
import pyoxigraph as ox

from vrdemo.dataset import DatasetError, Layout
from vrdemo.dataset.layout import EVENTS_FILE, scenario_of
from vrdemo.kb.encoding import KIND_IRI, Key, lexical_key

RDF_FORMATS: Final = {
    ".ttl": ox.RdfFormat.TURTLE,
    ".nt": ox.RdfFormat.N_TRIPLES,
    ".owl": ox.RdfFormat.RDF_XML,
}

# Below this many files a process pool costs more (start-up, pickling) than it saves.
_PARALLEL_MIN_FILES: Final = 32


def discover(root: Path) -> list[Path]:
    """The RDF files under ``root`` (a file or a directory), in load order."""
    if not root.exists():
        raise DatasetError(root, "no such file or directory")
    if root.is_file():
        if root.suffix not in RDF_FORMATS:
            raise DatasetError(root, f"not an RDF file (expected {', '.join(RDF_FORMATS)})")
        return [root]
    return list(_walk(root))


def _walk(directory: Path) -> Iterator[Path]:
    for entry in _sorted_entries(directory):
        if entry.name.startswith("."):
            continue
        path = Path(entry.path)
        if entry.is_dir():
            scenario = scenario_of(path, is_dir=True)
            if scenario is not None:
                episodes = Layout(directory).scenario_episodes(scenario, (EVENTS_FILE,))
                yield from (Path(e.location, EVENTS_FILE) for e in episodes)
            else:
                yield from _walk(path)
        elif path.suffix in RDF_FORMATS and entry.is_file():
            yield path


def _sorted_entries(directory: Path) -> list[os.DirEntry[str]]:
    try:
        with os.scandir(directory) as entries:
            return sorted(entries, key=lambda entry: entry.name)
    except OSError as error:
        raise DatasetError(directory, f"cannot list: {error.strerror or error}") from None


@dataclass(frozen=True)
class ParsedFile:
    """One file's triples: ``triples[i] = (s, p, o)`` as indexes into ``keys``."""

    keys: list[Key]
    triples: np.ndarray


def parse_file(path: Path) -> ParsedFile:
    """Parse one RDF file with pyoxigraph; any failure is a :class:`DatasetError` naming the
    file. Triples are kept in document order, each once."""
    rdf_format = RDF_FORMATS.get(path.suffix)
    if rdf_format is None:
        raise DatasetError(path, f"not an RDF file (expected {', '.join(RDF_FORMATS)})")
    try:
        data = path.read_bytes()
    except OSError as error:
        raise DatasetError(path, f"cannot read: {error.strerror or error}") from None
    if not data:
        raise DatasetError(path, "empty file")
    if rdf_format is ox.RdfFormat.RDF_XML:
        data = double_quoted_entities(data)
    blank_tag = hashlib.sha1(str(path).encode()).hexdigest()[:8]
    try:
        triples = ox.parse(data, rdf_format, base_iri=path.resolve().as_uri())
        return _encode_triples(triples, blank_tag)
    except SyntaxError as error:  # pyoxigraph's parse errors, with the line and column
        message = f"not valid {_FORMAT_NAMES[rdf_format]}: {_one_line(error)}"
        raise DatasetError(path, message) from None


_FORMAT_NAMES: Final = {
    ox.RdfFormat.TURTLE: "Turtle",
    ox.RdfFormat.N_TRIPLES: "N-Triples",
    ox.RdfFormat.RDF_XML: "RDF/XML",
}

_SINGLE_QUOTED_ENTITY: Final = re.compile(rb"(<!ENTITY\s+[^\s'\"<>]+\s+)'([^'\"<>]*)'(\s*>)")


def double_quoted_entities(data: bytes) -> bytes:
    """The document with the entity declarations of its DTD written in double quotes:
    XML allows ``<!ENTITY rdf 'http://…'>`` (KnowRob's exp1.owl has it), pyoxigraph's parser
    takes only ``"…"``. Only the internal subset before the root element is touched."""
    end = data.find(b"]>")
    if end < 0 or data.find(b"<!ENTITY", 0, end) < 0:
        return data
    head = _SINGLE_QUOTED_ENTITY.sub(rb'\1"\2"\3', data[:end])
    return head + data[end:]


def _one_line(error: Exception) -> str:
    text = " ".join(str(error).split())
    return (text[:300] + " …") if len(text) > 300 else (text or type(error).__name__)


def _encode_triples(quads: Iterable[ox.Quad], blank_tag: str) -> ParsedFile:
    """Each distinct term once in ``keys`` (in order of first appearance), each distinct
    triple once (at its first appearance), as ids. (The parser gives quads; a file's graph
    name is the default graph.) Ids and rows are assigned in C (``setdefault`` in one list
    comprehension, ``dict.fromkeys``), only each distinct term is looked at in Python."""
    local: dict[ox.NamedNode | ox.BlankNode | ox.Literal | ox.Triple, int] = {}
    flat = [
        local.setdefault(n, len(local)) for q in quads for n in (q.subject, q.predicate, q.object)
    ]
    keys: list[Key] = []
    blanks = 0
    for node in local:  # in order of first appearance
        if isinstance(node, ox.NamedNode):
            keys.append((KIND_IRI, node.value))
        elif isinstance(node, ox.Literal):
            keys.append(lexical_key(node.value, node.datatype.value))
        else:  # a blank node: named by its first appearance in the file
            keys.append((KIND_IRI, f"_:{blank_tag}_{blanks}"))
            blanks += 1
    rows = dict.fromkeys(zip(flat[0::3], flat[1::3], flat[2::3], strict=True))
    if 3 * len(rows) < len(flat):  # a triple stated twice: keep its first statement
        flat = [term_id for row in rows for term_id in row]
    return ParsedFile(keys, np.array(flat, dtype=np.int32).reshape(-1, 3))


def parse_files(paths: Sequence[Path], jobs: int | None = None) -> list[ParsedFile]:
    """Parse many files, in a process pool of ``jobs`` workers (default: the CPU count) when
    there are enough of them to pay for it. Results are in the order of ``paths``."""
    workers = min(jobs or os.cpu_count() or 1, len(paths))
    if workers <= 1 or len(paths) < _PARALLEL_MIN_FILES:
        return [parse_file(path) for path in paths]
    chunk = max(1, len(paths) // (workers * 8))
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(parse_file, paths, chunksize=chunk))
