"""An immutable triple store: decoded terms, int columns, and lazy per-predicate indexes.

The rule engine asks three kinds of question millions of times in a query over thousands of
episodes: the objects of a subject under a predicate (S, P bound), the subjects with a given
object under a predicate (P, O bound), and all pairs of a predicate (P bound). Each is one
dict lookup on an index built the first time its predicate is asked for: the index maps a
decoded subject (or object) straight to a tuple of decoded values, so a call costs a dict
probe and returns a ready tuple, with no decoding and no numpy on the hot path.

Triples are kept in load order (file order, then the parser's order within a file) with
duplicates removed (the first stays), and every answer lists its values in that order, as
SWI-Prolog's rdf_db does (tests/kb/test_swipl.py checks it). Values are typed exactly as the
engine compares them: the IRI 'x', the string "x" and the atom x are three different values,
as are 1 and 1.0.
"""

from __future__ import annotations

import operator
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from vrdemo.logic.memory import collector_paused
from vrdemo.logic.relation import Answers
from vrdemo.logic.terms import IRI, NAME_TYPES, Term

Triple = tuple[Term, Term, Term]
_NO_VALUES: tuple[Term, ...] = ()
_EMPTY: dict[Any, tuple[Term, ...]] = {}


def object_key(value: Term) -> Any:
    """How an object is looked up: an IRI as itself, anything else with its type, so that
    equal-comparing values of different types (IRI and String, 1 and 1.0) stay apart."""
    return value if type(value) in NAME_TYPES else (type(value), value)


def _same(a: Term, b: Term) -> bool:
    return type(a) is type(b) and a == b


class TripleStore:
    """Triples over decoded terms; see the module docstring for the ordering guarantees.

    ``terms[i]`` is the decoded value of term id ``i``; ``triples`` is an (n, 3) int array of
    (s, p, o) ids in load order. Subjects and predicates must be IRIs.
    """

    def __init__(self, terms: list[Term], triples: np.ndarray) -> None:
        triples = _unique_rows_in_order(np.asarray(triples, dtype=np.int32).reshape(-1, 3))
        self._in_load_order = triples  # for the rare patterns without P
        triples = triples[np.argsort(triples[:, 1], kind="stable")]
        self._terms = terms
        self._s = np.ascontiguousarray(triples[:, 0])
        self._p = np.ascontiguousarray(triples[:, 1])
        self._o = np.ascontiguousarray(triples[:, 2])
        predicate_ids, starts = np.unique(self._p, return_index=True)
        ends = [*starts[1:].tolist(), len(self._p)] if len(starts) else []
        self._ranges: dict[IRI, tuple[int, int]] = {
            terms[pid]: (start, end)
            for pid, start, end in zip(predicate_ids.tolist(), starts.tolist(), ends, strict=True)
        }
        self._by_subject: dict[IRI, dict[IRI, tuple[Term, ...]]] = {}
        self._by_object: dict[IRI, dict[Any, tuple[IRI, ...]]] = {}
        self._pairs: dict[IRI, tuple[tuple[IRI, Term], ...]] = {}
        self._distinct: dict[tuple[IRI, bool], int] = {}
        self._wraps: tuple[list[Any], list[Any]] = ([None] * len(terms), [None] * len(terms))
        self._wrap_made = (np.zeros(len(terms), bool), np.zeros(len(terms), bool))
        self._subject_index: dict[IRI, tuple[tuple[IRI, Term], ...]] | None = None
        self._object_index: dict[Any, tuple[tuple[IRI, IRI], ...]] | None = None

    def __len__(self) -> int:
        return len(self._p)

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
            if type(s) not in NAME_TYPES:
                return
            for predicate, value in self._subjects().get(s, _NO_VALUES):
                if o is None or _same(value, o):
                    yield (s, predicate, value)
        elif o is not None:
            for subject, predicate in self._objects().get(object_key(o), _NO_VALUES):
                yield (subject, predicate, o)
        else:
            yield from self._decoded_in_load_order()

    def contains(self, s: Term, p: Term, o: Term) -> bool:
        """Whether the ground triple is in the store."""
        return any(_same(value, o) for value in self.objects(s, p))

    def predicates(self) -> tuple[IRI, ...]:
        """Every predicate in the store."""
        return tuple(self._ranges)

    # -- for relations (vrdemo.kb.relations) ------------------------------------------------

    def subject_rows(self, p: Term) -> dict[Any, Answers]:
        """Subject → its objects under ``p`` as 1-tuples, in load order (a relation's
        answers; built in one pass, not kept)."""
        return self._index(p, by_object=False, rows=True)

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

    def count(self, p: Term) -> int:
        """How many triples have predicate ``p``."""
        span = self._ranges.get(p) if type(p) in NAME_TYPES else None
        return 0 if span is None else span[1] - span[0]

    def distinct(self, p: Term, *, objects: bool = False) -> int:
        """How many distinct subjects (or objects) predicate ``p`` has: a planner's estimate,
        counted on the id columns without building an index."""
        span = self._ranges.get(p) if type(p) in NAME_TYPES else None
        if span is None:
            return 0
        found = self._distinct.get((p, objects))
        if found is None:
            column = (self._o if objects else self._s)[span[0] : span[1]]
            found = self._distinct[(p, objects)] = len(np.unique(column))
        return found

    # -- lazy index building ---------------------------------------------------------------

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
        span = self._ranges.get(p) if type(p) in NAME_TYPES else None
        if span is None:
            return ()
        start, end = span
        terms = self._terms
        with collector_paused():
            found = tuple(
                zip(
                    decode(terms, self._s[start:end]),
                    decode(terms, self._o[start:end]),
                    strict=True,
                )
            )
        self._pairs[p] = found
        return found

    def _index(self, p: Term, *, by_object: bool, rows: bool) -> dict[Any, Any]:
        """The triples of ``p`` grouped by subject (or by :func:`object_key` of the object):
        each key's values (objects, or subjects) in load order, as 1-tuples with ``rows``.

        The triples of ``p`` are sorted by key (a stable sort keeps load order within a key).
        A key with one value, most keys of most predicates, gets the group of that value that
        every index shares (:meth:`_wrapped`); only keys with several values get a tuple of
        their own."""
        span = self._ranges.get(p) if type(p) in NAME_TYPES else None
        if span is None:
            return _EMPTY
        start, end = span
        key_ids, value_ids = (self._o, self._s) if by_object else (self._s, self._o)
        keys_in_span = key_ids[start:end]
        order = np.argsort(keys_in_span, kind="stable")
        sorted_keys = keys_in_span[order]
        sorted_values = value_ids[start:end][order]
        firsts = np.flatnonzero(np.concatenate(([True], sorted_keys[1:] != sorted_keys[:-1])))
        # An index holds no reference cycle; with the collector on, its collections during
        # the build were two thirds of the build's time (1,000 episodes).
        with collector_paused():
            keys = decode(self._terms, sorted_keys[firsts])
            if by_object:
                keys = tuple(map(object_key, keys))
            alone = sorted_values[firsts]  # each key's first value: its group when alone
            groups: Sequence[Any] = decode(self._wrapped(alone, 2 if rows else 1), alone)
            if len(firsts) < len(sorted_values):  # some keys have several values
                groups = several_values = list(groups)
                values = decode(
                    self._wrapped(sorted_values, 1) if rows else self._terms, sorted_values
                )
                sizes = np.diff(np.append(firsts, len(sorted_values)))
                several = np.flatnonzero(sizes > 1)
                starts, counts = firsts[several].tolist(), sizes[several].tolist()
                for k, first, size in zip(several.tolist(), starts, counts, strict=True):
                    several_values[k] = values[first : first + size]
            return dict(zip(keys, groups, strict=True))

    def _wrapped(self, ids: np.ndarray, depth: int) -> list[Any]:
        """By term id: ``(term,)`` (depth 1) or ``((term,),)`` (depth 2), made for ``ids``
        where not made yet, once per store.

        Every index shares them: a term's answer row ``(term,)`` and the group of a key whose
        one value it is are the same object in every predicate's indexes. Fewer objects to
        make, and fewer for Python's collector to walk: a tuple holding an IRI (an instance
        of a Python class, so tracked) is never untracked, and every full collection walks it
        for the store's life."""
        table, made = self._wraps[depth - 1], self._wrap_made[depth - 1]
        missing = np.unique(ids[~made[ids]])
        if len(missing):
            inner = self._terms if depth == 1 else self._wrapped(missing, 1)
            wraps = zip(decode(inner, missing))
            for term_id, wrapped in zip(missing.tolist(), wraps, strict=True):
                table[term_id] = wrapped
            made[missing] = True
        return table

    def _decoded_in_load_order(self) -> Iterator[Triple]:
        terms = self._terms
        rows = self._in_load_order
        for s, p, o in zip(
            rows[:, 0].tolist(), rows[:, 1].tolist(), rows[:, 2].tolist(), strict=True
        ):
            yield (terms[s], terms[p], terms[o])

    def _subjects(self) -> dict[IRI, tuple[tuple[IRI, Term], ...]]:
        if self._subject_index is None:
            index: dict[IRI, list[tuple[IRI, Term]]] = {}
            for subject, predicate, value in self._decoded_in_load_order():
                index.setdefault(subject, []).append((predicate, value))
            self._subject_index = {k: tuple(v) for k, v in index.items()}
        return self._subject_index

    def _objects(self) -> dict[Any, tuple[tuple[IRI, IRI], ...]]:
        if self._object_index is None:
            index: dict[Any, list[tuple[IRI, IRI]]] = {}
            for subject, predicate, value in self._decoded_in_load_order():
                index.setdefault(object_key(value), []).append((subject, predicate))
            self._object_index = {k: tuple(v) for k, v in index.items()}
        return self._object_index


def decode(terms: Sequence[Any], ids: np.ndarray) -> tuple[Any, ...]:
    """The items of ``terms`` at ``ids``, looked up in C by one itemgetter call."""
    if len(ids) < 2:
        return tuple(terms[i] for i in ids.tolist())
    return operator.itemgetter(*ids.tolist())(terms)


def _unique_rows_in_order(triples: np.ndarray) -> np.ndarray:
    """The rows without repeats, each at its first position."""
    if len(triples) == 0:
        return triples
    rows = np.ascontiguousarray(triples).view(np.dtype((np.void, triples.dtype.itemsize * 3)))
    _, first = np.unique(rows.ravel(), return_index=True)
    if len(first) == len(triples):
        return triples
    return triples[np.sort(first)]
