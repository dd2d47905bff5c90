"""Unification, apart from proving (as in PAIP): one function, iterative, no occurs check.

Without an occurs check, terms can be cyclic (``X = f(X)``), and unifying two of them
(``X = f(X), Y = f(Y), X = Y``) would go round their cycles for ever. So, past
:data:`RATIONAL_AFTER` pairs of compounds, unification remembers the pairs it has taken on
and does not take one on twice (unification of rational trees, as SWI-Prolog's): a
pair met again is being unified already, further up. Small unifications never pay for it.

Bindings go on the trail so the engine can undo them when it backtracks. Constants unify
when they have the same type and value: ``1`` and ``1.0`` do not unify, nor an atom and a
string of the same text, as in SWI-Prolog. An IRI is an atom whose text is the full IRI (as in
SWI-Prolog's semweb libraries): ``knowrob:'Spatula'`` unifies with the quoted atom
``'http://knowrob.org/kb/knowrob.owl#Spatula'``.
"""

from __future__ import annotations

from vrdemo.logic.terms import IRI, Term, Var

RATIONAL_AFTER = 50_000
"""Pairs of compounds one unification takes on before it starts remembering them."""


def unify(a: Term, b: Term, trail: list[Var]) -> bool:
    """Make ``a`` and ``b`` equal by binding variables; False (bindings left for undo) if not."""
    stack = [a, b]
    pop, push = stack.pop, stack.append
    compounds = 0
    seen: set[tuple[int, int]] | None = None
    while stack:
        b = pop()
        a = pop()
        while type(a) is Var:
            ref = a.ref
            if ref is None:
                break
            a = ref
        while type(b) is Var:
            ref = b.ref
            if ref is None:
                break
            b = ref
        if a is b:
            continue
        ta = type(a)
        if ta is Var:
            a.ref = b
            trail.append(a)
            continue
        tb = type(b)
        if tb is Var:
            b.ref = a
            trail.append(b)
            continue
        if ta is not tb:
            if (ta is str or ta is IRI) and (tb is str or tb is IRI) and a == b:
                continue  # an IRI is an atom whose text is the full IRI
            return False
        if ta is tuple:
            n = len(a)
            if n != len(b) or a[0] != b[0]:
                return False
            compounds += 1
            if compounds > RATIONAL_AFTER:
                if seen is None:
                    seen = set()
                pair = (id(a), id(b))
                if pair in seen:
                    continue
                seen.add(pair)
            for i in range(n - 1, 0, -1):
                push(a[i])
                push(b[i])
        elif a != b:
            return False
    return True


def undo(trail: list[Var], mark: int) -> None:
    """Unbind every variable bound since the trail had length ``mark``."""
    for var in trail[mark:]:
        var.ref = None
    del trail[mark:]
