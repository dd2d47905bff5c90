"""The clause database: predicates, their clauses in order, and first-argument indexes.

A :class:`Predicate` is what a continuation frame points at. Its ``kind`` tells the engine
how to run a call: by its clauses (``USER``, ``TABLED``), as a deterministic built-in
(``DET``: a function that returns True or False), as a nondeterministic one (``NONDET``: a
function returning an iterator that yields once per answer), by a relation of the boundary
(``RELATION``: :mod:`vrdemo.logic.relation`, e.g. the triples of an RDF store or a computed
predicate), or as a control construct the engine runs itself (``CONTROL``). ``UNDEFINED``
marks a predicate that was referenced but has no definition; calling it is an existence
error.

A predicate made only of ground facts is a relation too: :meth:`Predicate.facts` gives its
clauses as a :class:`~vrdemo.logic.relation.FactRelation`, which is how evaluators other than
the top-down engine read them. :meth:`Predicate.clause_terms` gives any predicate's clauses as
terms ``(head, body goals)``, for an interpreter that reads clauses rather than running their
compiled functions.

Indexing: a call whose first argument is bound to a constant or a compound looks up only the
clauses whose first argument could match (same constant, same functor, or a variable); a call
whose first argument is unbound uses its first bound argument instead, for predicates with
many clauses. So a call with a bound argument does not scan all clauses. Each index is built
on the first call that needs it after a change.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

from vrdemo.logic.compiler import ClauseFn
from vrdemo.logic.errors import Location
from vrdemo.logic.relation import FactRelation, Relation
from vrdemo.logic.terms import Term, Var, is_ground

UNDEFINED, USER, TABLED, DET, NONDET, CONTROL, RELATION = range(7)

Body = tuple[tuple[Term, Location | None], ...]
"""A clause's body: its goals in order, each with where it is written."""


MIN_CLAUSES_FOR_DEEP_INDEX = 8
"""A call with an unbound first argument looks for another bound argument to index on only
when the predicate has at least this many clauses (below, a scan is as fast)."""


class Predicate:
    __slots__ = (
        "arity",
        "bodies",
        "clauses",
        "defined_at",
        "fact_relation",
        "facts_only",
        "first_index",
        "function",
        "heads",
        "indexes",
        "kind",
        "name",
        "opcode",
        "places",
        "relation",
        "setwise",
    )

    def __init__(self, name: str, arity: int) -> None:
        self.name = name
        self.arity = arity
        self.kind = UNDEFINED
        self.clauses: list[ClauseFn] = []
        self.heads: list[tuple[Term, ...]] = []  # each clause's head arguments (for indexing)
        self.bodies: list[Body] = []  # each clause's body goals (for set-at-a-time tabling)
        self.places: list[Location | None] = []  # where each clause is written (explanations)
        self.first_index: ArgumentIndex | None = None  # the index on argument 1, once built
        self.indexes: dict[int, ArgumentIndex] = {}  # indexes on other arguments, once built
        self.function: Callable[..., Any] | None = None
        self.opcode = 0
        self.defined_at: Location | None = None
        self.relation: Relation | None = None  # the relation of a RELATION predicate
        self.fact_relation: FactRelation | None = None  # its facts as a relation, once made
        self.facts_only: bool | None = None  # is_facts(), once asked since the last change
        self.setwise: Any = None  # the set-at-a-time evaluator, when it may take the calls

    @property
    def indicator(self) -> str:
        return f"{self.name}/{self.arity}"

    def __repr__(self) -> str:
        return f"<Predicate {self.indicator}>"

    def add_clause(
        self,
        clause: ClauseFn,
        head_args: tuple[Term, ...],
        body: Body = (),
        place: Location | None = None,
    ) -> None:
        if self.kind == UNDEFINED:
            self.kind = USER
        self.clauses.append(clause)
        self.heads.append(head_args)
        self.bodies.append(body)
        self.places.append(place)
        self.first_index = None
        self.indexes = {}
        self.fact_relation = None
        self.facts_only = None

    def is_facts(self) -> bool:
        """Whether the predicate is made only of ground facts (clauses without a body)."""
        if self.kind != USER:
            return False
        if self.facts_only is None:
            self.facts_only = all(
                not body and all(map(is_ground, head))
                for head, body in zip(self.heads, self.bodies, strict=True)
            )
        return self.facts_only

    def facts(self) -> FactRelation | None:
        """The predicate's ground facts as a relation, or None when it has other clauses."""
        if self.fact_relation is None and self.is_facts():
            self.fact_relation = FactRelation(self.name, self.heads, self.arity)
        return self.fact_relation

    def clause_terms(self) -> list[tuple[Term, Body]]:
        """Each clause as its head term and its body goals (with their places)."""
        return [
            ((self.name, *head) if self.arity else self.name, body)
            for head, body in zip(self.heads, self.bodies, strict=True)
        ]

    def select(self, goal: Any) -> list[ClauseFn]:
        """The clauses that may match ``goal``, in order.

        The first argument, when bound, picks its clauses from the first-argument index. When
        it is unbound and the predicate has many clauses, the first other bound argument is
        indexed instead (built just in time, on the first call that needs it).
        """
        if self.arity == 0:
            return self.clauses
        x = goal[1]
        while type(x) is Var:
            ref = x.ref
            if ref is None:
                return self.deep_select(goal)
            x = ref
        index = self.first_index
        if index is None:
            index = self.first_index = ArgumentIndex(self.clauses, self.heads, 0)
        return index.table.get(x[0] if type(x) is tuple else x, index.unindexed)

    def deep_select(self, goal: Any) -> list[ClauseFn]:
        if len(self.clauses) < MIN_CLAUSES_FOR_DEEP_INDEX:
            return self.clauses
        for position in range(2, self.arity + 1):
            x = goal[position]
            while type(x) is Var:
                x = x.ref
                if x is None:
                    break
            if x is None:
                continue
            index = self.indexes.get(position)
            if index is None:
                index = self.indexes[position] = ArgumentIndex(
                    self.clauses, self.heads, position - 1
                )
            return index.table.get(x[0] if type(x) is tuple else x, index.unindexed)
        return self.clauses


class ArgumentIndex:
    """The clauses of a predicate by the constant or functor name of one head argument.

    ``table[key]`` lists, in clause order, the clauses whose argument has that key or is a
    variable; ``unindexed`` lists the clauses with a variable there (they match any key).
    Keys are conservative: ``1`` and ``1.0``, an atom and a functor of the same name share a
    bucket, and head unification tells them apart.
    """

    __slots__ = ("table", "unindexed")

    def __init__(self, clauses: list[ClauseFn], heads: list[tuple[Term, ...]], i: int) -> None:
        table: dict[Any, list[ClauseFn]] = {}
        unindexed: list[ClauseFn] = []
        for clause, args in zip(clauses, heads, strict=True):
            arg = args[i]
            if type(arg) is Var:
                for bucket in table.values():
                    bucket.append(clause)
                unindexed.append(clause)
            else:
                key = arg[0] if type(arg) is tuple else arg
                # A new key starts with every earlier variable-headed clause, to keep order.
                table.setdefault(key, list(unindexed)).append(clause)
        self.table = table
        self.unindexed = unindexed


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
