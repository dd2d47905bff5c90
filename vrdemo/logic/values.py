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
unbound variable          None
other compound            :class:`Compound` (prints as the term's text)
========================  ==========================================
"""

from __future__ import annotations

from typing import Any

from vrdemo.logic.errors import RuleError
from vrdemo.logic.terms import CONS, IRI, NIL, String, Term, Var, deref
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
        return format_term(to_term(self))

    def __repr__(self) -> str:
        return f"Compound({self.name!r}, {self.args!r})"


def to_python(term: Term) -> Any:
    """The plain Python value of a term (see the table above)."""
    try:
        return python_value(term)
    except RecursionError:  # compounds convert argument by argument (lists in a loop)
        raise RuleError("resource error", "a term is nested too deeply to convert") from None


def python_value(term: Term) -> Any:
    term = deref(term)
    tt = type(term)
    if tt is int or tt is float or tt is IRI:
        return term
    if tt is str:
        return [] if term == NIL else term
    if tt is String:
        return str.__str__(term)
    if tt is Var:
        return None
    if term == TRUE:
        return True
    if term == FALSE:
        return False
    if term[0] == CONS and len(term) == 3:
        items: list[Any] = []
        t = term
        while type(t) is tuple and t[0] == CONS and len(t) == 3:
            items.append(python_value(t[1]))
            t = deref(t[2])
        if type(t) is str and t == NIL:
            return items
    return Compound(term[0], tuple(python_value(a) for a in term[1:]))


def to_term(value: Any) -> Term:
    """The term for a Python value: the inverse of :func:`to_python` where it has one."""
    if value is True:
        return TRUE
    if value is False:
        return FALSE
    if value is None:
        return Var()
    if isinstance(value, IRI | String) or type(value) in (int, float, str):
        return value
    if isinstance(value, Compound):
        return (value.name, *[to_term(a) for a in value.args])
    if isinstance(value, str):
        return str(value)
    if isinstance(value, int | float):  # numpy scalars and the like
        return int(value) if isinstance(value, int) else float(value)
    if hasattr(value, "item") and callable(value.item):
        return to_term(value.item())
    if isinstance(value, list | tuple):
        result: Term = NIL
        for item in reversed(value):
            result = (CONS, to_term(item), result)
        return result
    raise TypeError(f"no term for a Python value of type {type(value).__name__}")


def hashable(value: Any) -> Any:
    """A hashable form of a Python value from :func:`to_python` (lists become tuples)."""
    if isinstance(value, list):
        return tuple(hashable(v) for v in value)
    return (type(value).__name__, value)


def shown(value: Any) -> str:
    """A value of an answer as a table shows it (`vrdemo query`, the studio's console): IRIs
    as CURIEs, floats rounded for reading, lists element by element, unbound as ``_``."""
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list):
        return "[" + ", ".join(shown(v) for v in value) + "]"
    if value is None:
        return "_"
    return str(value)


def plain(value: Any) -> Any:
    """A value of an answer as JSON: IRIs as their full text, compounds (and terms) as their
    text, lists element by element (`vrdemo query --format json`, explanations, the studio)."""
    if isinstance(value, IRI):
        return value.full
    if isinstance(value, Compound):
        return str(value)
    if isinstance(value, tuple):
        return plain(to_python(value))
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value
