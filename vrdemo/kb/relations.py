"""The predicates over an RDF store, as relations of the engine's boundary.

``rdf_has(S, P, O)``, ``rdfs_individual_of(I, C)``, ``rdfs_subclass_of(C, D)`` and
``rdf_equal(A, B)`` are :class:`~vrdemo.logic.relation.Relation` objects over a
:class:`~vrdemo.kb.rdf.RdfStore`: every evaluator (the top-down engine, the set-at-a-time
evaluator) asks them the same way, for a pattern of bound arguments, and they answer from the
store's per-predicate indexes in load order. Answers are tuples of the unbound arguments'
values; each relation keeps the tuples it made (per predicate and bound side), so a lookup in
a join is a dict probe that returns a ready tuple.

The store is swapped when more files are loaded (:meth:`StoreRelation.use`); the relations
stay the same objects, registered once.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import Any

from vrdemo.kb.rdf import RdfStore
from vrdemo.kb.triples import object_key
from vrdemo.kb.vocabulary import RDF_TYPE
from vrdemo.logic.errors import PrologError
from vrdemo.logic.relation import (
    NOTHING,
    Answers,
    Counter,
    CountIndex,
    DenseIndex,
    GoalSolver,
    Index,
    Pattern,
    Prober,
    Relation,
    goal_solver,
)
from vrdemo.logic.terms import IRI, NAME_TYPES, Term, Var, deref

Rows = dict[Any, Answers]

ONE: Answers = ((),)  # the answer of a lookup with every argument bound, when it holds
SUBJECT_TYPES = frozenset({IRI, str})  # what a subject can equal (an atom is an IRI's twin)
NAME_KEYS = frozenset(NAME_TYPES)  # objects that are their own object_key


def column(values: tuple[Term, ...]) -> tuple[tuple[Term, ...], ...]:
    return tuple(zip(values))


class StoreRelation(Relation):
    """A relation over the knowledge base's current store, with its answer tuples kept."""

    distinct = True  # a triple holds or not; a class has an individual or not

    def __init__(self, store: RdfStore) -> None:
        self.store = store
        self.made: dict[Any, Any] = {}

    def use(self, store: RdfStore) -> None:
        """Answer from another store from now on."""
        self.store = store
        self.made = {}

    def kept(self, part: Any, make: Callable[[], Any]) -> Any:
        """What ``make()`` gives, made once per store (``part`` names it)."""
        found = self.made.get(part)
        if found is None:
            found = self.made[part] = make()
        return found


class RdfHas(StoreRelation):
    """``rdf_has(S, P, O)``: a triple of the loaded graphs; every pattern."""

    name = "rdf_has"
    arity = 3
    argument_names = ("S", "P", "O")

    def __init__(self, store: RdfStore) -> None:
        super().__init__(store)
        self.lookups: dict[Pattern, Callable[[tuple[Term, ...]], Answers]] = {
            (True, True, False): self.objects,
            (False, True, True): self.subjects,
            (True, True, True): self.holds,
            (False, True, False): lambda key: self.store.pairs(key[0]),
            (True, False, False): lambda key: self.store.subject_pairs(key[0]),
            (False, False, True): lambda key: self.store.object_pairs(key[0]),
        }
        self.object_rows: dict[Term, Rows] = {}

    def use(self, store: RdfStore) -> None:
        super().use(store)
        self.object_rows = {}

    def by_subject(self, p: Term) -> DenseIndex:
        """By a subject's position: its objects under ``p`` as 1-tuples
        (:meth:`TripleStore.subject_table`)."""
        table = self.kept(("table", p), lambda: self.store.subject_table(p))
        return DenseIndex(self.store.positions(), table, SUBJECT_TYPES)

    def by_object(self, p: Term) -> Rows:
        """object_key(object) → its subjects under ``p`` as 1-tuples."""
        rows = self.object_rows.get(p)
        if rows is None:
            rows = self.object_rows[p] = self.store.object_rows(p)
        return rows

    def objects(self, key: tuple[Term, ...]) -> Answers:
        s, p = key
        if type(s) not in NAME_TYPES or type(p) not in NAME_TYPES:
            return NOTHING
        positions, table, _ = self.by_subject(p)
        return table[positions.get(s, -1)]

    def subjects(self, key: tuple[Term, ...]) -> Answers:
        p, o = key
        if type(p) not in NAME_TYPES:
            return NOTHING
        return self.by_object(p).get(object_key(o), NOTHING)

    def holds(self, key: tuple[Term, ...]) -> Answers:
        s, p, o = key
        return ONE if self.store.contains(s, p, o) else NOTHING

    def lookup(self, pattern: Pattern, key: tuple[Term, ...]) -> Answers:
        answer = self.lookups.get(pattern)
        if answer is not None:
            return answer(key)
        values = iter(key)
        s, p, o = (next(values) if bound else None for bound in pattern)
        if pattern[1] and type(p) not in NAME_TYPES:
            return NOTHING
        return tuple(
            tuple(v for v, bound in zip(triple, pattern, strict=True) if not bound)
            for triple in self.store.match(s, p, o)
        )

    def index(self, pattern: Pattern, fixed: Mapping[int, Term]) -> DenseIndex | None:
        """With the predicate given: by a subject's position, its objects, or ``((),)`` for a
        membership test with the object given too (the store's tables by position: a subject
        of another type than an IRI or an atom has no triple)."""
        if 1 in fixed and 0 not in fixed and pattern[0] and pattern[1]:
            p = fixed[1]
            if not pattern[2]:
                return self.by_subject(p)
            if 2 in fixed:
                o = fixed[2]
                members = self.kept(
                    ("members", p, object_key(o)), lambda: self.store.members_table(p, o)
                )
                return DenseIndex(self.store.positions(), members, SUBJECT_TYPES)
        return None

    def paired(self, pattern: Pattern, fixed: Mapping[int, Term]) -> DenseIndex | None:
        """By a subject's position, its objects under the given predicate, each beside its
        own position (:meth:`TripleStore.subject_table`, paired)."""
        if pattern == (True, True, False) and 1 in fixed and 0 not in fixed:
            p = fixed[1]
            table = self.kept(("paired", p), lambda: self.store.subject_table(p, paired=True))
            return DenseIndex(self.store.positions(), table, SUBJECT_TYPES)
        return None

    def solver(self) -> GoalSolver:
        """The top-down engine's rdf_has: the store's look-ups straight (the hot path of a
        query run tuple at a time)."""
        store = self.store_now
        generic = goal_solver(self)

        def rdf_has(goal: Any, trail: list[Var]) -> Iterator[bool]:
            p = deref(goal[2])
            if type(p) is Var or type(p) is tuple:
                return generic(goal, trail)
            s, o = deref(goal[1]), deref(goal[3])
            if type(s) is not Var:
                if type(s) is tuple:
                    return generic(goal, trail)
                return bind_each(o, store().objects(s, p), trail)
            if type(o) is not Var and type(o) is not tuple:
                return bind_each(s, store().subjects(p, o), trail)
            return generic(goal, trail)

        return rdf_has

    def store_now(self) -> RdfStore:
        return self.store

    def prober(self, pattern: Pattern, fixed: Mapping[int, Term]) -> Prober:
        if pattern == (False, True, True) and 1 in fixed and 2 in fixed:
            # The subjects of one written object (the individuals of a class): its answers
            # alone, not every object's (an index of all rdf:type objects, 0.9M rows at
            # 50,000 episodes, to answer episode/1).
            p, o = fixed[1], fixed[2]
            found = self.kept(("rows", p, object_key(o)), lambda: column(self.store.subjects(p, o)))
            return lambda _: found
        index = self.index(pattern, fixed)
        if index is not None:  # the key of another type than the index's has no answer
            positions, table, types = index

            def entry(s: Term) -> Answers:
                return table[positions.get(s, -1)] if s.__class__ in types else NOTHING

            return entry
        if pattern == (False, True, True) and 1 in fixed and 2 not in fixed:
            subjects = self.by_object(fixed[1])
            return lambda o: subjects.get(object_key(o), NOTHING)
        if pattern == (True, True, True) and 1 in fixed and 0 not in fixed:
            p = fixed[1]
            contains = self.store.contains
            return lambda so: ONE if contains(so[0], p, so[1]) else NOTHING
        return super().prober(pattern, fixed)

    def counter(self, pattern: Pattern, fixed: Mapping[int, Term]) -> Counter:
        """With the predicate written and one side bound: the key's number of triples, read
        from the store's columns (:meth:`TripleStore.count_table` by subject,
        :meth:`TripleStore.object_counts` by object), with no index of answers made. The store
        holds each triple once, so this is the number of the lookup's answers."""
        index = self.count_index(pattern, fixed)
        if index is None:
            return super().counter(pattern, fixed)
        if isinstance(index, DenseIndex):  # by subject
            positions, table, types = index
            return lambda s: table[positions.get(s, -1)] if s.__class__ in types else 0
        counts = index[0]
        return lambda o: counts.get(object_key(o), 0)

    def count_index(
        self, pattern: Pattern, fixed: Mapping[int, Term]
    ) -> CountIndex | DenseIndex | None:
        if pattern == (True, True, True) and set(fixed) == {1, 2}:  # a membership test
            p, o = fixed[1], fixed[2]
            key = ("member flags", p, object_key(o))
            flags = self.kept(key, lambda: self.store.member_flags(p, o))
            return DenseIndex(self.store.positions(), flags, SUBJECT_TYPES)
        if len(fixed) != 1 or 1 not in fixed or not pattern[1] or pattern[0] == pattern[2]:
            return None
        p, by_object = fixed[1], pattern[2]
        if not by_object:  # by a subject's position, as its answers are (index)
            counts = self.kept(("count table", p), lambda: self.store.count_table(p))
            return DenseIndex(self.store.positions(), counts, SUBJECT_TYPES)
        counts = self.kept(("counts", p), lambda: self.store.object_counts(p))
        return counts, NAME_KEYS

    def estimate(self, pattern: Pattern, fixed: Mapping[int, Term] | None = None) -> float:
        fixed = fixed or {}
        store = self.store
        bound_s, bound_p, bound_o = pattern
        if 1 not in fixed:  # the predicate is not known before the run: an average one
            n = max(1, len(store))
            predicates = max(1, len(store.predicates()))
            per = n / predicates if bound_p else n
            return per / (10.0 if bound_s or bound_o else 1.0)
        p = fixed[1]
        count = store.count(p)
        if count == 0:
            return 0.0
        if bound_s and bound_o:  # a membership test: the share of subjects it keeps
            subjects = max(1, store.distinct(p))
            if 2 in fixed:
                return len(store.subjects(p, fixed[2])) / subjects
            return min(1.0, count / subjects / max(1, store.distinct(p, objects=True)))
        if bound_s:
            if 0 in fixed:
                return float(len(store.objects(fixed[0], p)))
            return count / max(1, store.distinct(p))
        if bound_o:
            if 2 in fixed:
                return float(len(store.subjects(p, fixed[2])))
            return count / max(1, store.distinct(p, objects=True))
        return float(count)


def bind_each(var: Term, values: tuple[Term, ...], trail: list[Var]) -> Iterator[bool]:
    """Unify ``var`` with each value in turn (a bound ``var`` is a membership test)."""
    if type(var) is not Var:
        if type(var) is tuple:
            return
        if any(same(value, var) for value in values):
            yield True
        return
    for value in values:
        var.ref = value
        trail.append(var)
        yield True


def by_mode_lookup(
    pattern: Pattern,
    key: tuple[Term, ...],
    forward: Callable[[Term], tuple[Term, ...]],
    backward: Callable[[Term], tuple[Term, ...]],
    pairs: Callable[[], tuple[tuple[Term, Term], ...]],
) -> Answers:
    """A relation R(A, B) answered by the store's look-up for whichever side is bound."""
    if pattern == (True, True):
        a, b = key
        return ONE if any(same(b, v) for v in forward(a)) else NOTHING
    if pattern == (True, False):
        return column(forward(key[0]))
    if pattern == (False, True):
        return column(backward(key[0]))
    return pairs()


def same(a: Term, b: Term) -> bool:
    """Equal as unification sees constants (an IRI equals its atom)."""
    return a == b and (type(a) is type(b) or (type(a) in NAME_TYPES and type(b) in NAME_TYPES))


class IndividualOf(StoreRelation):
    """``rdfs_individual_of(I, C)``: I has a type that is a subclass of C."""

    name = "rdfs_individual_of"
    arity = 2
    argument_names = ("I", "C")

    def lookup(self, pattern: Pattern, key: tuple[Term, ...]) -> Answers:
        store = self.store
        if pattern == (False, True):  # the individuals of a class: kept, a join asks often
            c = key[0]
            return self.kept(("of", object_key(c)), lambda: column(store.individuals_of(c)))
        return by_mode_lookup(
            pattern, key, store.classes_of, store.individuals_of, store.individual_pairs
        )

    def index(self, pattern: Pattern, fixed: Mapping[int, Term]) -> Index | None:
        """A class test with the class written, ``rdfs_individual_of(X, knowrob:'Hand')``
        with X bound: a probe of the class's individuals (a semi-join), not the classes of
        each X."""
        if pattern == (True, True) and 1 in fixed and 0 not in fixed:
            return self.members(fixed[1]), SUBJECT_TYPES
        return None

    def prober(self, pattern: Pattern, fixed: Mapping[int, Term]) -> Prober:
        if pattern == (True, True) and 1 in fixed and 0 not in fixed:
            members, c, lookup = self.members(fixed[1]), fixed[1], self.lookup

            def member(i: Term) -> Answers:
                if type(i) in NAME_TYPES:
                    return members.get(i, NOTHING)
                return lookup(pattern, (i, c))

            return member
        return super().prober(pattern, fixed)

    def members(self, c: Term) -> Rows:
        """The individuals of ``c`` (as rdfs_individual_of/2 counts them), each → ``((),)``."""
        return self.kept(
            ("members", object_key(c)), lambda: dict.fromkeys(self.store.individuals_of(c), ONE)
        )

    def estimate(self, pattern: Pattern, fixed: Mapping[int, Term] | None = None) -> float:
        if pattern == (False, True):
            c = (fixed or {}).get(1)
            if c is not None:
                return float(len(self.lookup(pattern, (c,))))
            return max(1.0, self.store.count(RDF_TYPE) / 10)
        if pattern == (True, False):
            return 4.0
        if pattern == (True, True):  # a class test: the share of typed things it keeps
            c = (fixed or {}).get(1)
            if c is None:
                return 1.0
            typed = max(1, self.store.distinct(RDF_TYPE))
            return min(1.0, len(self.members(c)) / typed)
        return float(self.store.count(RDF_TYPE)) * 4


class SubclassOf(StoreRelation):
    """``rdfs_subclass_of(C, D)``: reflexive, transitive subclass (with equivalences)."""

    name = "rdfs_subclass_of"
    arity = 2
    argument_names = ("C", "D")

    def lookup(self, pattern: Pattern, key: tuple[Term, ...]) -> Answers:
        store = self.store
        return by_mode_lookup(
            pattern, key, store.superclasses, store.subclasses, store.subclass_pairs
        )

    def estimate(self, pattern: Pattern, fixed: Mapping[int, Term] | None = None) -> float:
        return 1.0 if all(pattern) else 3.0 if any(pattern) else 100.0


class RdfEqual(StoreRelation):
    """``rdf_equal(A, B)``: the owl:sameAs closure; one side must be bound."""

    name = "rdf_equal"
    arity = 2
    argument_names = ("A", "B")

    def supports(self, pattern: Pattern) -> bool:
        return any(pattern)

    def unsupported(self, pattern: Pattern) -> PrologError:
        return PrologError("instantiation error", "rdf_equal/2: one side must be bound")

    def lookup(self, pattern: Pattern, key: tuple[Term, ...]) -> Answers:
        same_as = self.store.same_as
        if pattern == (True, True):
            a, b = key
            return ONE if any(same(b, v) for v in same_as(a)) else NOTHING
        return column(same_as(key[0]))


def rdf_relations(store: RdfStore) -> list[StoreRelation]:
    """The store's relations, to register in a program."""
    return [RdfHas(store), IndividualOf(store), SubclassOf(store), RdfEqual(store)]
