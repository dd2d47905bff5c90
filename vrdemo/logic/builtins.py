"""Built-in predicates written in Python.

A deterministic built-in is ``f(goal, trail) -> bool``: it reads its arguments from the goal
tuple, binds through :func:`unify` (which records bindings on the trail) and says whether
it succeeded. A nondeterministic one returns an iterator that binds and yields once per
answer; the engine undoes the bindings before asking for the next one.

List predicates whose answer order matters (member/2, append/3, nth0/3, …) are written in the
rule language itself, in :data:`LIBRARY`, so that they enumerate exactly as SWI-Prolog's do.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

from vrdemo.logic.arith import evaluate
from vrdemo.logic.errors import PrologError, domain_error, instantiation_error, type_error
from vrdemo.logic.order import compare, sort_key
from vrdemo.logic.terms import CONS, IRI, NIL, String, Term, Var, deref, is_ground
from vrdemo.logic.unify import undo, unify
from vrdemo.logic.variants import copy_term
from vrdemo.logic.writer import format_term

Det = Callable[[Any, list[Var]], bool]
Nondet = Callable[[Any, list[Var]], Iterator[bool]]

DETERMINISTIC: dict[tuple[str, int], Det] = {}
NONDETERMINISTIC: dict[tuple[str, int], Nondet] = {}


def det(name: str, arity: int) -> Callable[[Det], Det]:
    def register(f: Det) -> Det:
        DETERMINISTIC[(name, arity)] = f
        return f

    return register


def nondet(name: str, arity: int) -> Callable[[Nondet], Nondet]:
    def register(f: Nondet) -> Nondet:
        NONDETERMINISTIC[(name, arity)] = f
        return f

    return register


# -- unification and comparison -----------------------------------------------------------
@det("=", 2)
def unify_(goal: Any, trail: list[Var]) -> bool:
    return unify(goal[1], goal[2], trail)


@det("\\=", 2)
def not_unifiable(goal: Any, trail: list[Var]) -> bool:
    mark = len(trail)
    unifiable = unify(goal[1], goal[2], trail)
    undo(trail, mark)
    return not unifiable


def order_test(name: str, test: Callable[[int], bool]) -> None:
    DETERMINISTIC[(name, 2)] = lambda goal, trail: test(compare(goal[1], goal[2]))


order_test("==", lambda c: c == 0)
order_test("\\==", lambda c: c != 0)
order_test("@<", lambda c: c < 0)
order_test("@>", lambda c: c > 0)
order_test("@=<", lambda c: c <= 0)
order_test("@>=", lambda c: c >= 0)


@det("compare", 3)
def compare_(goal: Any, trail: list[Var]) -> bool:
    c = compare(goal[2], goal[3])
    return unify(goal[1], "<" if c < 0 else ">" if c > 0 else "=", trail)


@det("copy_term", 2)
def copy_term_(goal: Any, trail: list[Var]) -> bool:
    return unify(goal[2], copy_term(goal[1]), trail)


# -- arithmetic ---------------------------------------------------------------------------
@det("is", 2)
def is_(goal: Any, trail: list[Var]) -> bool:
    return unify(goal[1], evaluate(goal[2]), trail)


def arith_test(name: str, test: Callable[[Any, Any], bool]) -> None:
    DETERMINISTIC[(name, 2)] = lambda goal, trail: test(evaluate(goal[1]), evaluate(goal[2]))


arith_test("<", lambda a, b: a < b)
arith_test(">", lambda a, b: a > b)
arith_test("=<", lambda a, b: a <= b)
arith_test(">=", lambda a, b: a >= b)
arith_test("=:=", lambda a, b: a == b)
arith_test("=\\=", lambda a, b: a != b)


# -- type tests ---------------------------------------------------------------------------
def type_test(name: str, test: Callable[[Term], bool]) -> None:
    DETERMINISTIC[(name, 1)] = lambda goal, trail: test(deref(goal[1]))


def is_atom(t: Term) -> bool:
    # The empty list is the atom '[]' here, but SWI-Prolog 7+ says atom([]) is false.
    return (type(t) is str and t != NIL) or type(t) is IRI


type_test("var", lambda t: type(t) is Var)
type_test("nonvar", lambda t: type(t) is not Var)
type_test("atom", is_atom)
type_test("number", lambda t: type(t) is int or type(t) is float)
type_test("integer", lambda t: type(t) is int)
type_test("float", lambda t: type(t) is float)
type_test("string", lambda t: type(t) is String)
type_test("compound", lambda t: type(t) is tuple)
type_test("atomic", lambda t: type(t) is not Var and type(t) is not tuple)
type_test("callable", lambda t: type(t) is tuple or is_atom(t))
type_test("is_list", lambda t: list_items(t) is not None)
type_test("ground", lambda t: is_ground(t))


# -- lists --------------------------------------------------------------------------------
def list_items(t: Term) -> list[Term] | None:
    """The elements of a proper list, or None when ``t`` is not one."""
    items: list[Term] = []
    t = deref(t)
    while type(t) is tuple and len(t) == 3 and t[0] == CONS:
        items.append(t[1])
        t = deref(t[2])
    return items if t == NIL and type(t) is str else None


def to_list(items: list[Term], tail: Term = NIL) -> Term:
    result = tail
    for item in reversed(items):
        result = (CONS, item, result)
    return result


def proper_list(t: Term, where: str) -> list[Term]:
    items = list_items(t)
    if items is None:
        t = deref(t)
        if type(t) is Var or partial_list(t):
            raise instantiation_error(f"{where}: the list")
        raise PrologError(
            "type error",
            f"{where}: expected a list, found {format_term(t)}",
            ("type_error", "list", t),
        )
    return items


def partial_list(t: Term) -> bool:
    t = deref(t)
    while type(t) is tuple and len(t) == 3 and t[0] == CONS:
        t = deref(t[2])
    return type(t) is Var


@det("msort", 2)
def msort(goal: Any, trail: list[Var]) -> bool:
    items = proper_list(goal[1], "msort/2")
    return unify(goal[2], to_list(sorted(items, key=sort_key)), trail)


@det("sort", 2)
def sort(goal: Any, trail: list[Var]) -> bool:
    items = sorted(proper_list(goal[1], "sort/2"), key=sort_key)
    unique = [x for i, x in enumerate(items) if i == 0 or compare(items[i - 1], x) != 0]
    return unify(goal[2], to_list(unique), trail)


@det("sum_list", 2)
def sum_list(goal: Any, trail: list[Var]) -> bool:
    total: int | float = 0
    for item in proper_list(goal[1], "sum_list/2"):
        total = total + evaluate(item)
    return unify(goal[2], total, trail)


def list_extreme(name: str, larger: bool) -> None:
    def f(goal: Any, trail: list[Var]) -> bool:
        values = [evaluate(x) for x in proper_list(goal[1], f"{name}/2")]
        if not values:
            return False
        return unify(goal[2], max(values) if larger else min(values), trail)

    DETERMINISTIC[(name, 2)] = f


list_extreme("max_list", True)
list_extreme("min_list", False)


@nondet("length", 2)
def length(goal: Any, trail: list[Var]) -> Iterator[bool]:
    n = deref(goal[2])
    if type(n) is not Var and type(n) is not int:
        raise type_error("integer", n, "length/2")
    if type(n) is int and n < 0:
        raise domain_error("not_less_than_zero", n, "length/2: the length must not be negative")
    count, t = 0, deref(goal[1])
    while type(t) is tuple and len(t) == 3 and t[0] == CONS:
        count += 1
        t = deref(t[2])
    if type(t) is not Var:
        if t == NIL and type(t) is str and unify(n, count, trail):
            yield True
        return
    if type(n) is int:  # a partial list with a known length: extend it
        if n >= count and unify(t, to_list([Var() for _ in range(n - count)]), trail):
            yield True
        return
    extra = 0
    while True:  # both open: lists of growing length, as SWI-Prolog does
        mark = len(trail)
        if unify(t, to_list([Var() for _ in range(extra)]), trail) and unify(
            n, count + extra, trail
        ):
            yield True
        undo(trail, mark)
        extra += 1


@nondet("between", 3)
def between(goal: Any, trail: list[Var]) -> Iterator[bool]:
    low, high, x = deref(goal[1]), deref(goal[2]), deref(goal[3])
    for value, what in ((low, "the lower bound"), (high, "the upper bound")):
        if type(value) is Var:
            raise instantiation_error(f"between/3: {what}")
    if type(low) is not int:
        raise type_error("integer", low, "between/3")
    if high in ("inf", "infinite"):
        high = float("inf")
    elif type(high) is not int:
        raise type_error("integer", high, "between/3")
    if type(x) is int:
        if low <= x <= high:
            yield True
        return
    if type(x) is not Var:
        raise type_error("integer", x, "between/3")
    value = low
    while value <= high:
        mark = len(trail)
        if unify(x, value, trail):
            yield True
        undo(trail, mark)
        value += 1


# -- atoms and strings --------------------------------------------------------------------
def text_of(t: Term, where: str, expected: str = "atomic") -> str:
    """The text of an atom, a string or a number (as written); ``expected`` names the type
    of the type error for anything else, as SWI-Prolog names it for that predicate."""
    t = deref(t)
    if type(t) is Var:
        raise instantiation_error(f"{where}: the text")
    if type(t) in (str, String, IRI):
        return str.__str__(t)
    if type(t) in (int, float):
        return format_term(t)
    raise type_error(expected, t, where)


@det("atom_string", 2)
def atom_string(goal: Any, trail: list[Var]) -> bool:
    a = deref(goal[1])
    if type(a) is not Var:
        return unify(goal[2], String(text_of(a, "atom_string/2")), trail)
    return unify(a, text_of(goal[2], "atom_string/2"), trail)


@det("atom_concat", 3)
def atom_concat(goal: Any, trail: list[Var]) -> bool:
    left = text_of(goal[1], "atom_concat/3")
    right = text_of(goal[2], "atom_concat/3")
    return unify(goal[3], left + right, trail)


@det("atom_length", 2)
def atom_length(goal: Any, trail: list[Var]) -> bool:
    text = text_of(goal[1], "atom_length/2", "text")
    n = deref(goal[2])
    if type(n) is not Var and type(n) is not int:
        raise type_error("integer", n, "atom_length/2")
    return unify(n, len(text), trail)


LIBRARY = r"""
member(X, [X|_]).
member(X, [_|T]) :- member(X, T).

append([], L, L).
append([H|T], L, [H|R]) :- append(T, L, R).

last([X], X).
last([_|T], X) :- last(T, X).

reverse(L, R) :- '$reverse'(L, [], R).
'$reverse'([], A, A).
'$reverse'([H|T], A, R) :- '$reverse'(T, [H|A], R).

nth0(I, L, E) :- '$nth'(I, L, E, 0).
nth1(I, L, E) :- '$nth'(I, L, E, 1).
'$nth'(I, L, E, B) :-
    (   integer(I) -> Skip is I - B, Skip >= 0, '$nth_fixed'(Skip, L, E)
    ;   var(I) -> '$nth_gen'(L, E, B, I)
    ;   '$type_error'(integer, I)
    ).
'$nth_fixed'(0, [E|_], E).
'$nth_fixed'(N, [_|T], E) :- N > 0, M is N - 1, '$nth_fixed'(M, T, E).
'$nth_gen'([E|_], E, B, B).
'$nth_gen'([_|T], E, B0, I) :- B1 is B0 + 1, '$nth_gen'(T, E, B1, I).
"""


@det("$type_error", 2)
def raise_type_error(goal: Any, trail: list[Var]) -> bool:
    expected, culprit = deref(goal[1]), deref(goal[2])
    raise PrologError(
        "type error",
        f"expected {expected}, found {format_term(culprit)}",
        ("type_error", expected, culprit),
    )
