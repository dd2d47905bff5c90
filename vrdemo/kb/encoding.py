"""Dictionary encoding of RDF terms: each distinct decoded term gets an integer id.

Terms are decoded once, to the values the rule engine works with (vrdemo.logic.terms):

==============================================  ===========================================
RDF term                                        decoded value
==============================================  ===========================================
IRI                                             :class:`IRI`
blank node                                      :class:`IRI` ``_:<file tag>_<n>``
xsd integer types (integer, int, long, …)       ``int``
xsd:double, xsd:float, xsd:decimal              ``float``
xsd:boolean                                     the atom ``'true'`` or ``'false'`` (``str``)
xsd:string, plain, language-tagged, any other   :class:`String` of the lexical form
ill-typed numeric or boolean literal            :class:`String` of the lexical form
==============================================  ===========================================

Language tags and non-numeric datatypes are dropped: two literals that decode to the same
value are one term. An id is only meaningful inside one :class:`TermTable`; tables keep their
terms sorted by kind (IRIs, strings, atoms, integers, floats) so that decoding a cached table
is one ``map`` per kind instead of a Python loop with a branch per term.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np

from vrdemo.kb.vocabulary import XSD
from vrdemo.logic.terms import String, Term, iris_of

KIND_IRI: Final = 0
KIND_STRING: Final = 1
KIND_ATOM: Final = 2
KIND_INT: Final = 3
KIND_FLOAT: Final = 4

Key = tuple[int, str | int | float]
"""A term as (kind, value): the dictionary key, distinct for IRI 'x', String 'x', 1 and 1.0."""

_INTEGER_TYPES: Final = frozenset(
    XSD + name
    for name in (
        *("integer", "int", "long", "short", "byte"),
        *("nonNegativeInteger", "positiveInteger", "negativeInteger", "nonPositiveInteger"),
        *("unsignedLong", "unsignedInt", "unsignedShort", "unsignedByte"),
    )
)
_FLOAT_TYPES: Final = frozenset(XSD + name for name in ("double", "float", "decimal"))
_BOOLEAN: Final = XSD + "boolean"
_BOOLEAN_ATOMS: Final = {"true": "true", "1": "true", "false": "false", "0": "false"}


def lexical_key(lexical: str, datatype: str | None) -> Key:
    """The key of a literal given by its lexical form and its datatype IRI (None, or
    ``xsd:string``/``rdf:langString`` for a plain literal)."""
    if datatype is None:
        return (KIND_STRING, lexical)
    try:
        if datatype in _INTEGER_TYPES:
            value = int(lexical.strip())
            # Cached as int64; a larger integer stays a string rather than wrapping around.
            return (KIND_INT, value) if -(2**63) <= value < 2**63 else (KIND_STRING, lexical)
        if datatype in _FLOAT_TYPES:
            return (KIND_FLOAT, float(lexical.strip()))
    except ValueError:
        return (KIND_STRING, lexical)
    if datatype == _BOOLEAN:
        atom = _BOOLEAN_ATOMS.get(lexical.strip())
        return (KIND_STRING, lexical) if atom is None else (KIND_ATOM, atom)
    return (KIND_STRING, lexical)


@dataclass(frozen=True)
class TermTable:
    """Terms sorted by kind: ids ``0 … len(iris)-1`` are IRIs, then strings, atoms, ints, floats."""

    iris: list[str]
    strings: list[str]
    atoms: list[str]
    ints: np.ndarray
    floats: np.ndarray

    def __len__(self) -> int:
        return (
            len(self.iris) + len(self.strings) + len(self.atoms) + len(self.ints) + len(self.floats)
        )

    def decode(self) -> list[Term]:
        """The decoded terms, indexed by id."""
        terms: list[Term] = iris_of(self.iris)
        terms.extend(map(String, self.strings))
        terms.extend(self.atoms)
        terms.extend(self.ints.tolist())
        terms.extend(float(x) for x in self.floats.tolist())
        return terms

    def keys(self) -> list[Key]:
        """The keys of the terms, indexed by id."""
        keys: list[Key] = [(KIND_IRI, x) for x in self.iris]
        keys.extend((KIND_STRING, x) for x in self.strings)
        keys.extend((KIND_ATOM, x) for x in self.atoms)
        keys.extend((KIND_INT, x) for x in self.ints.tolist())
        keys.extend((KIND_FLOAT, float(x)) for x in self.floats.tolist())
        return keys

    @staticmethod
    def empty() -> TermTable:
        return TermTable([], [], [], np.zeros(0, np.int64), np.zeros(0, np.float64))


class TermEncoder:
    """Assigns ids to keys as files are added; :meth:`compact` gives a kind-sorted table."""

    def __init__(self, keys: list[Key] | None = None) -> None:
        self.keys: list[Key] = list(keys or [])
        self.ids: dict[Key, int] = {key: i for i, key in enumerate(self.keys)}

    def encode(self, local_keys: list[Key], local_triples: np.ndarray) -> np.ndarray:
        """Global ids for triples given with ids into ``local_keys``."""
        ids = self.ids
        keys = self.keys
        remap = np.empty(len(local_keys), dtype=np.int64)
        for i, key in enumerate(local_keys):
            term_id = ids.get(key)
            if term_id is None:
                term_id = ids[key] = len(keys)
                keys.append(key)
            remap[i] = term_id
        return remap[local_triples].astype(np.int32) if len(local_keys) else local_triples

    def compact(self, triples: np.ndarray) -> tuple[TermTable, np.ndarray]:
        """Drop terms no triple uses, sort the rest by kind, renumber the triples."""
        used = np.unique(triples)
        kinds = np.fromiter((self.keys[i][0] for i in used.tolist()), np.int8, len(used))
        order = used[np.argsort(kinds, kind="stable")]
        renumber = np.full(len(self.keys), -1, dtype=np.int32)
        renumber[order] = np.arange(len(order), dtype=np.int32)
        by_kind: dict[int, list[str | int | float]] = {k: [] for k in range(5)}
        for i in order.tolist():
            kind, value = self.keys[i]
            by_kind[kind].append(value)
        table = TermTable(
            iris=[str(x) for x in by_kind[KIND_IRI]],
            strings=[str(x) for x in by_kind[KIND_STRING]],
            atoms=[str(x) for x in by_kind[KIND_ATOM]],
            ints=np.array(by_kind[KIND_INT], dtype=np.int64),
            floats=np.array(by_kind[KIND_FLOAT], dtype=np.float64),
        )
        return table, renumber[triples]
