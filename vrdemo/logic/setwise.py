"""Rule bodies evaluated set-at-a-time: a predicate's clauses compiled to joins over batches.

The top-down engine proves one goal at a time. For the rules recognition is made of — joins
of relations (facts, ``rdf_has``, computed predicates), comparisons and arithmetic on bound
values, negation, aggregates, if-then-else — this evaluator runs each predicate once for a
whole *batch* of calls instead: a call pattern (which arguments are bound) and a list of
keys (their values) go in; for each key, its answers come out. Inside a clause the goals are
nested loops over relation look-ups; a call of another predicate, a negation, an aggregate or
a computed predicate gathers the distinct keys of all the rows that reach it and asks once for
all of them (so a query over 5,000 episodes makes one DuckDB query per computed predicate, and
each predicate runs once per distinct key). Each predicate and pattern is generated as one
Python function whose source carries the clauses it came from (registered in ``linecache``, so
a traceback shows the rule; :meth:`PredicatePlan.source` prints it).

**The same answers as the top-down engine.** The goals of a clause run left to right and each
look-up gives its answers in the relation's order, so a call's answers come out in Prolog's
order, each as often as Prolog finds it: ``findall/3``, ``aggregate_all(bag(…))``,
``(C -> T ; E)`` (which takes C's first answer) give the same results. Only where the order
cannot show — under ``\\+``, in the condition of an if-then-else that binds nothing used after
it, in ``aggregate_all(count, …)`` and ``aggregate_all(set(…), …)`` — are the goals of a clause
reordered: by the relations' estimates of how many answers each look-up gives for what is bound
then, cheapest first (a comparison as soon as its variables are bound). Goals that may raise an
error (arithmetic, computed predicates) are never moved across other goals.

**Which predicates.** :meth:`Planner.plan` decides, per predicate and call pattern, and says
why not when it cannot (``vrdemo query --explain-plan`` prints it). A clause may use:

- calls of relations (facts, the KB's RDF predicates, registered Python predicates), of
  tabled predicates that are Datalog (:mod:`vrdemo.logic.seminaive`), and of other predicates
  this evaluator takes (a single-clause one is inlined, its body joined with the caller's);
- comparisons (``<`` … ``@>=``, ``==``, ``\\==``), ``=`` and ``\\=``, ``is``, the Allen
  relations, type tests, ``atom_length/2``, ``sum_list/2`` and the other deterministic
  built-ins on bound values; ``between/3``, ``length/2`` with a list, ``atom_concat/3``
  with both parts or the whole bound, and ``member/2``, ``last/2``, ``append/3``, ``nth0/3``,
  ``nth1/3``, ``reverse/2`` on bound lists;
- ``\\+ G``, ``(C -> T ; E)``, ``(C -> T)``, ``(A ; B)``, ``findall/3``, ``aggregate_all/3``,
  ``forall/2``, ``bagof/3`` and ``setof/3`` (grouped by their free variables unbound there:
  :meth:`Planner.grouped`), whose goals are again of this list.

Every variable a goal needs bound (a comparison's, an input of a computed predicate) must be
bound by the goals before it, and every head variable by the end of the clause. Recursion
(through any path of calls) and anything else — ``call/1`` of a variable, cut, side effects —
is left to the top-down engine. Values in the rows are ground terms.

**Errors.** A negation and a condition stop at each key's first answer, as the engine does;
but the rows of a batch are met in another order than the engine's, so the first error met
here need not be the engine's. So an error (a budget of steps included) is never this
evaluator's answer: :meth:`Program.ask_setwise` runs the query again top-down, and a call the
engine handed over (:meth:`Engine.call_setwise`) is run by its clauses.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import suppress
from functools import partial
from itertools import combinations, count
from typing import Any

from vrdemo.logic.aggregate import aggregate_spec, bags
from vrdemo.logic.compiler import LOCATED
from vrdemo.logic.database import DET, NONDET, RELATION, TABLED, USER, Database, Predicate
from vrdemo.logic.errors import Location, PrologError
from vrdemo.logic.parser import INFIX, PREFIX
from vrdemo.logic.relation import Relation, weaker
from vrdemo.logic.temporal import RELATIONS as ALLEN_RELATIONS
from vrdemo.logic.temporal import IntervalTable
from vrdemo.logic.terms import CONS, NAME_TYPES, NIL, Term, Var, is_ground
from vrdemo.logic.unify import undo, unify
from vrdemo.logic.variants import resolve, variant_of
from vrdemo.logic.writer import format_term, quote_atom

Pattern = tuple[bool, ...]
Check = Callable[[int], None]

NO_RAISE_TESTS = {"==", "\\==", "@<", "@>", "@=<", "@>=", "=", "\\="}
"""Comparisons that never raise on ground values: they may move to where their variables are
bound first."""

ARITHMETIC_TESTS = {"<", ">", "=<", ">=", "=:=", "=\\="}
TYPE_TESTS = {"atom", "atomic", "callable", "compound", "float", "ground", "integer"}
TYPE_TESTS |= {"is_list", "nonvar", "number", "string", "var"}
ALLEN_TESTS = {short: test for short, (_, test) in ALLEN_RELATIONS.items()}
ALLEN_TESTS |= {long: test for long, test in ALLEN_RELATIONS.values()}
ALLEN = set(ALLEN_TESTS)

FUNCTIONS: dict[tuple[str, int], tuple[int, ...]] = {
    ("atom_length", 2): (1,),
    ("atom_string", 2): (1,),
    ("sum_list", 2): (1,),
    ("max_list", 2): (1,),
    ("min_list", 2): (1,),
    ("msort", 2): (1,),
    ("sort", 2): (1,),
    ("compare", 3): (0,),
}
"""Deterministic built-ins that bind outputs (their positions) from bound inputs."""

ONE_ANSWER: dict[tuple[str, int], frozenset[tuple[int, ...]]] = {
    ("atom_concat", 3): frozenset({(), (0,), (1,), (2,)}),
}
"""Nondeterministic built-ins and the outputs for which they give one answer at most
(``atom_concat(+Prefix, -Rest, +Whole)``): a row's answer is their own function's, called
as the engine calls it (no budget to check: it is one answer)."""

GENERATORS: dict[tuple[str, int], tuple[tuple[int, ...], ...]] = {
    ("atom_concat", 3): ((2,), (0, 1)),  # the whole of two, or a bound atom's splits
    ("between", 3): ((2,),),
    ("length", 2): ((1,),),
    ("member", 2): ((0,),),
    ("last", 2): ((1,),),
    ("append", 3): ((2,),),
    ("nth0", 3): ((2,),),
    ("nth1", 3): ((2,),),
    ("reverse", 2): ((1,),),
}
"""Built-ins and library predicates that give ground outputs (the positions of one of their
modes) for bound inputs (all the other arguments), run row by row by the top-down engine
(or, for one answer at most, :data:`ONE_ANSWER`, by the built-in's own function)."""


Text = str | Callable[[], str]
"""A name or a text, or how to write it when it is first shown (plans that are only tried,
most of those made, are never shown)."""


def written(text: Text) -> str:
    return text if type(text) is str else text()  # type: ignore[operator]


class NotSetwise(Exception):
    """Why a predicate (or a call pattern of it) is left to the top-down engine (the reason
    written when it is first shown: the planner tries goals that cannot run yet often)."""

    def __init__(self, why: Text) -> None:
        super().__init__()
        self.why = why

    def __str__(self) -> str:
        self.why = written(self.why)
        return self.why


# -- terms of a plan ----------------------------------------------------------------------
def unlocated(goal: Term) -> tuple[Term, Location | None]:
    if type(goal) is tuple and goal[0] == LOCATED and len(goal) == 3:
        return goal[1], goal[2]
    return goal, None


def variables(term: Term | list[Term]) -> list[Var]:
    """The variables of a term or a list of terms (clause terms: never bound), in order."""
    if type(term) is Var:
        return [term]
    if type(term) is not tuple and type(term) is not list:
        return []
    found: dict[Var, None] = {}
    stack = list(reversed(term)) if type(term) is list else [term]
    while stack:
        t = stack.pop()
        if type(t) is Var:
            found[t] = None
        elif type(t) is tuple:
            stack.extend(reversed(t[1:]))
    return list(found)


def rename(term: Term, mapping: dict[Var, Term]) -> Term:
    """A copy with fresh variables (shared alike), for inlining a clause; a variable that
    ``mapping`` has is replaced by its value there."""
    if type(term) is Var:
        fresh = mapping.get(term)
        if fresh is None:
            fresh = mapping[term] = Var(term.name)
        return fresh
    if type(term) is tuple:
        return (term[0], *[rename(a, mapping) for a in term[1:]])
    return term


def goal_text(goal: Term) -> str:
    """A goal as written (one line), without the places of the goals inside it."""
    term = bare_goal(goal)
    if type(term) is tuple and is_plain_call(term):  # most goals: name(A, b, …), written
        # as the writer writes them, argument by argument (a comment per generated goal)
        parts = [a.name if type(a) is Var else format_term(a) for a in term[1:]]
        text = f"{quote_atom(term[0])}({','.join(parts)})"
    else:
        names = {v: v.name for v in variables(term)}  # each _ shown as _
        text = format_term(term, names)
    return " ".join(text.split())


def is_plain_call(term: tuple) -> bool:
    """Whether a compound is written ``name(args)`` with no argument compound: not an
    operator, a list or a curly term, each variable named."""
    name = term[0]
    return (
        type(name) is str
        and name not in INFIX
        and name not in PREFIX
        and name not in ("{}", CONS, "$VAR")
        and all(type(a) is not tuple and (type(a) is not Var or a.name) for a in term[1:])
    )


def located(goal: Term, loc: Location | None) -> Term:
    """A body goal with its place (an error in it is reported there)."""
    if loc is None or (type(goal) is tuple and goal[0] == LOCATED):
        return goal
    return (LOCATED, goal, loc)


def bare_goal(term: Term) -> Term:
    """The term without its LOCATED wrappers."""
    if type(term) is tuple:
        if term[0] == LOCATED and len(term) == 3 and type(term[2]) is Location:
            return bare_goal(term[1])
        return (term[0], *[bare_goal(a) for a in term[1:]])
    return term


# -- plans ----------------------------------------------------------------------------------
class Step:
    """One goal of a clause plan: what it is, its arguments, where it is written."""

    __slots__ = ("arg_vars", "args", "cost", "data", "goal", "kind", "loc", "note", "raises")

    def __init__(
        self,
        kind: str,
        goal: Term,
        loc: Location | None,
        args: tuple[Term, ...] = (),
        data: Any = None,
        cost: float = 1.0,
        raises: bool = True,
    ) -> None:
        self.kind = kind  # lookup, batch, call, union, not, aggregate, test, is, unify, det,
        # gen, fail
        self.goal = goal
        self.loc = loc
        self.args = args
        self.data = data
        self.cost = cost  # answers per row it is estimated to give (a test: its share kept)
        self.raises = raises
        self.arg_vars = variables(list(args))
        self.note = ""  # what --explain-plan says it does, when not its kind's words

    def binds(self, bound: set[Var]) -> list[Var]:
        """The variables this step binds, given those bound before it."""
        if self.kind in ("not", "absent", "test", "fail"):
            return []
        return [v for v in self.arg_vars if v not in bound]

    def __repr__(self) -> str:
        return f"<{self.kind} {goal_text(self.goal)}>"


class ClausePlan:
    """A clause for one call pattern: head arguments and the steps of its body, in order."""

    def __init__(self, head: tuple[Term, ...], steps: list[Step], text: Text) -> None:
        self.head = head
        self.steps = steps
        self._text = text

    @property
    def text(self) -> str:
        self._text = written(self._text)
        return self._text


class PredicatePlan:
    """A predicate (or an anonymous goal: a negation's, an aggregate's) for one call pattern:
    its clause plans, or for an if-then-else its three parts; and its generated function
    ``run(keys, memo, check) -> [answers of each key]``."""

    ids = count()

    def __init__(self, name: Text, pattern: Pattern, ordered: bool) -> None:
        self.id = next(self.ids)
        self._name = name
        self.pattern = pattern
        self.ordered = ordered
        self.clauses: list[ClausePlan] = []
        self.choice: tuple[PredicatePlan, PredicatePlan, PredicatePlan | None] | None = None
        self.estimate = 1.0
        self.run: Callable[[list[tuple[Term, ...]], dict[int, Any], Check], list[list[Any]]]
        self.run = no_run
        self.source = ""
        self.inlined: set[Predicate] = set()  # the predicates whose bodies were joined in
        self.first_only = False  # only each key's first answer is asked for (\+, a condition)
        self.distinct = False  # only which answers each key has, not how often (a set)
        self.counted = False  # only how many answers each key has (aggregate_all(count, …))

    @property
    def name(self) -> str:
        self._name = written(self._name)
        return self._name

    @property
    def label(self) -> str:
        shown = "".join("b" if bound else "f" for bound in self.pattern)
        return f"{self.name} ({shown})"


def no_run(keys: list[tuple[Term, ...]], memo: dict[int, Any], check: Check) -> list[list[Any]]:
    return [[] for _ in keys]


class LazyRun:
    """A plan's ``run`` until it is first called: then its function is generated."""

    __slots__ = ("plan", "planner")

    def __init__(self, plan: PredicatePlan, planner: Planner) -> None:
        self.plan = plan
        self.planner = planner

    def __call__(
        self, keys: list[tuple[Term, ...]], memo: dict[Any, Any], check: Check
    ) -> list[list[Any]]:
        compile_plan(self.plan, self.planner)
        return self.plan.run(keys, memo, check)


# -- analysis -------------------------------------------------------------------------------
class Planner:
    """Plans predicates for call patterns (remembered until the program changes)."""

    def __init__(
        self,
        database: Database,
        sets: Any,
        solve: Callable[..., Iterator[None]],
        interval: Callable[[], Callable[[Term], tuple[float, float] | None]],
        intervals: Callable[[], IntervalTable | None] = lambda: None,
    ) -> None:
        self.db = database
        self.interval = interval  # the program's interval resolver (Allen relations on events)
        self.intervals = intervals  # its table, when it has one (Program.interval_table)
        self.sets = sets  # the engine's seminaive.SetTables, for tabled Datalog predicates
        self.solve = solve  # the engine's top-down solve, for library predicates row by row
        self.plans: dict[tuple[Predicate, Pattern, bool], PredicatePlan | NotSetwise] = {}
        self.stack: list[Predicate] = []
        # the plans being made: a predicate that calls itself directly calls its own plan
        # for that pattern (run again for the keys its rows reach; a cycle in the data
        # recurses until Python's limit, and the top-down engine then decides)
        self.building: dict[tuple[Predicate, Pattern, bool], PredicatePlan] = {}
        self.inlining: list[set[Predicate]] = []  # per plan being made: what it inlined
        self.flat: dict[tuple[int | None, ...], tuple[list[Term], set[Predicate], Any]] = {}
        self.counts: dict[int, PredicatePlan] = {}  # plan id -> the plan counting its answers

    def clear(self) -> None:
        self.plans.clear()
        self.flat.clear()
        self.counts.clear()

    def counting(self, plan: PredicatePlan) -> PredicatePlan:
        """A plan that counts each key's answers of ``plan``, with its clauses (a count's
        callee, :func:`~vrdemo.logic.setwise_code.counted_call`): its own memo, and its
        calls of a count's kind counted again, so that a recursion is counted level by level
        and no answer is kept."""
        known = self.counts.get(plan.id)
        if known is None:
            known = self.counts[plan.id] = PredicatePlan(
                lambda: f"{plan.name}, counted", plan.pattern, plan.ordered
            )
            known.clauses, known.estimate, known.inlined = plan.clauses, plan.estimate, plan.inlined
            known.counted = True
            known.run = LazyRun(known, self)
        return known

    # -- predicates ------------------------------------------------------------------------
    def plan(self, predicate: Predicate, pattern: Pattern, ordered: bool = True) -> PredicatePlan:
        """The plan of a user predicate for a call pattern; raises :class:`NotSetwise`."""
        key = (predicate, pattern, ordered)
        known = self.plans.get(key)
        if isinstance(known, PredicatePlan):
            return known
        if known is not None:
            raise known
        if self.stack and self.stack[-1] is predicate and key in self.building:
            return self.building[key]  # direct recursion: the plan being made calls itself
        made = len(self.plans)
        try:
            plan = self.make(predicate, pattern, ordered)
        except NotSetwise as why:
            # plans made meanwhile may call one that was being made and is not to be
            for later in list(self.plans)[made:]:
                if isinstance(self.plans[later], PredicatePlan):
                    del self.plans[later]
            self.plans[key] = why
            raise
        except RecursionError:  # the analysis recurses into terms; the engine does not
            deep = self.plans[key] = NotSetwise("a term is nested too deeply to plan")
            raise deep from None
        self.plans[key] = plan
        return plan

    def make(self, predicate: Predicate, pattern: Pattern, ordered: bool) -> PredicatePlan:
        if predicate.kind != USER:
            raise NotSetwise(f"{predicate.indicator} is not defined by clauses")
        if predicate in self.stack and self.stack[-1] is not predicate:
            path = " -> ".join(p.indicator for p in self.stack[self.stack.index(predicate) :])
            cycle = f"{path} -> {predicate.indicator}"
            raise NotSetwise(f"recursive through other predicates ({cycle})")
        if is_library(predicate):
            raise NotSetwise("a library predicate")
        self.stack.append(predicate)
        self.inlining.append(set())
        plan = PredicatePlan(predicate.indicator, pattern, ordered)
        self.building[(predicate, pattern, ordered)] = plan
        try:
            for head, body in predicate.clause_terms():
                args = head[1:] if type(head) is tuple else ()
                text = partial(format_clause, head, body)
                goals = [located(goal, where) for goal, where in body]
                plan.clauses.append(self.clause(args, goals, pattern, ordered, text))
        finally:
            self.stack.pop()
            del self.building[(predicate, pattern, ordered)]
            inlined = self.inlining.pop()
        plan.inlined = inlined
        self.finish(plan)
        return plan

    def anonymous_plan(
        self,
        kind: str,
        inputs: list[Var],
        outputs: list[Var],
        bodies: list[list[Term]],
        ordered: bool,
        goal: Term,
        tail: set[Var] | None = None,
    ) -> PredicatePlan:
        """The plan of a goal inside a construct: ``'$kind'(inputs…, outputs…) :- body.``
        for each body (a disjunction has several); ``tail``: the variables read after it,
        when more than its head's."""
        head = tuple(inputs) + tuple(outputs)
        pattern = tuple([True] * len(inputs) + [False] * len(outputs))
        plan = PredicatePlan(partial(construct_name, kind, goal), pattern, ordered)
        self.inlining.append(set())
        try:
            for body in bodies:
                text = partial(construct_text, kind, body)
                plan.clauses.append(self.clause(head, body, pattern, ordered, text, tail))
        finally:
            plan.inlined = self.inlining.pop()
        self.finish(plan)
        return plan

    def finish(self, plan: PredicatePlan) -> None:
        estimate = 0.0
        for clause in plan.clauses:
            product = 1.0
            for step in clause.steps:
                product *= step.cost
            estimate += product
        plan.estimate = max(estimate, 0.01)
        plan.run = LazyRun(plan, self)  # compiled when first run (trial plans never are)

    # -- clauses ---------------------------------------------------------------------------
    def clause(
        self,
        head: tuple[Term, ...],
        goals: list[Term],
        pattern: Pattern,
        ordered: bool,
        text: Text,
        tail: set[Var] | None = None,
    ) -> ClausePlan:
        bound: set[Var] = set()
        steps: list[Step] = []
        for arg, given in zip(head, pattern, strict=True):
            if given:
                # a term with variables is matched against each key's value (a list's
                # head and tail: [X|Xs])
                bound.update(variables(arg))
        goals = self.flatten(goals)
        inputs = [v for v in variables(list(head)) if v in bound]
        try:
            read = set(variables(list(head))) | (tail or set())
            steps = self.body(goals, inputs, bound, ordered, read)
        except NotSetwise as why:
            if str(why).startswith("in "):
                raise
            raise NotSetwise(f"in {written(text)} {why}") from None
        for arg, given in zip(head, pattern, strict=True):
            if not given and not set(variables(arg)) <= bound:
                missing = ", ".join(v.name for v in variables(arg) if v not in bound)
                raise NotSetwise(f"head variable {missing} is not bound by the body")
        return ClausePlan(head, steps, text)

    def flatten(self, goals: list[Term]) -> list[Term]:
        """Conjunctions split, ``true`` dropped, single-clause predicates inlined. Kept for
        the goals (and the predicates being planned, which are not inlined): a construct's
        branches are read for what they bind, then planned, inside one another; a plan and
        the reading share the inlined bodies' fresh variables, which nothing else sees."""
        key = (*map(id, goals), None, *map(id, self.stack))
        known = self.flat.get(key)
        if known is None:
            inlined: set[Predicate] = set()
            self.inlining.append(inlined)
            try:
                flat = self.flat_goals(goals)
            finally:
                self.inlining.pop()
            if len(self.flat) > FLAT_KEPT:
                self.flat.clear()
            known = self.flat[key] = (flat, inlined, goals)  # goals kept: their ids are keys
        if self.inlining:
            self.inlining[-1].update(known[1])
        return list(known[0])

    def flat_goals(self, goals: list[Term]) -> list[Term]:
        out: list[Term] = []
        todo = list(reversed(goals))
        while todo:
            goal = todo.pop()
            bare, loc = unlocated(goal)
            if type(bare) is tuple and bare[0] == "," and len(bare) == 3:
                todo.append(bare[2])
                todo.append(bare[1])
                continue
            if bare == "true":
                continue
            if type(bare) is tuple and bare[0] == "^" and len(bare) == 3:
                todo.append(bare[2])  # V^G outside bagof/setof: G (as the engine calls it)
                continue
            inlined = self.inline(bare, loc)
            if inlined is not None:
                out.extend(inlined)  # flat already
                continue
            out.append(goal)
        return out

    def inline(self, goal: Term, loc: Location | None) -> list[Term] | None:
        """The body of a single-clause user predicate called by ``goal``, with fresh
        variables, its head arguments put in (or matched by ``=`` goals); None when the
        callee is not such a predicate."""
        name, args = functor(goal)
        if name is None:
            return None
        callee = self.db.find(name, len(args))
        if (
            callee is None
            or callee.kind != USER
            or len(callee.clauses) != 1
            or is_library(callee)
            or not callee.bodies[0]
            or callee in self.stack
        ):
            return None
        head, body = callee.clause_terms()[0]
        formals = head[1:] if type(head) is tuple else ()
        # One walk of the body: each head variable met first with a variable or a constant
        # is that argument, the others fresh; the other head arguments matched by ``=``.
        mapping: dict[Var, Term] = {}
        given = []
        for formal, actual in zip(formals, args, strict=True):
            simple = type(actual) is Var or not variables(actual)
            given.append(type(formal) is Var and formal not in mapping and simple)
            if given[-1]:
                mapping[formal] = actual
        matches: list[Term] = [
            (LOCATED, ("=", rename(formal, mapping), actual), loc)
            for formal, actual, put in zip(formals, args, given, strict=True)
            if not put
        ]
        goals = [*matches, *(located(rename(g, mapping), where) for g, where in body)]
        if self.inlining:
            self.inlining[-1].add(callee)
        self.stack.append(callee)
        try:
            return self.flat_goals(goals)
        finally:
            self.stack.pop()

    # -- sharing what does not depend on every key ------------------------------------------
    def body(
        self, goals: list[Term], inputs: list[Var], bound: set[Var], ordered: bool, tail: set[Var]
    ) -> list[Step]:
        """The steps of a clause's body, ``bound`` updated with what they bind: nested loops
        per key, or, when the estimates say it is cheaper, the part of the body that does not
        depend on some of the keys' values first, shared (see :meth:`split`)."""
        nested_bound = set(bound)
        nested = self.order(goals, nested_bound, ordered, tail)
        split = self.split(goals, inputs, bound, ordered, tail, rows_read(nested))
        if split is None:
            bound |= nested_bound
            return nested
        steps, split_bound = split
        bound |= split_bound
        return steps

    def split(
        self,
        goals: list[Term],
        inputs: list[Var],
        bound: set[Var],
        ordered: bool,
        tail: set[Var],
        nested_cost: float,
    ) -> tuple[list[Step], set[Var]] | None:
        """Decorrelation: the goals that use none of the inputs ``T`` (for some subset ``T``),
        planned as a call of their own with the other inputs ``S``, so that keys that share
        their values of ``S`` share its answers (one batch of the distinct ``S``, its answers
        kept for the query), then the goals that use ``T`` over those answers. In
        ``\\+ (grasp(Ep, G, Bottle, _, _), comp_duringI(C, G))`` over every contact ``C``
        of every episode, the bottle's grasps are found once per episode, not once per
        contact. The split keeps the written order where order shows (the shared goals must
        then come first as written) and moves only goals that may move. None when no split
        is estimated to read fewer rows than the nested loops."""
        if not inputs or len(goals) < 2 or SPLIT_GAIN * nested_cost < SPLIT_LEAST:
            return None  # (nested loops this cheap: no split can be cheaper, none is tried)
        best: tuple[float, list[Term], list[Term], list[Var], list[Var]] | None = None
        goal_vars = [set(variables(g)) for g in goals]
        for shared_inputs in subsets(inputs):
            correlated = set(inputs) - set(shared_inputs)
            first = [g for g, vs in zip(goals, goal_vars, strict=True) if not correlated & vs]
            rest = [g for g, vs in zip(goals, goal_vars, strict=True) if correlated & vs]
            if not first or not rest:
                continue
            used_first = set(variables(first))
            if any(v not in used_first for v in shared_inputs):
                continue  # the same split as with fewer inputs, shared less
            in_order = goals[: len(first)] == first
            if not in_order and (ordered or not all(self.movable(g) for g in goals)):
                continue
            known = set(shared_inputs) | (bound - set(inputs))
            try:
                first_steps = self.order(first, known, ordered, set(variables(rest)) | tail)
                used = set(variables(rest)) | tail
                outputs = [v for v in variables(first) if v in known and v in used]
                outputs = [v for v in outputs if v not in shared_inputs and v not in bound]
                after = bound | set(outputs)
                rest_steps = self.order(rest, after, ordered, tail)
            except NotSetwise:
                continue
            answers = product(s.cost for s in first_steps)
            cost = SHARED_SHARE * rows_read(first_steps) + 1 + rows_read(rest_steps, answers)
            if best is None or cost < best[0]:
                best = (cost, first, rest, shared_inputs, outputs)
        if best is None or best[0] > SPLIT_GAIN * nested_cost:
            return None
        _, first, rest, shared_inputs, outputs = best
        conjunction = first[-1]
        for goal in reversed(first[:-1]):
            conjunction = (",", goal, conjunction)
        plan = self.anonymous_plan("shared", shared_inputs, outputs, [first], ordered, conjunction)
        args = (*shared_inputs, *outputs)
        known = bound | set(outputs)
        raises = any(step.raises for clause in plan.clauses for step in clause.steps)
        call = Step(
            "call", conjunction, None, args, (plan, args, set(bound)), plan.estimate, raises
        )
        return [call, *self.order(rest, known, ordered, tail)], known

    # -- ordering --------------------------------------------------------------------------
    def order(
        self, goals: list[Term], bound: set[Var], ordered: bool, tail: set[Var]
    ) -> list[Step]:
        """The steps of a body, ``bound`` updated with what they bind. In an ordered context
        as written; else each run of goals that raise nothing is reordered by estimated
        answers, cheapest first, a comparison as soon as its variables are bound."""
        steps: list[Step] = []
        pending: list[Term] = []  # unifications waiting for one side to be bound
        initial = set(bound)
        after = [set(tail)]
        for goal in reversed(goals):
            after.append(after[-1] | set(variables(goal)))
        after.reverse()  # after[i]: used by goals[i:] or after the body
        i = 0
        while i < len(goals):
            run: list[Term] = []
            while not ordered and i < len(goals) and self.movable(goals[i]):
                run.append(goals[i])
                i += 1
            if run:
                steps.extend(self.greedy(run, bound, ordered, after[i]))
                continue
            goal = goals[i]
            i += 1
            if is_unification(goal) and not self.either_side_bound(goal, bound):
                # Unification raises nothing and binds no more than it is given: it may wait
                # until a side is bound (a head's X-Y built after the body binds X and Y).
                pending.append(goal)
                continue
            step = self.step(goal, bound, ordered, after[i])
            bound.update(step.binds(bound))
            steps.append(step)
            while ready := [g for g in pending if self.either_side_bound(g, bound)]:
                for goal in ready:
                    pending.remove(goal)
                    step = self.step(goal, bound, ordered, tail)
                    bound.update(step.binds(bound))
                    steps.append(step)
        if pending:
            self.step(pending[0], bound, ordered, tail)  # raises: says which and why
        return hoist_filters(steps, initial)

    def either_side_bound(self, goal: Term, bound: set[Var]) -> bool:
        _, (left, right) = functor(unlocated(goal)[0])
        return set(variables(left)) <= bound or set(variables(right)) <= bound

    def movable(self, goal: Term) -> bool:
        """Whether a goal may move within its clause: a look-up in a relation that raises
        nothing, a comparison that raises nothing, an Allen relation between events."""
        bare, _ = unlocated(goal)
        name, args = functor(bare)
        if name is None:
            return False
        if name in NO_RAISE_TESTS and len(args) == 2:
            return True
        predicate = self.db.find(name, len(args))
        if predicate is None:
            return False
        if predicate.kind == RELATION:
            relation = predicate.relation
            return (
                relation is not None
                and relation.pure
                and not relation.batched
                and not relation.may_raise
            )
        if name in ALLEN and predicate.kind == DET and len(args) == 2:
            return all(type(a) is not tuple for a in args)  # events, not [Start, End] lists
        return predicate.kind == USER and predicate.is_facts()

    def greedy(self, run: list[Term], bound: set[Var], ordered: bool, tail: set[Var]) -> list[Step]:
        """Goals that may move, cheapest estimated first. A goal's step depends only on which
        of its variables are bound, so each is planned once per such set (a negation or an
        aggregate plans its whole body: re-planning it at every choice was most of the cost
        of planning)."""
        steps: list[Step] = []
        left = list(enumerate(run))
        goal_vars = [variables(goal) for goal in run]
        tried: dict[tuple[int, frozenset[Var]], Step | NotSetwise] = {}
        # each goal's key: which of its variables are bound (made again when one is bound)
        keys = [(n, frozenset(v for v in vs if v in bound)) for n, vs in enumerate(goal_vars)]
        while left:
            best: tuple[float, int, Step] | None = None
            for k, (n, goal) in enumerate(left):
                key = keys[n]
                step = tried.get(key)
                if step is None:
                    try:
                        step = self.step(goal, set(bound), ordered, set())
                    except NotSetwise as why:
                        step = why
                    tried[key] = step
                if isinstance(step, NotSetwise):
                    continue  # not yet: too little bound
                if step.kind == "test" and step.goal[0] not in ALLEN:
                    best = (-1.0, k, step)  # a comparison whose variables are bound: at once
                    break
                # An Allen relation reads two intervals: a look-up that binds nothing and
                # keeps fewer rows (a type check) goes before it.
                if best is None or step.cost < best[0]:
                    best = (step.cost, k, step)
            if best is None:  # nothing can run: the first as written (it says why)
                best = (0.0, 0, self.step(left[0][1], bound, ordered, set()))
            _, k, step = best
            del left[k]
            steps.append(step)
            new = step.binds(bound)
            bound.update(new)
            for n, _ in left if new else ():
                if any(v in bound for v in goal_vars[n] if v not in keys[n][1]):
                    keys[n] = (n, frozenset(v for v in goal_vars[n] if v in bound))
        return steps

    # -- one goal --------------------------------------------------------------------------
    def step(self, goal: Term, bound: set[Var], ordered: bool, later: set[Var]) -> Step:
        """One goal as a step, given what is bound before it and what is used after it."""
        bare, loc = unlocated(goal)
        name, args = functor(bare)
        if name is None:
            raise NotSetwise(f"{goal_text(bare)} is not a goal that can be planned")
        key = (name, len(args))
        if key in (("fail", 0), ("false", 0)):
            return Step("fail", bare, loc, (), None, 0.0, False)
        if key in (("\\+", 1), ("not", 1)):
            return self.negation(bare, args[0], loc, bound)
        if key == ("forall", 2):
            inner = ("\\+", (",", args[0], ("\\+", args[1])))
            return self.negation(bare, inner[1], loc, bound)
        if key == (";", 2) or key == ("->", 2):
            return self.construct(bare, loc, bound, ordered, later)
        if key in (("once", 1), ("ignore", 1)):  # (G -> true), (G -> true ; true)
            construct = ("->", args[0], "true")
            if name == "ignore":
                construct = (";", construct, "true")
            return self.construct(construct, loc, bound, ordered, later)
        if key == ("findall", 3):
            return self.collect(bare, loc, bound, args[0], args[1], args[2], None)
        if key in (("setof", 3), ("bagof", 3)):
            template, inner, free = bag_parts(args)
            grouped = [v for v in free if v not in bound]
            if grouped:
                return self.grouped(bare, loc, bound, args, grouped, ordered, later)
            one = one_group(name, template, inner, args[2])
            return self.construct(one, loc, bound, ordered, later)
        if key == ("aggregate_all", 3):
            spec = args[0]
            if type(spec) is Var or not is_ground_spec(spec):
                raise NotSetwise("aggregate_all/3 with a specification not written out")
            return self.collect(bare, loc, bound, spec, args[1], args[2], spec)
        predicate = self.db.find(name, len(args))
        if predicate is None:
            raise NotSetwise(f"unknown predicate {name}/{len(args)}")
        if key == ("is", 2):
            return self.arithmetic(bare, loc, args, bound)
        if key == ("=", 2):
            return self.unification(bare, loc, args, bound)
        if key == ("\\=", 2) or (predicate.kind == DET and name in NO_RAISE_TESTS):
            return self.test(bare, loc, args, bound, predicate, raises=False)
        if predicate.kind == DET and (name in ARITHMETIC_TESTS or name in TYPE_TESTS):
            return self.test(bare, loc, args, bound, predicate, raises=name in ARITHMETIC_TESTS)
        if predicate.kind == DET and key in FUNCTIONS:
            return self.function(bare, loc, args, bound, predicate, FUNCTIONS[key])
        if key in GENERATORS and (predicate.kind == NONDET or is_library(predicate)):
            return self.generator(bare, loc, args, bound, predicate, GENERATORS[key])
        if predicate.kind == DET and len(args) == 2 and name in ALLEN:
            # the Allen relations: between events (their intervals, or none) nothing raises;
            # a [Start, End] list may hold something that is not a number
            lists = any(type(a) is tuple for a in args)
            return self.test(bare, loc, args, bound, predicate, raises=lists)
        if predicate.kind == RELATION:
            return self.relation(bare, loc, args, bound, predicate)
        if predicate.kind == TABLED:
            return self.tabled(bare, loc, args, bound, predicate)
        if predicate.kind == USER:
            if predicate.is_facts():
                return self.relation(bare, loc, args, bound, predicate)
            return self.call(bare, loc, args, bound, predicate, ordered)
        raise NotSetwise(f"{predicate.indicator} is not a goal this evaluator runs")

    def bound_pattern(self, args: Sequence[Term], bound: set[Var]) -> Pattern:
        return tuple(
            a in bound if type(a) is Var else type(a) is not tuple or set(variables(a)) <= bound
            for a in args
        )

    def relation(
        self,
        goal: Term,
        loc: Location | None,
        args: tuple[Term, ...],
        bound: set[Var],
        predicate: Predicate,
    ) -> Step:
        relation = predicate.relation if predicate.kind == RELATION else predicate.facts()
        assert relation is not None
        if not relation.pure:
            raise NotSetwise(f"{predicate.indicator} is not a pure relation")
        pattern = self.bound_pattern(args, bound)
        chosen = weaker(relation, pattern)
        if chosen is None:
            raise NotSetwise(f"{predicate.indicator} is called with too little bound")
        fixed = {i: a for i, a in enumerate(args) if chosen[i] and not variables(a)}
        cost = relation.estimate(chosen, fixed)
        kind = "batch" if relation.batched else "lookup"
        data = (relation, args, bound.copy(), chosen, fixed)
        return Step(kind, goal, loc, args, data, cost, relation.may_raise)

    def tabled(
        self,
        goal: Term,
        loc: Location | None,
        args: tuple[Term, ...],
        bound: set[Var],
        predicate: Predicate,
    ) -> Step:
        pattern = self.bound_pattern(args, bound)
        if not all(p or type(a) is Var for a, p in zip(args, pattern, strict=True)):
            raise NotSetwise(f"{predicate.indicator} (tabled) is called with a term with variables")
        if self.sets.plan(predicate, pattern) is None:
            raise NotSetwise(f"{predicate.indicator} is tabled and not Datalog")
        return Step(
            "batch",
            goal,
            loc,
            args,
            (TabledRelation(predicate, self.sets), args, bound.copy(), pattern, {}),
            10.0,
            True,
        )

    def call(
        self,
        goal: Term,
        loc: Location | None,
        args: tuple[Term, ...],
        bound: set[Var],
        predicate: Predicate,
        ordered: bool,
    ) -> Step:
        pattern = self.bound_pattern(args, bound)
        try:
            plan = self.plan(predicate, pattern, ordered)
        except NotSetwise as why:
            raise NotSetwise(f"calls {predicate.indicator}, which runs top-down: {why}") from None
        recursive = any(p is plan for p in self.building.values())  # not all planned yet
        raises = recursive or any(step.raises for clause in plan.clauses for step in clause.steps)
        return Step("call", goal, loc, args, (plan, args, bound.copy()), plan.estimate, raises)

    def unification(
        self, goal: Term, loc: Location | None, args: tuple[Term, ...], bound: set[Var]
    ) -> Step:
        """``A = B``: one side must be ground by then (the other is matched against it)."""
        left, right = args
        if not (set(variables(left)) <= bound or set(variables(right)) <= bound):
            raise NotSetwise(lambda: f"{goal_text(goal)}: neither side is bound")
        return Step("unify", goal, loc, args, None, 1.0, False)

    def negation(self, goal: Term, inner: Term, loc: Location | None, bound: set[Var]) -> Step:
        while (once := negated(inner)) is not None and (twice := negated(once)) is not None:
            inner = twice  # \+ \+ \+ G is \+ G (forall(C, \+ \+ A) is \+ (C, \+ \+ \+ A))
        inputs = [v for v in variables(inner) if v in bound]
        plan = self.anonymous_plan("\\+", inputs, [], [[inner]], False, inner)
        plan.first_only = True
        lookup = single_lookup(plan, bound)
        if lookup is not None:  # one look-up (its free arguments the negation's own)
            return Step("absent", goal, loc, tuple(inputs), lookup.data, 0.5, lookup.raises)
        return Step("not", goal, loc, tuple(inputs), (plan, inputs), 0.5, True)

    def collect(
        self,
        goal: Term,
        loc: Location | None,
        bound: set[Var],
        template: Term,
        inner: Term,
        result: Term,
        spec: Term | None,
    ) -> Step:
        finish: Callable[[list[Term]], Term | None]
        if spec is None:
            collected, finish = template, list_of
        else:
            collected, finish = aggregate_spec(spec)
        order_free = spec is not None and (spec == "count" or spec[0] in ("count", "set"))
        inputs = [v for v in variables([collected, inner]) if v in bound]
        outputs = [v for v in variables(collected) if v not in bound]
        plan = self.anonymous_plan(
            "aggregate" if spec is not None else "findall",
            inputs,
            outputs,
            [[inner]],
            not order_free,
            inner,
        )
        plan.distinct = spec is not None and spec[0] in ("set", "max", "min") and len(spec) == 2
        plan.counted = spec == "count"
        if plan.counted:
            lookup = single_lookup(plan, bound)
            if lookup is not None:  # the relation counts the look-up's answers, in place
                return Step("count", goal, loc, (result,), lookup.data, 1.0, lookup.raises)
        return Step(
            "aggregate",
            goal,
            loc,
            (result,),
            (plan, inputs, outputs, collected, finish, result),
            1.0,
            True,
        )

    def grouped(
        self,
        goal: Term,
        loc: Location | None,
        bound: set[Var],
        args: tuple[Term, ...],
        free: list[Var],
        ordered: bool,
        later: set[Var],
    ) -> Step:
        """``bagof(T, V^G, L)`` or ``setof(…)`` grouped by the free variables ``W`` of ``G``
        unbound here, as the engine does it: one pass over ``G``'s answers collects each
        ``v(W)-T`` (an aggregate, in ``G``'s order for bagof), :func:`bags` groups them
        (the groups in the standard order of ``v(W)``, a group's templates in the order
        found, or sorted without duplicates for setof; no answer, no group), and each group
        is an answer in turn (``member(v(W)-L, Groups)``). A call of its own plan, so that
        the two steps are one goal of the clause."""
        name = goal[0]
        template, inner, _ = bag_parts(args)
        witness: Term = ("v", *free)
        pair: Term = ("-", witness, template)
        groups = Var("Groups")
        as_set = name == "setof"
        inputs = [v for v in variables([pair, inner]) if v in bound]
        outputs = [v for v in variables(pair) if v not in bound]
        body = self.anonymous_plan(name, inputs, outputs, [[inner]], not as_set, inner)
        body.distinct = as_set  # which pairs, not how often: setof removes duplicates
        by = ", ".join(v.name for v in free)
        collect = Step(
            "aggregate",
            goal,
            loc,
            (groups,),
            (body, inputs, outputs, pair, bags(as_set), groups),
            1.0,
            True,
        )
        collect.note = f"grouped by {by}: one pass over its answers, a group per {by}"
        local = bound | {groups}
        pick = self.step(("member", ("-", witness, args[2]), groups), local, ordered, later)
        pick.note = "each group in turn, in the standard order of " + by
        keys = [v for v in variables(goal) if v in bound]
        values = [v for v in variables([witness, args[2]]) if v not in bound]
        head = (*keys, *values)
        plan = PredicatePlan(
            partial(construct_name, "grouped", goal),
            (True,) * len(keys) + (False,) * len(values),
            ordered,
        )
        plan.clauses.append(
            ClausePlan(head, [collect, pick], partial(construct_text, name, [goal]))
        )
        self.finish(plan)
        return Step("call", goal, loc, head, (plan, head, bound.copy()), plan.estimate, True)

    def construct(
        self, goal: Term, loc: Location | None, bound: set[Var], ordered: bool, later: set[Var]
    ) -> Step:
        """``(C -> T ; E)``, ``(C -> T)``, ``(A ; B)``: an anonymous predicate whose outputs
        are the variables it binds in every branch."""
        name, args = functor(goal)
        branches: list[list[Term]] = []
        condition: Term | None = None
        if name == "->":
            condition, then, otherwise = args[0], args[1], "fail"
        else:
            left, _ = unlocated(args[0])
            if type(left) is tuple and left[0] == "->" and len(left) == 3:
                condition, then, otherwise = left[1], left[2], args[1]
            else:
                branches = [[args[0]], [args[1]]]
        inputs = [v for v in variables(goal) if v in bound]
        if condition is None:
            outputs = [v for v in self.common_outputs(branches, inputs, later) if v in later]
            plan = self.anonymous_plan(";", inputs, outputs, branches, ordered, goal)
            if all(inline_branch(clause) for clause in plan.clauses):
                # nested loops, no batch: written in place, each branch's rows in turn
                args = (*inputs, *outputs)
                raises = any(step.raises for clause in plan.clauses for step in clause.steps)
                data = (plan, args, bound.copy())
                return Step("union", goal, loc, args, data, plan.estimate, raises)
        else:
            outputs = self.common_outputs([[condition, then], [otherwise]], inputs, later)
            outputs = [v for v in outputs if v in later]
            plan = self.choice(goal, condition, then, otherwise, inputs, outputs, ordered)
        return Step(
            "call",
            goal,
            loc,
            tuple(inputs) + tuple(outputs),
            (plan, tuple(inputs) + tuple(outputs), bound.copy()),
            plan.estimate,
            True,
        )

    def common_outputs(
        self, branches: list[list[Term]], inputs: list[Var], later: set[Var]
    ) -> list[Var]:
        """The variables every branch that can succeed binds (a branch that fails binds
        everything, vacuously). A variable used after the construct that some branches bind
        and others leave free is not for this evaluator (its rows hold values, never a free
        variable)."""
        sets = []
        written = [v for body in branches for g in body for v in variables(g)]
        for body in branches:
            binds = self.binds_of(self.flatten(body))
            if binds is not None:
                sets.append(binds - set(inputs))
        common = set.intersection(*sets) if sets else set()
        partial = (set().union(*sets) - common) & later
        if partial:
            names = ", ".join(sorted(v.name for v in partial))
            raise NotSetwise(f"{names}: bound in some branches only")
        return [v for v in dict.fromkeys(written) if v in common]

    def binds_of(self, goals: list[Term]) -> set[Var] | None:
        """The variables a flat conjunction binds when its plan runs (None: it fails, so
        binds everything, vacuously). Every step's rows are ground values, so a goal binds
        all its variables, but a negation none and an aggregate its result, and a construct
        what every branch binds. (What the plan cannot run, its plan says.)"""
        found: set[Var] = set()
        for goal in goals:
            bare, _ = unlocated(goal)
            name, args = functor(bare)
            key = (name, len(args))
            if key in (("fail", 0), ("false", 0)):
                return None
            if key in (("\\+", 1), ("not", 1), ("forall", 2)):
                continue
            if key in (("findall", 3), ("aggregate_all", 3)):
                found.update(variables(args[2]))
            elif key in (("setof", 3), ("bagof", 3)):  # a group per value of its free ones
                found.update(variables(args[2]))
                found.update(bag_parts(args)[2])
            elif key == ("is", 2):
                found.update(variables(args[0]))
            elif key in ((";", 2), ("->", 2)):
                found |= self.construct_binds(bare)
            elif key == ("once", 1):
                found |= self.construct_binds(("->", args[0], "true"))
            elif key == ("ignore", 1):
                found |= self.construct_binds((";", ("->", args[0], "true"), "true"))
            else:
                found.update(variables(bare))
        return found

    def construct_binds(self, goal: Term) -> set[Var]:
        _, args = functor(goal)
        if goal[0] == "->":
            branches = [[args[0], args[1]]]
        else:
            left, _ = unlocated(args[0])
            if type(left) is tuple and left[0] == "->" and len(left) == 3:
                branches = [[left[1], left[2]], [args[1]]]
            else:
                branches = [[args[0]], [args[1]]]
        sets = [b for body in branches if (b := self.binds_of(self.flatten(body))) is not None]
        return set.intersection(*sets) if sets else set()

    def choice(
        self,
        goal: Term,
        condition: Term,
        then: Term,
        otherwise: Term,
        inputs: list[Var],
        outputs: list[Var],
        ordered: bool,
    ) -> PredicatePlan:
        """The three plans of an if-then-else: the condition (its first answer counts), then
        the branch taken for each key."""
        binds = [v for v in variables(condition) if v not in inputs]
        used = set(variables([then, *outputs]))
        passed = [v for v in binds if v in used]  # what the condition gives the then-branch
        exists = not passed
        cond = self.anonymous_plan("if", inputs, passed, [[condition]], not exists, condition)
        cond.first_only = True  # each key takes its first answer (in Prolog's order)
        then_plan = self.anonymous_plan("then", inputs + passed, outputs, [[then]], ordered, then)
        else_plan = (
            None
            if otherwise == "fail"
            else self.anonymous_plan("else", inputs, outputs, [[otherwise]], ordered, otherwise)
        )
        pattern = tuple([True] * len(inputs) + [False] * len(outputs))
        plan = PredicatePlan(partial(construct_name, "->", goal), pattern, True)
        plan.choice = (cond, then_plan, else_plan)
        plan.estimate = max(then_plan.estimate, else_plan.estimate if else_plan else 0.0)
        plan.run = choice_runner(cond, then_plan, else_plan, len(passed))
        return plan

    def arithmetic(
        self, goal: Term, loc: Location | None, args: tuple[Term, ...], bound: set[Var]
    ) -> Step:
        _left, right = args
        if not set(variables(right)) <= bound:
            raise NotSetwise(lambda: f"{goal_text(goal)}: the expression is not bound")
        return Step("is", goal, loc, args, None, 1.0, True)

    def test(
        self,
        goal: Term,
        loc: Location | None,
        args: tuple[Term, ...],
        bound: set[Var],
        predicate: Predicate,
        raises: bool,
    ) -> Step:
        if not set(variables(list(args))) <= bound:
            raise NotSetwise(lambda: f"{goal_text(goal)}: its variables are not bound")
        return Step("test", goal, loc, args, predicate.function, 0.5, raises)

    def function(
        self,
        goal: Term,
        loc: Location | None,
        args: tuple[Term, ...],
        bound: set[Var],
        predicate: Predicate,
        outputs: tuple[int, ...],
    ) -> Step:
        require_inputs(goal, args, outputs, bound)
        return Step("det", goal, loc, args, predicate.function, 1.0, True)

    def generator(
        self,
        goal: Term,
        loc: Location | None,
        args: tuple[Term, ...],
        bound: set[Var],
        predicate: Predicate,
        modes: tuple[tuple[int, ...], ...],
    ) -> Step:
        for outputs in modes[:-1]:  # the first mode whose inputs are bound
            with suppress(NotSetwise):
                require_inputs(goal, args, outputs, bound)
                break
        else:
            require_inputs(goal, args, modes[-1], bound)  # or the last: it says why not
        if predicate.name == "between" and type(args[1]) is not int:
            # between(1, inf, X) never ends: where the engine takes a first answer (a
            # negation, a condition) it stops, and all answers would not
            raise NotSetwise(f"{goal_text(goal)}: the upper bound is not an integer written")
        return Step("gen", goal, loc, args, (predicate, args, bound.copy()), 3.0, True)


def hoist_filters(steps: list[Step], bound: set[Var]) -> list[Step]:
    """Each filter moved up to where its variables are bound, past steps that raise nothing.

    A filter binds nothing, raises nothing and keeps a row at most once (a comparison, a type
    test, an Allen relation between events, a look-up with every argument bound in a relation
    of distinct tuples): where it runs changes no answer and no answer's place, only the rows
    the steps between read. (Past a step that may raise it could drop a row on which the
    top-down engine meets the error.) A filter passes the filters of later variables (a
    type test of ``O1`` goes before the loop over ``O2`` and ``O1 \\== O2``); filters that
    land at one place keep their order (the cheapest first, where the body was reordered).
    ``bound``: what is bound before the first step."""
    out: list[Step] = []
    binders: list[set[Var]] = []  # what each step of out binds
    known = set(bound)
    for step in steps:
        new = set(step.binds(known))
        known |= new
        place = len(out)
        if not new and is_filter(step):
            needs = set(step.arg_vars)
            while place and not (out[place - 1].raises or needs & binders[place - 1]):
                place -= 1
            while place < len(out) and not binders[place] and is_filter(out[place]):
                place += 1  # after the filters already there
        out.insert(place, step)
        binders.insert(place, new)
    return out


FLAT_KEPT = 10_000
"""The most flattened bodies a planner keeps (then it starts again)."""

INLINE_LOOPS = 6
"""The most nested loops of a disjunction's branch written in place (deeper: a batch)."""


def inline_branch(clause: ClausePlan) -> bool:
    """Whether a disjunction's branch can be written in place of the disjunction: nested
    loops over look-ups and tests, nothing that gathers a batch."""
    loops = sum(1 for step in clause.steps if step.kind in ("lookup", "gen", "union"))
    return loops <= INLINE_LOOPS and all(
        step.kind not in ("batch", "call", "not", "aggregate") for step in clause.steps
    )


def single_lookup(plan: PredicatePlan, bound: set[Var]) -> Step | None:
    """The one look-up of a construct's body (``\\+ rdf_has(E, P, _)``, ``aggregate_all(count,
    rdf_has(_, P, O), N)``) when its answers for the key are exactly the goal's, to test or
    count in place: every bound argument part of the pattern looked up, and the others
    distinct variables of the look-up alone (none bound before it, none repeated)."""
    steps = plan.clauses[0].steps if len(plan.clauses) == 1 else []
    if len(steps) != 1 or steps[0].kind != "lookup":
        return None
    _, args, _, chosen, _ = steps[0].data
    free = [a for a, given in zip(args, chosen, strict=True) if not given]
    fresh = {a for a in free if type(a) is Var and a not in bound}
    return steps[0] if len(fresh) == len(free) else None


def is_filter(step: Step) -> bool:
    if step.raises:
        return False
    if step.kind in ("test", "unify", "absent"):
        return True
    if step.kind == "lookup":
        relation, _, _, chosen, _ = step.data
        return all(chosen) and relation.distinct
    return False


SHARED_SHARE = 0.25
"""The share of a shared part's rows a key pays: keys share the part's answers, assumed four
keys to each distinct value of the inputs it uses (an episode's contacts, its grasps)."""

SPLIT_GAIN = 0.7
"""A split is taken when it is estimated to read at most this share of the nested loops'
rows (its batch and memo cost something too)."""


SPLIT_LEAST = 2.0
"""The least a split costs a key (a probe of the shared answers, and its row)."""


def rows_read(steps: list[Step], rows: float = 1.0) -> float:
    """The rows a key's steps are estimated to read: each step's input rows, and the rows
    that come out of the last."""
    total = 0.0
    for step in steps:
        total += rows
        rows *= step.cost
    return total + rows


def product(values: Iterator[float]) -> float:
    result = 1.0
    for value in values:
        result *= value
    return result


def subsets(inputs: list[Var]) -> list[list[Var]]:
    """The proper subsets of the inputs (the empty one included), largest first; for many
    inputs, those that leave out one."""
    if len(inputs) > 4:
        return [[v for v in inputs if v is not left] for left in inputs]
    found: list[list[Var]] = []
    for size in range(len(inputs) - 1, -1, -1):
        found.extend(list(c) for c in combinations(inputs, size))
    return found


def is_library(predicate: Predicate) -> bool:
    """A predicate of the built-in library (member/2, append/3, …), written in the rule
    language but no user's."""
    return predicate.defined_at is None or predicate.defined_at.file == "<library>"


def is_unification(goal: Term) -> bool:
    bare, _ = unlocated(goal)
    return type(bare) is tuple and bare[0] == "=" and len(bare) == 3


def is_ground_spec(spec: Term) -> bool:
    return type(spec) is str or (type(spec) is tuple and type(spec[0]) is str)


def replace(term: Term, mapping: dict[Var, Term]) -> Term:
    if type(term) is Var:
        return mapping.get(term, term)
    if type(term) is tuple:
        return (term[0], *[replace(a, mapping) for a in term[1:]])
    return term


def bag_parts(args: tuple[Term, ...]) -> tuple[Term, Term, list[Var]]:
    """The template of ``setof(T, V^G, L)`` or ``bagof(…)``, its goal ``G`` (without the
    ``^``), and ``G``'s free variables: those in neither ``T`` nor a ``V`` (the engine's
    witness, :func:`~vrdemo.logic.engine.free_variables`)."""
    template, inner, _ = args
    hidden: set[Var] = set()
    while True:
        caret, _ = unlocated(inner)  # a goal inside a construct carries its place
        if type(caret) is not tuple or len(caret) != 3 or caret[0] != "^":
            break
        hidden.update(variables(caret[1]))
        inner = caret[2]
    kept = set(variables(template)) | hidden
    return template, inner, [v for v in variables(inner) if v not in kept]


def one_group(name: str, template: Term, inner: Term, result: Term) -> Term:
    """``setof(T, G, L)`` or ``bagof(…)`` whose free variables are all bound by then: one
    group, so it is ``aggregate_all(set(T), G, L)`` or ``findall(T, G, L)`` that fails when
    ``L`` is ``[]`` (written as the condition of an if-then: one goal, whose one answer is
    the condition's). (With a free variable unbound: :meth:`Planner.grouped`.)"""
    collection: Term = (
        ("aggregate_all", ("set", template), inner, result)
        if name == "setof"
        else ("findall", template, inner, result)
    )
    return ("->", (",", collection, ("\\==", result, NIL)), "true")


def functor(goal: Term) -> tuple[str | None, tuple[Term, ...]]:
    if type(goal) is tuple and type(goal[0]) is str:
        return goal[0], goal[1:]
    if type(goal) is str:
        return goal, ()
    return None, ()


def construct_name(kind: str, goal: Term) -> str:
    return f"{kind} {goal_text(goal)}"


def construct_text(kind: str, body: list[Term]) -> str:
    return f"{kind}: {' , '.join(goal_text(g) for g in body) or 'true'}"


def format_clause(head: Term, body: Sequence[tuple[Term, Location | None]]) -> str:
    text = goal_text(head)
    if body:
        text += " :- " + ", ".join(goal_text(g) for g, _ in body)
    return text + "."


def list_of(items: list[Term]) -> Term:
    result: Term = NIL
    for item in reversed(items):
        result = (CONS, item, result)
    return result


class TabledRelation(Relation):
    """A tabled Datalog predicate as a relation: its set-at-a-time answers per key."""

    batched = True

    def __init__(self, predicate: Predicate, sets: Any) -> None:
        self.name = predicate.name
        self.arity = predicate.arity
        self.predicate = predicate
        self.sets = sets

    def lookup(self, pattern: Pattern, key: tuple[Term, ...]) -> list[tuple[Term, ...]]:
        return self.checked(pattern, [key], {"work": 0}, lambda work: None)[0]

    def checked(
        self, pattern: Pattern, keys: list[tuple[Term, ...]], memo: dict[Any, Any], check: Check
    ) -> list[list[tuple[Term, ...]]]:
        """The answers of each key (all asked in one fixpoint), the work counted against the
        query's budget."""
        found = self.sets.answers_of_keys(
            self.predicate, pattern, keys, partial(offset_check, check, memo["work"])
        )
        if found is None:  # cannot happen: the plan checked it is Datalog
            raise PrologError("system error", f"{self.predicate.indicator} is not Datalog")
        memo["work"] += found[1]
        return found[0]


def negated(goal: Term) -> Term | None:
    r"""G of a goal ``\+ G`` (or ``not(G)``), else None."""
    bare, _ = unlocated(goal)
    if type(bare) is tuple and len(bare) == 2 and bare[0] in ("\\+", "not"):
        return bare[1]
    return None


def offset_check(check: Check, done: int, work: int) -> None:
    check(done + work)


def choice_runner(
    cond: PredicatePlan, then: PredicatePlan, otherwise: PredicatePlan | None, passed: int
) -> Callable[[list[tuple[Term, ...]], dict[int, Any], Check], list[list[Any]]]:
    """``run`` of an if-then-else: each key takes its condition's first answer (if any) to
    the then-branch, the others go to the else-branch."""

    def run(keys: list[tuple[Term, ...]], memo: dict[int, Any], check: Check) -> list[list[Any]]:
        firsts = cond.run(keys, memo, check)
        taken = [i for i, found in enumerate(firsts) if found]
        out: list[list[Any]] = [[] for _ in keys]
        if taken:
            then_keys = [keys[i] + tuple(firsts[i][0][:passed]) for i in taken]
            for i, answers in zip(taken, then.run(then_keys, memo, check), strict=True):
                out[i] = answers
        if otherwise is not None:
            rest = [i for i, found in enumerate(firsts) if not found]
            if rest:
                for i, answers in zip(
                    rest, otherwise.run([keys[i] for i in rest], memo, check), strict=True
                ):
                    out[i] = answers
        return out

    return run


# -- run-time helpers -------------------------------------------------------------------------
def same(a: Term, b: Term) -> bool:
    """Whether two ground terms unify."""
    if a.__class__ is tuple or b.__class__ is tuple:
        return unify(a, b, [])
    return a == b and (
        a.__class__ is b.__class__ or (a.__class__ in NAME_TYPES and b.__class__ in NAME_TYPES)
    )


def row_solver(
    solve: Callable[..., Iterator[None]],
    predicate: Predicate,
    outputs: list[int],
    loc: Location | None,
) -> Callable[..., list[tuple[Term, ...]]]:
    """Answers of a library predicate or a built-in for one row (its inputs given), by the
    top-down engine (which checks the query's budget as they come: ``between(1, 10^8, X)``);
    of a built-in whose outputs give one answer at most (:data:`ONE_ANSWER`), by its own
    function."""
    one = ONE_ANSWER.get((predicate.name, predicate.arity), frozenset())
    if predicate.kind == NONDET and tuple(outputs) in one:
        return builtin_solver(predicate, outputs)

    def answers(*args: Term) -> list[tuple[Term, ...]]:
        goal_args = [Var() if i in outputs else a for i, a in enumerate(args)]
        goal = (predicate.name, *goal_args)
        found = []
        for _ in solve(goal, loc):
            found.append(ground_values(predicate, goal_args, outputs))
        return found

    return answers


def builtin_solver(
    predicate: Predicate, outputs: list[int]
) -> Callable[..., list[tuple[Term, ...]]]:
    """:func:`row_solver` of a nondeterministic built-in: its answers' bindings on the trail,
    undone before the next (as the engine calls it)."""
    function, name = predicate.function, predicate.name
    assert function is not None

    def answers(*args: Term) -> list[tuple[Term, ...]]:
        goal_args = [Var() if i in outputs else a for i, a in enumerate(args)]
        trail: list[Var] = []
        found = []
        for _ in function((name, *goal_args), trail):
            found.append(ground_values(predicate, goal_args, outputs))
            undo(trail, 0)
        return found

    return answers


def ground_values(predicate: Predicate, args: list[Term], outputs: list[int]) -> tuple[Term, ...]:
    """The values of an answer's outputs, which must be ground (a row holds values)."""
    values = tuple(resolve(args[i]) for i in outputs)
    if not all(is_ground(v) for v in values):
        raise PrologError("instantiation error", f"{predicate.indicator}: a value is not ground")
    return values


def require_inputs(
    goal: Term, args: tuple[Term, ...], outputs: tuple[int, ...], bound: set[Var]
) -> None:
    """A built-in runs row by row only with its inputs (every argument but ``outputs``)
    bound by the goals before it."""
    inputs = [a for i, a in enumerate(args) if i not in outputs]
    if not set(variables(inputs)) <= bound:
        raise NotSetwise(lambda: f"{goal_text(goal)}: its inputs are not bound")


# -- what the engine and the program ask -------------------------------------------------------
class Setwise:
    """The set-at-a-time evaluator of one engine: plans, and the calls it answers."""

    def __init__(
        self,
        engine: Any,
        calls: dict[Predicate, list[tuple[Predicate, Any]]],
        interval: Callable[[], Callable[[Term], tuple[float, float] | None]],
        intervals: Callable[[], IntervalTable | None] = lambda: None,
    ) -> None:
        self.engine = engine
        self.calls = calls  # the program's static call graph
        self.planner = Planner(engine.db, engine.sets, self.solve_nested, interval, intervals)
        self.marked: list[Predicate] = []
        self.ready = False
        self.queries: dict[Any, tuple[PredicatePlan, list[int]] | NotSetwise] = {}
        # the running query's budget and deadline (Program.ask_setwise sets them)
        self.limits: tuple[Any, float | None] | None = None

    def solve_nested(self, goal: Term, loc: Location | None) -> Iterator[None]:
        """The top-down engine's answers of a goal, inside an evaluation (no table reset),
        within the query's budget: its steps, and the time left of it (a library predicate
        of many answers, `between(1, 100000000, X)`, ran unbounded before)."""
        from vrdemo.logic.engine import Budget

        budget = Budget()
        if self.limits is not None:
            budget, deadline = self.limits
            if deadline is not None:
                left = max(deadline - time.monotonic(), 1e-9)
                budget = Budget(budget.steps, left, budget.digits, budget.hint, budget.given)
        return self.engine.run((self.engine.call_predicate, ("call", goal), loc, None), budget)

    def reset(self) -> None:
        """The program changed: plans are made again, candidates marked again."""
        self.planner.clear()
        self.queries.clear()
        for predicate in self.marked:
            predicate.setwise = None
        self.marked = []
        self.ready = False

    def prepare(self) -> None:
        """Mark the predicates whose calls the engine gives this evaluator first: those
        written by the user that cannot reach themselves through calls."""
        if self.ready:
            return
        for predicate in list(self.calls):
            if (
                predicate.kind == USER
                and not is_library(predicate)
                and not predicate.is_facts()  # the engine's own indexes answer those
                and not self.recursive(predicate)
            ):
                predicate.setwise = self
                self.marked.append(predicate)
        self.ready = True

    def recursive(self, start: Predicate) -> bool:
        seen: set[Predicate] = set()
        todo = [p for p, _ in self.calls.get(start, ())]
        while todo:
            predicate = todo.pop()
            if predicate is start:
                return True
            if predicate not in seen:
                seen.add(predicate)
                todo.extend(p for p, _ in self.calls.get(predicate, ()))
        return False

    def answers(
        self, predicate: Predicate, goal: Any, check: Check
    ) -> tuple[list[tuple[Term, ...]], int] | None:
        """The answers of an engine's call, as tuples of the values of its unbound
        arguments (distinct variables), and the work done; None: not for this evaluator."""
        values = []
        pattern = []
        seen: set[Var] = set()
        for arg in goal[1:] if type(goal) is tuple else ():
            arg = resolve(arg)
            if type(arg) is Var:
                if arg in seen:
                    return None  # a repeated variable: the engine's unification does it
                seen.add(arg)
                pattern.append(False)
            elif type(arg) is tuple and not is_ground(arg):
                return None
            else:
                values.append(arg)
                pattern.append(True)
        try:
            plan = self.planner.plan(predicate, tuple(pattern), True)
        except NotSetwise:
            return None
        memo: dict[Any, Any] = {"work": 0}
        return plan.run([tuple(values)], memo, check)[0], memo["work"]

    def query_plan(self, goal: Term, names: dict[str, Var]) -> tuple[PredicatePlan, list[Var]]:
        """The plan of a query and the variables it binds (the others stay unbound, as
        findall's template does); raises :class:`NotSetwise`. Kept per query (up to the
        names of its variables) until the program changes."""
        bare = bare_goal(goal)
        key, order = variant_of(("?-", bare, *names.values()))
        known = self.queries.get(key)
        if known is None:
            try:
                # what the query binds, read from its goals (planning it to learn that made
                # every plan it reaches twice)
                # (every variable of the query counts as read after it: one that a branch
                # binds and another leaves free is not for this evaluator)
                bound = self.planner.binds_of(self.planner.flatten([goal])) or set()
                outputs = [v for v in dict.fromkeys(names.values()) if v in bound]
                plan = self.planner.anonymous_plan(
                    "?-", [], outputs, [[goal]], True, goal, set(names.values())
                )
                known = (plan, [order.index(v) for v in outputs])
            except NotSetwise as why:
                known = why
            self.queries[key] = known
        if isinstance(known, NotSetwise):
            raise known
        plan, positions = known
        return plan, [order[i] for i in positions]

    def query(
        self, goal: Term, names: dict[str, Var], check: Check
    ) -> list[dict[Var, Term]] | None:
        """The answers of a query (the values of the variables it binds), or None."""
        try:
            plan, outputs = self.query_plan(goal, names)
        except NotSetwise:
            return None
        memo: dict[Any, Any] = {"work": 0}
        return [dict(zip(outputs, row, strict=True)) for row in plan.run([()], memo, check)[0]]

    def explain(self, goal: Term, names: dict[str, Var], reachable: set[Predicate]) -> str:
        """Which evaluator runs the query and each predicate it reaches, and why."""
        lines = []
        plans: dict[int, PredicatePlan] = {}
        try:
            plan, _ = self.query_plan(goal, names)
            lines.append(f"query {goal_text(goal)}: set-at-a-time")
            collect_plans(plan, plans)
        except NotSetwise as why:
            lines.append(f"query {goal_text(goal)}: top-down: {why}")
        for plan in plans.values():
            lines.extend(describe(plan))
        shown = {p.name for p in plans.values()}
        inlined = set().union(*(p.inlined for p in plans.values()))
        users = sorted(
            (p for p in reachable if p.kind in (USER, TABLED) and not is_library(p)),
            key=lambda p: p.indicator,
        )
        for predicate in users:
            if predicate.indicator in shown:
                continue
            lines.append(f"{predicate.indicator}: {self.evaluator_of(predicate, inlined)}")
        return "\n".join(lines)

    def evaluator_of(self, predicate: Predicate, inlined: set[Predicate]) -> str:
        """Which evaluator runs a predicate that no plan of the query shows, and why."""
        if predicate.kind == TABLED:
            return "tabled: set-at-a-time where it is Datalog (seminaive.py), else top-down tables"
        if predicate.is_facts():
            return "facts: a relation, read by look-ups in both evaluators"
        if predicate in inlined:
            return "inlined (its body joined with its callers')"
        if self.recursive(predicate):
            return "top-down: recursive (it reaches itself through its calls)"
        tried = [r for k, r in self.planner.plans.items() if k[0] is predicate]
        if not tried:  # not met yet: as a call with nothing bound would be
            with suppress(NotSetwise):
                self.planner.plan(predicate, (False,) * predicate.arity)
            tried = [r for k, r in self.planner.plans.items() if k[0] is predicate]
        reasons = [str(r) for r in tried if isinstance(r, NotSetwise)]
        if reasons:
            return f"top-down: {reasons[0]}"
        return "set-at-a-time when the engine calls it (planned per pattern of bound arguments)"


def collect_plans(plan: PredicatePlan, found: dict[int, PredicatePlan]) -> None:
    if plan.id in found:
        return
    found[plan.id] = plan
    parts = list(plan.choice) if plan.choice else []
    for clause in plan.clauses:
        for step in clause.steps:
            if step.kind in ("call", "union", "not", "aggregate"):
                parts.append(step.data[0])
    for part in parts:
        if part is not None:
            collect_plans(part, found)


def describe(plan: PredicatePlan) -> list[str]:
    if plan.choice is not None:
        return [
            f"{plan.label}: set-at-a-time, if-then-else (each key takes its condition's"
            " first answer)"
        ]
    order = "in the written order" if plan.ordered else "goals ordered by estimated answers"
    lines = [f"{plan.label}: set-at-a-time, {order}, ~{plan.estimate:.3g} answers per call"]
    for n, clause in enumerate(plan.clauses, start=1):
        lines.append(f"  {n}. {clause.text}")
        for step in clause.steps:
            if step.kind == "call" and step.data[0].name.startswith("shared "):
                pattern = step.data[0].pattern
                inputs = [a for a, given in zip(step.args, pattern, strict=True) if given]
                keys = ", ".join(goal_text(a) for a in inputs)
                once = f"once per distinct {keys}" if keys else "once per query"
                lines.append(f"       {goal_text(step.goal)}  [shared, {once}]")
                continue
            what = {
                "lookup": "look-up",
                "batch": "batched look-up",
                "call": "call",
                "union": "disjunction, in place",
                "not": "negation",
                "absent": "negation of a look-up, in place",
                "aggregate": "aggregate",
                "count": "count of a look-up, in place",
                "test": "test",
                "is": "is",
                "unify": "unify",
                "det": "built-in",
                "gen": "built-in, row by row",
                "fail": "fail",
            }[step.kind]
            if step is clause.steps[-1] and counted_call(plan, clause) is not None:
                what = "call, each key's answers counted by the callee, none kept"
            what = step.note or what
            lines.append(f"       {goal_text(step.goal)}  [{what}, ~{step.cost:.3g}]")
    return lines


from vrdemo.logic.setwise_code import compile_plan, counted_call  # noqa: E402
