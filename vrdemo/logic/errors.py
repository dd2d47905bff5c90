"""Errors of the rule language.

One exception type reaches users: :class:`RuleError`. It carries where (file, line, column,
when known) and what, and prints as ``FILE:LINE:COL: KIND: WHAT`` followed by the source line
and a caret under the column, the way compilers report mistakes.

Inside the engine, a failing built-in raises :class:`PrologError` with an ISO-style error term
(``type_error(evaluable, foo/0)``, ``instantiation_error``, …). The engine adds the call site
and turns it into a :class:`RuleError` before it leaves the engine.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from typing import Any


class Source:
    """A rule text and its name. Where its lines start is worked out only when a location
    in it is shown, so that reading a big file costs no line bookkeeping per token."""

    __slots__ = ("file", "line_starts_", "text")

    def __init__(self, file: str, text: str) -> None:
        self.file = file
        self.text = text
        self.line_starts_: list[int] | None = None

    def line_column(self, offset: int) -> tuple[int, int]:
        """The 1-based line and column of a character offset."""
        starts = self.line_starts_
        if starts is None:
            starts = self.line_starts_ = [0, *(m.end() for m in re.finditer("\n", self.text))]
        line = bisect_right(starts, offset) - 1  # the last line start <= offset
        return line + 1, offset - starts[line] + 1


class Location:
    """A place in a rule source: file name, 1-based line and column, and the source text.

    The parser makes one for every goal and term it reads, as a source and an offset
    (:meth:`at`); line and column are computed the first time they are asked for.
    """

    __slots__ = ("column_", "file", "line_", "offset", "origin", "source")

    def __init__(self, file: str, line: int, column: int, source: str = "") -> None:
        self.file = file
        self.line_ = line
        self.column_ = column
        self.source = source
        self.origin: Source | None = None
        self.offset = -1

    @classmethod
    def at(cls, origin: Source, offset: int) -> Location:
        """The location of a character offset in a source (line and column found lazily)."""
        loc = cls.__new__(cls)
        loc.file = origin.file
        loc.source = origin.text
        loc.origin = origin
        loc.offset = offset
        loc.line_ = 0
        return loc

    def resolve(self) -> None:
        if self.line_ == 0 and self.origin is not None:
            self.line_, self.column_ = self.origin.line_column(self.offset)

    @property
    def line(self) -> int:
        self.resolve()
        return self.line_

    @property
    def column(self) -> int:
        self.resolve()
        return self.column_

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Location):
            return NotImplemented
        return (self.file, self.line, self.column) == (other.file, other.line, other.column)

    def __hash__(self) -> int:
        return hash((self.file, self.line, self.column))

    def __repr__(self) -> str:
        return f"Location({self.file!r}, {self.line}, {self.column})"

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"

    def source_line(self) -> str:
        """The text of the line this location points into ('' when unknown)."""
        if self.origin is not None:
            start = self.offset - self.column + 1
            end = self.source.find("\n", start)
            return self.source[start : end if end >= 0 else len(self.source)].rstrip("\r")
        lines = self.source.splitlines()
        return lines[self.line - 1] if 0 < self.line <= len(lines) else ""


class RuleError(Exception):
    """A mistake in a rule program or a query: syntax, unknown predicate, type, instantiation.

    ``kind`` is the short class of error (``syntax error``, ``existence error``, …);
    ``message`` says what; ``location`` says where, when known. ``formal`` is ISO's error term
    for it (``type_error(integer, foo)``; None for mistakes in the program text), and
    ``ball`` the term an uncaught ``throw/1`` threw (None for the engine's own errors).
    """

    def __init__(
        self,
        kind: str,
        message: str,
        location: Location | None = None,
        formal: Any = None,
        ball: Any = None,
    ) -> None:
        self.kind = kind
        self.message = message
        self.location = location
        self.formal = formal
        self.ball = ball
        super().__init__(self.render())

    @property
    def file(self) -> str | None:
        return self.location.file if self.location else None

    @property
    def line(self) -> int | None:
        return self.location.line if self.location else None

    @property
    def column(self) -> int | None:
        return self.location.column if self.location else None

    def headline(self) -> str:
        where = f"{self.location}: " if self.location else ""
        return f"{where}{self.kind}: {self.message}"

    def render(self) -> str:
        """The headline, then the source line and a caret under the column."""
        text = self.headline()
        if self.location is None:
            return text
        line = self.location.source_line()
        if not line:
            return text
        caret = " " * (self.location.column - 1) + "^"
        return f"{text}\n{line}\n{caret}"


class BudgetExceeded(RuleError):
    """A query ran past one of its budgets (steps, time, integer size). ``catch/3`` does not
    catch it: a rule cannot keep a runaway query running."""


# ISO's error terms by functor, with their arities: a PrologError made from a kind alone
# gets the term of its class with unbound arguments (``type_error(_, _)``), so that catch/3
# can still tell the classes apart.
FORMAL_ARITY = {
    "instantiation_error": 0,
    "uninstantiation_error": 1,
    "type_error": 2,
    "domain_error": 2,
    "existence_error": 2,  # SWI-Prolog also has existence_error(argument, N, Term)
    "permission_error": 3,
    "representation_error": 1,
    "evaluation_error": 1,
    "resource_error": 1,
    "syntax_error": 1,
    "system_error": 1,
}


class PrologError(Exception):
    """An ISO error raised by a built-in: ``kind`` (``type error``), the human ``message``
    and ``formal``, ISO's error term (``type_error(integer, foo)``, as a term).

    The engine attaches the call site and re-raises it as a :class:`RuleError`, unless a
    ``catch/3`` catches it as ``error(Formal, Context)``.
    """

    def __init__(self, kind: str, message: str, formal: Any = None) -> None:
        self.kind = kind
        self.message = message
        self.formal = formal if formal is not None else formal_of_kind(kind)
        super().__init__(message)


def formal_of_kind(kind: str) -> Any:
    """The error term of a class of error, its arguments unknown (fresh variables)."""
    from vrdemo.logic.terms import Var

    name = kind.replace(" ", "_")
    arity = FORMAL_ARITY.get(name)
    if arity is None:
        return ("system_error", kind)
    return name if arity == 0 else (name, *[Var("_") for _ in range(arity)])


def kind_of(formal: Any) -> str:
    """The class of an error term, as errors are headed: ``type_error(…)`` is a type error."""
    name = formal[0] if type(formal) is tuple else formal
    return str(name).replace("_", " ")


def instantiation_error(what: str) -> PrologError:
    return PrologError("instantiation error", f"{what} must be bound", "instantiation_error")


def type_error(expected: str, culprit: Any, where: str) -> PrologError:
    """``type_error(Expected, Culprit)``: ``culprit`` is the offending term."""
    from vrdemo.logic.writer import format_term

    return PrologError(
        "type error",
        f"{where}: expected {readable(expected)}, found {format_term(culprit)}",
        ("type_error", expected, culprit),
    )


def readable(expected: str) -> str:
    """A type of ISO's type errors as a message says it: ``integer`` as "an integer"."""
    words = expected.replace("_", " ")
    if expected in ("text", "acyclic_term"):
        return words
    return ("an " if words[0] in "aeiou" else "a ") + words


def domain_error(domain: str, culprit: Any, message: str) -> PrologError:
    return PrologError("domain error", message, ("domain_error", domain, culprit))


def evaluation_error(message: str, error: str = "undefined") -> PrologError:
    """``evaluation_error(Error)``: ``zero_divisor``, ``undefined``, ``float_overflow``, …"""
    return PrologError("evaluation error", message, ("evaluation_error", error))


def representation_error(what: str, message: str) -> PrologError:
    return PrologError("representation error", message, ("representation_error", what))


def resource_error(what: str, message: str) -> PrologError:
    return PrologError("resource error", message, ("resource_error", what))
