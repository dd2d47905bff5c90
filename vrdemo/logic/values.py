"""Between terms and plain Python values, for answers and for foreign predicates.

========================  ==========================================
term                      Python value
========================  ==========================================
integer, float            int, float
atom, string              str
``[]``                    []
IRI                       :class:`~vrdemo.logic.terms.IRI` (a str)
proper list               list
``@true``, ``@false``     True, False
unbound variable          None; inside a compound or list of an answer, its :class:`Unbound`
other compound            :class:`Compound` (prints as the term's text)
========================  ==========================================
"""

from __future__ import annotations

import re
from typing import Any

from vrdemo.logic.terms import CONS, IRI, NIL, String, Term, Var, deref
from vrdemo.logic.variants import factorized, is_cyclic
from vrdemo.logic.writer import format_term

TRUE = ("@", "true")
FALSE = ("@", "false")


class Compound(tuple):
    """A compound term as a Python value: ``name`` and ``args`` (plain values); ``str()`` is
    the term's text, e.g. ``on(batter,pancake_maker)``."""

    __slots__ = ()

    def __new__(cls, name: str, args: tuple[Any, ...]) -> Compound:
        return super().__new__(cls, (name, *args))

    @property
    def name(self) -> str:
        return str(self[0])

    @property
    def args(self) -> tuple[Any, ...]:
        return tuple(self[1:])

    def __str__(self) -> str:
        return self.text()

    def text(self, namespaces: dict[str, str] | None = None) -> str:
        """The term's text, IRIs under ``namespaces`` (a program's) as CURIEs."""
        term, names = term_and_names(self)
        return format_term(term, names, namespaces)

    def __repr__(self) -> str:
        return f"Compound({self.name!r}, {self.args!r})"


class Unbound:
    """An unbound variable inside a compound or a list of an answer: the same object wherever
    the same variable occurs in the answer, named after the query's variable when it is one (else
    ``_G1``, ``_G2``, …), so that ``C = f(X, Y, X)`` is written ``f(X,Y,X)`` and
    ``copy_term(f(X, Y, X), C)`` ``f(_G1,_G2,_G1)``. An unbound variable that is not inside a
    compound or a list is None. Like None, and as answers compared before there were Unbounds, any
    unbound variable equals any other (``is`` tells them apart)."""

    __slots__ = ("name",)

    def __init__(self, name: str) -> None:
        self.name = name

    def __eq__(self, other: object) -> bool:
        return other is None or isinstance(other, Unbound)

    def __hash__(self) -> int:
        return hash(None)

    def __repr__(self) -> str:
        return f"Unbound({self.name!r})"


def to_python(term: Term) -> Any:
    """The plain Python value of a term (see the table above). A cyclic term (``X = [a|X]``)
    has none: it comes as the compound ``@(S_1, [S_1 = [a|S_1]])``, as SWI-Prolog writes it
    (:func:`vrdemo.logic.variants.factorized`)."""
    return converted(term)[0]


def converted(term: Term, variables: dict[Var, Unbound] | None = None) -> tuple[Any, int]:
    """:func:`to_python` of a term, and the work that took: the compounds and list cells
    converted, which a query's step budget is charged with (an answer can be far bigger
    than the steps that made it: ``length(L, N)`` makes each one cell longer in a step).
    With ``variables`` (an answer's, shared by its values), an unbound variable inside a
    compound becomes its :class:`Unbound`, added there if it is new."""
    try:
        return python_value(term, variables)
    except Cyclic:
        template, knots = factorized(term)
        value, work = python_value(template, variables)
        bindings = []
        for knot, binding in knots:
            (name, _), (cycle, size) = python_value(knot), python_value(binding, variables)
            bindings.append(Compound("=", (name, cycle)))
            work += size + 1
        return Compound("@", (value, bindings)), work


def ground_to_python(term: Term) -> Any:
    """:func:`to_python` of a ground term (the set-at-a-time evaluator's values: no
    variables, so no cycles), by plain recursion: several times faster than the explicit
    stack on the small terms answers are made of. A term nested too deeply for it, or not
    ground after all, goes to :func:`to_python`."""
    try:
        return _ground(term)
    except (RecursionError, _NotGround):
        return to_python(term)


class _NotGround(Exception):
    pass


def _ground(t: Term) -> Any:
    tt = type(t)
    if tt is int or tt is float or tt is IRI:
        return t
    if tt is str:
        return [] if t == NIL else t
    if tt is String:
        return str.__str__(t)
    if tt is not tuple:
        raise _NotGround
    if t[0] == CONS and len(t) == 3:
        items = []
        cell = t
        while type(cell) is tuple and cell[0] == CONS and len(cell) == 3:
            items.append(_ground(cell[1]))
            cell = cell[2]
        if type(cell) is str and cell == NIL:
            return items
        raise _NotGround  # a partial or improper list: the general conversion's
    if t == TRUE:
        return True
    if t == FALSE:
        return False
    return Compound(t[0], tuple([_ground(a) for a in t[1:]]))


class Cyclic(Exception):
    """A term converted so far that it may be cyclic, and is."""


CHECK_CYCLES_AFTER = 100_000  # compounds converted before the term is checked for cycles


def python_value(term: Term, variables: dict[Var, Unbound] | None = None) -> tuple[Any, int]:
    """:func:`converted` of an acyclic term, by an explicit stack (a term can be as deep
    as memory allows); raises :class:`Cyclic` for a cyclic one."""
    values: list[Any] = []
    tasks: list[tuple[int, Any]] = [(0, term)]  # 0: a term to convert, 3: one in a compound
    inner = 0 if variables is None else 3
    named = 0 if variables is None else sum(u.name.startswith("_G") for u in variables.values())
    compounds = 0
    work = 0  # list cells past the first of each list (counted in ``compounds``)
    while tasks:
        op, t = tasks.pop()
        if op == 1:  # a compound: its arguments' values are on the stack
            n = len(t) - 1
            args = tuple(values[len(values) - n :])
            del values[len(values) - n :]
            values.append(Compound(t[0], args))
            continue
        if op == 2:  # a proper list of ``t`` items
            items = values[len(values) - t :] if t else []
            del values[len(values) - t :]
            values.append(items)
            continue
        t = deref(t)
        tt = type(t)
        if tt is int or tt is float or tt is IRI:
            values.append(t)
        elif tt is str:
            values.append([] if t == NIL else t)
        elif tt is String:
            values.append(str.__str__(t))
        elif tt is Var:
            if op == 3 and variables is not None:
                unbound = variables.get(t)
                if unbound is None:
                    named += 1
                    unbound = variables[t] = Unbound(f"_G{named}")
                values.append(unbound)
            else:
                values.append(None)
        elif t == TRUE:
            values.append(True)
        elif t == FALSE:
            values.append(False)
        else:
            compounds += 1
            if compounds == CHECK_CYCLES_AFTER and is_cyclic(term):
                raise Cyclic
            if t[0] == CONS and len(t) == 3:
                cells: list[Term] = []
                cell = t
                while type(cell) is tuple and cell[0] == CONS and len(cell) == 3:
                    cells.append(cell[1])
                    cell = deref(cell[2])
                    if len(cells) == CHECK_CYCLES_AFTER and is_cyclic(term):
                        raise Cyclic
                if type(cell) is str and cell == NIL:
                    work += len(cells) - 1
                    tasks.append((2, len(cells)))
                    tasks.extend((inner, item) for item in reversed(cells))
                    continue
            tasks.append((1, t))
            tasks.extend((inner, a) for a in reversed(t[1:]))
    return values[0], compounds + work


def to_term(value: Any) -> Term:
    """The term for a Python value: the inverse of :func:`to_python` where it has one
    (by an explicit stack: a value can nest as deep as a term)."""
    return term_and_names(value)[0]


def term_and_names(value: Any) -> tuple[Term, dict[Var, str]]:
    """:func:`to_term`, and the names of the variables made for its :class:`Unbound` values
    (one variable for each, wherever it occurs)."""
    made: dict[int, tuple[Unbound, Var]] = {}  # by identity: all Unbounds are equal
    terms: list[Term] = []
    tasks: list[tuple[int, Any]] = [(0, value)]
    while tasks:
        op, v = tasks.pop()
        if op == 1:  # a compound's arguments are on the stack
            name, n = v
            args = terms[len(terms) - n :]
            del terms[len(terms) - n :]
            terms.append((name, *args))
        elif op == 2:  # a list's items are on the stack
            result: Term = NIL
            for _ in range(v):
                result = (CONS, terms.pop(), result)
            terms.append(result)
        elif isinstance(v, Compound):
            tasks.append((1, (v.name, len(v) - 1)))
            tasks.extend((0, a) for a in reversed(v[1:]))
        elif isinstance(v, list | tuple):
            tasks.append((2, len(v)))
            tasks.extend((0, item) for item in reversed(v))
        elif isinstance(v, Unbound):
            known = made.get(id(v))
            if known is None:
                known = made[id(v)] = (v, Var(v.name))
            terms.append(known[1])
        else:
            terms.append(constant_term(v))
    return terms[0], {var: unbound.name for unbound, var in made.values()}


def constant_term(value: Any) -> Term:
    """The term of a Python value that is not a list or a compound."""
    if value is True:
        return TRUE
    if value is False:
        return FALSE
    if value is None:
        return Var()
    if isinstance(value, IRI | String) or type(value) in (int, float, str):
        return value
    if isinstance(value, str):
        return str(value)
    if isinstance(value, int | float):  # numpy scalars and the like
        return int(value) if isinstance(value, int) else float(value)
    if hasattr(value, "item") and callable(value.item):
        return constant_term(value.item())
    raise TypeError(f"no term for a Python value of type {type(value).__name__}")


def hashable(value: Any) -> Any:
    """A hashable form of a Python value from :func:`to_python` (lists become tuples)."""
    if isinstance(value, list):
        return tuple(hashable(v) for v in value)
    return (type(value).__name__, value)


def shown(value: Any, namespaces: dict[str, str] | None = None) -> str:
    """A value of an answer as a table shows it (`vrdemo query`, the studio's console): IRIs
    as CURIEs (``namespaces``: a program's own prefixes), floats rounded for reading, lists
    element by element, an unbound variable by its name in the answer (``[A, A, _G1]``) or,
    alone, as ``_``; a lone surrogate escaped (:func:`printable`)."""
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list):
        return "[" + ", ".join(shown(v, namespaces) for v in value) + "]"
    if value is None:
        return "_"
    if isinstance(value, Unbound):
        return value.name
    if isinstance(value, IRI):
        return printable(value.curie(namespaces) or value.full)
    if isinstance(value, Compound):
        return printable(value.text(namespaces))
    return printable(str(value))


SURROGATE = re.compile(r"[\ud800-\udfff]")


def printable(text: str) -> str:
    """``text`` with each lone surrogate escaped (``\\xD800\\``): no encoding can print one."""
    if SURROGATE.search(text) is None:
        return text
    return SURROGATE.sub(lambda m: f"\\x{ord(m.group()):X}\\", text)


def plain(value: Any) -> Any:
    """A value of an answer as JSON: IRIs as their full text, compounds (and terms) as their
    text, lists element by element, unbound variables as null (`vrdemo query --format json`,
    explanations, the studio)."""
    if isinstance(value, Unbound):
        return None
    if isinstance(value, IRI):
        return value.full
    if isinstance(value, Compound):
        return str(value)
    if isinstance(value, tuple):
        return plain(to_python(value))
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value
