"""An immutable triple store: decoded terms, int columns arranged once, lazy per-predicate indexes.

The rule engine asks three kinds of question millions of times in a query over thousands of
episodes: the objects of a subject under a predicate (S, P bound), the subjects with a given
object under a predicate (P, O bound), and all pairs of a predicate (P bound). Each is one
dict lookup on an index built the first time its predicate is asked for: the index maps a
decoded subject (or object) straight to a tuple of decoded values, so a call costs a dict
probe and returns a ready tuple, with no decoding and no numpy on the hot path.

What an index needs besides Python objects is computed once, from the triples, by
:func:`arrange` (:class:`Columns`: the triples de-duplicated and sorted by predicate, each
predicate's rows ordered by subject and by object, the distinct counts the planner's estimates
read) and kept in the columnar cache beside a dataset (vrdemo.kb.cache), so that a cached open
reads it instead of sorting again. Building an index is then numpy gathers and C loops over
the rows (``dict(zip(...))``, ``map``), no Python statement per row.

The set-at-a-time evaluator's joins read tables by position instead (:meth:`positions`,
:meth:`subject_table`, :meth:`members_table`): every IRI of the store has one position, in
term id order, which is load order, and a table is a list of answers by position. A join that
probes one subject in several predicates (an event's type, start, end, participants) finds
its position once, in one dict, and then reads each table at that position; a dict per
predicate would be probed at a place its key's hash picks, one cache miss per predicate
once the store outgrows the processor's caches (bench/lookups.py), while a table's entries
lie in the order the loops visit the subjects (an episode's events have consecutive ids).

The rarer look-ups with the predicate unbound and one side bound (``rdf_has(Ev, P, O)`` with
only Ev bound: :meth:`subject_pairs`, :meth:`object_pairs`) read the rows grouped by that side
(:class:`_KeyGroups`: one stable sort of the column in load order, made on the first such
look-up) and decode only the asked key's rows, kept once decoded: the cost of a look-up is
that of its answers, not of the store's.

Triples are kept in load order (file order, then the parser's order within a file) with
duplicates removed (the first stays), and every answer lists its values in that order, as
SWI-Prolog's rdf_db does (tests/kb/test_swipl.py checks it). Values are typed exactly as the
engine compares them: the IRI 'x', the string "x" and the atom x are three different terms,
as are 1 and 1.0. Unification takes an IRI and the atom of its text for one value (and 0.0 and
-0.0): a look-up by such a value answers the rows of both terms, merged in load order
(:func:`object_key`, the *twins* below).
"""

from __future__ import annotations

import dataclasses
import operator
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vrdemo.logic.memory import collector_paused
from vrdemo.logic.relation import Answers
from vrdemo.logic.terms import IRI, NAME_TYPES, Term

Triple = tuple[Term, Term, Term]
_NO_VALUES: tuple[Term, ...] = ()
_EMPTY: dict[Any, tuple[Term, ...]] = {}
_NAMES = frozenset(NAME_TYPES)


def object_key(value: Term) -> Any:
    """How an object is looked up: an IRI as itself, anything else with its type, so that
    equal-comparing values of different types (IRI and String, 1 and 1.0) stay apart."""
    return value if type(value) in NAME_TYPES else (type(value), value)


def _same(a: Term, b: Term) -> bool:
    return type(a) is type(b) and a == b


@dataclass(frozen=True)
class Columns:
    """A store's triples arranged for its look-ups (made by :func:`arrange`).

    Rows are the distinct triples sorted by predicate, in load order within a predicate:
    predicate ``k`` (``predicates[k]``, ids ascending) has the rows
    ``offsets[k] : offsets[k + 1]``, whose subjects and objects are ``s`` and ``o``."""

    s: np.ndarray
    """int32 (n,): each row's subject id."""
    o: np.ndarray
    """int32 (n,): each row's object id."""
    predicates: np.ndarray
    """int32 (k,): the predicate ids, ascending."""
    offsets: np.ndarray
    """int64 (k + 1,): where each predicate's rows start, then n."""
    by_subject: np.ndarray
    """int32 (n,): row numbers, each predicate's rows ordered by subject (then load order)."""
    by_object: np.ndarray
    """int32 (n,): row numbers, each predicate's rows ordered by object (then load order)."""
    subjects: np.ndarray
    """int64 (k,): each predicate's number of distinct subjects."""
    objects: np.ndarray
    """int64 (k,): each predicate's number of distinct objects."""
    load_order: np.ndarray
    """int32 (n,): row numbers in load order (for the rare patterns without a predicate)."""

    def check(self, term_count: int) -> None:
        """Raise ValueError unless the arrays fit together and name terms below
        ``term_count`` (a damaged cache is rebuilt, never answered from)."""
        n, k = len(self.s), len(self.predicates)
        sizes = (len(self.o), len(self.by_subject), len(self.by_object), len(self.load_order))
        if sizes != (n,) * 4 or len(self.offsets) != k + 1 or self.offsets[-1] != n:
            raise ValueError("store columns of different lengths")
        if (len(self.subjects), len(self.objects)) != (k, k):
            raise ValueError("store counts of the wrong length")
        for ids, bound in (
            (self.s, term_count),
            (self.o, term_count),
            (self.predicates, term_count),
        ):
            if len(ids) and (ids.min() < 0 or ids.max() >= bound):
                raise ValueError("a term id out of range")
        for rows in (self.by_subject, self.by_object, self.load_order):
            if n and (rows.min() < 0 or rows.max() >= n):
                raise ValueError("a row number out of range")


COLUMN_NAMES = tuple(field.name for field in dataclasses.fields(Columns))


def arrange(triples: np.ndarray) -> Columns:
    """The :class:`Columns` of ``triples`` (an (n, 3) int array of s, p, o ids in load order;
    a triple stated twice is kept at its first statement)."""
    triples = _unique_rows_in_order(np.asarray(triples, dtype=np.int32).reshape(-1, 3))
    by_predicate = np.argsort(triples[:, 1], kind="stable").astype(np.int32)
    rows = triples[by_predicate]
    s, p, o = (np.ascontiguousarray(rows[:, k]) for k in range(3))
    predicates, starts = np.unique(p, return_index=True)
    offsets = np.append(starts, len(p)).astype(np.int64)
    rank = np.repeat(np.arange(len(predicates), dtype=np.int64), np.diff(offsets))
    by_subject, subjects = _grouped(rank, s, offsets)
    by_object, objects = _grouped(rank, o, offsets)
    load_order = np.empty_like(by_predicate)
    load_order[by_predicate] = np.arange(len(p), dtype=np.int32)
    return Columns(
        s=s,
        o=o,
        predicates=predicates.astype(np.int32),
        offsets=offsets,
        by_subject=by_subject,
        by_object=by_object,
        subjects=subjects,
        objects=objects,
        load_order=load_order,
    )


def _grouped(
    rank: np.ndarray, keys: np.ndarray, offsets: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The rows ordered by (predicate, key), load order kept within a key (a stable sort),
    and each predicate's number of distinct keys."""
    combined = (rank << 32) | keys.astype(np.int64)
    order = np.argsort(combined, kind="stable")
    in_order = combined[order]
    new = np.ones(len(in_order), dtype=np.int64)
    new[1:] = in_order[1:] != in_order[:-1]
    distinct = np.add.reduceat(new, offsets[:-1]) if len(new) else np.zeros(0, np.int64)
    return order.astype(np.int32), distinct


class TripleStore:
    """Triples over decoded terms; see the module docstring for the ordering guarantees.

    ``terms[i]`` is the decoded value of term id ``i``; ``columns`` are the triples as
    :func:`arrange` gives them. Subjects and predicates must be IRIs.
    """

    def __init__(self, terms: list[Term], columns: Columns) -> None:
        self._terms = terms
        self._columns = columns
        self._values = np.empty(len(terms), dtype=object)  # the terms, for numpy gathers
        self._values[:] = terms
        self._predicates: dict[IRI, int] = {
            terms[pid]: k for k, pid in enumerate(columns.predicates.tolist())
        }
        self._offsets: list[int] = columns.offsets.tolist()
        self._by_subject: dict[IRI, dict[IRI, tuple[Term, ...]]] = {}
        self._by_object: dict[IRI, dict[Any, tuple[IRI, ...]]] = {}
        self._pairs: dict[IRI, tuple[tuple[IRI, Term], ...]] = {}
        # (depth, paired) → by term id, its row or group where made (see _wrapped)
        self._wraps: dict[tuple[int, bool], tuple[np.ndarray, np.ndarray]] = {}
        # the look-ups without a predicate (subject_pairs, object_pairs): by subject, by object
        self._key_grouping: list[_KeyGroups | None] = [None, None]
        self._key_pairs_made: list[dict[Any, tuple[tuple[Any, Any], ...]]] = [{}, {}]
        self._atom_ids: dict[str, int] = {}  # atom → term id, made with the positions
        self._literal_ids: dict[Any, list[int]] | None = None  # object_key → term ids
        self._positions: dict[Any, int] | None = None
        self._position_of = np.zeros(0, np.int64)  # term id → position, -1 for no IRI
        self._iri_ids = np.zeros(0, np.int64)  # position → term id

    @classmethod
    def of(cls, terms: list[Term], triples: np.ndarray) -> TripleStore:
        """The store of ``triples`` (s, p, o ids into ``terms``, in load order)."""
        return cls(terms, arrange(triples))

    def __len__(self) -> int:
        return len(self._columns.s)

    # -- the hot paths --------------------------------------------------------------------

    def objects(self, s: Term, p: Term) -> tuple[Term, ...]:
        """The objects of ``(s, p, _)``, in load order (S and P bound)."""
        index = self._by_subject.get(p)
        if index is None or type(p) not in NAME_TYPES:
            index = self._subject_map(p)
        return index.get(s, _NO_VALUES) if type(s) in NAME_TYPES else _NO_VALUES

    def subjects(self, p: Term, o: Term) -> tuple[IRI, ...]:
        """The subjects of ``(_, p, o)``, in load order (P and O bound)."""
        index = self._by_object.get(p)
        if index is None or type(p) not in NAME_TYPES:
            index = self._object_map(p)
        return index.get(o if type(o) in NAME_TYPES else (type(o), o), _NO_VALUES)

    def pairs(self, p: Term) -> tuple[tuple[IRI, Term], ...]:
        """The ``(s, o)`` pairs of predicate ``p``, in load order (P bound)."""
        found = self._pairs.get(p)
        if found is None or type(p) not in NAME_TYPES:
            found = self._pair_list(p)
        return found

    def subject_pairs(self, s: Term) -> tuple[tuple[IRI, Term], ...]:
        """The ``(predicate, object)`` pairs of subject ``s``, in load order (S bound only)."""
        return self._key_pairs(s, by_object=False) if type(s) in NAME_TYPES else _NO_VALUES

    def object_pairs(self, o: Term) -> tuple[tuple[IRI, IRI], ...]:
        """The ``(subject, predicate)`` pairs of object ``o``, in load order (O bound only)."""
        return self._key_pairs(o, by_object=True)

    def match(self, s: Term = None, p: Term = None, o: Term = None) -> Iterator[Triple]:
        """Every triple matching the pattern; ``None`` is unbound, anything else must equal."""
        if p is not None:
            if s is not None:
                values = self.objects(s, p)
                if o is None:
                    for value in values:
                        yield (s, p, value)
                elif any(_same(value, o) for value in values):
                    yield (s, p, o)
            elif o is not None:
                for subject in self.subjects(p, o):
                    yield (subject, p, o)
            else:
                for subject, value in self.pairs(p):
                    yield (subject, p, value)
        elif s is not None:
            for predicate, value in self.subject_pairs(s):
                if o is None or _same(value, o):
                    yield (s, predicate, value)
        elif o is not None:
            for subject, predicate in self.object_pairs(o):
                yield (subject, predicate, o)
        else:
            yield from self._decoded_in_load_order()

    def contains(self, s: Term, p: Term, o: Term) -> bool:
        """Whether the ground triple is in the store."""
        return any(_same(value, o) for value in self.objects(s, p))

    def predicates(self) -> tuple[IRI, ...]:
        """Every predicate in the store."""
        return tuple(self._predicates)

    # -- for relations (vrdemo.kb.relations) ------------------------------------------------

    def object_rows(self, p: Term) -> dict[Any, Answers]:
        """:func:`object_key` of an object → its subjects under ``p`` as 1-tuples."""
        return self._index(p, by_object=True, rows=True)

    def subject_index(self, p: Term) -> dict[IRI, tuple[Term, ...]]:
        """Subject → its objects under ``p``, in load order (the index :meth:`objects` reads)."""
        index = self._by_subject.get(p)
        return index if index is not None else self._subject_map(p)

    def object_index(self, p: Term) -> dict[Any, tuple[IRI, ...]]:
        """:func:`object_key` of an object → its subjects under ``p``, in load order."""
        index = self._by_object.get(p)
        return index if index is not None else self._object_map(p)

    def object_counts(self, p: Term) -> dict[Any, int]:
        """:func:`object_key` of an object → how many triples of ``p`` it has: the lengths of
        the key's range in the predicate's rows sorted by object, read from the columns. No
        answer rows are made (a count of a look-up; by subject: :meth:`count_table`)."""
        span = self._span(p)
        if span is None:
            return {}
        start, end = span
        columns = self._columns
        if columns.objects[self._predicates[p]] == end - start:
            # every object once (an event's startTime): the rows in any order, each key 1
            ids, lengths = columns.o[start:end], None
        else:
            sorted_keys = columns.o[columns.by_object[start:end]]
            firsts = np.flatnonzero(np.concatenate(([True], sorted_keys[1:] != sorted_keys[:-1])))
            ids, lengths = sorted_keys[firsts], np.diff(np.append(firsts, len(sorted_keys)))
        keys = self._values[ids].tolist()
        if not set(map(type, keys)) <= _NAMES:
            keys = list(map(object_key, keys))
        if lengths is None:
            counts = dict.fromkeys(keys, 1)
        else:
            counts = dict(zip(keys, lengths.tolist(), strict=True))
        if len(counts) < len(keys):  # twins: an IRI and an atom of one text, 0.0 and -0.0
            for key, twin_ids in _twins(keys, ids).items():
                counts[key] = len(self._twin_values(p, twin_ids, by_object=True))
        return counts

    def count(self, p: Term) -> int:
        """How many triples have predicate ``p``."""
        span = self._span(p)
        return 0 if span is None else span[1] - span[0]

    def distinct(self, p: Term, *, objects: bool = False) -> int:
        """How many distinct subjects (or objects) predicate ``p`` has: a planner's estimate,
        counted once by :func:`arrange`."""
        k = self._predicates.get(p) if type(p) in NAME_TYPES else None
        if k is None:
            return 0
        return int((self._columns.objects if objects else self._columns.subjects)[k])

    # -- lazy index building ---------------------------------------------------------------

    def _span(self, p: Term) -> tuple[int, int] | None:
        """The rows of predicate ``p``, or None when the store has none."""
        k = self._predicates.get(p) if type(p) in NAME_TYPES else None
        return None if k is None else (self._offsets[k], self._offsets[k + 1])

    def _subject_map(self, p: Term) -> dict[IRI, tuple[Term, ...]]:
        index = self._index(p, by_object=False, rows=False)
        if index:
            self._by_subject[p] = index
        return index

    def _object_map(self, p: Term) -> dict[Any, tuple[IRI, ...]]:
        index = self._index(p, by_object=True, rows=False)
        if index:
            self._by_object[p] = index
        return index

    def _pair_list(self, p: Term) -> tuple[tuple[IRI, Term], ...]:
        span = self._span(p)
        if span is None:
            return ()
        start, end = span
        with collector_paused():
            found = tuple(
                zip(
                    self._values[self._columns.s[start:end]].tolist(),
                    self._values[self._columns.o[start:end]].tolist(),
                    strict=True,
                )
            )
        self._pairs[p] = found
        return found

    def _index(self, p: Term, *, by_object: bool, rows: bool) -> dict[Any, Any]:
        """The triples of ``p`` grouped by subject (or by :func:`object_key` of the object):
        each key's values (objects, or subjects) in load order, as 1-tuples with ``rows``."""
        grouped = self._groups(p, by_object=by_object, rows=rows)
        if grouped is None:
            return _EMPTY
        key_ids, groups = grouped
        with collector_paused():
            keys = self._values[key_ids].tolist()
            if by_object and not set(map(type, keys)) <= _NAMES:
                keys = list(map(object_key, keys))
            index = dict(zip(keys, groups.tolist(), strict=True))
            if len(index) < len(keys):  # twins: their rows merged, in load order
                for key, ids in _twins(keys, key_ids).items():
                    values = self._twin_values(p, ids, by_object=by_object)
                    found = self._wrapped(values, 1)[values] if rows else self._values[values]
                    index[key] = tuple(found.tolist())
            return index

    def _twin_values(self, p: Term, ids: list[int], *, by_object: bool) -> np.ndarray:
        """The values (subjects, or objects) of the rows of ``p`` whose key (object, or
        subject) is one of ``ids``, in load order (a predicate's rows are in load order)."""
        span = self._span(p)
        assert span is not None  # a twin is a key of p
        columns = self._columns
        keys, values = (columns.o, columns.s) if by_object else (columns.s, columns.o)
        at = np.flatnonzero(np.isin(keys[span[0] : span[1]], ids)) + span[0]
        return values[at]

    def _groups(
        self, p: Term, *, by_object: bool, rows: bool, paired: bool = False
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """The triples of ``p`` grouped by subject (or by object): the keys' term ids
        (ascending) and each key's group, its values (objects, or subjects) in load order,
        as 1-tuples with ``rows`` (``(value, position)`` pairs with ``paired`` too: see
        :meth:`subject_table`) (an object array); None when the store has no ``p``.

        The rows come in key order from :class:`Columns`. A key with one value, most keys of
        most predicates, gets the group of that value that every index shares
        (:meth:`_wrapped`); only keys with several values get a tuple of their own."""
        span = self._span(p)
        if span is None:
            return None
        start, end = span
        columns = self._columns
        order = (columns.by_object if by_object else columns.by_subject)[start:end]
        key_ids, value_ids = (columns.o, columns.s) if by_object else (columns.s, columns.o)
        sorted_keys, sorted_values = key_ids[order], value_ids[order]
        firsts = np.flatnonzero(np.concatenate(([True], sorted_keys[1:] != sorted_keys[:-1])))
        # An index holds no reference cycle; with the collector on, its collections during
        # the build were two thirds of the build's time (1,000 episodes).
        with collector_paused():
            alone = sorted_values[firsts]  # each key's first value: its group when alone
            groups = self._wrapped(alone, 2 if rows else 1, paired)[alone]
            ends = np.append(firsts[1:], len(sorted_values))
            several = np.flatnonzero(ends - firsts > 1)
            if len(several):  # their groups: slices of one tuple of every value, made in C
                items = self._wrapped(sorted_values, 1, paired) if rows else self._values
                values = tuple(items[sorted_values].tolist())
                slices = map(slice, firsts[several].tolist(), ends[several].tolist())
                groups[several] = np.fromiter(
                    map(values.__getitem__, slices), dtype=object, count=len(several)
                )
        return sorted_keys[firsts], groups

    # -- tables by position ----------------------------------------------------------------

    def positions(self) -> dict[Any, int]:
        """Each IRI of the store → its position: 0, 1, … in term id order (load order),
        the index into every table of :meth:`subject_table` and :meth:`members_table`."""
        if self._positions is None:
            with collector_paused():
                kinds = np.fromiter(map(type, self._terms), object, len(self._terms))
                iris = np.flatnonzero(kinds == IRI)  # every type compared in one numpy pass
                at = np.full(len(self._terms), -1, dtype=np.int64)
                at[iris] = np.arange(len(iris))
                self._position_of, self._iri_ids = at, iris
                named = self._values[iris].tolist()
                self._positions = dict(zip(named, range(len(iris)), strict=True))
                atoms = np.flatnonzero(kinds == str)  # noqa: E721 (the IRIs' twins: _term_ids)
                self._atom_ids = dict(
                    zip(self._values[atoms].tolist(), atoms.tolist(), strict=True)
                )
        return self._positions

    def subject_table(self, p: Term, *, paired: bool = False) -> list[Answers]:
        """By position (:meth:`positions`) of a subject: its objects under ``p`` as 1-tuples,
        in load order (a relation's answers; built in one pass, not kept); the last entry,
        and every position without ``p``, is the empty answer.

        With ``paired``, each object beside its own position, ``(o, position)`` (-1 for an
        object that has none: a literal, as :meth:`positions` answers it), in the same order.
        A join that goes on to look the object up in other tables reads its position here,
        where the loop is, instead of probing :meth:`positions` for it: a random probe in a
        dict of every IRI, which outgrows the processor's caches (at 50,000 episodes, 900,000
        IRIs: half the time of a loop over the events' types)."""
        grouped = self._groups(p, by_object=False, rows=True, paired=paired)
        key_ids, groups = grouped if grouped is not None else (np.zeros(0, np.int32), None)
        return self._table(key_ids, groups)

    def count_table(self, p: Term) -> Sequence[int]:
        """By position of a subject: how many triples of ``p`` it has (0 for the last entry
        and every position without ``p``), read from the columns, no answers made (see
        :func:`int_table`)."""
        span = self._span(p)
        counts = np.zeros(len(self.positions()) + 1, dtype=np.int64)
        if span is not None:
            subjects = self._columns.s[span[0] : span[1]]
            np.add.at(counts, self.subject_positions(subjects)[0], 1)
        return int_table(counts)

    def member_flags(self, p: Term, o: Term) -> bytes:
        """By position of a subject: 1 when ``(s, p, o)`` is in the store, else 0 (the count
        of a membership test, a byte each: see :func:`int_table`)."""
        flags = np.zeros(len(self.positions()) + 1, dtype=np.uint8)
        flags[self.subject_positions(self._subject_ids(p, o))[0]] = 1
        return flags.tobytes()

    def members_table(self, p: Term, o: Term) -> list[Answers]:
        """By position of a subject: ``((),)`` when ``(s, p, o)`` is in the store, else the
        empty answer (a membership test's table)."""
        one = np.empty(1, dtype=object)
        one[0] = ((),)
        return self._table(self._subject_ids(p, o), one)

    def _subject_ids(self, p: Term, o: Term) -> np.ndarray:
        """The term ids of the subjects of ``(_, p, o)``: for a name, the ranges of its terms
        (an IRI, an atom of its text) in the predicate's rows by object (no index of every
        object of ``p``), for a literal from that index."""
        span = self._span(p)
        if span is None:
            return np.zeros(0, np.int32)
        if type(o) not in NAME_TYPES:
            subjects = map(self.positions().__getitem__, self.subjects(p, o))
            return self._iri_ids[np.fromiter(subjects, dtype=np.int64)]
        columns = self._columns
        order = columns.by_object[span[0] : span[1]]
        sorted_objects = columns.o[order]
        found = [np.zeros(0, np.int32)]
        for o_id in self._term_ids(o):
            first, last = np.searchsorted(sorted_objects, [o_id, o_id + 1])
            found.append(columns.s[order[first:last]])
        return np.concatenate(found)

    def _table(self, key_ids: np.ndarray, groups: Any) -> list[Answers]:
        positions = self.positions()
        table = np.empty(len(positions) + 1, dtype=object)
        table.fill(_NO_VALUES)
        if len(key_ids):
            at, placed = self.subject_positions(key_ids)
            table[at] = groups[placed] if len(groups) == len(key_ids) else groups
        with collector_paused():
            return table.tolist()

    def subject_positions(self, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The positions of the subjects ``ids`` that have one, and which of ``ids`` those
        are. A store made by hand may have an atom subject, which has none: its -1 would
        write the last entry of a table, the one every key without a position reads."""
        at = self._position_of[ids]
        placed = at >= 0
        return at[placed], placed

    def _wrapped(self, ids: np.ndarray, depth: int, paired: bool = False) -> np.ndarray:
        """By term id: ``(term,)`` (depth 1) or ``((term,),)`` (depth 2), made for ``ids``
        where not made yet, once per store; with ``paired``, ``(term, position)`` and
        ``((term, position),)`` (:meth:`subject_table` paired).

        Every index shares them: a term's answer row ``(term,)`` and the group of a key whose
        one value it is are the same object in every predicate's indexes. Fewer objects to
        make, and fewer for Python's collector to walk: a tuple holding an IRI (an instance
        of a Python class, so tracked) is never untracked, and every full collection walks it
        for the store's life."""
        kept = self._wraps.get((depth, paired))
        if kept is None:
            empty = (np.empty(len(self._terms), dtype=object), np.zeros(len(self._terms), bool))
            kept = self._wraps[depth, paired] = empty
        table, made = kept
        wanted = np.zeros(len(made), dtype=bool)
        wanted[ids] = True
        missing = np.flatnonzero(wanted & ~made)
        if len(missing):
            rows: Iterator[tuple[Any, ...]]
            if depth == 2:
                rows = zip(self._wrapped(missing, 1, paired)[missing])
            elif paired:
                rows = zip(self._values[missing], self._term_positions(missing), strict=True)
            else:
                rows = zip(self._values[missing])
            table[missing] = np.fromiter(rows, dtype=object, count=len(missing))
            made[missing] = True
        return table

    def _term_positions(self, ids: np.ndarray) -> list[int]:
        """The position of each term of ``ids`` as ``positions().get(term, -1)`` of a name
        gives it (an atom finds the IRI of its text), -1 for any other term."""
        positions = self.positions()
        at = self._position_of[ids]
        found = at.tolist()
        for k in np.flatnonzero(at < 0).tolist():
            term = self._terms[ids[k]]
            if type(term) in NAME_TYPES:
                found[k] = positions.get(term, -1)
        return found

    def _decoded_in_load_order(self) -> Iterator[Triple]:
        terms, columns = self._terms, self._columns
        rows = columns.load_order
        predicates = np.repeat(columns.predicates, np.diff(columns.offsets))
        for s, p, o in zip(
            columns.s[rows].tolist(),
            predicates[rows].tolist(),
            columns.o[rows].tolist(),
            strict=True,
        ):
            yield (terms[s], terms[p], terms[o])

    def _key_groups(self, by_object: bool) -> _KeyGroups:
        """The rows grouped by subject (or by object), made on the first look-up without a
        predicate (:class:`_KeyGroups`)."""
        groups = self._key_grouping[by_object]
        if groups is None:
            columns = self._columns
            rows = columns.load_order
            predicates = np.repeat(columns.predicates, np.diff(columns.offsets))[rows]
            keys = (columns.o if by_object else columns.s)[rows]
            first, second = (
                (columns.s[rows], predicates) if by_object else (predicates, columns.o[rows])
            )
            groups = _KeyGroups(keys, first, second, len(self._terms))
            self._key_grouping[by_object] = groups
        return groups

    def _key_pairs(self, value: Term, *, by_object: bool) -> tuple[tuple[Any, Any], ...]:
        """The pairs of :meth:`subject_pairs` (or :meth:`object_pairs`) of ``value``: the
        rows of its terms (:meth:`_term_ids`) in its group, decoded once and kept."""
        key = object_key(value)
        made = self._key_pairs_made[by_object]
        found = made.get(key)
        if found is None:
            groups = self._key_groups(by_object)
            found = made[key] = groups.pairs(self._terms, self._term_ids(value))
        return found

    def _term_ids(self, value: Term) -> list[int]:
        """The ids of the terms that unification takes for ``value`` (its :func:`object_key`):
        a name's IRI (from :meth:`positions`) and its atom; a literal's term, or two (0.0 and
        -0.0). The atoms are found with the positions, the literals by a pass over the terms
        on the first look-up of one."""
        if type(value) not in NAME_TYPES:
            if self._literal_ids is None:
                self._literal_ids = {}
                with collector_paused():
                    for i, term in enumerate(self._terms):
                        if type(term) not in NAME_TYPES:
                            self._literal_ids.setdefault(object_key(term), []).append(i)
            return self._literal_ids.get(object_key(value), [])
        ids = []
        position = self.positions().get(value)
        if position is not None:
            ids.append(int(self._iri_ids[position]))
        atom = self._atom_ids.get(value)  # made with the positions
        if atom is not None:
            ids.append(atom)
        return ids


class _KeyGroups:
    """A store's rows grouped by the term id of one column (the subject, or the object), in
    load order within a term: the rows of term ``t`` are ``starts[t] : starts[t + 1]`` of
    ``first`` and ``second`` (the other two columns' ids, in the order the pairs name them)
    and of ``ranks`` (their places in load order).

    The look-ups with neither the predicate nor the other side bound read it, one term's
    slice at a time: made with one stable sort of a column in load order (nearly sorted:
    term ids are given in order of first appearance; 0.05 s for the subjects of 4.4 million
    triples), where an index of every key's decoded pairs took 4.8 s to answer one subject.
    """

    def __init__(
        self, keys: np.ndarray, first: np.ndarray, second: np.ndarray, term_count: int
    ) -> None:
        self.ranks = np.argsort(keys, kind="stable")
        self.first = first[self.ranks]
        self.second = second[self.ranks]
        self.starts: list[int] = [0, *np.cumsum(np.bincount(keys, minlength=term_count)).tolist()]

    def pairs(self, terms: Sequence[Term], ids: list[int]) -> tuple[tuple[Any, Any], ...]:
        """The decoded ``(first, second)`` pairs of the rows of the terms ``ids``, in load
        order."""
        if not ids:
            return ()
        starts = self.starts
        if len(ids) == 1:
            a, b = starts[ids[0]], starts[ids[0] + 1]
            first, second = self.first[a:b], self.second[a:b]
        else:  # several terms of one key: their rows merged back into load order
            at = np.concatenate([np.arange(starts[i], starts[i + 1]) for i in ids])
            at = at[np.argsort(self.ranks[at])]
            first, second = self.first[at], self.second[at]
        return tuple(zip(decode(terms, first), decode(terms, second), strict=True))


def _twins(keys: list[Any], ids: np.ndarray) -> dict[Any, list[int]]:
    """The keys that stand for several terms (equal as keys: an IRI and an atom of one text,
    0.0 and -0.0), each with its terms' ids."""
    by_key: dict[Any, list[int]] = {}
    for key, term_id in zip(keys, ids.tolist(), strict=True):
        by_key.setdefault(key, []).append(term_id)
    return {key: found for key, found in by_key.items() if len(found) > 1}


def int_table(counts: np.ndarray) -> Sequence[int]:
    """A table of small counts as ``bytes`` (an item is a Python int): a byte an entry,
    where a list holds a pointer to an int object, so the entries a join reads share the
    processor's cache lines, and Python's collector has nothing to walk (a list of 900,000
    entries is walked at every collection of its generation); a list when a count passes
    255."""
    if len(counts) and int(counts.max()) > 255:
        return counts.tolist()
    return counts.astype(np.uint8).tobytes()


def decode(terms: Sequence[Any], ids: np.ndarray) -> tuple[Any, ...]:
    """The items of ``terms`` at ``ids``, looked up in C by one itemgetter call."""
    if len(ids) < 2:
        return tuple(terms[i] for i in ids.tolist())
    return operator.itemgetter(*ids.tolist())(terms)


def _unique_rows_in_order(triples: np.ndarray) -> np.ndarray:
    """The rows without repeats, each at its first position: a stable sort brings a row's
    repeats after it. Rows are sorted as one int64 each when their ids fit in 21 bits (4.4M
    rows of 50,000 episodes: 0.08 s, against 1.7 s for the rows as 12-byte strings)."""
    if len(triples) == 0:
        return triples
    if int(triples.max()) < 1 << 21:
        wide = triples.astype(np.int64)
        keys = (wide[:, 0] << 42) | (wide[:, 1] << 21) | wide[:, 2]
    else:
        keys = np.ascontiguousarray(triples).view(np.dtype((np.void, triples.dtype.itemsize * 3)))
        keys = keys.ravel()
    order = np.argsort(keys, kind="stable")
    in_order = keys[order]
    repeats = order[1:][in_order[1:] == in_order[:-1]]
    if len(repeats) == 0:
        return triples
    keep = np.ones(len(triples), dtype=bool)
    keep[repeats] = False
    return triples[keep]
