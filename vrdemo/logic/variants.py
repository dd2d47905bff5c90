"""Walking whole terms: copies (``copy_term/2``, findall's templates, tabled answers) and
variant keys (tabling looks tables up by them).

Each walker has a fast path for the terms the engine meets all the time (small, shallow,
acyclic): a plain recursion over a few thousand nodes at most. A term past that (deep,
big, shared or cyclic) is walked again by :func:`rebuild`, an explicit-stack walk that never
recurses in Python, visits each shared subterm once (``X1 = f(X0, X0), X2 = f(X1, X1), …``
is linear, not exponential) and ties a cyclic term's copy into the same cycle
(``X = f(X), copy_term(X, Y)`` gives ``Y = f(Y)``), as SWI-Prolog copies them.

Variant keys: two terms get equal keys exactly when they are the same up to the renaming
of their variables. Python would take ``1`` and ``1.0`` for one key, and an atom and a
string of the same text: those constants are tagged in a key, so that the keys are as
exact as unification. A cyclic term has no variant key (tabling one is a type error).
A key nested deeper than :data:`KEY_DEPTH` is a :class:`DeepKey` (Python would crash hashing
it as nested tuples).
"""

from __future__ import annotations

from typing import Any

from vrdemo.logic.errors import PrologError
from vrdemo.logic.terms import IRI, Term, Var

VARIABLE = object()  # marks a variable in a variant key
TAGGED = object()  # marks a constant of a type Python would confuse with another

FAST_NODES = 600
"""How much the fast recursive walks take (the arities of the compounds they visit, plus
one each) before they hand the term to the careful walk: well under Python's recursion
limit however the term is shaped, and small enough that a shared term cannot make them
exponential."""


KEY_DEPTH = 1000
"""The deepest a key may be as nested tuples. Python hashes a tuple by recursion in C,
unguarded by the recursion limit: a key as deep as a list of 300,000 elements crashes the
process when it is hashed (a dict or set look-up). A deeper key is a :class:`DeepKey`."""


class DeepKey:
    """A key nested deeper than :data:`KEY_DEPTH`: hashed and compared as its flat pre-order
    (each tuple marked with its length), which Python hashes without recursion. Equal for two
    deep terms exactly when their nested keys would be; never equal to a tuple key (a term
    deep enough for this is never keyed any other way). ``term`` is the term it stands for."""

    __slots__ = ("flat", "hash", "term")

    def __init__(self, key: Any, term: Term) -> None:
        flat: list[Any] = []
        stack = [key]
        while stack:
            t = stack.pop()
            if t.__class__ is tuple:
                flat.append(NESTED)
                flat.append(len(t))
                stack.extend(reversed(t))
            else:
                flat.append(t)
        self.flat = tuple(flat)
        self.hash = hash(self.flat)
        self.term = term

    def __hash__(self) -> int:
        return self.hash

    def __eq__(self, other: object) -> bool:
        return other.__class__ is DeepKey and other.hash == self.hash and other.flat == self.flat

    def __repr__(self) -> str:
        return f"DeepKey({len(self.flat)} items)"


NESTED = object()  # marks the start of a tuple in a DeepKey's flat pre-order


def deeper_than(key: Any, limit: int) -> bool:
    """Whether tuples nest more than ``limit`` deep in ``key`` (an explicit stack)."""
    stack = [(key, 1)]
    while stack:
        t, depth = stack.pop()
        if depth > limit:
            return True
        stack.extend((a, depth + 1) for a in t if a.__class__ is tuple)
    return False


class TooBig(Exception):
    """The fast path's signal that a term needs the careful walk."""


def copy_term(term: Term) -> Term:
    """A copy with bindings resolved; unbound variables become fresh ones (shared alike)."""
    while type(term) is Var and term.ref is not None:
        term = term.ref
    if type(term) is not tuple and type(term) is not Var:
        return term  # a constant: nothing to copy
    try:
        return copy_small(term, {}, [FAST_NODES])
    except TooBig:
        return rebuild(term, fresh=True)


def copy_small(t: Term, mapping: dict[Var, Var], budget: list[int]) -> Term:
    while type(t) is Var:
        if t.ref is None:
            fresh = mapping.get(t)
            if fresh is None:
                fresh = mapping[t] = Var(t.name)
            return fresh
        t = t.ref
    if type(t) is not tuple:
        return t
    budget[0] -= len(t)
    if budget[0] < 0:
        raise TooBig
    return (t[0], *[copy_small(a, mapping, budget) for a in t[1:]])


def resolve(term: Term) -> Term:
    """The term with every bound variable replaced by its value (unbound ones stay)."""
    while type(term) is Var:
        if term.ref is None:
            return term
        term = term.ref
    if type(term) is not tuple:
        return term
    try:
        return resolve_small(term, [FAST_NODES])
    except TooBig:
        return rebuild(term, fresh=False)


def resolve_small(t: Term, budget: list[int]) -> Term:
    while type(t) is Var:
        if t.ref is None:
            return t
        t = t.ref
    if type(t) is not tuple:
        return t
    budget[0] -= len(t)
    if budget[0] < 0:
        raise TooBig
    return (t[0], *[resolve_small(a, budget) for a in t[1:]])


def factorized(term: Term) -> tuple[Term, list[tuple[Term, Term]]]:
    """A cyclic term as acyclic parts, the way SWI-Prolog writes one: the term with each
    place where a cycle closes as ``'$VAR'('S_1')``, … and the bindings ``S_i = Value``
    (``X = [a|X]`` is ``S_1`` with ``S_1 = [a|S_1]``). An acyclic term has no bindings."""
    knots: list[tuple[Term, Term]] = []
    return rebuild(term, fresh=False, knots=knots), knots


def rebuild(term: Term, fresh: bool, knots: list[tuple[Term, Term]] | None = None) -> Term:
    """``term`` rebuilt without bound variables, by an explicit stack: unbound variables
    renamed apart (``fresh``) or kept. Each shared subterm (the same tuple, or the same
    bound variable) is rebuilt once; a bound variable met again inside its own value closes
    a cycle, and the copy gets a variable bound to the copied cycle in its place (or, given
    ``knots``, the name ``'$VAR'('S_n')``, its value added to them: :func:`factorized`)."""
    renamed: dict[Var, Var] = {}
    done: dict[int, Term] = {}  # id of a tuple or a bound variable -> its rebuilt term
    open_knots: dict[int, Any] = {}  # bound variables being rebuilt -> placeholder
    values: list[Term] = []
    # Tasks: (0, term) rebuild a term; (1, tuple) assemble it from its arguments' values;
    # (2, var) finish a bound variable (tie its placeholder, if a cycle came back to it).
    tasks: list[tuple[int, Any]] = [(0, term)]
    pop, push, give = tasks.pop, tasks.append, values.append
    while tasks:
        op, t = pop()
        if op == 0:
            tt = type(t)
            if tt is Var:
                if t.ref is None:
                    if fresh:
                        new = renamed.get(t)
                        if new is None:
                            new = renamed[t] = Var(t.name)
                        give(new)
                    else:
                        give(t)
                    continue
                key = id(t)
                known = done.get(key)
                if known is not None:
                    give(known)
                elif key in open_knots:  # a cycle: stand for the value by a variable
                    knot = open_knots[key]
                    if knot is None:
                        if knots is None:
                            knot = Var(t.name)
                        else:
                            knots.append((("$VAR", f"S_{len(knots) + 1}"), None))
                            knot = knots[-1][0]
                        open_knots[key] = knot
                    give(knot)
                else:
                    open_knots[key] = None
                    push((2, t))
                    push((0, t.ref))
            elif tt is tuple:
                known = done.get(id(t))
                if known is not None:
                    give(known)
                    continue
                push((1, t))
                for i in range(len(t) - 1, 0, -1):
                    push((0, t[i]))
            else:
                give(t)
        elif op == 1:
            n = len(t) - 1
            built = (t[0], *values[len(values) - n :])
            del values[len(values) - n :]
            done[id(t)] = built
            give(built)
        else:
            knot = open_knots.pop(id(t))
            if type(knot) is Var:
                knot.ref = values[-1]
                values[-1] = knot
            elif knot is not None and knots is not None:
                at = next(i for i, (name, _) in enumerate(knots) if name is knot)
                knots[at] = (knot, values[-1])
                values[-1] = knot
            done[id(t)] = values[-1]
    return values[0]


def variant_of(term: Term) -> tuple[Any, tuple[Var, ...]]:
    """A hashable key equal for two terms exactly when they are variants of each other, and
    the term's distinct unbound variables in order of first appearance.

    Variables become ``(VARIABLE, n)``; types that Python would confuse (``1`` and ``1.0``,
    an atom and a string of the same text) are tagged. A key whose tuples all start with a
    name (no variable, no tag) is the ground term itself.
    """
    numbering: dict[Var, int] = {}
    try:
        return key_small(term, numbering, [FAST_NODES]), tuple(numbering)
    except TooBig:
        numbering.clear()
        if plain_compounds(term) >= 0:  # its own key (no variable can make it cyclic)
            return (DeepKey(term, term) if deeper_than(term, KEY_DEPTH) else term), ()
        return key_large(term, numbering), tuple(numbering)


def key_small(t: Term, numbering: dict[Var, int], budget: list[int]) -> Any:
    while type(t) is Var:
        if t.ref is None:
            n = numbering.get(t)
            if n is None:
                n = numbering[t] = len(numbering)
            return (VARIABLE, n)
        t = t.ref
    tt = type(t)
    if tt is tuple:
        budget[0] -= len(t)
        if budget[0] < 0:
            raise TooBig
        return (t[0], *[key_small(a, numbering, budget) for a in t[1:]])
    if tt is str or tt is int or tt is IRI:  # an IRI is an atom
        return t
    return (TAGGED, tt.__name__, t)


def key_large(term: Term, numbering: dict[Var, int]) -> Any:
    """:func:`key_small` by an explicit stack, for big or deep terms (a cyclic one is a type
    error: it has no finite key)."""
    if is_cyclic(term):
        raise PrologError(
            "type error",
            "a cyclic term cannot be tabled or compared as a variant",
            ("type_error", "acyclic_term", "cyclic"),
        )
    values: list[Any] = []
    tasks: list[tuple[int, Any]] = [(0, term)]
    while tasks:
        op, t = tasks.pop()
        if op == 1:
            n = len(t) - 1
            built = (t[0], *values[len(values) - n :])
            del values[len(values) - n :]
            values.append(built)
            continue
        while type(t) is Var and t.ref is not None:
            t = t.ref
        tt = type(t)
        if tt is Var:
            number = numbering.get(t)
            if number is None:
                number = numbering[t] = len(numbering)
            values.append((VARIABLE, number))
        elif tt is tuple:
            tasks.append((1, t))
            for i in range(len(t) - 1, 0, -1):
                tasks.append((0, t[i]))
        elif tt is str or tt is int or tt is IRI:
            values.append(t)
        else:
            values.append((TAGGED, tt.__name__, t))
    key = values[0]
    return DeepKey(key, term) if deeper_than(key, KEY_DEPTH) else key


def variant_key(term: Term) -> Any:
    return variant_of(term)[0]


def is_cyclic(term: Term) -> bool:
    """Whether following bindings from ``term`` can come back to where it started (a
    rational tree such as ``X = f(X)``): a subterm met again inside itself."""
    on_path: set[int] = set()
    finished: set[int] = set()
    tasks: list[tuple[bool, Any]] = [(False, term)]
    while tasks:
        leaving, t = tasks.pop()
        if leaving:
            on_path.discard(id(t))
            finished.add(id(t))
            continue
        tt = type(t)
        if tt is Var:
            if t.ref is None:
                continue
            children: Any = (t.ref,)
        elif tt is tuple:
            children = t[1:]
        else:
            continue
        key = id(t)
        if key in on_path:
            return True
        if key in finished:
            continue
        on_path.add(key)
        tasks.append((True, t))
        tasks.extend((False, c) for c in reversed(children))
    return False


def is_plain(key: Any) -> bool:
    """Whether a variant key is itself the (ground) term it stands for: no variables and no
    tagged constants, and not so deep that hashing it would crash (:data:`KEY_DEPTH`), so a
    tabled answer can be stored as its key."""
    compounds = plain_compounds(key)
    return compounds >= 0 and (compounds <= KEY_DEPTH or not deeper_than(key, KEY_DEPTH))


def plain_compounds(term: Any) -> int:
    """How many compounds a term of only atoms, integers and compounds has; -1 for any
    other term (a variable, bound or not, or a constant a key tags)."""
    stack = [term]
    compounds = 0
    while stack:
        t = stack.pop()
        c = t.__class__
        if c is tuple:
            if t[0].__class__ is not str:
                return -1
            compounds += 1
            stack.extend(t[1:])
        elif c is not str and c is not int and c is not IRI:
            return -1
    return compounds
