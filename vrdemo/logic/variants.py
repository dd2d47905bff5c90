"""Variant keys: hashable keys that are equal for two terms exactly when the terms are the
same up to the renaming of their variables (tabling looks tables up by them).

Python would take ``1`` and ``1.0`` for one key, and an atom and a string of the same text:
those constants are tagged in a key, so that the keys are as exact as unification.
"""

from __future__ import annotations

from typing import Any

from vrdemo.logic.terms import IRI, Term, Var

VARIABLE = object()  # marks a variable in a variant key
TAGGED = object()  # marks a constant of a type Python would confuse with another


def variant_of(term: Term) -> tuple[Any, tuple[Var, ...]]:
    """A hashable key equal for two terms exactly when they are variants of each other, and
    the term's distinct unbound variables in order of first appearance.

    Variables become ``(VARIABLE, n)``; types that Python would confuse (``1`` and ``1.0``,
    an atom and a string of the same text) are tagged. A key whose tuples all start with a
    name (no variable, no tag) is the ground term itself.
    """
    numbering: dict[Var, int] = {}

    def key(t: Term) -> Any:
        while type(t) is Var:
            if t.ref is None:
                n = numbering.get(t)
                if n is None:
                    n = numbering[t] = len(numbering)
                return (VARIABLE, n)
            t = t.ref
        tt = type(t)
        if tt is tuple:
            return tuple([t[0], *[key(a) for a in t[1:]]])
        if tt is str or tt is int or tt is IRI:  # an IRI is an atom
            return t
        return (TAGGED, tt.__name__, t)

    return key(term), tuple(numbering)


def variant_key(term: Term) -> Any:
    return variant_of(term)[0]


def resolve(term: Term) -> Term:
    """The term with every bound variable replaced by its value (unbound ones stay)."""
    while type(term) is Var:
        if term.ref is None:
            return term
        term = term.ref
    if type(term) is tuple:
        return (term[0], *[resolve(a) for a in term[1:]])
    return term


def is_plain(key: Any) -> bool:
    """Whether a variant key is itself the (ground) term it stands for: no variables and no
    tagged constants, so a tabled answer can be stored as its key."""
    stack = [key]
    while stack:
        t = stack.pop()
        c = t.__class__
        if c is tuple:
            if t[0].__class__ is not str:
                return False
            stack.extend(t[1:])
        elif c is not str and c is not int and c is not IRI:
            return False
    return True
