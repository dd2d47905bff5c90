"""Relations: the one boundary between the evaluators and whatever answers lookups.

A *relation* is a predicate whose answers come from outside the rules: the facts of a
program, the triples of an RDF store, a computed predicate over raw data, a Python function
given to :meth:`Program.register`. Every evaluator consumes relations through this interface
and nothing else (the top-down engine, the set-at-a-time evaluator, a tracing interpreter),
as Mangle's fact stores and external predicates are consumed: a relation is asked for the
answers of a *pattern* of bound arguments, for one key or for a batch of keys, and says which
patterns it supports and roughly how many answers each gives, so that an evaluator can order
its joins and a caller can gather its demand.

Terms
-----
*pattern*
    ``tuple[bool, ...]``, one per argument: True where the argument is bound (a ground term).
*key*
    the values of the bound arguments, in argument order (ground terms).
*answer*
    the values of the arguments that are not bound, in argument order, as a tuple; a lookup
    with every argument bound answers ``()`` once per time the tuple holds (facts may repeat).
*fixed*
    positions whose value is the same in every lookup (a constant written in the rule, such
    as the predicate of ``rdf_has(S, rdf:type, C)``): ``{position: value}``. A relation may use
    them to prepare a faster lookup (:meth:`Relation.prober`) and a sharper estimate.

Answers are in the relation's own order (load order for triples, clause order for facts),
which both evaluators keep: a rule asks the same relation and gets the same sequence.
Values follow unification's equality: an IRI equals the atom of the same text, ``1`` does not
equal ``1.0``, a string does not equal an atom.

A relation answers any pattern it :meth:`~Relation.supports`; for another, the caller looks up
a supported pattern with fewer bound arguments (:func:`weaker`) and checks the others itself,
or, when there is none, raises :meth:`~Relation.unsupported` (an instantiation error naming the
argument that must be bound).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from itertools import combinations
from typing import Any, NamedTuple

from vrdemo.logic.errors import PrologError
from vrdemo.logic.terms import IRI, Term, Var, is_ground
from vrdemo.logic.unify import undo, unify
from vrdemo.logic.values import hashable, to_python, to_term
from vrdemo.logic.variants import is_plain, resolve, variant_key

Pattern = tuple[bool, ...]
Answers = Sequence[tuple[Term, ...]]
Prober = Callable[[Any], Answers]
"""A prepared lookup of one pattern: called with the key's one value when one argument is
bound and not fixed, else with the tuple of those values; returns the answers."""

Counter = Callable[[Any], int]
"""A prepared count of one pattern's lookup (:meth:`Relation.counter`): called with the key as
a :data:`Prober` is, returns how many answers the lookup gives."""

CountIndex = tuple[Mapping[Any, int], frozenset[type]]
"""A ready mapping from a probe key to its number of answers (a key absent: none), exact for
keys of the given types (:meth:`Relation.count_index`)."""

GoalSolver = Callable[[Any, list[Var]], Iterator[bool]]
"""The top-down engine's call of a relation: ``solve(goal, trail)`` binds the goal's
arguments to each answer in turn (an iterator; the engine undoes the trail between)."""

Index = tuple[Mapping[Any, Answers], frozenset[type]]
"""A ready mapping from a probe key (as :data:`Prober` takes it) to answers, exact for keys
of the given types (a key of another type goes to the prober): an evaluator may look it up
directly instead of calling the prober."""


class DenseIndex(NamedTuple):
    """A ready table by position: a key of ``types`` has the entry
    ``table[positions.get(key, -1)]``, a key of another type the entry of none, which is
    ``table[-1]`` (:data:`NOTHING` in a table of answers, 0 in one of counts or of
    membership flags; a store's intervals by position are
    :class:`~vrdemo.logic.temporal.DenseIntervals`). A store gives its terms one set of
    positions, in the order it holds them, for all its tables: the entries a join reads lie
    in the order it reads them, and a key's position is found once, in one dict, for every
    table it is probed in, where a dict per table would be probed at a random place in each
    (docs/performance.md, "The store's tables by position")."""

    positions: Mapping[Any, int]
    table: Sequence[Any]
    types: frozenset[type]


NOTHING: Answers = ()


class Relation:
    """A predicate answered from outside the rules (see the module docstring).

    Subclasses give :attr:`name`, :attr:`arity` and :meth:`lookup`; the others have defaults:
    every pattern supported, one answer per lookup estimated, batches answered one key at a
    time, a prober that calls :meth:`lookup`.
    """

    name: str = "relation"
    arity: int = 0
    argument_names: tuple[str, ...] = ()
    pure = True
    """Whether a lookup only reads (answers depend on the key alone and nothing changes):
    an evaluator may then reorder, repeat or share lookups. An impure relation (a goal that
    loads files) runs where it is written."""
    may_raise = False
    """Whether a lookup may raise an error for some keys (a Python function, a computed
    predicate): an evaluator keeps such a call where the rule has it, so that it is asked
    exactly the keys the rule's order asks."""
    batched = False
    """Whether :meth:`lookup_batch` is cheaper than its keys' lookups one by one (a DuckDB
    query for all of them): evaluators then gather a query's keys before asking."""
    distinct = False
    """Whether a lookup with every argument bound answers at most once (the relation is a
    set of tuples, as a store of triples is): such a lookup is a filter that an evaluator may
    move to where its arguments are bound without changing the order of any answers."""

    @property
    def indicator(self) -> str:
        return f"{self.name}/{self.arity}"

    def supports(self, pattern: Pattern) -> bool:
        """Whether lookups with this pattern are answered."""
        return True

    def estimate(self, pattern: Pattern, fixed: Mapping[int, Term] | None = None) -> float:
        """About how many answers one lookup of the pattern gives (join ordering)."""
        return 1.0

    def lookup(self, pattern: Pattern, key: tuple[Term, ...]) -> Answers:
        """The answers of one key."""
        raise NotImplementedError

    def lookup_batch(self, pattern: Pattern, keys: Sequence[tuple[Term, ...]]) -> list[Answers]:
        """The answers of each key, in the keys' order."""
        return [self.lookup(pattern, key) for key in keys]

    def prober(self, pattern: Pattern, fixed: Mapping[int, Term]) -> Prober:
        """A lookup of the pattern prepared for the ``fixed`` values (see :data:`Prober`)."""
        positions = [i for i, bound in enumerate(pattern) if bound]
        free = [i for i in positions if i not in fixed]
        lookup = self.lookup
        if not free:
            key = tuple(fixed[i] for i in positions)
            return lambda _: lookup(pattern, key)
        if len(free) == len(positions):
            if len(free) == 1:
                return lambda value: lookup(pattern, (value,))
            return lambda values: lookup(pattern, values)

        def probe(given: Any) -> Answers:
            values = iter((given,) if len(free) == 1 else given)
            return lookup(
                pattern, tuple(fixed[i] if i in fixed else next(values) for i in positions)
            )

        return probe

    def counter(self, pattern: Pattern, fixed: Mapping[int, Term]) -> Counter:
        """How many answers a lookup of the pattern gives, each as often as the lookup gives
        it (see :data:`Counter`): ``aggregate_all(count, G)`` of one lookup whose free
        arguments nothing else reads. The default counts the prober's answers; a relation may
        count without making them (a store counts a key's rows in its sorted columns)."""
        probe = self.prober(pattern, fixed)
        return lambda key: len(probe(key))

    def count_index(
        self, pattern: Pattern, fixed: Mapping[int, Term]
    ) -> CountIndex | DenseIndex | None:
        """:meth:`counter`'s ready mapping, when the relation has one (see
        :data:`CountIndex`; a key of another type goes to the counter; or a
        :class:`DenseIndex` of counts, a key of another type none): an evaluator may look
        it up in place, and test by it a lookup whose answers nothing reads (none made)."""
        return None

    def solver(self) -> GoalSolver:
        """What the top-down engine calls to answer a goal of this relation (see
        :func:`goal_solver`; a relation may give a faster one of the same answers)."""
        return goal_solver(self)

    def index(self, pattern: Pattern, fixed: Mapping[int, Term]) -> Index | DenseIndex | None:
        """A ready mapping for the pattern and ``fixed`` values (see :data:`Index` and
        :class:`DenseIndex`), or None when the relation has none (then :meth:`prober` is the
        way)."""
        return None

    def paired(self, pattern: Pattern, fixed: Mapping[int, Term]) -> DenseIndex | None:
        """For a :class:`DenseIndex` of :meth:`index` whose answers have one value: the same
        index with each answer ``(value,)`` as ``(value, position)``, the value's own entry
        in the index's positions (-1 for none), or None. A join that looks the value up
        next in tables of the same positions reads its position here instead of finding
        it in their dict (docs/performance.md, "Answer rows carry their values' positions")."""
        return None

    def unsupported(self, pattern: Pattern) -> PrologError:
        """The error of a call whose bound arguments no supported pattern covers."""
        for i, bound in enumerate(pattern):
            if not bound and self.supports(tuple(b or j == i for j, b in enumerate(pattern))):
                return PrologError(
                    "instantiation error",
                    f"{self.indicator}: {self.argument_name(i)} (argument {i + 1}) must be bound",
                )
        return PrologError("instantiation error", f"{self.indicator}: arguments must be bound")

    def argument_name(self, i: int) -> str:
        return self.argument_names[i] if i < len(self.argument_names) else f"argument {i + 1}"

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.indicator}>"


def weaker(relation: Relation, pattern: Pattern) -> Pattern | None:
    """The supported pattern with the fewest answers among those that bind a subset of
    ``pattern``'s arguments (``pattern`` itself first), or None."""
    if relation.supports(pattern):
        return pattern
    bound = [i for i, b in enumerate(pattern) if b]
    best: tuple[float, Pattern] | None = None
    for size in range(len(bound) - 1, -1, -1):
        for subset in combinations(bound, size):
            candidate = tuple(i in subset for i in range(len(pattern)))
            if relation.supports(candidate):
                cost = relation.estimate(candidate)
                if best is None or cost < best[0]:
                    best = (cost, candidate)
        if best is not None:
            return best[1]
    return None


# -- the relation of a goal, for a tuple-at-a-time evaluator ---------------------------------
def goal_solver(relation: Relation) -> GoalSolver:
    """The function the top-down engine calls to answer a goal ``name(A1, …, An)`` from a
    relation: an iterator that binds the arguments for each answer in turn. A ground
    argument is bound; anything else (a variable, a term with variables) is unified with the
    answers. What to look up for each pattern of the call is worked out once."""
    # pattern of the call -> (pattern looked up, its bound positions, the others)
    plans: dict[Pattern, tuple[Pattern, list[int], list[int]]] = {}
    lookup = relation.lookup

    def plan(pattern: Pattern) -> tuple[Pattern, list[int], list[int]]:
        chosen = weaker(relation, pattern)
        if chosen is None:
            raise relation.unsupported(pattern)
        found = plans[pattern] = (
            chosen,
            [i for i, bound in enumerate(chosen) if bound],
            [i for i, bound in enumerate(chosen) if not bound],
        )
        return found

    def solve(goal: Any, trail: list[Var]) -> Iterator[bool]:
        values = []
        bound = []
        for a in goal[1:]:
            while type(a) is Var:
                ref = a.ref
                if ref is None:
                    break
                a = ref
            values.append(a)
            bound.append(type(a) is not Var and (type(a) is not tuple or is_ground(a)))
        pattern = tuple(bound)
        chosen, given, open_ = plans.get(pattern) or plan(pattern)
        key = tuple(
            [values[i] if type(values[i]) is not tuple else resolve(values[i]) for i in given]
        )
        answers = lookup(chosen, key)
        if not answers:
            return
        if len(open_) == 1 and type(values[open_[0]]) is Var:
            var = values[open_[0]]  # the engine undoes the trail before it resumes this
            for (value,) in answers:
                var.ref = value
                trail.append(var)
                yield True
            return
        if not open_:
            for _ in answers:
                yield True
            return
        targets = [values[i] for i in open_]
        for answer in answers:
            mark = len(trail)
            if all(unify(t, v, trail) for t, v in zip(targets, answer, strict=True)):
                yield True
            undo(trail, mark)

    return solve


# -- facts -------------------------------------------------------------------------------
class FactRelation(Relation):
    """The ground facts of a predicate as a relation, in clause order, with hash indexes per
    pattern built on first use (repeated facts answer as often as they are written)."""

    def __init__(self, name: str, rows: Iterable[tuple[Term, ...]], arity: int) -> None:
        self.name = name
        self.arity = arity
        self.rows = [tuple(row) for row in rows]
        self.indexes: dict[Pattern, dict[Any, list[tuple[Term, ...]]]] = {}
        self.unique: bool | None = None  # no fact written twice (`distinct`), once known

    @property
    def distinct(self) -> bool:  # type: ignore[override]
        """No fact written twice (then a lookup of a whole fact answers at most once)."""
        if self.unique is None:
            self.unique = len({exact_key(row) for row in self.rows}) == len(self.rows)
        return self.unique

    def estimate(self, pattern: Pattern, fixed: Mapping[int, Term] | None = None) -> float:
        if not any(pattern):
            return float(len(self.rows))
        return len(self.rows) / max(1, len(self.table(pattern)))

    def table(self, pattern: Pattern) -> dict[Any, list[tuple[Term, ...]]]:
        """The answers by key for a pattern, built on first use."""
        found = self.indexes.get(pattern)
        if found is None:
            found = self.indexes[pattern] = {}
            bound = [i for i, b in enumerate(pattern) if b]
            free = [i for i, b in enumerate(pattern) if not b]
            for row in self.rows:
                key = fact_key(tuple(row[i] for i in bound))
                found.setdefault(key, []).append(tuple(row[i] for i in free))
        return found

    def lookup(self, pattern: Pattern, key: tuple[Term, ...]) -> Answers:
        return self.table(pattern).get(fact_key(key), NOTHING)

    def index(self, pattern: Pattern, fixed: Mapping[int, Term]) -> Index | None:
        if sum(pattern) == 1 and not fixed:  # one value: it is its own key when plain
            return self.table(pattern), PLAIN_TYPES
        return None


PLAIN_TYPES = frozenset({str, int, IRI})  # values that are their own keys


def fact_key(values: tuple[Term, ...]) -> Any:
    """The key of a fact index: one value as itself when plain, else :func:`exact_key`."""
    if len(values) == 1 and values[0].__class__ in PLAIN_TYPES:
        return values[0]
    return exact_key(values)


def exact_key(values: tuple[Term, ...]) -> Any:
    """A hashable key of ground values, equal for two tuples exactly when they unify: values
    Python would confuse (``1`` and ``1.0``, a string and an atom) are tagged."""
    for value in values:
        kind = type(value)
        plain = kind is str or kind is int or kind is IRI or (kind is tuple and is_plain(value))
        if not plain:
            return variant_key(("key", *values))
    return values


# -- Python functions (Program.register) ---------------------------------------------------
class ForeignRelation(Relation):
    """A Python function as a relation, with its modes: ``+`` must be bound, ``-`` is an
    output, ``?`` either (see :meth:`Program.register`). The function takes the arguments as
    plain Python values (None for an unbound one) and yields one sequence of all the
    arguments' values per answer; ``batch`` takes a list of such argument tuples and returns
    one answer iterable per tuple."""

    def __init__(
        self,
        name: str,
        function: Callable[..., Iterable[Sequence[Any]]],
        mode: str,
        names: Sequence[str] | None = None,
        batch: Callable[[list[tuple[Any, ...]]], Sequence[Iterable[Sequence[Any]]]] | None = None,
    ) -> None:
        self.name = name
        self.arity = len(mode)
        self.function = function
        self.mode = mode
        self.argument_names = tuple(names) if names else ()
        self.batch = batch
        self.batched = batch is not None
        self.may_raise = True
        self.required = tuple(m == "+" for m in mode)
        # While Program.ask answers a query's calls in rounds: the answers known so far, by
        # call, and the calls met that are not known yet (the next round's batch).
        self.cache: dict[Any, list[Sequence[Any]] | PrologError] | None = None
        self.misses: dict[Any, tuple[Any, ...]] = {}

    def supports(self, pattern: Pattern) -> bool:
        return all(b or not r for b, r in zip(pattern, self.required, strict=True))

    def unsupported(self, pattern: Pattern) -> PrologError:
        for i, (bound, required) in enumerate(zip(pattern, self.required, strict=True)):
            if required and not bound:
                return PrologError(
                    "instantiation error",
                    f"{self.indicator}: {self.argument_name(i)} (argument {i + 1}) must be bound",
                )
        return super().unsupported(pattern)

    def arguments(self, pattern: Pattern, key: tuple[Term, ...]) -> tuple[Any, ...]:
        values = iter(key)
        return tuple(to_python(next(values)) if bound else None for bound in pattern)

    def lookup(self, pattern: Pattern, key: tuple[Term, ...]) -> Answers:
        args = self.arguments(pattern, key)
        if self.cache is None:
            return self.answers(pattern, key, self.function(*args))
        call = tuple(hashable(a) for a in args)
        known = self.cache.get(call)
        if known is None:
            self.misses[call] = args
            return NOTHING
        if isinstance(known, PrologError):
            raise known  # at the call, where a catch/3 around it sees it
        return self.answers(pattern, key, known)

    def lookup_batch(self, pattern: Pattern, keys: Sequence[tuple[Term, ...]]) -> list[Answers]:
        if self.batch is None:
            return super().lookup_batch(pattern, keys)
        results = self.batch([self.arguments(pattern, key) for key in keys])
        return [self.answers(pattern, key, found) for key, found in zip(keys, results, strict=True)]

    def answer_misses(self) -> None:
        """Answer the calls gathered in this round with one batch (Program.ask)."""
        assert self.cache is not None and self.batch is not None
        calls = list(self.misses)
        try:
            results: Sequence[Iterable[Sequence[Any]] | PrologError]
            results = [list(found) for found in self.batch([self.misses[c] for c in calls])]
        except PrologError:  # a bad call spoils its batch: each alone, its error kept
            results = [self.alone(self.misses[c]) for c in calls]
        for call, found in zip(calls, results, strict=True):
            self.cache[call] = found if isinstance(found, PrologError) else list(found)
        self.misses = {}

    def alone(self, args: tuple[Any, ...]) -> list[Sequence[Any]] | PrologError:
        """The answers of one call, or its error: raised when the query meets the call
        again, in the engine, so that a catch/3 around the call can catch it."""
        try:
            return list(self.function(*args))
        except PrologError as error:
            return error

    def answers(
        self, pattern: Pattern, key: tuple[Term, ...], found: Iterable[Sequence[Any]]
    ) -> list[tuple[Term, ...]]:
        """The function's answers as relation answers: those that agree with the key, as the
        values of the other arguments."""
        out = []
        scratch: list[Var] = []
        for answer in found:
            if len(answer) != self.arity:
                raise PrologError(
                    "system error",
                    f"{self.indicator} answered {len(answer)} values, not {self.arity}",
                )
            terms = [to_term(v) for v in answer]
            given = iter(key)
            if all(
                not bound or unify(next(given), term, scratch)
                for bound, term in zip(pattern, terms, strict=True)
            ):
                out.append(tuple(t for t, bound in zip(terms, pattern, strict=True) if not bound))
            undo(scratch, 0)
        return out
