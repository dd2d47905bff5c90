"""The term model: how the engine represents Prolog terms in Python.

The representation is chosen for speed in CPython; each kind of term is a Python type that
the engine tells apart with one ``type(t) is …`` test:

=================  ==========================================================================
term               Python value
=================  ==========================================================================
atom               ``str`` (``'[]'`` is the empty list)
integer, float     ``int``, ``float`` (never ``bool``)
string ``"abc"``   :class:`String`, a ``str`` subclass
IRI                :class:`IRI`, a ``str`` subclass holding the full IRI
compound           ``tuple``: ``(name, arg1, ..., argN)``; lists are ``('[|]', Head, Tail)``
variable           :class:`Var`; bound when ``ref`` is not ``None``
=================  ==========================================================================

Compound terms are plain tuples because CPython builds and indexes them in C: a clause body
``app(T, L, R)`` costs one tuple, not an object with a dict. Variables are the only mutable
terms; binding one sets ``ref`` and pushes it on the engine's trail, so undoing a binding is
resetting ``ref`` to ``None``.
"""

from __future__ import annotations

from collections.abc import Iterable
from functools import partial
from typing import Any, ClassVar

Term = Any
"""Any term: str, int, float, String, IRI, tuple or Var (see the table above)."""

NIL = "[]"
CONS = "[|]"


class String(str):
    """A Prolog string (double quotes in the source). Distinct from an atom of the same text."""

    __slots__ = ()

    def __repr__(self) -> str:
        return f"String({str.__repr__(self)})"


class IRI(str):
    """An IRI constant, written ``prefix:'Local'`` or ``prefix:local`` in rules.

    The value is the full IRI; ``str()`` gives it in CURIE form when a prefix for it is known,
    which is how answers print. Two IRIs are equal when their full texts are equal; an IRI is
    never equal to an atom in the engine (the engine compares types before values).
    """

    __slots__ = ()

    def __new__(cls, text: str = "") -> IRI:
        # str() of an IRI is its CURIE, and str's constructor takes str() of a str subclass:
        # an IRI made from an IRI (or a String) takes the full text instead.
        if type(text) is not str and isinstance(text, str):
            text = str.__str__(text)
        return str.__new__(cls, text)

    prefixes: ClassVar[dict[str, str]] = {}
    """Namespace → prefix, for display only: the built-in prefixes and those of the system's
    own vocabularies (:func:`register_prefix`), the same for every program. A program's
    ``:- prefix`` declarations are its own (``Program.namespaces``), passed to the printers
    that print its answers."""

    @property
    def full(self) -> str:
        """The full IRI text."""
        return str.__str__(self)

    def curie(self, namespaces: dict[str, str] | None = None) -> str | None:
        """``prefix:Local`` when a namespace of ``namespaces`` (namespace → prefix), or one
        known to every program, covers this IRI; else None."""
        text = str.__str__(self)
        cut = max(text.rfind("#"), text.rfind("/")) + 1
        if cut <= 0:
            return None
        namespace = text[:cut]
        prefix = namespaces.get(namespace) if namespaces else None
        if prefix is None:
            prefix = IRI.prefixes.get(namespace)
        return None if prefix is None else f"{prefix}:{text[cut:]}"

    def __str__(self) -> str:
        curie = self.curie()
        return curie if curie is not None else str.__str__(self)

    def __repr__(self) -> str:
        return f"IRI({str.__repr__(str.__str__(self))})"


def iris_of(texts: Iterable[str]) -> list[IRI]:
    """The IRIs of plain texts, made by str's own constructor (as fast as ``str``; IRI()
    first looks at what it was given): for decoding many at once."""
    return list(map(partial(str.__new__, IRI), texts))


NAME_TYPES = (IRI, str)
"""The types of a name: an IRI is an atom whose text is the full IRI, so a rule may write it
``knowrob:'Spatula'`` or ``'http://knowrob.org/kb/knowrob.owl#Spatula'``."""

BUILTIN_PREFIXES: dict[str, str] = {
    "rdf": "http://www.w3.org/1999/02/22-rdf-syntax-ns#",
    "rdfs": "http://www.w3.org/2000/01/rdf-schema#",
    "owl": "http://www.w3.org/2002/07/owl#",
    "xsd": "http://www.w3.org/2001/XMLSchema#",
    "knowrob": "http://knowrob.org/kb/knowrob.owl#",
    "knowrob_sim": "http://knowrob.org/kb/knowrob_sim.owl#",
}


def register_prefix(prefix: str, namespace: str) -> None:
    """Make IRIs under ``namespace`` print as ``prefix:Local`` in every program: for the
    system's own vocabularies (the knowledge base's), not for a program's declarations
    (first registration wins)."""
    IRI.prefixes.setdefault(namespace, prefix)


for _prefix, _namespace in BUILTIN_PREFIXES.items():
    register_prefix(_prefix, _namespace)


class Var:
    """A logic variable. ``ref`` is None while unbound, else the term it is bound to."""

    __slots__ = ("name", "ref")

    def __init__(self, name: str = "_") -> None:
        self.ref: Term = None
        self.name = name

    def __repr__(self) -> str:
        return f"Var({self.name})" if self.ref is None else f"Var({self.name}={self.ref!r})"


def deref(term: Term) -> Term:
    """Follow variable bindings to the term a variable stands for (or the unbound variable)."""
    while type(term) is Var:
        ref = term.ref
        if ref is None:
            return term
        term = ref
    return term


def is_ground(term: Term) -> bool:
    """Whether a term has no unbound variable (bindings followed). Each bound variable's
    value is looked at once, so shared and cyclic terms are walked in linear time."""
    stack = [term]
    seen: set[int] = set()
    while stack:
        t = stack.pop()
        while type(t) is Var:
            if t.ref is None:
                return False
            if id(t) in seen:
                break
            seen.add(id(t))
            t = t.ref
        if type(t) is tuple:
            stack.extend(t[1:])
    return True


DIGITS_AT_ONCE = 4000
"""Python converts integers of at most 4,300 digits to and from text (its guard against
quadratic conversions); longer ones are converted in halves, here."""


def integer_text(n: int) -> str:
    """The decimal text of an integer of any size (Python's ``str`` refuses past 4,300
    digits): split at a power of ten, each half converted on its own."""
    if n < 0:
        return "-" + integer_text(-n)
    if n.bit_length() <= DIGITS_AT_ONCE * 3:  # 3 bits a digit is less than log2(10)
        return str(n)
    half = int(n.bit_length() * 0.30103) // 2
    high, low = divmod(n, 10**half)
    return integer_text(high) + integer_text(low).rjust(half, "0")


def integer_of(digits: str) -> int:
    """The integer of a text of decimal digits, of any length (see :func:`integer_text`)."""
    if len(digits) <= DIGITS_AT_ONCE:
        return int(digits)
    half = len(digits) // 2
    return integer_of(digits[:-half]) * 10**half + integer_of(digits[-half:])


def variables_in(term: Term) -> list[Var]:
    """The distinct unbound variables of a term, in order of first appearance (each bound
    variable followed once: shared and cyclic terms are walked in linear time)."""
    found: dict[Var, None] = {}
    seen: set[int] = set()
    stack = [term]
    while stack:
        t = stack.pop()
        while type(t) is Var:
            if t.ref is None:
                found[t] = None
                break
            if id(t) in seen:
                break
            seen.add(id(t))
            t = t.ref
        if type(t) is tuple:
            stack.extend(reversed(t[1:]))
    return list(found)
