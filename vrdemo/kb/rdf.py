"""The event graphs and ontologies of a dataset as one store: loading, aliases, reasoning, time.

:meth:`RdfStore.open` reads every RDF file under a path (see vrdemo.kb.sources for which
files), through the columnar cache beside it (vrdemo.kb.cache), adds the canonical triples of
the alias tables (vrdemo.kb.vocabulary), and gives the rule engine's built-ins:

=====================================  ==================================================
built-in                               store call
=====================================  ==================================================
``rdf_has(S, P, O)``                   :meth:`objects`, :meth:`subjects`, :meth:`pairs`,
                                       :meth:`match` (inherited from TripleStore)
``rdfs_subclass_of(C, D)``             :meth:`superclasses` (C bound), :meth:`subclasses`
                                       (D bound), :meth:`subclass_pairs`, :meth:`is_subclass_of`
``rdfs_individual_of(I, C)``           :meth:`classes_of` (I bound), :meth:`individuals_of`
                                       (C bound), :meth:`individual_pairs`,
                                       :meth:`is_individual_of`
``rdf_equal(A, B)``                    :meth:`same_as`
Allen relations between events         :meth:`interval_of` (:meth:`intervals`),
                                       :meth:`time_value`
=====================================  ==================================================

Subclass reasoning is the reflexive, transitive closure of ``rdfs:subClassOf``, with
``owl:equivalentClass`` (either direction) and the class alias table counting as subclass
both ways. ``rdf_equal`` is
the reflexive, symmetric, transitive closure of ``owl:sameAs``, which is plain identity when no
file states ``owl:sameAs`` (the case of every KnowRob and vrdemo file seen so far). ``rdf_has``
does not follow ``rdfs:subPropertyOf`` (no file uses it).
"""

from __future__ import annotations

import hashlib
import os
import time
from array import array
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from vrdemo.dataset import DatasetError, Layout
from vrdemo.kb.cache import (
    CACHE_DIR,
    CachedStore,
    CachedTriples,
    SourceStamp,
    holds_all,
    read_cache,
    write_cache,
)
from vrdemo.kb.encoding import KIND_IRI, TermEncoder
from vrdemo.kb.sources import ParsedFile, discover, parse_files
from vrdemo.kb.timepoints import node_seconds
from vrdemo.kb.triples import Columns, TripleStore, arrange, decode
from vrdemo.kb.vocabulary import (
    CLASS_ALIASES,
    END_TIME,
    OWL,
    OWL_EQUIVALENT_CLASS,
    OWL_SAME_AS,
    PROPERTY_ALIASES,
    RDF_TYPE,
    RDFS,
    RDFS_SUBCLASS_OF,
    START_TIME,
    TIME_END,
    TIME_START,
    TIME_VALUE,
)
from vrdemo.logic.memory import collector_paused
from vrdemo.logic.temporal import DenseIntervals
from vrdemo.logic.terms import IRI, NAME_TYPES, Term, iris_of

__all__ = ["DatasetError", "LoadReport", "RdfStore"]

_CLASS_TYPES = (IRI(OWL + "Class"), IRI(RDFS + "Class"))

# The alias tables a cached store was made with: another release's tables rebuild it.
ALIAS_TABLES = hashlib.sha1(
    repr((sorted(PROPERTY_ALIASES.items()), sorted(CLASS_ALIASES.items()))).encode()
).hexdigest()[:16]


@dataclass(frozen=True)
class LoadReport:
    """What an open did: files found, parsed and taken from the cache, triples, time."""

    files: int
    parsed: int
    reused: int
    source_triples: int
    """Triples as the files state them (a triple stated in two files counts twice)."""
    triples: int
    """Triples in the store: distinct, plus the canonical triples of the alias tables."""
    cache: str
    """``reused``, ``written``, ``off: <reason>`` or ``not written: <reason>``."""
    seconds: float


class RdfStore(TripleStore):
    """A dataset's event graphs and ontologies (immutable once opened)."""

    def __init__(self, terms: list[Term], columns: Columns, *, aliases: bool = True) -> None:
        """A store over ``columns`` (vrdemo.kb.triples.arrange); with ``aliases`` the alias
        tables' classes are equivalent classes (their triples are in ``columns`` already:
        see :meth:`of`)."""
        super().__init__(terms, columns)
        self.report: LoadReport | None = None
        self._super: dict[IRI, tuple[IRI, ...]] = {}
        self._sub: dict[IRI, tuple[IRI, ...]] = {}
        self._same: dict[Term, tuple[Term, ...]] = {}
        self._times: dict[Term, float | None] = {}
        self._interval_table: dict[IRI, tuple[float, float]] | None = None
        self._interval_index: DenseIntervals | None = None
        self._interval_spans: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._has_same_as = OWL_SAME_AS in self.predicates()
        self._aliased: dict[IRI, tuple[IRI, ...]] = {}
        if aliases:
            for alias, canonical in CLASS_ALIASES.items():
                self._aliased[alias] = (*self._aliased.get(alias, ()), canonical)
                self._aliased[canonical] = (*self._aliased.get(canonical, ()), alias)

    @classmethod
    def of(
        cls,
        terms: list[Term],
        triples: np.ndarray,
        *,
        aliases: bool = True,
    ) -> RdfStore:
        """The store of ``triples`` (s, p, o ids into ``terms``, in load order), with the
        canonical twin of every triple that uses an alias when ``aliases`` (a store in
        memory: :meth:`open` keeps a dataset's in its cache)."""
        if aliases:
            iris = [term if type(term) is IRI else "" for term in terms]
            added, triples = _with_aliases(iris, len(terms), triples)
            terms = [*terms, *iris_of(added)]
        return cls(terms, arrange(triples), aliases=aliases)

    @classmethod
    def open(
        cls,
        path: str | Path,
        *,
        extra: Iterable[str | Path] = (),
        cache: bool = True,
        jobs: int | None = None,
        aliases: bool = True,
        before_parse: Callable[[list[Path]], None] | None = None,
    ) -> RdfStore:
        """Load every RDF file under ``path`` (a dataset, a folder of KnowRob logs, one file)
        and under each ``extra`` path (e.g. a shipped ontology).

        With ``cache`` and a dataset ``path`` (a folder with ``dataset.json`` or
        ``scenario=…`` folders; not read-only), the triples are cached in
        ``<path>/.vrdemo-cache`` and only new or changed files are parsed (``jobs`` worker
        processes; default: one per CPU). Other folders (KnowRob logs) are parsed every time.
        ``aliases=False`` keeps the files' triples only. ``before_parse`` is called with the
        files about to be parsed (none when the cache holds them all), before any is.
        Raises :class:`DatasetError` naming the file when one is missing or not valid RDF.
        """
        started = time.perf_counter()
        root = Path(path)
        # An open makes millions of objects (paths, stamps, the manifest's entries, the terms)
        # and no reference cycle: with the collector on, its full collections were a third of
        # a cached open of 50,000 episodes (10 of them, 1.1 of 3.1 s).
        with collector_paused():
            files = discover(root) + [f for e in extra for f in discover(Path(e))]
            cache_dir, status = _cache_dir(root) if cache else (None, "off")
            stamps = _stamps(files, root, by_content=cache_dir is not None)
            loaded, parsed, status = _load(
                files, stamps, cache_dir, jobs, status, aliases, before_parse
            )
            terms = loaded.table.decode()
            if aliases:
                assert loaded.store is not None  # _load makes it
                terms.extend(iris_of(loaded.store.added_iris))
                store = cls(terms, loaded.store.columns)
            else:
                store = cls.of(terms, loaded.triples, aliases=False)
        store.report = LoadReport(
            files=len(files),
            parsed=parsed,
            reused=len(files) - parsed,
            source_triples=sum(loaded.counts),
            triples=len(store),
            cache=status,
            seconds=time.perf_counter() - started,
        )
        return store

    # -- rdfs_subclass_of ------------------------------------------------------------------

    def superclasses(self, c: Term) -> tuple[IRI, ...]:
        """Every D with rdfs_subclass_of(c, D): c itself first, then nearest first."""
        if type(c) not in NAME_TYPES:
            return ()
        found = self._super.get(c)
        if found is None:
            found = self._super[c] = self._closure(c, upwards=True)
        return found

    def subclasses(self, d: Term) -> tuple[IRI, ...]:
        """Every C with rdfs_subclass_of(C, d): d itself first, then nearest first."""
        if type(d) not in NAME_TYPES:
            return ()
        found = self._sub.get(d)
        if found is None:
            found = self._sub[d] = self._closure(d, upwards=False)
        return found

    def is_subclass_of(self, c: Term, d: Term) -> bool:
        return type(d) in NAME_TYPES and d in self.superclasses(c)

    def subclass_pairs(self) -> tuple[tuple[IRI, IRI], ...]:
        """Every (C, D) with rdfs_subclass_of(C, D), over the classes the store mentions."""
        return tuple((c, d) for c in self.classes() for d in self.superclasses(c))

    def classes(self) -> tuple[IRI, ...]:
        """Every class mentioned: declared, used as a type, or in a subclass/equivalence."""
        found: dict[IRI, None] = {}
        for c in _CLASS_TYPES:
            found.update(dict.fromkeys(self.subjects(RDF_TYPE, c)))
        for predicate in (RDFS_SUBCLASS_OF, OWL_EQUIVALENT_CLASS):
            for c, d in self.pairs(predicate):
                found[c] = None
                if type(d) is IRI:
                    found[d] = None
        for _, c in self.pairs(RDF_TYPE):
            if type(c) is IRI:
                found[c] = None
        return tuple(found)

    def _closure(self, start: IRI, *, upwards: bool) -> tuple[IRI, ...]:
        seen: dict[IRI, None] = {start: None}
        frontier = [start]
        while frontier:
            following = []
            for c in frontier:
                step = (
                    self.objects(c, RDFS_SUBCLASS_OF)
                    if upwards
                    else self.subjects(RDFS_SUBCLASS_OF, c)
                )
                equivalent = (
                    self.objects(c, OWL_EQUIVALENT_CLASS)
                    + self.subjects(OWL_EQUIVALENT_CLASS, c)
                    + self._aliased.get(c, ())
                )
                for d in (*step, *equivalent):
                    if type(d) is IRI and d not in seen:
                        seen[d] = None
                        following.append(d)
            frontier = following
        return tuple(seen)

    # -- rdfs_individual_of ----------------------------------------------------------------

    def classes_of(self, individual: Term) -> tuple[IRI, ...]:
        """Every C with rdfs_individual_of(individual, C): its types and their superclasses."""
        found: dict[IRI, None] = {}
        for t in self.objects(individual, RDF_TYPE):
            found.update(dict.fromkeys(self.superclasses(t)))
        return tuple(found)

    def individuals_of(self, c: Term) -> tuple[IRI, ...]:
        """Every I with rdfs_individual_of(I, c): individuals of c or of a subclass of it."""
        found: dict[IRI, None] = {}
        for sub in self.subclasses(c):
            found.update(dict.fromkeys(self.subjects(RDF_TYPE, sub)))
        return tuple(found)

    def is_individual_of(self, individual: Term, c: Term) -> bool:
        return any(self.is_subclass_of(t, c) for t in self.objects(individual, RDF_TYPE))

    def individual_pairs(self) -> tuple[tuple[IRI, IRI], ...]:
        """Every (I, C) with rdfs_individual_of(I, C)."""
        found: dict[tuple[IRI, IRI], None] = {}
        for individual, t in self.pairs(RDF_TYPE):
            for c in self.superclasses(t):
                found[(individual, c)] = None
        return tuple(found)

    # -- rdf_equal -------------------------------------------------------------------------

    def same_as(self, a: Term) -> tuple[Term, ...]:
        """Every B with rdf_equal(a, B): a first, then what owl:sameAs links it to."""
        if not self._has_same_as or type(a) not in NAME_TYPES:
            return (a,)
        found = self._same.get(a)
        if found is None:
            seen: dict[Term, None] = {a: None}
            frontier: list[Term] = [a]
            while frontier:
                x = frontier.pop()
                for y in (*self.objects(x, OWL_SAME_AS), *self.subjects(OWL_SAME_AS, x)):
                    if y not in seen:
                        seen[y] = None
                        frontier.append(y)
            found = self._same[a] = tuple(seen)
        return found

    # -- time ------------------------------------------------------------------------------

    def time_value(self, node: Term) -> float | None:
        """Seconds of a time node: a number, a numeric string, or a TimePoint IRI (its
        ``knowrob:timeValue`` if numeric, else the seconds in ``…#timepoint_<s>``)."""
        if type(node) not in NAME_TYPES:
            return node_seconds(node)
        if node in self._times:
            return self._times[node]
        seconds = self._times[node] = node_seconds(node, self.objects(node, TIME_VALUE))
        return seconds

    def interval_of(self, event: Term) -> tuple[float, float] | None:
        """``(start, end)`` seconds of an event or episode, from ``knowrob:startTime`` and
        ``knowrob:endTime`` (else the CRAM exporter's ``knowrob:timeStart``/``timeEnd``);
        None when either is missing or is not a time. The Allen relations' resolver: one
        probe of :meth:`intervals`."""
        if type(event) not in NAME_TYPES:
            return None
        table = self._interval_table
        if table is None:
            table = self.intervals()
        return table.get(event)

    def intervals(self) -> dict[IRI, tuple[float, float]]:
        """Every subject with an interval (see :meth:`interval_of`) → its interval, built for
        all events at once on first use: each side is a subject's first time, in load order,
        under the first of its two predicates that gives it one."""
        if self._interval_table is None:
            ids, starts, ends = self._spans()
            with collector_paused():
                keys = decode(self._terms, ids)
                spans = zip(starts.tolist(), ends.tolist(), strict=True)
                self._interval_table = dict(zip(keys, spans, strict=True))
        return self._interval_table

    def interval_index(self) -> DenseIntervals:
        """:meth:`intervals` by position (:meth:`positions`): the set-at-a-time evaluator
        reads an event's start and end at the position its joins found for it (NaN for a
        position, or a value, without one). Made from the columns, not from
        :meth:`intervals`: a dict of every event (600,000 at 50,000 episodes) is a random
        write per event, and a tuple each."""
        if self._interval_index is None:
            ids, starts, ends = self._spans()
            positions = self.positions()
            at, placed = self.subject_positions(ids)
            columns = []
            for seconds in (starts, ends):
                by_position = np.full(len(positions) + 1, np.nan)
                by_position[at] = seconds[placed]
                columns.append(array("d", by_position.tobytes()))
            index = DenseIntervals(positions, columns[0], columns[1], frozenset(NAME_TYPES))
            self._interval_index = index
        return self._interval_index

    def _spans(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The term ids (ascending) of the subjects with an interval, their starts and their
        ends, found once: :meth:`intervals` and :meth:`interval_index` are made of them."""
        if self._interval_spans is None:
            start_ids, starts = self._first_times(START_TIME, TIME_START)
            end_ids, ends = self._first_times(END_TIME, TIME_END)
            both, at_start, at_end = np.intersect1d(
                start_ids, end_ids, assume_unique=True, return_indices=True
            )
            self._interval_spans = both, starts[at_start], ends[at_end]
        return self._interval_spans

    def _first_times(self, *predicates: IRI) -> tuple[np.ndarray, np.ndarray]:
        """The subjects (ids, ascending) that have a time under one of ``predicates``, and
        for each the seconds of its first one (the first predicate that gives one wins)."""
        found_ids = np.zeros(0, np.int32)
        found = np.zeros(0, np.float64)
        for predicate in predicates:
            span = self._span(predicate)
            if span is None:
                continue
            columns = self._columns
            subjects, nodes = columns.s[span[0] : span[1]], columns.o[span[0] : span[1]]
            node_ids, node_of_row = np.unique(nodes, return_inverse=True)
            seconds = self._node_seconds(node_ids)[node_of_row]
            timed = ~np.isnan(seconds)
            timed &= ~np.isin(subjects, found_ids)  # an earlier predicate gave it a time
            subjects, seconds = subjects[timed], seconds[timed]
            new_ids, first = np.unique(subjects, return_index=True)  # first in load order
            found_ids = np.concatenate([found_ids, new_ids])
            found = np.concatenate([found, seconds[first]])
        order = np.argsort(found_ids)
        return found_ids[order], found[order]

    def _node_seconds(self, node_ids: np.ndarray) -> np.ndarray:
        """:meth:`time_value` of each node, NaN for none: numbers converted at once (the
        common case: ``xsd:double`` literals), anything else one by one."""
        nodes = decode(self._terms, node_ids)
        if set(map(type, nodes)) <= {float, int}:
            seconds = np.array(nodes, dtype=np.float64)
            seconds[~np.isfinite(seconds)] = np.nan
            return seconds
        values = [self.time_value(node) for node in nodes]
        return np.array([np.nan if v is None else v for v in values], dtype=np.float64)


def _cache_dir(root: Path) -> tuple[Path | None, str]:
    """Where the cache of ``root`` lives, or None and why not. Only datasets get one: a
    folder of someone else's files is not ours to write in (permission bits are checked too,
    as root ignores them)."""
    if not root.is_dir():
        return None, "off: not a folder"
    if not Layout(root).looks_like_dataset():
        return None, "off: not a dataset"
    if not root.stat().st_mode & 0o222:
        return None, "off: read-only folder"
    return root / CACHE_DIR, "written"


def _stamps(files: Sequence[Path], root: Path, *, by_content: bool) -> list[SourceStamp]:
    """The stamps of ``files``, named relative to ``root`` when inside it, else absolute;
    with ``by_content``, a file outside ``root`` with its content's hash (a cache's stamp:
    vrdemo.kb.cache)."""
    prefix = str(root) + os.sep if root.is_dir() else None
    stamps = []
    for file in files:
        text = str(file)
        inside = prefix is not None and text.startswith(prefix)
        name = text[len(prefix) :] if inside and prefix is not None else str(file.resolve())
        try:
            stat = os.stat(text)
            sha256 = "" if inside or not by_content else _content_hash(file, stat)
        except OSError as error:
            raise DatasetError(file, f"cannot read: {error.strerror or error}") from None
        stamps.append(SourceStamp(name, stat.st_size, stat.st_mtime_ns, stat.st_ctime_ns, sha256))
    return stamps


# (path, size, mtime_ns, ctime_ns) → the content's sha256: a file outside a dataset (the
# shipped ontology) is hashed once per process, not on every open
_CONTENT_HASHES: dict[tuple[str, int, int, int], str] = {}


def _content_hash(file: Path, stat: os.stat_result) -> str:
    key = (str(file), stat.st_size, stat.st_mtime_ns, stat.st_ctime_ns)
    found = _CONTENT_HASHES.get(key)
    if found is None:
        found = _CONTENT_HASHES[key] = hashlib.sha256(file.read_bytes()).hexdigest()
    return found


def _load(
    files: Sequence[Path],
    stamps: list[SourceStamp],
    cache_dir: Path | None,
    jobs: int | None,
    no_cache_status: str,
    aliases: bool,
    before_parse: Callable[[list[Path]], None] | None,
) -> tuple[CachedTriples, int, str]:
    """The encoded triples of ``files``: from the cache where it is valid, else parsed, and
    with ``aliases`` the store made of them (cached, or made and cached). Returns them with
    the number of files parsed and the cache status."""
    cached = read_cache(cache_dir) if cache_dir is not None else None
    held = cached is not None and holds_all(cached.sources, stamps)
    if cached is not None and held and aliases and _store_held(cached.store):
        return cached, 0, "reused"  # the cached store answers: its source triples stay unread
    if cached is not None:  # what follows reads the source triples: now (None: damaged)
        cached = cached.with_triples()
    if cached is not None and held:
        loaded, parsed = cached, 0
    else:
        loaded, parsed = _parse_changed(files, stamps, cached, jobs, before_parse)
    if aliases and not _store_held(loaded.store):
        loaded = replace(loaded, store=_store_with_aliases(loaded))
    elif not aliases and parsed:
        loaded = replace(loaded, store=None)  # a store made without the alias tables is not kept
    if loaded is cached:
        return loaded, 0, "reused"
    if cache_dir is None:
        return loaded, parsed, no_cache_status
    try:
        write_cache(cache_dir, loaded)
    except OSError as error:
        return loaded, parsed, f"not written: {error.strerror or error}"
    return loaded, parsed, "written"


def _store_held(store: CachedStore | None) -> bool:
    """Whether a cached store was made with this release's alias tables."""
    return store is not None and store.aliases == ALIAS_TABLES


def _parse_changed(
    files: Sequence[Path],
    stamps: list[SourceStamp],
    cached: CachedTriples | None,
    jobs: int | None,
    before_parse: Callable[[list[Path]], None] | None,
) -> tuple[CachedTriples, int]:
    """The encoded triples of ``files``, parsing those the cache does not hold as they are
    now; with the number parsed."""
    reusable = _reusable(cached, stamps) if cached is not None else {}
    to_parse = [i for i in range(len(stamps)) if i not in reusable]
    if before_parse is not None and to_parse:
        before_parse([files[i] for i in to_parse])
    parsed = dict(zip(to_parse, parse_files([files[i] for i in to_parse], jobs), strict=True))
    encoder = TermEncoder(cached.table.keys() if cached is not None and reusable else None)
    parts, now = [], []
    for i, stamp in enumerate(stamps):
        if i in reusable:
            holder, part = reusable[i]
            parts.append(part)
            now.append(replace(stamp, anywhere=holder.anywhere))
        else:
            parts.append(encoder.encode(parsed[i].keys, parsed[i].triples))
            now.append(replace(stamp, anywhere=bool(stamp.sha256) and _anywhere(parsed[i])))
    counts = [len(part) for part in parts]
    stacked = np.concatenate(parts) if parts else np.zeros((0, 3), np.int32)
    table, triples = encoder.compact(stacked)
    return CachedTriples(now, counts, table, triples.reshape(-1, 3)), len(to_parse)


def _reusable(
    cached: CachedTriples, stamps: list[SourceStamp]
) -> dict[int, tuple[SourceStamp, np.ndarray]]:
    """By index into ``stamps``: the cache's stamp that holds that file
    (:meth:`SourceStamp.holds`) and its triples."""
    offsets = np.cumsum([0, *cached.counts]).tolist()
    by_stamp: dict[SourceStamp, tuple[SourceStamp, np.ndarray]] = {}
    by_content: list[tuple[SourceStamp, np.ndarray]] = []  # files outside the dataset: few
    for k, stamp in enumerate(cached.sources):
        entry = (stamp, cached.triples[offsets[k] : offsets[k + 1]])
        if stamp.sha256:
            by_content.append(entry)
        else:
            by_stamp[stamp] = entry
    found = {}
    for i, stamp in enumerate(stamps):
        if stamp.sha256:
            holding = next((e for e in by_content if e[0].holds(stamp)), None)
        else:
            holding = by_stamp.get(stamp)
        if holding is not None:
            found[i] = holding
    return found


def _anywhere(parsed: ParsedFile) -> bool:
    """Whether a file's triples would be the same wherever it lay: no blank node (named
    after the file's path, vrdemo.kb.sources) and no IRI resolved against the file's own
    ``file:`` IRI (any ``file:`` IRI counts, to be safe)."""
    return not any(
        kind == KIND_IRI and str(text).startswith(("_:", "file:")) for kind, text in parsed.keys
    )


def _store_with_aliases(loaded: CachedTriples) -> CachedStore:
    """The store of ``loaded``'s triples with the alias tables' twins, as the cache keeps it."""
    added, triples = _with_aliases(loaded.table.iris, len(loaded.table), loaded.triples)
    return CachedStore(ALIAS_TABLES, added, arrange(triples))


def _with_aliases(
    iris: Sequence[str], term_count: int, triples: np.ndarray
) -> tuple[list[str], np.ndarray]:
    """``triples`` with, right after each triple that uses an alias, its canonical twin; and
    the canonical IRIs the twins name that no term is (their ids follow ``term_count``, in
    the order given). ``iris[i]`` is the text of term ``i`` when it is an IRI, else ``""``."""
    triples = np.asarray(triples, dtype=np.int32).reshape(-1, 3)
    wanted = {RDF_TYPE, *CLASS_ALIASES, *CLASS_ALIASES.values()}
    wanted |= {*PROPERTY_ALIASES, *PROPERTY_ALIASES.values()}
    ids = {text: i for i, text in enumerate(iris) if text in wanted}
    added: list[str] = []

    def id_of(iri: IRI) -> int:
        if iri not in ids:
            ids[iri] = term_count + len(added)
            added.append(str.__str__(iri))
        return ids[iri]

    positions: list[np.ndarray] = []
    twins: list[np.ndarray] = []
    for alias, canonical in PROPERTY_ALIASES.items():
        if alias in ids:
            rows = np.flatnonzero(triples[:, 1] == ids[alias])
            twin = triples[rows].copy()
            twin[:, 1] = id_of(canonical)
            positions.append(rows)
            twins.append(twin)
    if RDF_TYPE in ids:
        for alias, canonical in CLASS_ALIASES.items():
            if alias in ids:
                rows = np.flatnonzero(
                    (triples[:, 1] == ids[RDF_TYPE]) & (triples[:, 2] == ids[alias])
                )
                twin = triples[rows].copy()
                twin[:, 2] = id_of(canonical)
                positions.append(rows)
                twins.append(twin)
    if not twins:
        return added, triples
    order_keys = np.concatenate(
        [np.arange(len(triples)) * 2, *(rows * 2 + 1 for rows in positions)]
    )
    combined = np.concatenate([triples, *twins])
    return added, combined[np.argsort(order_keys, kind="stable")]
