"""Tabled predicates evaluated set-at-a-time: semi-naive Datalog, driven by the call.

**Which calls take this evaluator.** A call to a tabled predicate whose arguments are each
ground or an unbound variable, when the tabled predicates it can reach form a *Datalog
program*: every clause of every one of them is

* a fact with a ground head, or
* a rule whose body is a conjunction of goals, each one of

  - a call to a tabled predicate (itself Datalog, by the same test) or to an untabled one
    of rules (the same test: its answers are derived as a tabled predicate's), to a predicate made
    only of ground facts, or to a relation of the engine's boundary that only reads and
    never raises (``rdf_has/3``, ``rdfs_individual_of/2``, a registered Relation; not a
    computed predicate) answering the pattern of the constants the goal writes, with
    arguments that are variables or ground terms;
  - a comparison ``<  >  =<  >=  =:=  =\\=  ==  \\==  @<  @>  @=<  @>=  =  \\=``, an Allen
    relation (``comp_beforeI``, ``during``, …) or ``is``,
    whose variables are all bound when it runs — except that ``V is Expr``, ``V = T`` and
    ``T = V`` may bind a new variable ``V`` (``T`` a bound variable or a ground term);

  and whose head's variables are all bound at its end (the rule is range-restricted).
  *Bound* means bound by the goals before, left to right, or by a head argument that the
  call binds: whether a program is Datalog is decided per pattern of bound arguments.

Anything else — negation, disjunction, if-then-else, other built-ins, foreign or rule-defined
predicates, compound terms with variables, a call with a partly bound argument, a rule of
more than :data:`MAX_GOALS` goals — goes to the engine's top-down tabling, unchanged.
:meth:`SetTables.answers` says which.

**How.** Two classic pieces, in the spirit of datafrog (Frank McSherry's Rust library):

* *Demand (magic sets)*: a call with bound arguments asks only for what it needs. Each tabled
  predicate is specialised to each pattern of bound arguments it is called with (its
  *adornment*, e.g. ``path`` with argument 1 bound); a *magic* relation holds the bound values
  asked for, and every rule of the specialised predicate starts by reading it. A rule body's
  calls to tabled predicates add to their magic relations what they are called with, left to
  right as Prolog would call them. So ``path(0, Y)`` derives only paths from 0.
* *Semi-naive evaluation*: each relation is a list of distinct tuples in arrival order, a
  membership structure and hash indexes. Each rule is compiled once per body atom over a
  derived relation (its *delta* position): that *join* reads the relation's rows from its own
  cursor, and looks the other atoms up in the indexes, reading the rows there when the
  look-up starts. Datafrog's three parts of a variable are positions in one list: the rows
  before a join's cursor are *stable* for it, the rows after are *recent*, and a derived
  tuple is appended (and indexed) at once rather than waiting in *to_add*. A combination of
  tuples is joined when the join of its newest tuple reads that tuple, since the others were
  there by then; a few are joined twice (tuples that arrive together), which the set absorbs.
  The fixpoint is reached when no join has rows left to read.

The joins of one program (a predicate and adornment with all they reach) are generated as one
Python function, ``fixpoint``, so that the inner loops are plain ``for`` loops over tuples and
dict look-ups with everything in local variables (what the clause compiler does for the
prover). Values in tuples are *keys*: an integer, an atom or a compound of those is its own
key; a float, a string, or a compound holding one, is tagged (:func:`key_of`), since Python
takes ``1 == 1.0`` and ``"s" == s`` where unification does not.

A program's state (its relations and cursors) lives until the query ends; a later call in
the same query with other bound values adds them to the magic relation and resumes the
fixpoint from there. When the query ends (:meth:`SetTables.settle`), what the state answered
is kept until the program changes, and the state is let go: the answers of every key it was
asked for, or derived for itself (a recursive call of the same pattern: ``within(B, C)``
under ``within(Ep, C)``), as :class:`Answered`. A later query's call of a kept key reads them
without a fixpoint; a new key is derived by a new state. (The state is made of a tuple per
row, a set per value and a list per index entry, all tracked by Python's cyclic collector:
kept, a big one made the next queries' collections walk it, 20–50 ms each at 1,000 episodes.
Kept answers are one numpy array of objects, which the collector does not see.)
Answers come out in the order they were derived, roughly breadth first (``path(0, Y)``
over a chain: 1, 2, 3, …), not in Prolog's clause order. Facts (the predicates made only of
ground facts) are indexed once per predicate and kept until their clauses change, as the
clause database keeps its first-argument index. A relation's goal is a :class:`Lookup`: the
joins ask the relation's prepared look-up (:meth:`~vrdemo.logic.relation.Relation.prober`)
for each key of its bound columns as they meet it, and keep its answer tuples as they are
(kept for the state's life); they read all its answers only when a join scans it.

A join's goals after its delta atom are taken bound-first (:meth:`FixpointWriter.bound_first`)
rather than as written, and a state's demand for many keys (the set-at-a-time evaluator's
batch) is seeded at once and answered by one run of the fixpoint.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from itertools import chain, islice
from operator import itemgetter
from typing import Any

from vrdemo.logic.arith import evaluate
from vrdemo.logic.codegen import SourceWriter
from vrdemo.logic.database import RELATION, TABLED, USER, Predicate
from vrdemo.logic.errors import Location, PrologError, RuleError
from vrdemo.logic.relation import Pattern, weaker
from vrdemo.logic.temporal import RELATIONS
from vrdemo.logic.terms import IRI, Term, Var, is_ground
from vrdemo.logic.variants import TAGGED, DeepKey, is_plain, resolve, variant_key

EMPTY: Any = frozenset()  # looked up or iterated: nothing
TESTS = {
    (name, 2)
    for name in ("<", ">", "=<", ">=", "=:=", "=\\=", "==", "\\==", "@<", "@>", "@=<", "@>=")
} | {("=", 2), ("\\=", 2), ("is", 2)}
TESTS |= {(name, 2) for short, (long, _) in RELATIONS.items() for name in (short, long)}
"""The built-ins a Datalog rule may use (on bound values, or binding one new variable): the
comparisons, unification, ``is`` and the Allen relations."""

MAX_GOALS = 12
"""The most goals a rule's body may have here: each is a nested block of the generated
function, and CPython compiles at most 20 (a longer rule is left to top-down tabling)."""

Check = Callable[[int], None]
"""Called with the work done so far (tuples read); raises when the query's budget is spent."""


# -- keys ---------------------------------------------------------------------------------
def key_of(term: Term) -> Any:
    """The key of a ground term: itself when Python's equality is unification's, else tagged."""
    kind = type(term)
    if kind is int or kind is str or kind is IRI or (kind is tuple and is_plain(term)):
        return term
    key = variant_key(term)
    return key if key.__class__ is DeepKey else (TAGGED, key, term)


def term_of(key: Any) -> Term:
    """The term a key stands for."""
    if type(key) is tuple:
        return key[2] if key[0] is TAGGED else key
    return key.term if type(key) is DeepKey else key


def is_tagged(key: Any) -> bool:
    """Whether a key is not the term itself (:func:`key_of`)."""
    return (type(key) is tuple and key[0] is TAGGED) or type(key) is DeepKey


def ground_key(term: Term) -> tuple[bool, Any]:
    """(True, key) for a bound argument that is ground, (False, None) for an unbound one;
    raises :class:`NotDatalog` for a partly bound one."""
    term = resolve(term)
    if type(term) is Var:
        return False, None
    if type(term) is tuple and not is_ground(term):
        raise NotDatalog
    return True, key_of(term)


class NotDatalog(Exception):
    """The program or the call is outside what this evaluator takes."""


# -- relations ----------------------------------------------------------------------------
class Relation:
    """Distinct tuples in arrival order, and hash indexes on columns.

    ``rows`` lists the tuples. ``seen`` tells which are there: for a relation of two or more
    columns, a dict from the first column's value to the set of the rest (the second value,
    or the tuple of the others), which hashes small values instead of whole tuples; for one
    column, the set of values; for none, a set holding ``()`` or not. ``indexes[columns]``
    maps a key (one column: the value; several: the tuple of values) to its rows.
    """

    __slots__ = ("arity", "indexes", "rows", "seen")

    def __init__(self, arity: int) -> None:
        self.arity = arity
        self.rows: list[tuple[Any, ...]] = []
        self.seen: Any = {} if arity >= 2 else set()
        self.indexes: dict[tuple[int, ...], dict[Any, list[tuple[Any, ...]]]] = {}

    def index(self, columns: tuple[int, ...]) -> dict[Any, list[tuple[Any, ...]]]:
        """The index on ``columns``, built from the rows on first use, then kept up to date."""
        found = self.indexes.get(columns)
        if found is None:
            found = self.indexes[columns] = {}
            for row in self.rows:
                found.setdefault(index_key(row, columns), []).append(row)
        return found

    def add(self, row: tuple[Any, ...]) -> None:
        """Add a row (the generated joins do the same inline)."""
        if self.arity >= 2:
            rest = row[1] if self.arity == 2 else row[1:]
            known = self.seen.setdefault(row[0], set())
        else:
            rest = row[0] if self.arity == 1 else ()
            known = self.seen
        if rest not in known:
            known.add(rest)
            self.rows.append(row)
            for columns, index in self.indexes.items():
                index.setdefault(index_key(row, columns), []).append(row)


def index_key(row: tuple[Any, ...], columns: tuple[int, ...]) -> Any:
    return row[columns[0]] if len(columns) == 1 else tuple(row[c] for c in columns)


@dataclass(frozen=True)
class Lookup:
    """A relation of the engine's boundary (``rdf_has/3``, ``rdfs_individual_of/2``, …) as a
    base relation of a plan: its answers with the constants a goal writes given (``pattern``
    marks their positions); its columns are the other positions, in order."""

    predicate: Predicate
    pattern: Pattern
    constants: tuple[Term, ...]

    @property
    def positions(self) -> list[int]:
        """Where the constants are."""
        return [i for i, given in enumerate(self.pattern) if given]


Probe = tuple[dict[Any, Any], Callable[[Any], Any]]
"""A look-up of a :class:`LookupRows` by some columns: the answers of the keys met so far,
and the function that fetches a key's answers (and keeps them in the dict)."""


class LookupRows:
    """The rows of a :class:`Lookup` as keys, fetched from the relation as the joins probe
    them (one look-up per key, kept), or all of them once a join scans the relation.

    A probe answers the columns its key does not give, in order: the relation's own answer
    tuples (:meth:`~vrdemo.logic.relation.Relation.prober`, a prepared look-up of the
    pattern), kept as they are when every value is its own key (IRIs, atoms, integers: no
    tuple is made), else as keys. ``tagged`` tells whether a tagged key was made."""

    def __init__(self, lookup: Lookup) -> None:
        relation = lookup.predicate.relation
        assert relation is not None
        self.relation = relation
        self.lookup = lookup
        self.free = [i for i, given in enumerate(lookup.pattern) if not given]
        self.all: Relation | None = None
        self.probes: dict[tuple[int, ...], Probe] = {}
        self.tagged = False

    def whole(self) -> Relation:
        if self.all is None:
            self.all = Relation(len(self.free))
            answers = self.relation.lookup(self.lookup.pattern, self.lookup.constants)
            for answer in self.keyed(answers):
                self.all.add(answer)
        return self.all

    @property
    def rows(self) -> list[tuple[Any, ...]]:
        return self.whole().rows

    @property
    def seen(self) -> Any:
        return self.whole().seen

    def keyed(self, answers: Any) -> Any:
        """The answers as keys: the same tuples when every value is its own key."""
        for answer in answers:
            for value in answer:
                if value.__class__ not in OWN_KEYS and not (
                    value.__class__ is tuple and is_plain(value)
                ):
                    converted = [tuple([key_of(v) for v in a]) for a in answers]
                    self.tagged = self.tagged or any(map(has_tagged, converted))
                    return converted
        return answers

    def probe(self, columns: tuple[int, ...]) -> Probe:
        """The answers whose ``columns`` hold a key (one value, or a tuple of them): the
        values of the other columns, each key asked once for the state's life. A
        :data:`Probe`: the joins read the dict, and call the function on a miss."""
        found = self.probes.get(columns)
        if found is None:
            found = self.probes[columns] = self.prober(columns)
        return found

    def prober(self, columns: tuple[int, ...]) -> Probe:
        pattern = list(self.lookup.pattern)
        for c in columns:
            pattern[self.free[c]] = True
        asked = tuple(pattern)
        found: dict[Any, Any] = {}
        if not self.relation.supports(asked):  # the whole relation, indexed here
            index = self.whole().index(columns)
            others = [c for c in range(len(self.free)) if c not in columns]

            def from_index(key: Any) -> Any:
                rows = found[key] = [tuple([r[c] for c in others]) for r in index.get(key, EMPTY)]
                return rows

            return found, from_index
        fixed = dict(zip(self.lookup.positions, self.lookup.constants, strict=True))
        answers_of = self.relation.prober(asked, fixed)  # one value, or a tuple of them
        keyed = self.keyed
        single = len(columns) == 1

        def miss(key: Any) -> Any:
            if single:
                given = term_of(key) if is_tagged(key) else key
            else:
                given = tuple([term_of(k) for k in key])
            rows = found[key] = keyed(answers_of(given))
            return rows

        return found, miss

    def index(self, columns: tuple[int, ...]) -> dict[Any, list[tuple[Any, ...]]]:
        return self.whole().index(columns)


OWN_KEYS = frozenset({int, str, IRI})
"""The classes of values that are their own keys (:func:`key_of`)."""


def has_tagged(row: tuple[Any, ...]) -> bool:
    return any(map(is_tagged, row))


# -- the Datalog program of a call ----------------------------------------------------------
# A goal of an analysed rule body is ("atom", relation, args) with args variables or keys,
# or ("test", predicate, goal term, location) for a built-in.
Goal = tuple[Any, ...]


class Rule:
    """``head_relation(head_args) :- goals``: relations are numbers in a :class:`Plan`."""

    __slots__ = ("goals", "head", "head_args")

    def __init__(self, head: int, head_args: tuple[Any, ...], goals: list[Goal]) -> None:
        self.head = head
        self.head_args = head_args
        self.goals = goals


class Plan:
    """A tabled predicate specialised to a pattern of bound arguments, with every relation it
    reaches and the generated ``fixpoint`` function that evaluates them."""

    def __init__(self) -> None:
        self.relations: list[Any] = []  # a key per relation: ("answers"|"magic", p, a) or p
        self.numbers: dict[Any, int] = {}
        self.rules: list[Rule] = []
        self.may_tag = False  # whether a tagged key can occur (floats, strings...)
        self.makes_tags = False  # whether the rules make one (not only a relation's answers)
        self.fixpoint: Callable[..., int] = no_fixpoint
        self.indexes: list[tuple[int, tuple[int, ...]]] = []  # (relation, columns) to keep
        self.joins = 0  # how many joins read a derived relation (each has a cursor)

    def relation(self, key: Any) -> int:
        number = self.numbers.get(key)
        if number is None:
            number = self.numbers[key] = len(self.relations)
            self.relations.append(key)
        return number


def fingerprint(predicates: list[Predicate]) -> tuple[Any, ...]:
    """Changes when any of the predicates gains a clause or changes kind."""
    return tuple((p.kind, len(p.clauses)) for p in predicates)


def no_fixpoint(*_: Any) -> int:
    return 0


def is_fact_predicate(predicate: Predicate) -> bool:
    """A predicate made only of ground facts (a relation, for this evaluator)."""
    return predicate.is_facts()


class Analyser:
    """Builds the :class:`Plan` of a predicate and adornment, or raises :class:`NotDatalog`."""

    def __init__(self, find: Callable[[str, int], Predicate | None]) -> None:
        self.find = find
        self.used: dict[Predicate, None] = {}  # every predicate looked at, in order

    def plan(self, root: Predicate, adornment: tuple[bool, ...]) -> Plan:
        plan = Plan()
        todo = [(root, adornment)]
        done: set[tuple[Predicate, tuple[bool, ...]]] = set()
        while todo:
            predicate, bound = todo.pop()
            if (predicate, bound) in done:
                continue
            done.add((predicate, bound))
            self.specialise(plan, predicate, bound, todo)
        return plan

    def specialise(
        self,
        plan: Plan,
        predicate: Predicate,
        bound: tuple[bool, ...],
        todo: list[tuple[Predicate, tuple[bool, ...]]],
    ) -> None:
        """The rules of ``predicate`` called with ``bound`` arguments bound."""
        self.used[predicate] = None
        answers = plan.relation(("answers", predicate, bound))
        magic = plan.relation(("magic", predicate, bound)) if any(bound) else None
        facts_used = False
        for head, body in zip(predicate.heads, predicate.bodies, strict=True):
            if not body:
                if not all(map(is_ground, head)):
                    raise NotDatalog
                facts_used = True
                continue
            if len(body) > MAX_GOALS:
                raise NotDatalog  # its joins would nest deeper than Python compiles
            head_args = tuple(self.argument(a, plan) for a in head)
            goals: list[Goal] = []
            if magic is not None:
                goals.append(("atom", magic, masked(head_args, bound)))
            known = set(v for v, b in zip(head_args, bound, strict=True) if b and type(v) is Var)
            for goal, loc in body:
                goals.append(self.goal(plan, goal, loc, goals, known, todo))
            if not all(type(a) is not Var or a in known for a in head_args):
                raise NotDatalog  # a head variable the body does not bind
            if magic is not None and implies_demand(goals, answers, bound):
                del goals[0]
            plan.rules.append(Rule(answers, head_args, goals))
        if facts_used:  # p(X1..Xn) :- [magic,] facts of p(X1..Xn)
            args = tuple(Var() for _ in range(predicate.arity))
            goals = [] if magic is None else [("atom", magic, masked(args, bound))]
            goals.append(("atom", self.facts(plan, predicate), args))
            plan.rules.append(Rule(answers, args, goals))

    def goal(
        self,
        plan: Plan,
        goal: Term,
        loc: Location | None,
        before: list[Goal],
        known: set[Var],
        todo: list[tuple[Predicate, tuple[bool, ...]]],
    ) -> Goal:
        """One body goal, analysed; ``known`` gains the variables it binds."""
        if type(goal) is tuple:
            name, arity = goal[0], len(goal) - 1
        elif type(goal) is str:
            name, arity = goal, 0
        else:
            raise NotDatalog
        callee = self.find(name, arity)
        if callee is None:
            raise NotDatalog
        self.used[callee] = None  # whatever it is now, the plan is remade when it changes
        args = goal[1:] if type(goal) is tuple else ()
        if callee.kind == TABLED or (callee.kind == USER and not is_fact_predicate(callee)):
            # An untabled predicate of rules is derived as a tabled one: the caller's table
            # holds a set, which its answers' duplicates and order cannot change.
            keys = tuple(self.argument(a, plan) for a in args)
            bound = tuple(type(a) is not Var or a in known for a in keys)
            if any(bound):  # what this call asks for, as Prolog would call it here
                magic = plan.relation(("magic", callee, bound))
                asked = masked(keys, bound)
                if before != [("atom", magic, asked)]:  # not p's own demand, unchanged
                    plan.rules.append(Rule(magic, asked, list(before)))
            todo.append((callee, bound))
            known.update(a for a in keys if type(a) is Var)
            return ("atom", plan.relation(("answers", callee, bound)), keys)
        if is_fact_predicate(callee):
            keys = tuple(self.argument(a, plan) for a in args)
            known.update(a for a in keys if type(a) is Var)
            return ("atom", self.facts(plan, callee), keys)
        if callee.kind == RELATION:
            return self.lookup(plan, callee, args, known)
        if (name, arity) in TESTS:
            return self.test(callee, goal, loc, known, plan)
        raise NotDatalog

    def lookup(
        self, plan: Plan, callee: Predicate, args: tuple[Term, ...], known: set[Var]
    ) -> Goal:
        """A goal of a relation: a :class:`Lookup` of the constants it writes (a relation
        that may raise, or changes what it answers, stays the top-down engine's)."""
        relation = callee.relation
        if relation is None or not relation.pure or relation.may_raise or relation.batched:
            raise NotDatalog
        if any(type(a) is tuple and variables(a) for a in args):
            raise NotDatalog
        written = tuple(type(a) is not Var for a in args)
        pattern = weaker(relation, written)
        if pattern is None:
            raise NotDatalog
        constants = tuple(a for a, given in zip(args, pattern, strict=True) if given)
        keys = tuple(
            self.argument(a, plan) for a, given in zip(args, pattern, strict=True) if not given
        )
        known.update(a for a in keys if type(a) is Var)
        plan.may_tag = True  # its values may be floats or strings (LookupRows.tagged)
        return ("atom", plan.relation(Lookup(callee, pattern, constants)), keys)

    def test(
        self, callee: Predicate, goal: Term, loc: Location | None, known: set[Var], plan: Plan
    ) -> Goal:
        name, left, right = goal
        if name == "is" and type(left) is Var and left not in known:
            if not variables(right) <= known:
                raise NotDatalog
            known.add(left)
            plan.may_tag = plan.makes_tags = True  # the value may be a float
            return ("test", callee, goal, loc)
        if name == "=":
            for new, other in ((left, right), (right, left)):
                if type(new) is Var and new not in known and variables(other) <= known:
                    if type(other) is not Var and variables(other):
                        raise NotDatalog  # a compound built from variables
                    known.add(new)
                    if type(other) is not Var:
                        self.argument(other, plan)  # may tag
                    return ("test", callee, goal, loc)
        if not variables(goal) <= known:
            raise NotDatalog
        return ("test", callee, goal, loc)

    def facts(self, plan: Plan, predicate: Predicate) -> int:
        self.used[predicate] = None
        if any(not is_plain(a) for head in predicate.heads for a in head):
            plan.may_tag = plan.makes_tags = True
        return plan.relation(predicate)

    def argument(self, term: Term, plan: Plan) -> Any:
        """A variable stays; a ground term becomes its key; anything else is not Datalog."""
        if type(term) is Var:
            return term
        if type(term) is tuple and variables(term):
            raise NotDatalog
        key = key_of(term)
        if key is not term:
            plan.may_tag = plan.makes_tags = True
        return key


def implies_demand(goals: list[Goal], answers: int, bound: tuple[bool, ...]) -> bool:
    """Whether the goal after a rule's demand (its magic atom) implies it: a call of the same
    specialised predicate with the same bound arguments (``path(X, Z)`` in ``path(X, Y)``'s
    rule, left recursion), whose every answer was asked for with those arguments."""
    if len(goals) < 2 or goals[1][0] != "atom" or goals[1][1] != answers:
        return False
    return masked(goals[1][2], bound) == goals[0][2]


def masked(args: tuple[Any, ...], bound: tuple[bool, ...]) -> tuple[Any, ...]:
    return tuple(a for a, b in zip(args, bound, strict=True) if b)


def variables(term: Term) -> set[Var]:
    found: set[Var] = set()
    stack = [term]
    while stack:
        t = stack.pop()
        if type(t) is Var:
            found.add(t)
        elif type(t) is tuple:
            stack.extend(t[1:])
    return found


# -- the generated fixpoint ---------------------------------------------------------------
class FixpointWriter(SourceWriter):
    """Writes the source of a plan's ``fixpoint(R, C, check, first)``: ``R`` its relations,
    ``C`` the cursors of its joins, ``check`` the budget, ``first`` whether to run the rules
    that read no derived relation (they run once). Returns the number of rows it read."""

    def __init__(self, plan: Plan, indexes: dict[tuple[int, tuple[int, ...]], str]) -> None:
        super().__init__()
        self.plan = plan
        self.indexes = indexes  # (relation, columns) -> local name; filled on a first pass
        self.names: dict[Var, str] = {}
        self.joins = 0
        self.progress = "0"  # the sum of the join cursors, as code
        self.probes: dict[tuple[int, tuple[int, ...]], str] = {}  # a Lookup's, by columns
        self.scanned: set[int] = set()  # the Lookups whose rows are read whole

    def derived(self, relation: int) -> bool:
        return type(self.plan.relations[relation]) is tuple  # answers or magic, not facts

    def looked_up(self, relation: int) -> bool:
        return type(self.plan.relations[relation]) is Lookup

    def write(self) -> str:
        plan = self.plan
        joins = [
            (rule, i)
            for rule in plan.rules
            for i, goal in enumerate(rule.goals)
            if goal[0] == "atom" and self.derived(goal[1])
        ]
        self.joins = len(joins)
        progress = self.progress = " + ".join(f"c{j}" for j in range(len(joins))) or "0"
        body: list[str] = []
        self.lines = body
        for rule in plan.rules:
            if not any(g[0] == "atom" and self.derived(g[1]) for g in rule.goals):
                self.names = {}
                self.emit(2, "for _ in ONCE:")  # a loop, for the tests' ``continue``
                self.join(rule, None, [], 3)
        initial, body = body, []
        self.lines = body
        for j, (rule, delta) in enumerate(joins):
            # The join reads its relation from its cursor on, rows derived meanwhile too.
            relation, args = rule.goals[delta][1:]
            self.names = {}
            target, checks = self.unpack(args, ())
            # By index, not islice(rows, c): islice steps over the c rows before, and a
            # fixpoint resumed once per call (a key at a time) would read them all again.
            self.emit(2, f"while c{j} < len(rows{relation}):")
            self.emit(3, f"{target} = rows{relation}[c{j}]")
            self.emit(3, f"c{j} += 1")
            self.emit(3, f"if not c{j} & 4095: check(n + {progress} - start)")
            self.join(rule, delta, checks, 3)
        prelude = ["def fixpoint(R, C, check, first):"]
        for r in range(len(plan.relations)):
            if not self.looked_up(r) or r in self.scanned:  # a Lookup's rows: only if read
                prelude.append(f"    rows{r} = R[{r}].rows; seen{r} = R[{r}].seen")
        for (r, columns), name in self.probes.items():
            prelude.append(f"    {name}, {name}m = R[{r}].probe({columns!r})")
        for r in sorted(set(rule.head for rule in plan.rules)):
            prelude.append(f"    push{r} = rows{r}.append")
        for (r, columns), name in self.indexes.items():
            prelude.append(f"    {name} = R[{r}].indexes[{columns!r}]")
        cursors = "".join(f"c{j}, " for j in range(len(joins)))
        if joins:
            prelude.append(f"    {cursors} = C")
        # The work, in steps, is the rows read by the delta loops (their cursors' progress)
        # and by the loops nested in them, but the innermost: that one is as long as an
        # index bucket at most, while the others multiply (a runaway recursion, a big join).
        prelude += [f"    start = {progress}", "    n = 0", "    if first:"]
        prelude += initial or ["        pass"]
        prelude += ["    while True:", f"        before = {progress}"]
        prelude += body
        prelude += [f"        if {progress} == before:", "            break"]
        if joins:
            prelude.append(f"    C[:] = ({cursors})")
        prelude.append(f"    return n + {progress} - start")
        return "\n".join(prelude)

    # -- pieces ---------------------------------------------------------------------------
    def arg(self, a: Any) -> str:
        return self.names[a] if type(a) is Var else self.const(a)

    def index(self, relation: int, columns: tuple[int, ...]) -> str:
        name = self.indexes.get((relation, columns))
        if name is None:
            name = self.indexes[relation, columns] = f"ix{relation}_" + "_".join(map(str, columns))
        return name

    def join(self, rule: Rule, delta: int | None, checks: list[str], indent: int) -> None:
        """The body of one join, inside the loop over its delta atom's rows (``checks``
        filter them): the other goals in their order, each a nested loop, a look-up or a
        test; last, the head's insertion."""
        goals = list(rule.goals)
        if delta is not None:
            del goals[delta]
            goals = self.bound_first(goals)
        if checks:
            self.emit(indent, f"if {' or '.join(checks)}: continue")
        loops = []  # where each nested loop's body starts
        for goal in goals:
            if goal[0] == "atom":
                deeper = self.atom(goal[1], goal[2], indent)
                if deeper > indent:
                    loops.append((len(self.lines), deeper))
                indent = deeper
            else:
                self.test(goal[1], goal[2], goal[3], indent)
        self.insert(rule.head, rule.head_args, indent)
        for at, depth in reversed(loops[:-1]):  # all but the innermost: see write
            self.lines[at:at] = [
                "    " * depth + "n += 1",
                "    " * depth + f"if not n & 4095: check(n + {self.progress} - start)",
            ]

    def bound_first(self, goals: list[Goal]) -> list[Goal]:
        """The goals of a join after its delta atom, each next one the first (as written)
        with the most of its columns bound by then, a test with all its variables bound, or
        else the first left: a rule ``p(A, C) :- magic(A), e(A, B), p(B, C)`` joined on a new
        ``p(B, C)`` looks ``e(A, B)`` up by ``B`` and tests ``magic(A)``, instead of reading
        every demanded ``A`` for each new row (the written order is valid too, since every
        goal but the delta keeps its place relative to the others it depends on)."""
        bound = set(self.names)
        ordered: list[Goal] = []
        while goals:
            best, most = 0, -1
            for k, goal in enumerate(goals):
                if goal[0] == "atom":
                    args = goal[2]
                    count = sum(type(a) is not Var or a in bound for a in args)
                    score = 2 * len(args) + 1 if count == len(args) else 2 * count
                else:
                    score = 2 * 99 if variables(goal[2]) <= bound else -1
                if score > most and (score > 0 or k == 0):
                    best, most = k, score
            goal = goals.pop(best)
            ordered.append(goal)
            bound.update(
                variables(goal[2]) if goal[0] == "test" else (a for a in goal[2] if type(a) is Var)
            )
        return ordered

    def unpack(self, args: tuple[Any, ...], matched: tuple[int, ...]) -> tuple[str, list[str]]:
        """The loop target naming a row's columns that bind new variables, and the tests
        of the others (a repeated variable or a constant in a column not looked up)."""
        parts, checks = [], []
        for i, a in enumerate(args):
            if i in matched:
                parts.append("_")
            elif type(a) is Var and a not in self.names:
                self.names[a] = self.fresh("v")
                parts.append(self.names[a])
            else:
                part = self.fresh("t")
                parts.append(part)
                checks.append(f"{part} != {self.arg(a)}")
        if all(p == "_" for p in parts):
            return "_", checks
        return f"({''.join(f'{p}, ' for p in parts)})", checks

    def atom(self, relation: int, args: tuple[Any, ...], indent: int) -> int:
        matched = tuple(i for i, a in enumerate(args) if type(a) is not Var or a in self.names)
        if self.looked_up(relation):
            if not matched:
                self.scanned.add(relation)
            else:  # the relation asked for the bound columns' key
                fresh = f"pb{relation}_{len(self.probes)}"
                name = self.probes.setdefault((relation, matched), fresh)
                keys = [self.arg(args[i]) for i in matched]
                key = keys[0] if len(keys) == 1 else f"({', '.join(keys)})"
                found = self.fresh("r")  # the answers kept, or fetched on a miss
                self.emit(indent, f"{found} = {name}.get({key})")
                self.emit(indent, f"if {found} is None: {found} = {name}m({key})")
                if len(matched) == len(args):
                    self.emit(indent, f"if not {found}: continue")
                    return indent
                # a probe answers the other columns only
                others = tuple(a for i, a in enumerate(args) if i not in matched)
                target, checks = self.unpack(others, ())
                self.emit(indent, f"for {target} in {found}:")
                if checks:
                    self.emit(indent + 1, f"if {' or '.join(checks)}: continue")
                return indent + 1
        if len(matched) == len(args):
            first, rest = self.seen_parts([self.arg(a) for a in args])
            known = f"seen{relation}" if first is None else f"seen{relation}.get({first}, EMPTY)"
            self.emit(indent, f"if {rest} not in {known}: continue")
            return indent
        if matched:
            keys = [self.arg(args[i]) for i in matched]
            key = keys[0] if len(keys) == 1 else f"({', '.join(keys)})"
            source = f"{self.index(relation, matched)}.get({key}, EMPTY)"
        else:
            source = f"rows{relation}"
        if self.derived(relation):
            # Only the rows there now: those derived meanwhile are joined as deltas (by the
            # join whose delta they are), and reading them here too would do it twice.
            rows = self.fresh("r")
            self.emit(indent, f"{rows} = {source}")
            source = f"islice({rows}, len({rows}))"
        target, checks = self.unpack(args, matched)
        self.emit(indent, f"for {target} in {source}:")
        if checks:
            self.emit(indent + 1, f"if {' or '.join(checks)}: continue")
        return indent + 1

    def test(self, predicate: Predicate, goal: Term, loc: Location | None, indent: int) -> None:
        """A built-in: ``V is E`` and ``V = T`` with ``V`` new bind it; the others test."""
        name, left, right = goal
        code: list[str] = []
        if name == "is" and type(left) is Var and left not in self.names:
            value = self.names[left] = self.fresh("v")
            code.append(f"{value} = evaluate({self.term(right)})")
            code.append(f"if {value}.__class__ is float: {value} = key_of({value})")
        elif name == "=" and type(left) is Var and left not in self.names:
            self.names[left] = self.arg(right if type(right) is Var else key_of(right))
        elif name == "=" and type(right) is Var and right not in self.names:
            self.names[right] = self.arg(left if type(left) is Var else key_of(left))
        elif name in COMPARED and all(type(a) in (Var, int, float) for a in (left, right)):
            # numbers compared in place; anything else (an error to raise) by the built-in
            a, b = self.fresh("a"), self.fresh("a")
            code.append(f"{a} = {self.term(left)}; {b} = {self.term(right)}")
            code.append(f"if {a}.__class__ in NUMBERS and {b}.__class__ in NUMBERS:")
            code.append(f"    if not {a} {COMPARED[name]} {b}: continue")
            code.append(f"elif not {self.const(predicate.function)}(({name!r}, {a}, {b}), TRAIL):")
            code.append("    continue")
        else:
            code.append(f"if not {self.const(predicate.function)}({self.term(goal)}, TRAIL):")
            code.append("    continue")
        if code and loc is not None:  # an error names the goal, not the tabled call
            self.emit(indent, "try:")
            for text in code:
                self.emit(indent + 1, text)
            self.emit(indent, "except PrologError as error:")
            self.emit(indent + 1, f"raise RuleError(error.kind, error.message, {self.const(loc)})")
        else:
            for text in code:
                self.emit(indent, text)

    def term(self, term: Term) -> str:
        """An expression building a built-in's argument from the bound variables (as terms)."""
        if type(term) is Var:
            return f"term_of({self.names[term]})" if self.plan.may_tag else self.names[term]
        if type(term) is tuple and variables(term):
            parts = [repr(term[0])] + [self.term(a) for a in term[1:]]
            return "(" + "".join(f"{p}, " for p in parts) + ")"
        return self.const(term)

    def seen_parts(self, values: list[str]) -> tuple[str | None, str]:
        """How a row of these values is looked up in a relation's ``seen`` (see Relation)."""
        if len(values) >= 2:
            rest = values[1] if len(values) == 2 else f"({''.join(f'{v}, ' for v in values[1:])})"
            return values[0], rest
        return None, values[0] if values else "()"

    def insert(self, relation: int, args: tuple[Any, ...], indent: int) -> None:
        values = [self.arg(a) for a in args]
        first, rest = self.seen_parts(values)
        if first is None:
            self.emit(indent, f"if {rest} not in seen{relation}:")
            self.emit(indent + 1, f"seen{relation}.add({rest})")
        else:
            self.emit(indent, f"s = seen{relation}.get({first})")
            self.emit(indent, f"if s is None: s = seen{relation}[{first}] = set()")
            self.emit(indent, f"if {rest} not in s:")
            self.emit(indent + 1, f"s.add({rest})")
        self.emit(indent + 1, f"h = ({''.join(f'{v}, ' for v in values)})")
        self.emit(indent + 1, f"push{relation}(h)")
        for (r, columns), name in self.indexes.items():
            if r != relation:
                continue
            keys = [values[c] for c in columns]
            key = keys[0] if len(keys) == 1 else f"({', '.join(keys)})"
            self.emit(indent + 1, f"b = {name}.get({key})")
            self.emit(indent + 1, f"if b is None: {name}[{key}] = [h]")
            self.emit(indent + 1, "else: b.append(h)")


COMPARED = {"<": "<", ">": ">", "=<": "<=", ">=": ">=", "=:=": "==", "=\\=": "!="}
"""The arithmetic comparisons written in place (as Python's operators) when both sides are
numbers."""


def compile_plan(plan: Plan, root_index: tuple[int, tuple[int, ...]] | None) -> None:
    """Generate and compile ``plan.fixpoint``; ``root_index`` is the call's answer index."""
    indexes: dict[tuple[int, tuple[int, ...]], str] = {}
    if root_index is not None:
        indexes[root_index] = f"ix{root_index[0]}_" + "_".join(map(str, root_index[1]))
    FixpointWriter(plan, indexes).write()  # a first pass finds every index the joins use
    writer = FixpointWriter(plan, indexes)
    source = writer.write()
    namespace: dict[str, Any] = {
        "EMPTY": EMPTY,
        "NUMBERS": frozenset({int, float}),
        "islice": islice,
        "ONCE": (None,),
        "TRAIL": [],
        "evaluate": evaluate,
        "key_of": key_of,
        "term_of": term_of,
        "PrologError": PrologError,
        "RuleError": RuleError,
        **writer.consts,
    }
    exec(compile(source, "<fixpoint>", "exec"), namespace)
    plan.fixpoint = namespace["fixpoint"]
    plan.indexes = list(indexes)
    plan.joins = writer.joins


# -- the evaluator the engine asks ----------------------------------------------------------
class State:
    """The relations and join cursors of one plan, between the calls it answers."""

    __slots__ = ("cursors", "plan", "relations", "started", "tagged")

    def __init__(self, plan: Plan, relations: list[Relation | LookupRows]) -> None:
        self.plan = plan
        self.relations = relations
        self.cursors = [0] * plan.joins
        self.started = False  # whether the rules that read no derived relation have run
        # whether a tagged key can be in its rows: made by the rules or a seed (a relation's
        # answers say so themselves: tagged_rows)
        self.tagged = plan.makes_tags

    def tagged_rows(self) -> bool:
        """Whether a tagged key can be in its rows (the rules', a seed's, a relation's)."""
        return self.tagged or any(type(r) is LookupRows and r.tagged for r in self.relations)

    def derived(self, number: int) -> Relation:
        """A relation the plan derives (its answers or a magic relation)."""
        relation = self.relations[number]
        assert isinstance(relation, Relation)
        return relation


Adornment = tuple[bool, ...]

FROZEN_LEAST = 256
"""Kept answers of fewer rows stay a list of tuples (as few objects as the collector would
hardly notice); more become a numpy array (numpy is imported then, not before)."""


class Answered:
    """The complete answers of a plan's root (a predicate called with some arguments bound)
    for the keys earlier queries asked, kept until the program changes.

    ``rows`` holds each key's rows together, in the order they were derived; ``keys`` maps
    a key (the bound arguments' keys: one value, or a tuple of them) to its number ``i`` in
    the order kept, and its rows are ``rows[starts[i]:starts[i + 1]]`` (a key asked that has
    no answer, none). The rows are a numpy array of objects (``FROZEN_LEAST`` rows or more):
    one object to Python's cyclic collector, which does not look inside it, where a list of
    tuples of IRIs is as many objects as rows, walked by every collection of the generation
    they are in (the numbers are ints in a list: no object a collection walks either). With
    no argument bound there are no keys: every row is the answer."""

    __slots__ = ("every", "keys", "plan", "rows", "starts", "tagged")

    def __init__(self, plan: Plan, adornment: Adornment, tagged: bool) -> None:
        self.plan = plan
        self.every = not any(adornment)  # no argument bound: every row is the answer
        self.tagged = tagged
        self.rows: Any = []
        self.keys: dict[Any, int] = {}
        self.starts = [0]

    def rows_of(self, seed: tuple[Any, ...]) -> list[tuple[Any, ...]] | None:
        """The rows of a key (the values of every argument), None when it was never asked."""
        if self.every:
            return self.tuples(0, len(self.rows))
        i = self.keys.get(seed[0] if len(seed) == 1 else seed)
        return None if i is None else self.tuples(self.starts[i], self.starts[i + 1])

    def tuples(self, start: int, stop: int) -> list[tuple[Any, ...]]:
        if type(self.rows) is list:
            return self.rows[start:stop]
        return list(map(tuple, self.rows[start:stop].tolist()))

    def add_all(self, rows: list[tuple[Any, ...]]) -> None:
        """Every answer (no argument bound)."""
        self.rows = frozen(list(rows))

    def add(self, demanded: list[tuple[Any, ...]], index: dict[Any, list[tuple[Any, ...]]]) -> None:
        """The rows of each key demanded (the magic relation's) not kept already, from the
        answer relation's index by the bound columns."""
        keys, starts = self.keys, self.starts
        added: list[tuple[Any, ...]] = []
        for seed in demanded:
            key = seed[0] if len(seed) == 1 else seed
            if key in keys:
                continue  # kept from an earlier query (the same rows, maybe in another order)
            rows = index.get(key, EMPTY)
            keys[key] = len(starts) - 1
            starts.append(starts[-1] + len(rows))
            added.extend(rows)
        if not added:
            return
        if type(self.rows) is list:
            self.rows = frozen(self.rows + added)
        else:
            import numpy

            self.rows = numpy.concatenate([self.rows, frozen(added, least=0)])


def frozen(rows: list[tuple[Any, ...]], least: int = FROZEN_LEAST) -> Any:
    """Rows as kept: a list of tuples when fewer than ``least``, else a numpy array of
    objects (a row of it a row; a compound term one object)."""
    if len(rows) < least:
        return rows
    import numpy

    width = len(rows[0])
    flat = numpy.fromiter(chain.from_iterable(rows), dtype=object, count=len(rows) * width)
    return flat.reshape(len(rows), width)


class SetTables:
    """The set-at-a-time tables of one engine: plans by (predicate, adornment), their states
    until :meth:`clear`, and the relations of fact predicates."""

    def __init__(self, find: Callable[[str, int], Predicate | None]) -> None:
        self.find = find
        # (predicate, adornment) -> (fingerprint, plan or None, the predicates it depends on)
        self.plans: dict[tuple[Predicate, Adornment], tuple[Any, Plan | None, list[Predicate]]]
        self.plans = {}
        self.states: dict[tuple[Predicate, Adornment], State] = {}  # this query's
        self.answered: dict[tuple[Predicate, Adornment], Answered] = {}  # earlier queries'
        self.facts: dict[Predicate, tuple[int, Relation]] = {}

    def clear(self) -> None:
        self.states.clear()
        self.answered.clear()

    def settle(self) -> None:
        """The query has ended: what each state answered is kept (:class:`Answered`, merged
        with what earlier queries kept), and the states are let go."""
        for key, state in self.states.items():
            predicate, adornment = key
            plan = state.plan
            root = state.derived(plan.numbers["answers", predicate, adornment])
            kept = self.answered.get(key)
            if kept is None or kept.plan is not plan:
                kept = self.answered[key] = Answered(plan, adornment, state.tagged_rows())
            else:
                kept.tagged = kept.tagged or state.tagged_rows()
            if not any(adornment):
                kept.add_all(root.rows)
                continue
            magic = state.derived(plan.numbers["magic", predicate, adornment])
            index = root.indexes[tuple(i for i, bound in enumerate(adornment) if bound)]
            kept.add(magic.rows, index)
        self.states.clear()

    def answers(
        self, predicate: Predicate, goal: Any, check: Check
    ) -> tuple[list[tuple[Any, ...]], int] | None:
        """The answers of a call, as tuples of the values of its variables (in order of first
        appearance), and the work it took; None when the call is not for this evaluator."""
        args = goal[1:] if type(goal) is tuple else ()
        try:
            given = [ground_key(a) for a in args]
        except NotDatalog:
            return None
        adornment = tuple(bound for bound, _ in given)
        seed = tuple(k for bound, k in given if bound)
        found = self.derive(predicate, adornment, [seed], check)
        if found is None:
            return None
        (rows,), work, tagged = found
        return project(rows, args, tagged), work

    def answers_of_keys(
        self, predicate: Predicate, adornment: Adornment, keys: list[tuple[Term, ...]], check: Check
    ) -> tuple[list[list[tuple[Term, ...]]], int] | None:
        """For each key (the ground values of the bound arguments), the values of the free
        arguments of its answers, all keys asked at once (one fixpoint, not one a key); None
        when the predicate is not for this evaluator."""
        seeds = [tuple([key_of(v) for v in key]) for key in keys]
        found = self.derive(predicate, adornment, seeds, check)
        if found is None:
            return None
        per_key, work, tagged = found
        free = tuple(i for i, bound in enumerate(adornment) if not bound)
        pick = itemgetter(*free) if len(free) > 1 else None
        out = []
        for rows in per_key:
            if tagged:
                rows = [tuple([term_of(v) for v in r]) for r in rows]
            if pick is not None:
                out.append([pick(r) for r in rows])
            elif free:
                out.append([(r[free[0]],) for r in rows])
            else:
                out.append([() for _ in rows])
        return out, work

    def derive(
        self, predicate: Predicate, adornment: Adornment, seeds: list[tuple[Any, ...]], check: Check
    ) -> tuple[list[list[tuple[Any, ...]]], int, bool] | None:
        """Each seed's answer rows (keys): kept by an earlier query, or after one run of the
        fixpoint with every other seed demanded; the work; whether rows may hold tagged keys."""
        plan = self.plan(predicate, adornment)
        if plan is None:
            return None
        key = (predicate, adornment)
        kept = self.answered.get(key)
        if kept is not None and kept.plan is plan:
            known = [kept.rows_of(seed) for seed in seeds]
            if all(rows is not None for rows in known):
                return known, 0, kept.tagged  # type: ignore[return-value]
            new = [seed for seed, rows in zip(seeds, known, strict=True) if rows is None]
            found = self.derive_new(key, plan, new, check)
            rows_of_new = iter(found[0])
            rows = [next(rows_of_new) if rows is None else rows for rows in known]
            return rows, found[1], found[2] or kept.tagged
        return self.derive_new(key, plan, seeds, check)

    def derive_new(
        self,
        key: tuple[Predicate, Adornment],
        plan: Plan,
        seeds: list[tuple[Any, ...]],
        check: Check,
    ) -> tuple[list[list[tuple[Any, ...]]], int, bool]:
        """:meth:`derive` by this query's state of the plan (started on first use)."""
        predicate, adornment = key
        state = self.states.get(key)
        if state is None or state.plan is not plan:
            state = self.states[key] = self.start(plan)
        if any(adornment):
            magic = state.derived(plan.numbers["magic", predicate, adornment])
            for seed in seeds:
                if any(is_tagged(k) for k in seed):
                    state.tagged = True  # the call's own values can flow into answers
                magic.add(seed)
        try:
            work = plan.fixpoint(state.relations, state.cursors, check, not state.started)
        except BaseException:  # out of budget, or an error: the state is half done
            del self.states[key]
            raise
        state.started = True
        relation = state.derived(plan.numbers["answers", predicate, adornment])
        if not any(adornment):
            return [relation.rows for _ in seeds], work, state.tagged_rows()
        index = relation.indexes[tuple(i for i, bound in enumerate(adornment) if bound)]
        rows = [index.get(seed[0] if len(seed) == 1 else seed, []) for seed in seeds]
        return rows, work, state.tagged_rows()

    def plan(self, predicate: Predicate, adornment: Adornment) -> Plan | None:
        """The compiled plan, or None when the program is not Datalog (either is remembered
        until a predicate it was made from changes)."""
        known = self.plans.get((predicate, adornment))
        if known is not None and known[0] == fingerprint(known[2]):
            return known[1]
        analyser = Analyser(self.find)
        try:
            plan: Plan | None = analyser.plan(predicate, adornment)
        except NotDatalog:
            plan = None
        used = list(analyser.used)
        if plan is not None:
            columns = tuple(i for i, bound in enumerate(adornment) if bound)
            root = plan.numbers["answers", predicate, adornment]
            compile_plan(plan, (root, columns) if columns else None)
        self.plans[predicate, adornment] = (fingerprint(used), plan, used)
        return plan

    def start(self, plan: Plan) -> State:
        relations = [
            self.fact_relation(key)
            if isinstance(key, Predicate)
            else LookupRows(key)
            if isinstance(key, Lookup)
            else Relation(arity(key))
            for key in plan.relations
        ]
        for r, columns in plan.indexes:
            relations[r].index(columns)
        return State(plan, relations)

    def fact_relation(self, predicate: Predicate) -> Relation:
        """The ground facts of a predicate as a relation of keys (kept while it is unchanged)."""
        known = self.facts.get(predicate)
        if known is not None and known[0] == len(predicate.clauses):
            return known[1]
        relation = Relation(predicate.arity)
        for head, body in zip(predicate.heads, predicate.bodies, strict=True):
            if not body:
                relation.add(tuple([key_of(a) for a in head]))
        self.facts[predicate] = (len(predicate.clauses), relation)
        return relation


def arity(key: tuple[str, Predicate, Adornment]) -> int:
    """The arity of a derived relation: a predicate's, or its bound arguments' (magic)."""
    kind, predicate, adornment = key
    return predicate.arity if kind == "answers" else sum(adornment)


def project(rows: list[tuple[Any, ...]], args: tuple[Term, ...], tagged: bool) -> list[Any]:
    """The rows as answers of a call with these arguments: the values of its variables, in
    order of first appearance (a repeated variable keeps the rows equal in its columns)."""
    outputs: list[int] = []
    same: list[tuple[int, int]] = []
    first: dict[Var, int] = {}
    for i, a in enumerate(args):
        while type(a) is Var and a.ref is not None:
            a = a.ref
        if type(a) is Var:
            if a in first:
                same.append((first[a], i))
            else:
                first[a] = i
                outputs.append(i)
    if same:
        rows = [r for r in rows if all(r[i] == r[j] for i, j in same)]
    if tagged:
        rows = [tuple([term_of(v) for v in r]) for r in rows]
    if len(outputs) == len(args):
        return rows  # all the columns: a completed relation's rows do not change any more
    if not outputs:
        return [() for _ in rows]
    if len(outputs) == 1:
        column = outputs[0]
        return [(r[column],) for r in rows]
    pick = itemgetter(*outputs)
    return [pick(r) for r in rows]
