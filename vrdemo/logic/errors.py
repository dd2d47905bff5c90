"""Errors of the rule language.

One exception type reaches users: :class:`RuleError`. It carries where (file, line, column,
when known) and what, and prints as ``FILE:LINE:COL: KIND: WHAT`` followed by the source line
and a caret under the column, the way compilers report mistakes.

Inside the engine, a failing built-in raises :class:`PrologError` with an ISO-style error term
(``type_error(evaluable, foo/0)``, ``instantiation_error``, …). The engine adds the call site
and turns it into a :class:`RuleError` before it leaves the engine.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Location:
    """A place in a rule source: file name, 1-based line and column, and the source text."""

    file: str
    line: int
    column: int
    source: str = ""

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"

    def source_line(self) -> str:
        """The text of the line this location points into ('' when unknown)."""
        lines = self.source.splitlines()
        return lines[self.line - 1] if 0 < self.line <= len(lines) else ""


class RuleError(Exception):
    """A mistake in a rule program or a query: syntax, unknown predicate, type, instantiation.

    ``kind`` is the short class of error (``syntax error``, ``existence error``, …);
    ``message`` says what; ``location`` says where, when known.
    """

    def __init__(self, kind: str, message: str, location: Location | None = None) -> None:
        self.kind = kind
        self.message = message
        self.location = location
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
    """A query ran past its step or time budget."""


class PrologError(Exception):
    """An ISO-style error raised by a built-in; ``term`` is the error's formal term.

    ``message`` is the human text. The engine attaches the call site and re-raises it as a
    :class:`RuleError`.
    """

    def __init__(self, kind: str, message: str) -> None:
        self.kind = kind
        self.message = message
        super().__init__(message)


def instantiation_error(what: str) -> PrologError:
    return PrologError("instantiation error", f"{what} must be bound")


def type_error(expected: str, culprit: str, where: str) -> PrologError:
    return PrologError("type error", f"{where}: expected {expected}, found {culprit}")


def evaluation_error(message: str) -> PrologError:
    return PrologError("evaluation error", message)
