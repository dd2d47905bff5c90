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
from vrdemo.logic.errors import (
    PrologError,
    RuleError,
    domain_error,
    instantiation_error,
    resource_error,
    type_error,
)
from vrdemo.logic.order import compare, sort_key, sorted_unique, standard_sorted
from vrdemo.logic.terms import CONS, IRI, NIL, String, Term, Var, deref, is_ground
from vrdemo.logic.unify import undo, unify
from vrdemo.logic.variants import copy_term, variant_key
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


@det("=@=", 2)
def variant(goal: Any, trail: list[Var]) -> bool:
    """``A =@= B``: A and B are the same up to the renaming of their variables."""
    return variant_key(goal[1]) == variant_key(goal[2])


@det("\\=@=", 2)
def not_variant(goal: Any, trail: list[Var]) -> bool:
    return variant_key(goal[1]) != variant_key(goal[2])


@det("compare", 3)
def compare_(goal: Any, trail: list[Var]) -> bool:
    order = deref(goal[1])
    if type(order) is not Var:
        if not is_atom(order):
            raise type_error("atom", order, "compare/3")
        if order not in ("<", "=", ">"):
            raise domain_error("order", order, f"compare/3: {format_term(order)} is no order")
    c = compare(goal[2], goal[3])
    return unify(order, "<" if c < 0 else ">" if c > 0 else "=", trail)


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
def list_cells(t: Term) -> tuple[list[Term], Term]:
    """The elements of a list up to its tail, and the tail (``[]`` for a proper list, a
    variable for a partial one, anything else otherwise). A cyclic list (``L = [a|L]``)
    has the cell where it cycles as its tail (Brent's cycle finding: a cell remembered at
    each power of two is met again)."""
    items: list[Term] = []
    t = deref(t)
    mark, next_mark = None, 1
    while type(t) is tuple and len(t) == 3 and t[0] == CONS:
        items.append(t[1])
        t = deref(t[2])
        if t is mark:
            return items, t
        if len(items) == next_mark:
            mark, next_mark = t, 2 * next_mark
    return items, t


def list_items(t: Term) -> list[Term] | None:
    """The elements of a proper list, or None when ``t`` is not one."""
    items, tail = list_cells(t)
    return items if tail == NIL and type(tail) is str else None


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
    return type(list_cells(t)[1]) is Var


@det("msort", 2)
def msort(goal: Any, trail: list[Var]) -> bool:
    items = proper_list(goal[1], "msort/2")
    return unify(goal[2], to_list(standard_sorted(items)), trail)


@det("sort", 2)
def sort(goal: Any, trail: list[Var]) -> bool:
    unique = sorted_unique(proper_list(goal[1], "sort/2"))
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
    items, t = list_cells(goal[1])
    count = len(items)
    if type(t) is tuple:  # a cyclic list
        raise type_error("list", goal[1], "length/2")
    if type(t) is not Var:
        if t == NIL and type(t) is str and unify(n, count, trail):
            yield True
        return
    if type(n) is int:  # a partial list with a known length: extend it
        if n >= count and unify(t, to_list([Var() for _ in range(n - count)]), trail):
            yield True
        return
    # Both open: lists of growing length, as SWI-Prolog does; each one cell longer than
    # the last, made in constant time (the cells of the last were unbound on backtracking).
    fresh: Term = NIL
    extra = 0
    while True:
        mark = len(trail)
        if unify(t, fresh, trail) and unify(n, count + extra, trail):
            yield True
        undo(trail, mark)
        fresh = (CONS, Var(), fresh)
        extra += 1


@nondet("repeat", 0)
def repeat(goal: Any, trail: list[Var]) -> Iterator[bool]:
    """Succeeds again on every backtrack (stopped by a cut, or by the query's budget)."""
    while True:
        yield True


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


@nondet("atom_concat", 3)
def atom_concat(goal: Any, trail: list[Var]) -> Iterator[bool]:
    left, right = deref(goal[1]), deref(goal[2])
    if type(left) is not Var and type(right) is not Var:
        whole = text_of(left, "atom_concat/3") + text_of(right, "atom_concat/3")
        given = deref(goal[3])
        if type(given) is Var:
            if unify(given, whole, trail):
                yield True
        elif text_of(given, "atom_concat/3") == whole:  # text against text, as SWI-Prolog
            yield True
        return
    whole = text_of(goal[3], "atom_concat/3")
    if type(left) is not Var:  # the rest after a given prefix: one answer or none
        prefix = text_of(left, "atom_concat/3")
        if whole.startswith(prefix) and unify(right, whole[len(prefix) :], trail):
            yield True
        return
    if type(right) is not Var:
        suffix = text_of(right, "atom_concat/3")
        if whole.endswith(suffix) and unify(left, whole[: len(whole) - len(suffix)], trail):
            yield True
        return
    for i in range(len(whole) + 1):  # split it, every way
        mark = len(trail)
        if unify(left, whole[:i], trail) and unify(right, whole[i:], trail):
            yield True
        undo(trail, mark)


@det("atom_length", 2)
def atom_length(goal: Any, trail: list[Var]) -> bool:
    text = text_of(goal[1], "atom_length/2", "text")
    n = deref(goal[2])
    if type(n) is not Var and type(n) is not int:
        raise type_error("integer", n, "atom_length/2")
    return unify(n, len(text), trail)


@det("atom_codes", 2)
def atom_codes(goal: Any, trail: list[Var]) -> bool:
    return text_and_list(goal, trail, "atom_codes/2", codes_of, text_of_codes, str)


@det("atom_chars", 2)
def atom_chars(goal: Any, trail: list[Var]) -> bool:
    return text_and_list(goal, trail, "atom_chars/2", chars_of, text_of_codes, str)


@det("number_codes", 2)
def number_codes(goal: Any, trail: list[Var]) -> bool:
    return text_and_list(goal, trail, "number_codes/2", codes_of, text_of_codes, number_of)


@det("number_chars", 2)
def number_chars(goal: Any, trail: list[Var]) -> bool:
    return text_and_list(goal, trail, "number_chars/2", chars_of, text_of_codes, number_of)


def text_and_list(
    goal: Any,
    trail: list[Var],
    where: str,
    as_list: Callable[[str], Term],
    from_list: Callable[[Term, str], str | None],
    make: Callable[[str], Term],
) -> bool:
    """atom_codes/2 and its kin: the text of the first argument as a list, or the list as
    text made into an atom or a number (``make``)."""
    value = deref(goal[1])
    if type(value) is not Var and make is number_of and type(value) not in (int, float):
        raise type_error("number", value, where)
    if type(value) is not Var and (make is not number_of or list_items(goal[2]) is None):
        text = text_of(value, where, "atom")
        if list_items(goal[2]) is not None:  # both known: either kind of list, as in SWI
            try:
                listed = from_list(goal[2], where)
            except PrologError:
                listed = None
            if listed is not None:
                return listed == text
        return unify(goal[2], as_list(text), trail)
    made = from_list(goal[2], where)
    if made is None:
        raise instantiation_error(f"{where}: the list")
    return unify(value, make(made), trail)


def codes_of(text: str) -> Term:
    return to_list([ord(c) for c in text])


def chars_of(text: str) -> Term:
    return to_list(list(text))


def text_of_codes(t: Term, where: str) -> str | None:
    """The text of a list of characters (None: a partial list). As SWI-Prolog reads one,
    the items are all codes or all one-character atoms (the first says which: another
    item is a type error), and a string stands for its text."""
    t = deref(t)
    if type(t) is String:
        return str.__str__(t)
    items, tail = list_cells(t)
    if type(tail) is Var:
        return None
    if not (tail == NIL and type(tail) is str):
        raise type_error("list", t, where)
    out = []
    codes: bool | None = None
    for item in items:
        char = deref(item)
        if type(char) is Var:
            return None
        is_char = is_atom(char) and len(char) == 1
        if codes is None:
            codes = not is_char
        if codes and not is_char:
            out.append(character(char, where))
        elif is_char and not codes:
            out.append(str.__str__(char))
        else:
            raise type_error("character_code" if codes else "character", char, where)
    return "".join(out)


def character(code: Term, where: str) -> str:
    """The character of a code, or the type error SWI-Prolog gives: a code is an integer
    naming a Unicode scalar value (not a surrogate)."""
    if type(code) is not int or not (0 <= code <= 0x10FFFF) or 0xD800 <= code <= 0xDFFF:
        raise type_error("character_code", code, where)
    return chr(code)


@det("char_code", 2)
def char_code(goal: Any, trail: list[Var]) -> bool:
    char, code = deref(goal[1]), deref(goal[2])
    if type(code) is not Var and type(code) is not int:
        raise type_error("integer", code, "char_code/2")
    if type(char) is not Var:
        if not (is_atom(char) and len(char) == 1):
            raise type_error("character", char, "char_code/2")
        return unify(code, ord(char), trail)
    if type(code) is Var:
        raise instantiation_error("char_code/2: the character or its code")
    return unify(char, character(code, "char_code/2"), trail)


def number_of(text: str) -> Term:
    """The number a text reads as (layout before it and a sign allowed, as SWI-Prolog
    reads it), or ISO's syntax error."""
    number = parse_number(text)
    if number is None:
        raise PrologError(
            "syntax error",
            f"not a number: {format_term(text)}",
            ("syntax_error", "illegal_number"),
        )
    return number


def parse_number(text: str) -> int | float | None:
    from vrdemo.logic.parser import Parser

    body = text.lstrip()
    sign = 1
    if body[:1] in ("-", "+"):
        sign = -1 if body[0] == "-" else 1
        body = body[1:]
    if not body[:1].isdigit():
        return None
    try:
        node = Parser(body, "<number>", {}).parse_query()
    except RuleError:
        return None
    if not isinstance(node, int | float) or isinstance(node, bool) or body != body.rstrip():
        return None
    return sign * node


@det("atom_number", 2)
def atom_number(goal: Any, trail: list[Var]) -> bool:
    atom = deref(goal[1])
    if type(atom) is Var:
        number = deref(goal[2])
        if type(number) is Var:
            raise instantiation_error("atom_number/2: the atom or the number")
        if type(number) not in (int, float):
            raise type_error("number", number, "atom_number/2")
        return unify(atom, format_term(number), trail)
    value = parse_number(text_of(atom, "atom_number/2"))
    return value is not None and unify(goal[2], value, trail)


@nondet("sub_atom", 5)
def sub_atom(goal: Any, trail: list[Var]) -> Iterator[bool]:
    """sub_atom(+Atom, ?Before, ?Length, ?After, ?Sub), in SWI-Prolog's order: by Before,
    then by Length (a known Sub: only where it occurs)."""
    text = text_of(goal[1], "sub_atom/5", "atom")
    n = len(text)
    bounds = []
    for i in (2, 3, 4):
        value = deref(goal[i])
        if type(value) is not Var and type(value) is not int:
            raise type_error("integer", value, "sub_atom/5")
        bounds.append(value if type(value) is int else None)
    before, length, after = bounds
    sub = deref(goal[5])
    if type(sub) is not Var:
        part = text_of(sub, "sub_atom/5")
        starts: Iterator[int] = (i for i in range(n - len(part) + 1) if text.startswith(part, i))
        spans = ((b, len(part)) for b in starts)
    elif before is not None:
        lengths = [length] if length is not None else range(n - before + 1)
        spans = ((before, k) for k in lengths)
    elif length is not None:
        spans = ((b, length) for b in range(n - length + 1))
    elif after is not None:
        spans = ((b, n - after - b) for b in range(n - after + 1))
    else:
        spans = ((b, k) for b in range(n + 1) for k in range(n - b + 1))
    for b, k in spans:
        if b < 0 or k < 0 or b + k > n:
            continue
        mark = len(trail)
        if (
            unify(goal[2], b, trail)
            and unify(goal[3], k, trail)
            and unify(goal[4], n - b - k, trail)
            and unify(goal[5], text[b : b + k], trail)
        ):
            yield True
        undo(trail, mark)


@det("atomic_list_concat", 2)
def atomic_list_concat2(goal: Any, trail: list[Var]) -> bool:
    where = "atomic_list_concat/2"
    parts = [text_of(x, where, "text") for x in proper_list(goal[1], where)]
    return unify(goal[2], "".join(parts), trail)


@det("atomic_list_concat", 3)
def atomic_list_concat3(goal: Any, trail: list[Var]) -> bool:
    """Join a list of atomics with a separator; or, when the list is not known, split the
    atom at each separator (which must not be empty), as SWI-Prolog does."""
    where = "atomic_list_concat/3"
    separator = text_of(goal[2], where)
    items = list_items(goal[1])
    if items is not None and all(type(deref(x)) is not Var for x in items):
        return unify(goal[3], separator.join(text_of(x, where, "text") for x in items), trail)
    whole = deref(goal[3])
    if type(whole) is Var:
        raise instantiation_error(f"{where}: the list or the atom")
    if separator == "":
        raise domain_error("non_empty_atom", goal[2], f"{where}: the separator must not be empty")
    return unify(goal[1], to_list(text_of(whole, where).split(separator)), trail)


@det("sort", 4)
def sort4(goal: Any, trail: list[Var]) -> bool:
    """sort(+Key, +Order, +List, -Sorted): by the Key-th argument (0: the whole term), in
    Order @< or @> (duplicates removed) or @=< or @>= (kept); stable."""
    where = "sort/4"
    key, order = deref(goal[1]), deref(goal[2])
    if type(key) is Var or type(order) is Var:
        raise instantiation_error(f"{where}: the key and the order")
    if type(key) is not int:
        raise type_error("compound", key, where)  # as SWI-Prolog names it
    if key < 0:
        raise domain_error("not_less_than_zero", key, f"{where}: the key must be 0 or more")
    if order not in ("@<", "@>", "@=<", "@>="):
        raise domain_error("order", order, f"{where}: {format_term(order)} is no order")
    items = proper_list(goal[3], where)

    def part(item: Term) -> Term:
        if key == 0:
            return item
        t = deref(item)
        if type(t) is not tuple:
            raise type_error("compound", t, where)
        if len(t) <= key:
            raise PrologError(
                "existence error",
                f"{where}: {format_term(t)} has no argument {key}",
                ("existence_error", "argument", key, t),
            )
        return t[key]

    keys = [part(item) for item in items]
    ordered = sorted(range(len(items)), key=lambda i: sort_key(keys[i]), reverse=order[1] == ">")
    if order in ("@<", "@>"):
        unique: list[int] = []
        for i in ordered:
            if not unique or compare(keys[unique[-1]], keys[i]) != 0:
                unique.append(i)
        ordered = unique
    return unify(goal[4], to_list([items[i] for i in ordered]), trail)


@det("succ", 2)
def succ(goal: Any, trail: list[Var]) -> bool:
    low, high = deref(goal[1]), deref(goal[2])
    for value in (low, high):
        if type(value) is not Var and type(value) is not int:
            raise type_error("integer", value, "succ/2")
        if type(value) is int and value < 0:
            raise domain_error("not_less_than_zero", value, "succ/2: must be 0 or more")
    if type(low) is int:
        return unify(high, low + 1, trail)
    if type(high) is int:
        return high > 0 and unify(low, high - 1, trail)
    raise instantiation_error("succ/2: one of its arguments")


# -- terms --------------------------------------------------------------------------------
MAX_ARITY = 1_000_000
"""The largest compound functor/3 and =../2 make (a bound before memory runs out)."""


@det("functor", 3)
def functor(goal: Any, trail: list[Var]) -> bool:
    t = deref(goal[1])
    if type(t) is tuple:
        return unify(goal[2], t[0], trail) and unify(goal[3], len(t) - 1, trail)
    if type(t) is not Var:
        return unify(goal[2], t, trail) and unify(goal[3], 0, trail)
    name, arity = deref(goal[2]), deref(goal[3])
    if type(name) is Var or type(arity) is Var:
        raise instantiation_error("functor/3: the name and the arity")
    if type(arity) is not int:
        raise type_error("integer", arity, "functor/3")
    if arity < 0:
        raise domain_error("not_less_than_zero", arity, "functor/3: the arity must be 0 or more")
    if arity == 0:
        if type(name) is tuple:
            raise type_error("atomic", name, "functor/3")
        return unify(t, name, trail)
    if type(name) is tuple:
        raise type_error("atomic", name, "functor/3")
    if not is_atom(name) and name != NIL:
        raise type_error("atom", name, "functor/3")
    check_arity(arity, "functor/3")
    return unify(t, (str.__str__(name), *[Var() for _ in range(arity)]), trail)


def check_arity(arity: int, where: str) -> None:
    if arity > MAX_ARITY:
        raise resource_error(
            "max_arity", f"{where}: a compound of {arity} arguments, more than {MAX_ARITY}"
        )


@nondet("arg", 3)
def arg(goal: Any, trail: list[Var]) -> Iterator[bool]:
    n, t = deref(goal[1]), deref(goal[2])
    if type(t) is Var:
        raise instantiation_error("arg/3: the term")
    if type(t) is not tuple:
        raise type_error("compound", t, "arg/3")
    if type(n) is int:
        if n < 0:
            raise domain_error("not_less_than_zero", n, "arg/3: the position must be 0 or more")
        if 1 <= n < len(t) and unify(goal[3], t[n], trail):
            yield True
        return
    if type(n) is not Var:
        raise type_error("integer", n, "arg/3")
    for i in range(1, len(t)):
        mark = len(trail)
        if unify(n, i, trail) and unify(goal[3], t[i], trail):
            yield True
        undo(trail, mark)


@det("=..", 2)
def univ(goal: Any, trail: list[Var]) -> bool:
    t = deref(goal[1])
    if type(t) is tuple:
        return unify(goal[2], to_list([t[0], *t[1:]]), trail)
    if type(t) is not Var:
        return unify(goal[2], to_list([t]), trail)
    items, tail = list_cells(goal[2])
    if type(tail) is Var or not items:
        if type(tail) is Var:
            raise instantiation_error("=../2: the list")
        raise domain_error("non_empty_list", NIL, "=../2: the list must not be empty")
    if not (tail == NIL and type(tail) is str):
        raise type_error("list", goal[2], "=../2")
    head = deref(items[0])
    if type(head) is Var:
        raise instantiation_error("=../2: the name")
    if len(items) == 1:
        if type(head) is tuple:
            raise type_error("atomic", head, "=../2")
        return unify(t, head, trail)
    if not is_atom(head) and head != NIL:
        raise type_error("atom", head, "=../2")
    check_arity(len(items) - 1, "=../2")
    return unify(t, (str.__str__(head), *items[1:]), trail)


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
