"""The standard order of terms, as SWI-Prolog 9 orders them: Var < Number < String < Atom <
Compound (SWI's manual lists atoms before strings, but ``msort([a, "a"], L)`` gives
``["a", a]``: the engine follows what SWI does, since answers must come out in the same order).

Numbers compare by value (a float before an integer of the same value); strings and atoms
alphabetically (IRIs sort with the atoms, by their full text); compounds by arity, then name,
then arguments from left to right.
"""

from __future__ import annotations

from functools import cmp_to_key
from typing import Any

from vrdemo.logic.terms import IRI, String, Term, Var, deref


def rank(t: Term) -> int:
    tt = type(t)
    if tt is Var:
        return 0
    if tt is int or tt is float:
        return 1
    if tt is String:
        return 2
    if tt is tuple:
        return 4
    return 3  # atoms and IRIs


RATIONAL_AFTER = 50_000
"""Pairs of compounds one comparison takes on before it remembers them: two cyclic terms
(``X = f(X), Y = f(Y), X == Y``) would otherwise be compared round their cycles for ever.
A pair met again is being compared already, further up, and counts as equal here."""


def compare(a: Term, b: Term, ages: dict[Var, int] | None = None) -> int:
    """-1, 0 or 1 as ``a`` comes before, equals or comes after ``b`` in the standard order.
    Variables compare by address; or, given ``ages``, by age (SWI-Prolog's variables sort
    by age: bagof/3 relies on it)."""
    stack = [(a, b)]
    compounds = 0
    seen: set[tuple[int, int]] | None = None
    while stack:
        a, b = stack.pop()
        a, b = deref(a), deref(b)
        if a is b:
            continue
        ra, rb = rank(a), rank(b)
        if ra != rb:
            return -1 if ra < rb else 1
        if ra == 0:
            if ages is not None and a in ages and b in ages:
                return -1 if ages[a] < ages[b] else 1
            return -1 if id(a) < id(b) else 1
        if ra == 1:
            if a != b:
                return -1 if a < b else 1
            if type(a) is not type(b):
                return -1 if type(a) is float else 1
            continue
        if ra == 4:
            if len(a) != len(b):
                return -1 if len(a) < len(b) else 1
            if a[0] != b[0]:
                return -1 if a[0] < b[0] else 1
            compounds += 1
            if compounds > RATIONAL_AFTER:
                if seen is None:
                    seen = set()
                pair = (id(a), id(b))
                if pair in seen:
                    continue
                seen.add(pair)
            stack.extend(reversed(list(zip(a[1:], b[1:], strict=True))))
            continue
        sa, sb = str.__str__(a), str.__str__(b)
        if sa != sb:
            return -1 if sa < sb else 1
    return 0


sort_key: Any = cmp_to_key(compare)

ATOM_TYPES = frozenset({str, IRI})
INTEGER_TYPES = frozenset({int})


def natively_ordered(items: list[Term]) -> bool:
    """Whether every item is an atom, or every one an integer: then Python's own order and
    equality are the standard order's (atoms by their text, an IRI's full text), and a
    native sort is ~20 times faster than a :func:`compare` per pair."""
    kinds = set(map(type, items))
    return kinds <= ATOM_TYPES or kinds <= INTEGER_TYPES


def standard_sorted(items: list[Term]) -> list[Term]:
    """``items`` in the standard order, stably (``msort/2``)."""
    return sorted(items) if natively_ordered(items) else sorted(items, key=sort_key)


def sorted_unique(items: list[Term], ages: dict[Var, int] | None = None) -> list[Term]:
    """``items`` in standard order without duplicates (variables by ``ages``, if given):
    ``sort/2``, ``setof/3``, ``aggregate_all(set(…))``."""
    out: list[Term] = []
    if ages is None and natively_ordered(items):
        for item in sorted(items):
            if not out or out[-1] != item:
                out.append(item)
        return out
    key = sort_key if ages is None else cmp_to_key(lambda x, y: compare(x, y, ages))
    for item in sorted(items, key=key):
        if not out or compare(out[-1], item, ages) != 0:
            out.append(item)
    return out
