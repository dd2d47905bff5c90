"""The clause database: predicates, their clauses in order, and first-argument indexes.

A :class:`Predicate` is what a continuation frame points at. Its ``kind`` tells the engine
how to run a call: by its clauses (``USER``, ``TABLED``), as a deterministic built-in
(``DET``: a function that returns True or False), as a nondeterministic one (``NONDET``: a
function returning an iterator that yields once per answer), or as a control construct the
engine runs itself (``CONTROL``). ``UNDEFINED`` marks a predicate that was referenced but
has no definition; calling it is an existence error.

Indexing: a call whose first argument is bound to a constant or a compound looks up only the
clauses whose first argument could match (same constant, same functor, or a variable), so a
call with a bound argument does not scan all clauses. The index is built on the first call
after a change, per predicate.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

from vrdemo.logic.compiler import ClauseFn
from vrdemo.logic.errors import Location
from vrdemo.logic.terms import Term, Var

UNDEFINED, USER, TABLED, DET, NONDET, CONTROL = range(6)


class Predicate:
    __slots__ = (
        "arity",
        "clauses",
        "defined_at",
        "first_args",
        "function",
        "index",
        "kind",
        "name",
        "opcode",
        "var_clauses",
    )

    def __init__(self, name: str, arity: int) -> None:
        self.name = name
        self.arity = arity
        self.kind = UNDEFINED
        self.clauses: list[ClauseFn] = []
        self.first_args: list[Term] = []  # each clause's first head argument (for indexing)
        self.index: dict[Any, list[ClauseFn]] | None = None
        self.var_clauses: list[ClauseFn] = []
        self.function: Callable[..., Any] | None = None
        self.opcode = 0
        self.defined_at: Location | None = None

    @property
    def indicator(self) -> str:
        return f"{self.name}/{self.arity}"

    def __repr__(self) -> str:
        return f"<Predicate {self.indicator}>"

    def add_clause(self, clause: ClauseFn, first_arg: Term) -> None:
        if self.kind == UNDEFINED:
            self.kind = USER
        self.clauses.append(clause)
        self.first_args.append(first_arg)
        self.index = None

    def select(self, goal: Any) -> list[ClauseFn]:
        """The clauses that may match ``goal``, in order (all of them for an unbound first arg)."""
        if self.arity == 0:
            return self.clauses
        x = goal[1]
        while type(x) is Var:
            ref = x.ref
            if ref is None:
                return self.clauses
            x = ref
        index = self.index
        if index is None:
            index = self.build_index()
        return index.get(x[0] if type(x) is tuple else x, self.var_clauses)

    def build_index(self) -> dict[Any, list[ClauseFn]]:
        index: dict[Any, list[ClauseFn]] = {}
        var_clauses: list[ClauseFn] = []
        for clause, first in zip(self.clauses, self.first_args, strict=True):
            if type(first) is Var:
                for bucket in index.values():
                    bucket.append(clause)
                var_clauses.append(clause)
            else:
                key = first[0] if type(first) is tuple else first
                # A new key starts with every earlier variable-headed clause, to keep order.
                index.setdefault(key, list(var_clauses)).append(clause)
        self.index = index
        self.var_clauses = var_clauses
        return index


class Database:
    """All predicates of a program, by name and arity."""

    def __init__(self) -> None:
        self.predicates: dict[tuple[str, int], Predicate] = {}

    def get(self, name: str, arity: int) -> Predicate:
        """The predicate ``name/arity``, created (undefined) on first reference."""
        key = (name, arity)
        predicate = self.predicates.get(key)
        if predicate is None:
            predicate = self.predicates[key] = Predicate(name, arity)
        return predicate

    def find(self, name: str, arity: int) -> Predicate | None:
        return self.predicates.get((name, arity))

    def __iter__(self) -> Iterator[Predicate]:
        return iter(self.predicates.values())
