"""Which files a path holds, and parsing one file into encoded triples through rdflib.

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
from collections.abc import Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Final

import numpy as np
from rdflib import BNode, Graph
from rdflib.plugins.stores.memory import Memory
from rdflib.term import Node

from vrdemo.dataset import DatasetError, Layout
from vrdemo.dataset.layout import EVENTS_FILE, scenario_of
from vrdemo.kb.encoding import Key, node_key

RDF_FORMATS: Final = {".ttl": "turtle", ".nt": "nt", ".owl": "xml"}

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
    """Parse one RDF file; any failure is a :class:`DatasetError` naming the file."""
    rdf_format = RDF_FORMATS.get(path.suffix)
    if rdf_format is None:
        raise DatasetError(path, f"not an RDF file (expected {', '.join(RDF_FORMATS)})")
    try:
        if path.stat().st_size == 0:
            raise DatasetError(path, "empty file")
        recorder = _RecordingStore()
        _Sink(store=recorder, bind_namespaces="none").parse(str(path), format=rdf_format)
    except DatasetError:
        raise
    except OSError as error:
        raise DatasetError(path, f"cannot read: {error.strerror or error}") from None
    except Exception as error:  # rdflib raises many kinds; each means this file is bad
        message = f"not valid {_FORMAT_NAMES[rdf_format]}: {_one_line(error)}"
        raise DatasetError(path, message) from None
    blank_tag = hashlib.sha1(str(path).encode()).hexdigest()[:8]
    return _encode_triples(dict.fromkeys(recorder.added), blank_tag)


_FORMAT_NAMES: Final = {"turtle": "Turtle", "nt": "N-Triples", "xml": "RDF/XML"}


def _one_line(error: Exception) -> str:
    text = " ".join(str(error).split())
    return (text[:300] + " …") if len(text) > 300 else (text or type(error).__name__)


class _RecordingStore(Memory):
    """Keeps the parser's triples in document order (an rdflib graph iterates in hash order,
    which changes with the process's hash seed), without building the graph's indexes."""

    def __init__(self) -> None:
        super().__init__()
        self.added: list[tuple[Node, Node, Node]] = []

    def add(self, triple: tuple[Node, Node, Node], context: object, quoted: bool = False) -> None:
        self.added.append(triple)


class _Sink(Graph):
    """A graph that ignores the file's prefix bindings (a tenth of rdflib's parse time for a
    small file): the store keeps full IRIs, and prefixes for display are the engine's."""

    def bind(self, *args: object, **kwargs: object) -> None:
        pass


def _encode_triples(triples: Iterable[tuple[Node, Node, Node]], blank_tag: str) -> ParsedFile:
    local: dict[object, int] = {}
    keys: list[Key] = []
    blank_names: dict[BNode, str] = {}
    flat: list[int] = []
    for triple in triples:
        for node in triple:
            term_id = local.get(node)
            if term_id is None:
                term_id = local[node] = len(keys)
                keys.append(node_key(node, blank_names, blank_tag))
            flat.append(term_id)
    triples = np.array(flat, dtype=np.int32).reshape(-1, 3)
    return ParsedFile(keys, triples)


def parse_files(paths: Sequence[Path], jobs: int | None = None) -> list[ParsedFile]:
    """Parse many files, in a process pool of ``jobs`` workers (default: the CPU count) when
    there are enough of them to pay for it. Results are in the order of ``paths``."""
    workers = min(jobs or os.cpu_count() or 1, len(paths))
    if workers <= 1 or len(paths) < _PARALLEL_MIN_FILES:
        return [parse_file(path) for path in paths]
    chunk = max(1, len(paths) // (workers * 8))
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(parse_file, paths, chunksize=chunk))
