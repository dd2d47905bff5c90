"""The columnar triple cache kept beside a dataset: ``<dataset>/.vrdemo-cache/``.

Parsing Turtle costs far more than reading columns, so the encoded triples of every source file
are kept in three files of one *generation* plus a manifest:

- ``manifest.json``: format version, generation, the term counts per kind, and per source file
  (in load order) its path (relative to the dataset, or absolute when outside it), size,
  ``mtime_ns``, ``ctime_ns``, number of triples, and for a file outside the dataset its
  content's ``sha256`` and whether its triples hold wherever it lies (``anywhere``); the triples
  of file *k* are the rows that follow those of files ``0 … k-1``;
- ``terms-<generation>.arrow``: Arrow IPC, one string column: the IRIs, then the strings, then
  the atoms (see vrdemo.kb.encoding);
- ``arrays-<generation>.npz``: ``triples`` (int32, n × 3: s, p, o ids), ``ints`` (int64),
  ``floats`` (float64), and the store made of them (:class:`CachedStore`): ``store_<name>``
  for each array of vrdemo.kb.triples.Columns (the triples with the alias tables' added,
  de-duplicated, sorted by predicate, each predicate's rows ordered by subject and by object,
  its distinct counts), so that a cached open sorts nothing.

The manifest's ``store`` entry names the alias tables the store was made with (a fingerprint:
a release that changes them rebuilds the store, not the triples) and the IRIs they added to the
terms (ids after the table's). A store made without the alias tables is not kept.

A source file of the dataset whose size, ``mtime_ns`` and ``ctime_ns`` match its manifest entry
is not parsed again. Size and modification time alone are not enough: an editor (or ``touch
-r``) can put back both after changing a file, but the inode's change time is set by the kernel
on every write and cannot be restored (copying a dataset changes it too: the copy is parsed
once). A file outside the dataset (the shipped ontology, an extra path) is known by its content
instead (:meth:`SourceStamp.holds`): the same ontology from another install (another path,
other times) reuses the cache, a changed one is parsed again. Only when its triples do not
depend on where it lies, though: a blank node's name comes from the file's path, a relative
IRI is resolved against it; a file with either is known by its path and content. Writing
is atomic: the data files of a new generation are written under temporary names and renamed,
then the manifest is replaced (``os.replace``), then older generations are deleted; a reader
sees either the old cache or the new one (or, if an older generation is deleted while it reads,
a damaged one, which it ignores). Writers take an exclusive ``flock`` in turn. Source files are
only ever read. A cache that cannot be read (absent, from another vrdemo version, damaged,
deleted under our feet) is ignored and rebuilt from the sources: it holds nothing that the
sources do not.
"""

from __future__ import annotations

import fcntl
import json
import os
import secrets
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Final

import numpy as np
import pyarrow as pa

from vrdemo.kb.encoding import TermTable
from vrdemo.kb.triples import COLUMN_NAMES, Columns

CACHE_DIR: Final = ".vrdemo-cache"
MANIFEST: Final = "manifest.json"
FORMAT: Final = "vrdemo-triple-cache"
# Bump when decoding, file selection or the stamp changes, so that old caches are rebuilt.
# (Not for the files' ``sha256`` and ``anywhere``: a manifest without them is read, its
# files outside the dataset are parsed once more; an older reader ignores them.)
FORMAT_VERSION: Final = 4


@dataclass(frozen=True)
class SourceStamp:
    """What identifies a source file's content: a dataset's file by its path, size and
    times (without reading it), a file outside the dataset by its content's ``sha256`` too
    (see the module docstring)."""

    path: str
    size: int
    mtime_ns: int
    ctime_ns: int
    sha256: str = ""
    """The content's hash, for a file outside the dataset; empty for a dataset's file."""
    anywhere: bool = False
    """Whether the file's triples are the same wherever it lies (known once it is parsed)."""

    def holds(self, now: SourceStamp) -> bool:
        """Whether the triples cached under this stamp are those of the file stamped ``now``:
        the same content (and, for triples that depend on it, the same path), or for a
        dataset's file the same path, size and times."""
        if self.sha256 and now.sha256:
            return (
                self.sha256 == now.sha256
                and self.size == now.size
                and (self.anywhere or self.path == now.path)
            )
        return self == now


def holds_all(cached: list[SourceStamp], now: list[SourceStamp]) -> bool:
    """Whether a cache of the files stamped ``cached`` holds the files stamped ``now``."""
    return len(cached) == len(now) and all(c.holds(n) for c, n in zip(cached, now, strict=True))


@dataclass(frozen=True)
class CachedStore:
    """The store made of a cache's triples: the alias tables it was made with (their
    fingerprint), the IRIs they added to the terms (ids after the table's), its columns."""

    aliases: str
    added_iris: list[str]
    columns: Columns


@dataclass(frozen=True)
class CachedTriples:
    """A cache's content: sources in load order, their triple counts, the encoded triples,
    and the store made of them (None: not made yet, or made without the alias tables)."""

    sources: list[SourceStamp]
    counts: list[int]
    table: TermTable
    source_triples: np.ndarray | Callable[[], np.ndarray]
    """The encoded triples (int32, n × 3: s, p, o ids; :attr:`triples`), or, read from a
    cache, what reads them from its arrays file when first needed: an open that answers from
    the cached store needs only their counts (53 MB not read at 50,000 episodes)."""
    store: CachedStore | None = None

    @property
    def triples(self) -> np.ndarray:
        """The encoded triples (read now when they are a cache's not read yet: raises
        OSError or ValueError when its file is gone or damaged, see :meth:`with_triples`)."""
        found = self.source_triples
        return found() if callable(found) else found

    def with_triples(self) -> CachedTriples | None:
        """This content with its triples read, or None when they cannot be read (another
        writer deleted this generation since, or its file is damaged: rebuild)."""
        try:
            return replace(self, source_triples=self.triples)
        except Exception:  # as read_cache: any damage means the cache is not used
            return None


def read_cache(cache_dir: Path) -> CachedTriples | None:
    """The cache in ``cache_dir``, or None when there is none usable."""
    try:
        manifest = json.loads((cache_dir / MANIFEST).read_text())
        if manifest.get("format") != FORMAT or manifest.get("version") != FORMAT_VERSION:
            return None
        generation = manifest["generation"]
        with pa.memory_map(str(cache_dir / f"terms-{generation}.arrow")) as source:
            texts: list[str] = pa.ipc.open_file(source).read_all().column(0).to_pylist()
        arrays_path = cache_dir / f"arrays-{generation}.npz"
        with np.load(arrays_path) as arrays:
            ints, floats = arrays["ints"], arrays["floats"]
            store_entry = manifest["store"]
            columns = (
                Columns(**{name: arrays[f"store_{name}"] for name in COLUMN_NAMES})
                if store_entry is not None
                else None
            )
        n_iri, n_string, n_atom = (manifest["terms"][k] for k in ("iris", "strings", "atoms"))
        if len(texts) != n_iri + n_string + n_atom:
            return None
        table = TermTable(
            iris=texts[:n_iri],
            strings=texts[n_iri : n_iri + n_string],
            atoms=texts[n_iri + n_string :],
            ints=ints,
            floats=floats,
        )
        sources = [
            SourceStamp(
                f["path"],
                f["size"],
                f["mtime_ns"],
                f["ctime_ns"],
                str(f.get("sha256", "")),
                bool(f.get("anywhere", False)),
            )
            for f in manifest["files"]
        ]
        counts = [int(f["triples"]) for f in manifest["files"]]
        store = None
        if columns is not None:
            added = [str(iri) for iri in store_entry["added_iris"]]
            columns.check(len(table) + len(added))
            store = CachedStore(str(store_entry["aliases"]), added, columns)
        read = _triples_reader(arrays_path, sum(counts), len(table))
        return CachedTriples(sources, counts, table, read, store)
    except Exception:  # any damage (bad zip, truncated Arrow, odd JSON): rebuild from sources
        return None


def _triples_reader(path: Path, rows: int, term_count: int) -> Callable[[], np.ndarray]:
    """What reads a cache's source triples: ``rows`` of ids below ``term_count``, else
    ValueError. (A generation's files are never rewritten, only deleted: read later, they
    are the manifest's or they are gone.)"""

    def read() -> np.ndarray:
        with np.load(path) as arrays:
            triples: np.ndarray = arrays["triples"]
        if triples.shape != (rows, 3) or (
            rows and not 0 <= triples.min() <= triples.max() < term_count
        ):
            raise ValueError(f"{path}: source triples that do not fit the manifest")
        return triples

    return read


def write_cache(cache_dir: Path, content: CachedTriples) -> None:
    """Write ``content`` as the new generation of the cache (atomically, see module doc).
    Raises OSError when the directory cannot be written."""
    cache_dir.mkdir(exist_ok=True)
    # Two processes opening the same dataset take turns, so that neither deletes the other's
    # new generation before its manifest names it.
    with open(cache_dir / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        _write_generation(cache_dir, content)


def _write_generation(cache_dir: Path, content: CachedTriples) -> None:
    generation = secrets.token_hex(6)
    terms_path = cache_dir / f"terms-{generation}.arrow"
    arrays_path = cache_dir / f"arrays-{generation}.npz"
    table = content.table
    texts = pa.array(table.iris + table.strings + table.atoms, type=pa.string())
    _write_atomically(terms_path, lambda tmp: _write_arrow(tmp, texts))
    _write_atomically(arrays_path, lambda tmp: _write_arrays(tmp, content))
    manifest: dict[str, Any] = {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "generation": generation,
        "terms": {
            "iris": len(table.iris),
            "strings": len(table.strings),
            "atoms": len(table.atoms),
        },
        "files": [_file_entry(s, n) for s, n in zip(content.sources, content.counts, strict=True)],
        "store": None
        if content.store is None
        else {"aliases": content.store.aliases, "added_iris": content.store.added_iris},
    }
    _write_atomically(cache_dir / MANIFEST, lambda tmp: tmp.write_text(json.dumps(manifest)))
    _remove_other_generations(cache_dir, generation)


def _file_entry(stamp: SourceStamp, triples: int) -> dict[str, Any]:
    entry: dict[str, Any] = {
        "path": stamp.path,
        "size": stamp.size,
        "mtime_ns": stamp.mtime_ns,
        "ctime_ns": stamp.ctime_ns,
        "triples": triples,
    }
    if stamp.sha256:  # a file outside the dataset, known by its content
        entry.update(sha256=stamp.sha256, anywhere=stamp.anywhere)
    return entry


def _write_arrow(path: Path, texts: pa.Array) -> None:
    table = pa.table({"text": texts})
    with pa.OSFile(str(path), "wb") as sink, pa.ipc.new_file(sink, table.schema) as writer:
        writer.write_table(table)


def _write_arrays(path: Path, content: CachedTriples) -> None:
    arrays: dict[str, Any] = {
        "triples": content.triples,
        "ints": content.table.ints,
        "floats": content.table.floats,
    }
    if content.store is not None:
        columns = content.store.columns
        arrays.update({f"store_{name}": getattr(columns, name) for name in COLUMN_NAMES})
    with open(path, "wb") as sink:  # a file object: np.savez would append ".npz" to a name
        np.savez(sink, **arrays)


def _write_atomically(path: Path, write: Callable[[Path], object]) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _remove_other_generations(cache_dir: Path, generation: str) -> None:
    for path in cache_dir.iterdir():
        stem = path.name.split(".", 1)[0]
        if stem.startswith(("terms-", "arrays-")) and not stem.endswith(generation):
            path.unlink(missing_ok=True)
