"""Explanations: why a goal holds (its proof) and why it does not (where each attempt stopped).

    >>> from vrdemo.logic import Program
    >>> from vrdemo.logic.explain import explain
    >>> p = Program.from_text("big(X) :- size(X, S), S > 10. size(a, 3). size(b, 12).")
    >>> explain(p, "big(b)").holds
    True
    >>> print(explain(p, "big(a)").culprit.goal_text)
    3>10

This is a second interpreter beside the fast engine (:mod:`vrdemo.logic.engine`), in the
style of PAIP's and ProbLog's reference interpreters: short, recursive, written to be read,
and run only when an explanation is asked for, so that the engine's loop carries no tracing
hooks and a query pays nothing for explanations it does not ask.

It runs the same clauses from the same clause database (each clause's head and body as
terms, :attr:`Predicate.heads` and :attr:`Predicate.bodies`, and where it is written,
:attr:`Predicate.places`), in Prolog's order, one level of clauses at a time: a clause's body
goals run as the engine runs them (user predicates *by* the engine, on a copy; built-ins and
foreign predicates here, to see their values; the control constructs in place, with ISO's
semantics as the engine has them: a cut by a barrier per call, :class:`Cut`; catch/3 handing
a raised error to the engine), and only the goals the explanation shows are opened one
level down:

* for a solution, its :class:`Proof`: the goal instance proved, by which clause (with the
  clause's bindings), and the proofs of the clause's body goals; a built-in, a foreign
  predicate (with the values it returned), an Allen relation (with the two intervals it
  compared) are leaves;
* for a goal that has no solution, its :class:`Failure`: per clause, the body goal at which
  every attempt stopped (:class:`BodyFailure`; up to ``examples`` of those attempts, each
  with the bindings it had and the goals proved before it, and for the first, why the goal
  it stopped at failed, one level further down), clauses that got furthest first.

Only ``depth`` levels of user predicates are opened; a call below that depth, a library
predicate (member/2, append/3, …) and a tabled predicate are leaves the engine proved
(``how == "engine"``). Failed side branches cost what they cost the engine; what the
explanation shows is what runs here. The query is run this way too: its solutions are the
answers, in the engine's order (tests/logic/test_explain_differential.py compares the two
on the engine's test programs and on generated ones), and every proof can be checked again
against the program (:func:`verify`).

The logic layer knows nothing of events: a ``describe`` function (the knowledge base's) says
what an IRI in an explanation stands for (an event's class and interval), kept in
:attr:`Explanation.entities`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Generator, Iterator
from dataclasses import dataclass, field
from typing import Any, cast

from vrdemo.logic import arith
from vrdemo.logic.aggregate import Finish, aggregate_spec, bags
from vrdemo.logic.arith import evaluate
from vrdemo.logic.builtins import list_items
from vrdemo.logic.compiler import LOCATED, with_cut_barrier
from vrdemo.logic.database import CONTROL, DET, NONDET, RELATION, USER, Predicate
from vrdemo.logic.engine import (
    OP_AGGREGATE,
    OP_AND,
    OP_BAGOF,
    OP_CALL,
    OP_CALL_N,
    OP_CARET,
    OP_CATCH,
    OP_FAIL,
    OP_FINDALL,
    OP_FORALL,
    OP_IF_THEN,
    OP_IGNORE,
    OP_NOT,
    OP_ONCE,
    OP_OR,
    OP_TRUE,
    Budget,
    Engine,
    added_arguments,
    free_variables,
    list_of,
)
from vrdemo.logic.errors import BudgetExceeded, Location, PrologError, RuleError
from vrdemo.logic.program import Program
from vrdemo.logic.relation import ForeignRelation
from vrdemo.logic.temporal import RELATIONS, interval_of
from vrdemo.logic.terms import CONS, IRI, Term, Var, deref, is_ground
from vrdemo.logic.unify import undo, unify
from vrdemo.logic.values import to_python
from vrdemo.logic.variants import copy_term
from vrdemo.logic.writer import format_term

DEFAULT_DEPTH = 8
"""User predicates expanded below the goal explained (``vrdemo why --depth``)."""
MAX_DEPTH = 100
"""The deepest an explanation may go: the interpreter recurses in Python, the engine does not."""
EXAMPLES = 3
"""Attempts kept (with their bindings and why they stopped) per clause that failed."""
SOLUTIONS = 5
"""Proofs kept of the solutions of a findall/3 or aggregate_all/3 goal."""

COMPARISONS = {"<", ">", "=<", ">=", "=:=", "=\\="}
ALLEN = {name: test for short, (long, test) in RELATIONS.items() for name in (short, long)}
CHECK_EVERY = 256  # calls between checks of the time budget
TRANSPARENT = (OP_AND, OP_OR, OP_IF_THEN)
"""Control constructs that a cut runs through (``,``, ``;``, ``->``): run in place at any
depth when they hold a cut of the clause they are in."""
BELOW = "below"
"""The detail key of a leaf the explanation does not open (below the depth, a library or a
tabled predicate): proved, or failed, by the engine."""

Describe = Callable[[IRI], dict[str, Any] | None]
Solved = Generator[None, None, None]
Solutions = Generator["Proof", None, None]
"""A goal's proofs, one per solution (a generator: closing it abandons the goal)."""


# -- what an explanation is made of ---------------------------------------------------------
@dataclass
class Proof:
    """How one goal was proved. ``goal`` is the instance proved (bindings resolved).

    ``how`` says by what: ``"clause"`` (a rule or fact of the program: ``clause`` is where it
    is written, ``bindings`` its named variables, ``children`` the proofs of its body goals),
    ``"builtin"``, ``"foreign"`` (``detail["returned"]``: its output values by argument
    name), ``"allen"`` (``detail["relation"]`` and ``detail["intervals"]``), ``"engine"`` (a
    goal below the depth, a library or tabled predicate: proved by the fast engine, not
    expanded), and the control constructs ``"and"``, ``"or"``, ``"if"``, ``"not"`` (the goal
    that failed: ``detail["failure"]``), ``"aggregate"`` (``findall/3``, ``aggregate_all/3``:
    ``detail["solutions"]`` found, the first of them in ``children``) and ``"forall"``.
    """

    goal: Term
    how: str
    at: Location | None = None
    clause: Location | None = None
    bindings: dict[str, Term] = field(default_factory=dict)
    children: list[Proof] = field(default_factory=list)
    detail: dict[str, Any] = field(default_factory=dict)

    @property
    def goal_text(self) -> str:
        return term_text(self.goal)


@dataclass
class Stop:
    """One attempt of a clause body that stopped at a goal: that goal's instance, the
    clause's bindings then, the goals proved before it in this attempt, and why it failed."""

    goal: Term
    index: int  # of the goal in the body, from 0
    at: Location | None
    bindings: dict[str, Term]
    before: list[Proof]  # without their own children
    why: Failure | None = None
    owner: str | None = None  # the predicate whose clause it is in (None: a conjunction)

    @property
    def goal_text(self) -> str:
        return term_text(self.goal)


@dataclass
class BodyFailure:
    """Where the attempts of one clause body (or of a conjunction) stopped. ``furthest`` is
    the index of the furthest body goal any attempt reached, ``attempts`` how many stopped
    there, ``stops`` up to EXAMPLES of them; ``elsewhere`` counts the attempts that stopped
    earlier, by goal index."""

    clause: Location | None
    goals: int
    furthest: int
    attempts: int
    stops: list[Stop]
    elsewhere: dict[int, int]
    cut: bool = False  # a cut in the body fired: no other clause was tried after it


@dataclass
class Failure:
    """Why a goal has no solution. ``goal`` is the instance that failed.

    For a goal defined by clauses (``how == "clause"``): ``bodies``, the clauses whose head
    matched, those that got furthest first, and ``unmatched``, how many clauses' heads did not
    match the goal. For a built-in, a foreign predicate or an Allen relation: ``detail`` (the
    values compared, the values returned, the intervals and the relation that holds between
    them instead). For a control construct, the failures and proofs of its parts, in
    ``detail``: ``"not"`` (``proof``: the goal that held), ``"if"`` (``condition`` and
    ``then`` or ``else``), ``"or"`` (``branches``), ``"and"`` (``bodies``), ``"aggregate"``
    (``failure`` of its goal, or the ``result`` that did not match) and ``"forall"``
    (``counterexample`` and its ``failure``). ``"engine"`` is a goal below the depth: not
    expanded.
    """

    goal: Term
    how: str
    at: Location | None = None
    bodies: list[BodyFailure] = field(default_factory=list)
    unmatched: int = 0
    detail: dict[str, Any] = field(default_factory=dict)

    @property
    def goal_text(self) -> str:
        return term_text(self.goal)


@dataclass
class Explanation:
    """The explanation of a query: its answers with their proofs, or why it has none."""

    query: str
    answers: list[dict[str, Any]]
    proofs: list[Proof]
    failure: Failure | None
    depth: int
    more: bool = False  # more answers than were explained
    entities: dict[IRI, dict[str, Any]] = field(default_factory=dict)

    @property
    def holds(self) -> bool:
        return bool(self.answers)

    @property
    def near_miss(self) -> list[tuple[BodyFailure | None, Stop]]:
        """The near miss, followed down: the first stop of the clause that got furthest, then
        the first stop of the clause of that goal that got furthest, and so on, until a goal
        that failed for a reason of its own (a test, a negated goal that held) or one that
        several attempts reached (no one of them is the reason); each stop with the body it
        stopped. Empty when the query holds."""
        found: list[tuple[BodyFailure | None, Stop]] = []
        failure = self.failure
        while failure is not None:
            body, stop = nearest(failure)
            if stop is None:
                break
            found.append((body, stop))
            if body is not None and body.attempts > 1:
                break
            failure = stop.why
        return found

    @property
    def path(self) -> list[Stop]:
        """The stops of :attr:`near_miss`."""
        return [stop for _, stop in self.near_miss]

    @property
    def culprit(self) -> Stop | None:
        """The last stop of :attr:`path`: the condition that failed."""
        path = self.path
        return path[-1] if path else None

    def __str__(self) -> str:
        from vrdemo.logic.explain_text import render_text

        return render_text(self)


def term_text(term: Term) -> str:
    """A term as text, its variables under the names they have in the rules (``_`` for an
    anonymous one; a second variable of the same name numbered)."""
    names: dict[Var, str] = {}
    taken: set[str] = set()
    stack = [term]
    while stack:
        t = deref(stack.pop())
        if type(t) is Var and t not in names:
            name = t.name if t.name and t.name[0].isupper() else "_"
            if name != "_":
                n = 2
                base = name
                while name in taken:
                    name, n = f"{base}_{n}", n + 1
                taken.add(name)
            names[t] = name
        elif type(t) is tuple:
            stack.extend(reversed(t[1:]))
    return format_term(term, names)


def nearest(failure: Failure) -> tuple[BodyFailure | None, Stop | None]:
    """The body that got furthest and its first stop, looking through control constructs."""
    detail = failure.detail
    if failure.bodies:
        best = failure.bodies[0]
        return best, (best.stops[0] if best.stops else None)
    for key in ("condition", "then", "else", "failure"):
        inner = detail.get(key)
        if isinstance(inner, Failure):
            return nearest(inner)
    branches = detail.get("branches")
    if branches:
        return nearest(branches[0])
    return None, None


# -- the interpreter ------------------------------------------------------------------------
class Outcome:
    """Filled by a call that found no solution: why (read by the caller once it is done)."""

    __slots__ = ("failure",)

    def __init__(self) -> None:
        self.failure: Failure | None = None


class BodyRecord:
    """Where the attempts of one body stop, while it runs: counts per goal, and copies of the
    attempts at the furthest goal reached so far (a nearer one drops them)."""

    __slots__ = ("clause", "counts", "cut", "furthest", "goals", "owner", "stops")

    def __init__(self, clause: Location | None, goals: int, owner: str | None = None) -> None:
        self.clause = clause
        self.owner = owner
        self.goals = goals
        self.furthest = -1
        self.counts: dict[int, int] = {}
        self.stops: list[Stop] = []
        self.cut = False

    def result(self) -> BodyFailure:
        elsewhere = {i: n for i, n in sorted(self.counts.items()) if i != self.furthest}
        attempts = self.counts.get(self.furthest, 0)
        return BodyFailure(
            self.clause, self.goals, self.furthest, attempts, self.stops, elsewhere, self.cut
        )


class Cut:
    """The cut barrier of one call of a predicate (or of a goal called as call/1 calls
    it). ``!`` is true once; when backtracking comes back into it, it sets ``fired``, and
    every construct between it and its barrier (the clause's body, a ``,``, a ``;``, the
    branch of an if-then-else, the predicate's remaining clauses) stops instead of trying
    its alternatives: they were made before the cut, and the engine's ``'$cut_to'`` would
    have removed them."""

    __slots__ = ("fired",)

    def __init__(self) -> None:
        self.fired = False


class Tracer:
    """Proofs and failures of goals, one level of clauses at a time (see the module's text).

    Each level runs a clause's body goals as the engine does (:meth:`run`): user predicates
    by the fast engine, built-ins and foreign predicates here (to see their values), and
    negations, aggregates and if-then-else in place (their parts run the same way), so that
    what a level learns of them is not computed again below. Only then does it explain the
    goals that matter: the body goals of the solution taken, by proving their instances one
    level down (:meth:`opened`), and the goal the first kept attempt stopped at, by asking why
    that instance fails, one level down (:meth:`explained`). Failed side branches cost what
    they cost the engine; only what the explanation shows is opened.
    """

    def __init__(
        self,
        program: Program,
        depth: int = DEFAULT_DEPTH,
        examples: int = EXAMPLES,
        solutions: int = SOLUTIONS,
        budget: Budget | None = None,
    ) -> None:
        if not 0 <= depth <= MAX_DEPTH:
            raise ValueError(f"depth must be between 0 and {MAX_DEPTH}, not {depth}")
        self.program = program
        self.db = program.db
        self.engine = Engine(program.db)  # runs each goal of a level: its own tables
        self.depth = depth
        self.examples = examples
        self.solutions = solutions
        self.budget = budget or Budget()
        seconds = self.budget.seconds
        self.deadline = None if seconds is None else time.monotonic() + seconds
        self.trail: list[Var] = []
        self.steps = 0
        self.positions: dict[Predicate, dict[int, int]] = {}
        self.batched = [
            r for r in program.foreign.values() if isinstance(r, ForeignRelation) and r.batched
        ]

    # -- budgets ----------------------------------------------------------------------------
    def tick(self, loc: Location | None) -> None:
        """A goal run here: counted against the step budget, with the steps of the engine's
        runs that have ended; the clock read now and then."""
        self.steps += 1
        self.check(loc, self.steps % CHECK_EVERY == 0)

    def check(self, loc: Location | None, clock: bool) -> None:
        """The explanation's budgets: past one, its error (the budget the caller gave, also
        when an engine run stopped at what remained of it)."""
        budget = self.budget
        if budget.steps is not None and self.steps + self.engine.spent > budget.steps:
            raise BudgetExceeded(
                "resource error",
                f"the explanation ran past its budget of {budget.steps} steps"
                f" ({budget.raise_with('steps')})",
                loc,
                "resource_error",
            )
        if clock and self.deadline is not None and time.monotonic() > self.deadline:
            raise BudgetExceeded(
                "resource error",
                f"the explanation ran past its time budget of {budget.seconds:g} s"
                f" ({budget.raise_with('seconds')})",
                loc,
                "resource_error",
            )

    def check_misses(self) -> None:
        """Calls of batched foreign predicates met that a batch will answer: this round of
        :meth:`Program.batched` gives no explanation (:class:`Waiting`); the engine gathers
        the round's calls, and the next round is explained with their values known."""
        if any(relation.misses for relation in self.batched):
            raise Waiting

    def remaining(self) -> Budget:
        """The budget left, for a goal the engine runs."""
        budget = self.budget
        steps = budget.steps
        if steps is not None:
            steps = max(1, steps - self.steps - self.engine.spent)
        seconds = None if self.deadline is None else max(1e-3, self.deadline - time.monotonic())
        return Budget(steps, seconds, budget.digits, budget.hint)

    def predicate_of(
        self, goal: Term, loc: Location | None
    ) -> tuple[Term, Location | None, Predicate]:
        """The goal (its place unwrapped, its binding followed) and its predicate, with the
        engine's own errors for a goal that cannot be called (the engine's meta-call)."""
        self.tick(loc)
        predicate, goal, loc, _ = self.engine.call_term(goal, loc, None)
        return goal, loc, predicate

    def expands(self, predicate: Predicate, depth: int) -> bool:
        """Whether the explanation opens this predicate's clauses at this depth (library
        and tabled predicates are leaves: their clauses are not the user's reasons)."""
        return (
            predicate.kind == USER
            and depth > 0
            and (predicate.name, predicate.arity) not in self.program.builtin_names
        )

    # -- one goal, as the engine runs it ----------------------------------------------------
    def run(
        self, goal: Term, loc: Location | None, out: Outcome, depth: int, cut: Cut
    ) -> Solutions:
        """The solutions of one goal, in the engine's order, each as a proof whose bindings
        are in place while it is yielded: built-ins, foreign predicates and Allen relations
        with what they compared or returned; with ``depth`` above 0, the control constructs
        with their parts (run the same way, conditions examined); anything else (``how ==
        "engine"``) run by the engine, to be opened later. ``cut`` is the barrier of the
        clause the goal is in: a ``!`` run here, or in a ``,``, ``;`` or ``->`` run here,
        cuts to it (such a construct is run here at any depth). No solution:
        ``out.failure`` says what this level knows of why."""
        goal, loc, predicate = self.predicate_of(goal, loc)
        kind = predicate.kind
        if kind == CONTROL:
            if goal == "!":
                return self.run_cut(loc, cut)
            op = predicate.opcode
            if op in (OP_TRUE, OP_FAIL):
                return self.run_constant(goal, op == OP_TRUE, loc, out)
            if depth > 0 or (op in TRANSPARENT and cuts_in_place(goal)):
                found = self.run_control(op, goal, loc, out, depth, cut)
                if found is not None:
                    return found
        if kind == DET:
            return self.run_det(predicate, goal, loc, out)
        if isinstance(predicate.relation, ForeignRelation) and "-" in predicate.relation.mode:
            return self.run_foreign(predicate, predicate.relation, goal, loc, out)
        if kind in (NONDET, RELATION):
            return self.run_nondet(predicate, goal, loc, out)
        return self.run_engine(goal, loc, out)

    def run_control(
        self, op: int, goal: Term, loc: Location | None, out: Outcome, depth: int, cut: Cut
    ) -> Solutions | None:
        """A control construct run in place, as the engine runs it (engine.py's
        ``run_control``); None for one left to the engine (true/0, throw/1, …)."""
        if op == OP_AND:
            return self.run_and(goal, loc, out, depth, cut)
        if op == OP_OR:
            left = deref(goal[1])
            if type(left) is tuple and len(left) == 3 and left[0] == "->":
                return self.run_if(goal, left[1], left[2], goal[2], loc, out, depth, cut)
            return self.run_or(goal, loc, out, depth, cut)
        if op == OP_IF_THEN:
            return self.run_if(goal, goal[1], goal[2], None, loc, out, depth, cut)
        if op == OP_ONCE:
            return self.run_if(goal, goal[1], "true", None, loc, out, depth, cut)
        if op == OP_IGNORE:
            return self.run_if(goal, goal[1], "true", "true", loc, out, depth, cut)
        if op == OP_CALL:
            return self.run_call(goal, goal[1], loc, out, depth)
        if op == OP_CALL_N:
            try:
                called = added_arguments(goal)
            except PrologError as error:
                raise located(error, loc) from None
            return self.run_call(goal, called, loc, out, depth)
        if op == OP_CARET:  # V^G outside bagof/setof: G
            return self.run_call(goal, goal[2], loc, out, depth)
        if op == OP_NOT:
            return self.run_not(goal, loc, out, depth)
        if op in (OP_FINDALL, OP_AGGREGATE):
            return self.run_aggregate(op, goal, loc, out, depth)
        if op == OP_BAGOF:
            return self.run_bagof(goal, loc, out, depth)
        if op == OP_CATCH:
            return self.run_catch(goal, loc, out, depth)
        return None

    def run_constant(
        self, goal: Term, holds: bool, loc: Location | None, out: Outcome
    ) -> Solutions:
        """true/0, fail/0 and false/0."""
        if holds:
            yield Proof(goal, "builtin", loc)
        else:
            out.failure = Failure(goal, "builtin", loc)

    def run_cut(self, loc: Location | None, cut: Cut) -> Solutions:
        """``!``: true once; backtracking into it fires the cut (see :class:`Cut`)."""
        yield Proof("!", "cut", loc)
        cut.fired = True

    def run_det(
        self, predicate: Predicate, goal: Term, loc: Location | None, out: Outcome
    ) -> Solutions:
        trail = self.trail
        mark = len(trail)
        assert predicate.function is not None
        try:
            holds = predicate.function(goal, trail)
        except PrologError as error:
            raise located(error, loc) from None
        name = predicate.name
        how = "allen" if name in ALLEN and predicate.arity == 2 else "builtin"
        detail = self.allen_detail(goal) if how == "allen" else comparison_detail(goal, name)
        if holds:
            yield Proof(goal, how, loc, detail=detail)
        else:
            out.failure = Failure(freeze(goal), how, loc, detail=detail)
        undo(trail, mark)

    def allen_detail(self, goal: Term) -> dict[str, Any]:
        """The two intervals an Allen relation compared, and the relations that hold."""
        resolve = self.program.interval_resolver
        where = f"{goal[0]}/2"
        try:
            a = interval_of(goal[1], resolve, where)
            b = interval_of(goal[2], resolve, where)
        except PrologError:  # the relation itself raises it, at its place
            return {"relation": goal[0]}
        if a is None or b is None:
            return {"relation": goal[0], "intervals": [a, b]}
        holding = [short for short, (_, test) in RELATIONS.items() if test(a[0], a[1], b[0], b[1])]
        return {"relation": goal[0], "intervals": [list(a), list(b)], "holds": holding}

    def run_nondet(
        self, predicate: Predicate, goal: Term, loc: Location | None, out: Outcome
    ) -> Solutions:
        trail = self.trail
        mark = len(trail)
        assert predicate.function is not None
        answers = predicate.function(goal, trail)
        found = False
        while True:
            try:
                more = next(answers, False)
            except PrologError as error:
                raise located(error, loc) from None
            if more is False:
                break
            found = True
            yield Proof(goal, "builtin", loc)
            undo(trail, mark)
        undo(trail, mark)
        if not found:
            out.failure = Failure(freeze(goal), "builtin", loc)

    def run_foreign(
        self,
        predicate: Predicate,
        relation: ForeignRelation,
        goal: Term,
        loc: Location | None,
        out: Outcome,
    ) -> Solutions:
        """A foreign predicate (a Python function: the knowledge base's computed
        predicates), called with its outputs unbound (so that what it returned is known also
        where the goal's own values did not match), then matched to the goal."""
        outputs = [i for i, m in enumerate(relation.mode, start=1) if m == "-"]
        probe = tuple(Var() if i in outputs else a for i, a in enumerate(goal))
        trail = self.trail
        mark = len(trail)
        assert predicate.function is not None
        answers = predicate.function(probe, trail)
        returned: list[dict[str, Any]] = []
        found = False
        while True:
            try:
                more = next(answers, False)
            except PrologError as error:
                raise located(error, loc) from None
            if more is False:
                break
            values = {relation.argument_name(i - 1): to_python(probe[i]) for i in outputs}
            returned.append(values)
            inner = len(trail)
            if all(unify(goal[i], probe[i], trail) for i in outputs):
                found = True
                arguments = {  # the values it was asked about (instants, names), not lists
                    relation.argument_name(i - 1): value
                    for i in range(1, len(goal))
                    if not isinstance(value := to_python(goal[i]), list)
                }
                detail = {"returned": values, "arguments": arguments}
                yield Proof(goal, "foreign", loc, detail=detail)
            undo(trail, inner)
        undo(trail, mark)
        self.check_misses()
        if not found:
            out.failure = Failure(freeze(goal), "foreign", loc, detail={"returned": returned})

    def run_engine(self, goal: Term, loc: Location | None, out: Outcome) -> Solutions:
        """A goal run by the fast engine, on a copy (its bindings are the engine's own);
        each solution is copied back. A ground goal, which nothing binds, is run as it is
        (most goals that open a proof: instances proved one level down)."""
        ground = is_ground(goal)
        copy = goal if ground else copy_term(goal)
        trail = self.trail
        found = False
        solutions = cast(Solved, self.engine.solve(copy, loc, self.remaining()))
        try:
            for _ in solutions:
                self.check_misses()
                if ground:
                    found = True
                    yield Proof(goal, "engine", loc)
                    continue
                value = copy_term(copy)
                mark = len(trail)
                if unify(goal, value, trail):
                    found = True
                    yield Proof(goal, "engine", loc)
                undo(trail, mark)
            self.check_misses()
        except BudgetExceeded as error:
            self.check(error.location, clock=True)
            raise
        finally:
            solutions.close()
        if not found:
            out.failure = Failure(freeze(goal), "engine", loc)

    def run_body(
        self,
        body: list[tuple[Term, Location | None]],
        record: BodyRecord | None,
        bindings: dict[str, Var],
        depth: int,
        cut: Cut,
    ) -> Iterator[list[Proof]]:
        """The solutions of a conjunction, left to right, as lists of leaf proofs (one per
        goal); each attempt that stops is noted in ``record``. Backtracking into a cut of
        the body ends it (``cut.fired``). A loop over a stack of generators, not recursion
        (a body may be long)."""
        n = len(body)
        mark = len(self.trail)
        leaves: list[Proof | None] = [None] * n
        outs = [Outcome()]
        goal, at = body[0]
        generators = [self.run(goal, at, outs[0], depth, cut)]
        found = [False]
        i = 0
        while i >= 0:
            leaf = next(generators[i], None)
            if leaf is None:
                if not found[i] and record is not None:
                    self.note_stop(record, i, body, leaves, outs[i], bindings)
                generators.pop()
                outs.pop()
                found.pop()
                i -= 1
                if cut.fired:  # the goals before the cut (and their choices) are cut away
                    for generator in reversed(generators):
                        generator.close()
                    undo(self.trail, mark)  # what a closed generator left bound
                    return
                continue
            found[i] = True
            leaves[i] = leaf
            if i == n - 1:
                yield list(leaves)  # type: ignore[arg-type]
                continue
            i += 1
            goal, at = body[i]
            outs.append(Outcome())
            found.append(False)
            generators.append(self.run(goal, at, outs[i], depth, cut))

    def note_stop(
        self,
        record: BodyRecord,
        i: int,
        body: list[tuple[Term, Location | None]],
        leaves: list[Proof | None],
        out: Outcome,
        bindings: dict[str, Var],
    ) -> None:
        """An attempt stopped at body goal ``i`` (the goals before it still bound): count it,
        and keep a copy of it when it is among the first at the furthest goal so far."""
        record.counts[i] = record.counts.get(i, 0) + 1
        if i < record.furthest:
            return
        if i > record.furthest:
            record.furthest = i
            record.stops = []
        if len(record.stops) >= self.examples:
            return
        mapping: dict[Var, Var] = {}
        goal, at = body[i]
        if type(goal) is tuple and goal[0] == LOCATED and type(goal[-1]) is Location:
            goal, at = goal[1], goal[2]
        before = [shallow(p, mapping) for p in leaves[:i] if p is not None]
        values = {name: freeze(var, mapping) for name, var in bindings.items()}
        values = {name: v for name, v in values.items() if type(v) is not Var}
        stop = Stop(freeze(goal, mapping), i, at, values, before, out.failure, record.owner)
        record.stops.append(stop)

    # -- control constructs, run in place --------------------------------------------------
    def opaque(self, goal: Term, loc: Location | None) -> Term:
        """A goal called as call/1 calls it (its own cut barrier): each part of its ``,``,
        ``;`` and ``->`` must be callable, ISO's type error before anything runs (the
        engine's check, :func:`with_cut_barrier`)."""
        try:
            with_cut_barrier(goal, 0)
        except PrologError as error:
            raise located(error, loc) from None
        return goal

    def run_call(
        self, goal: Term, called: Term, loc: Location | None, out: Outcome, depth: int
    ) -> Solutions:
        """call/1, call/N and ``V^G``: the goal called, opaque to cut."""
        for leaf in self.run(self.opaque(called, loc), loc, out, depth, Cut()):
            yield Proof(goal, "call", loc, children=[leaf])

    def run_not(self, goal: Term, loc: Location | None, out: Outcome, depth: int) -> Solutions:
        """``\\+ G``: G examined (its proof, or why it fails: either is the explanation)."""
        found = self.examine(self.opaque(goal[1], loc), loc, depth)
        if isinstance(found, Failure):
            yield Proof(goal, "not", loc, detail={"failure": found})
        else:
            out.failure = Failure(freeze(goal), "not", loc, detail={"proof": found})

    def run_and(
        self, goal: Term, loc: Location | None, out: Outcome, depth: int, cut: Cut
    ) -> Solutions:
        body = [(g, loc) for g in conjunction(goal)]
        record = BodyRecord(None, len(body))
        found = False
        for leaves in self.run_body(body, record, {}, depth, cut):
            found = True
            yield Proof(goal, "and", loc, children=leaves)
        if not found:
            out.failure = Failure(freeze(goal), "and", loc, [record.result()])

    def run_or(
        self, goal: Term, loc: Location | None, out: Outcome, depth: int, cut: Cut
    ) -> Solutions:
        """``A ; B``: A's solutions, then B's, unless a cut in A fired."""
        found = False
        branches: list[Failure] = []
        for branch in (goal[1], goal[2]):
            inner = Outcome()
            tried = False
            for leaf in self.run(branch, loc, inner, depth, cut):
                found = tried = True
                yield Proof(goal, "or", loc, children=[leaf])
            if not tried:
                branches.append(inner.failure or Failure(freeze(branch), "engine", loc))
            if cut.fired:
                break
        if not found:
            out.failure = Failure(freeze(goal), "or", loc, detail={"branches": branches})

    def run_if(
        self,
        goal: Term,
        condition: Term,
        then: Term,
        otherwise: Term | None,
        loc: Location | None,
        out: Outcome,
        depth: int,
        cut: Cut,
    ) -> Solutions:
        """``Condition -> Then ; Else`` (and once/1, ignore/1): the condition examined,
        opaque to cut (its first proof commits to Then, with that proof's bindings), then
        the branch's solutions (a cut in the branch is the clause's)."""
        checked = self.examine(self.opaque(condition, loc), loc, depth)
        trail = self.trail
        mark = len(trail)
        detail: dict[str, Any]
        if isinstance(checked, Proof):
            rebind(condition, checked.goal, trail)  # the condition's first solution
            branch, detail = then, {"branch": "then"}
        else:
            branch, detail = otherwise, {"branch": "else", "condition": checked}
        found = False
        inner = Outcome()
        if branch is not None:
            for leaf in self.run(branch, loc, inner, depth, cut):
                found = True
                children = [checked, leaf] if isinstance(checked, Proof) else [leaf]
                yield Proof(goal, "if", loc, children=children, detail=detail)
        if not found:
            parts: dict[str, Any] = {"condition": checked}
            if branch is not None:
                why = inner.failure or Failure(freeze(branch), "engine", loc)
                parts["then" if branch is then else "else"] = why
            out.failure = Failure(freeze(goal), "if", loc, detail=parts)
        undo(trail, mark)

    def collected(
        self, template: Term, goal: Term, loc: Location | None, depth: int
    ) -> tuple[list[Term], list[Proof]]:
        """A copy of ``template`` for every solution of ``goal`` (opaque to cut), and the
        proofs of the first few solutions (opened only if the proof is taken)."""
        copies: list[Term] = []
        shown: list[Proof] = []
        for leaf in self.run(self.opaque(goal, loc), loc, Outcome(), depth, Cut()):
            copies.append(copy_term(template))
            if len(shown) < self.solutions:
                shown.append(freeze_proof(leaf))
        return copies, shown

    def run_aggregate(
        self, op: int, goal: Term, loc: Location | None, out: Outcome, depth: int
    ) -> Solutions:
        """findall/3 and aggregate_all/3: every solution of the goal, the first few kept."""
        if op == OP_FINDALL:
            template, finish = goal[1], cast(Finish, list_of)
        else:
            try:
                template, finish = aggregate_spec(goal[1])
            except PrologError as error:
                raise located(error, loc) from None
        copies, shown = self.collected(template, goal[2], loc, depth)
        try:
            value = finish(copies)
        except PrologError as error:
            raise located(error, loc) from None
        detail: dict[str, Any] = {"solutions": len(copies), "result": value}
        trail = self.trail
        mark = len(trail)
        if value is not None and unify(goal[3], value, trail):
            yield Proof(goal, "aggregate", loc, children=shown, detail=detail)
        else:
            if not copies:
                detail["failure"] = Failure(freeze(goal[2]), "engine", loc)  # explained later
            out.failure = Failure(freeze(goal), "aggregate", loc, detail=detail)
        undo(trail, mark)

    def run_bagof(self, goal: Term, loc: Location | None, out: Outcome, depth: int) -> Solutions:
        """bagof/3 and setof/3: the solutions as ``Witness-Template`` pairs, grouped by
        witness (the goal's free variables), one answer per group, as the engine groups
        them (:func:`free_variables`, :func:`bags`)."""
        witness, inner = free_variables(goal[1], goal[2])
        pair = ("-", witness, goal[1])
        copies, shown = self.collected(pair, inner, loc, depth)
        try:
            value = bags(goal[0] == "setof")(copies)
        except PrologError as error:
            raise located(error, loc) from None
        detail: dict[str, Any] = {"solutions": len(copies), "result": value}
        trail = self.trail
        found = False
        groups = list_items(value) if value is not None else None
        for group in groups or []:
            mark = len(trail)
            if unify(("-", witness, goal[3]), group, trail):
                found = True
                yield Proof(goal, "aggregate", loc, children=shown, detail=detail)
            undo(trail, mark)
        if not found:
            if not copies:
                detail["failure"] = Failure(freeze(inner), "engine", loc)  # explained later
            out.failure = Failure(freeze(goal), "aggregate", loc, detail=detail)

    def run_catch(self, goal: Term, loc: Location | None, out: Outcome, depth: int) -> Solutions:
        """catch/3: the goal's solutions, run here (opaque to cut). When the goal raises,
        the rest is the engine's: the whole catch/3 is run by it from the bindings it was
        called with, past the solutions already given (the ball, the catcher's match and
        the recovery are exactly the engine's)."""
        trail = self.trail
        mark = len(trail)
        given = 0
        inner = Outcome()
        try:
            for leaf in self.run(self.opaque(goal[1], loc), loc, inner, depth, Cut()):
                given += 1
                yield Proof(goal, "catch", loc, children=[leaf])
        except BudgetExceeded:
            raise
        except RuleError as error:
            raised = error
        else:
            if not given:
                why = inner.failure or Failure(freeze(goal[1]), "engine", loc)
                out.failure = Failure(freeze(goal), "catch", loc, detail={"failure": why})
            return
        undo(trail, mark)
        caught = {"raised": f"{raised.kind}: {raised.message}"}
        for n, _ in enumerate(self.run_engine(goal, loc, Outcome())):
            if n >= given:  # the recovery's instance is opened later, as a goal's
                given += 1
                recovery = Proof(goal[3], "engine", loc)
                yield Proof(goal, "catch", loc, children=[recovery], detail=caught)
        if not given:
            out.failure = Failure(freeze(goal), "catch", loc, detail=caught)

    # -- one level down: proofs and failures -----------------------------------------------
    def examine(self, goal: Term, loc: Location | None, depth: int) -> Proof | Failure:
        """The first proof of a goal, or why it has none, ``depth`` levels of clauses down.
        The goal's variables are bound only while this runs: the result is a copy."""
        mark = len(self.trail)
        out = Outcome()
        solutions = self.traced(goal, loc, depth, out)
        try:
            proof = next(solutions, None)
        finally:
            solutions.close()
            undo(self.trail, mark)
        if proof is not None:
            return proof
        assert out.failure is not None
        return out.failure

    def prove(self, goal: Term, loc: Location | None, depth: int) -> Proof | None:
        found = self.examine(goal, loc, depth)
        return found if isinstance(found, Proof) else None

    def why_not(self, goal: Term, loc: Location | None, depth: int) -> Failure:
        found = self.examine(goal, loc, depth)
        if isinstance(found, Failure):
            return found
        # It holds when run alone: a goal whose truth depends on how bound it is (var/1).
        return Failure(found.goal, "engine", loc, detail={"holds alone": True, BELOW: True})

    def traced(self, goal: Term, loc: Location | None, depth: int, out: Outcome) -> Solutions:
        """The solutions of a goal called as call/1 calls it, in the engine's order, each
        with its proof (a copy) opened ``depth`` levels of clauses down; the goal's bindings
        in place while each is yielded. None: ``out.failure`` says why."""
        goal, loc, predicate = self.predicate_of(goal, loc)
        if predicate.kind == CONTROL and predicate.opcode == OP_FORALL:
            found = self.examine_forall(goal, loc, depth)
            if isinstance(found, Proof):
                yield found
            else:
                out.failure = found
        elif self.expands(predicate, depth):
            yield from self.traced_clauses(predicate, goal, loc, depth, out)
        else:
            yield from self.traced_run(goal, loc, depth, out)

    def traced_run(self, goal: Term, loc: Location | None, depth: int, out: Outcome) -> Solutions:
        """A goal whose clauses are not opened here: a built-in, a control construct (run in
        place, its parts opened), or one the engine proves (below the depth, a library or a
        tabled predicate: not opened at all)."""
        inner = Outcome()
        found = False
        for first in self.run(goal, loc, inner, depth, Cut()):
            found = True
            if first.how == "engine":
                first.detail[BELOW] = True
            yield self.opened(first, depth)
        if not found:
            failure = inner.failure or Failure(freeze(goal), "engine", loc)
            if failure.how == "engine":
                failure.detail[BELOW] = True
            out.failure = self.explained(failure, depth)

    def candidates(self, predicate: Predicate, goal: Term) -> list[int]:
        """The clauses the engine would try, by position (through its first-argument index)."""
        positions = self.positions.get(predicate)
        if positions is None or len(positions) != len(predicate.clauses):
            positions = {id(c): i for i, c in enumerate(predicate.clauses)}
            self.positions[predicate] = positions
        return [positions[id(c)] for c in predicate.select(goal)]

    def clause(
        self, predicate: Predicate, index: int, goal: Term
    ) -> tuple[list[tuple[Term, Location | None]], dict[str, Var]] | None:
        """Clause ``index`` renamed, its head unified with the goal: its body and its named
        variables; None when the head does not match (bindings left for the caller to undo)."""
        mapping: dict[Var, Var] = {}
        head = rename(predicate.heads[index], mapping)
        args = goal[1:] if type(goal) is tuple else ()
        trail = self.trail
        if not all(unify(a, h, trail) for a, h in zip(args, head, strict=True)):
            return None
        body = [(rename(g, mapping), at) for g, at in predicate.bodies[index]]
        bindings = {v.name: fresh for v, fresh in mapping.items() if shown_name(v.name)}
        return body, bindings

    def traced_clauses(
        self, predicate: Predicate, goal: Term, loc: Location | None, depth: int, out: Outcome
    ) -> Solutions:
        """The clauses in order, each body's solutions a proof (each of its goals opened
        one level down); a cut that fires ends the clauses. When none has a solution,
        ``out.failure`` holds each clause's stops."""
        trail = self.trail
        candidates = self.candidates(predicate, goal)
        unmatched = len(predicate.clauses) - len(candidates)
        bodies: list[BodyFailure] = []
        cut = Cut()  # the call's cut barrier: one for all its clauses
        found = False
        skipped = 0
        for n, index in enumerate(candidates):
            mark = len(trail)
            renamed = self.clause(predicate, index, goal)
            if renamed is None:
                unmatched += 1
                undo(trail, mark)
                continue
            body, bindings = renamed
            place = predicate.places[index]
            record = BodyRecord(place, len(body), predicate.indicator)
            solutions = self.run_body(body, record, bindings, depth - 1, cut) if body else [[]]
            for leaves in solutions:
                found = True
                children = [self.opened(leaf, depth - 1) for leaf in leaves]
                yield frozen_root(Proof(goal, "clause", loc, place, bindings, children))
            undo(trail, mark)
            if not found:
                record.cut = cut.fired
                bodies.append(record.result())
            if cut.fired:
                skipped = len(candidates) - n - 1
                break
        if found:
            return
        for result in bodies:
            self.explain_stops(result, depth - 1)
        bodies.sort(key=lambda b: -b.furthest)  # stable: clause order among equals
        detail = {"cut off": skipped} if skipped else {}
        out.failure = Failure(freeze(goal), "clause", loc, bodies, unmatched, detail)

    def opened(self, leaf: Proof, depth: int) -> Proof:
        """The proof of one goal of the solution taken, as a copy: a goal the engine proved
        has its instance proved one level down (an instance that does not prove again, as
        with var/1, stays a leaf); a control construct run in place has its parts opened."""
        if leaf.how == "clause":
            return leaf  # examined already: complete, and a copy
        if leaf.how == "engine":
            if not leaf.detail.get(BELOW):
                proof = self.prove(freeze(leaf.goal), leaf.at, depth)
                if proof is not None:
                    return proof
            return freeze_proof(leaf)
        children = [self.opened(child, depth) for child in leaf.children]
        detail = dict(leaf.detail)
        for key in ("condition", "failure"):
            if isinstance(detail.get(key), Failure):
                detail[key] = self.explained(detail[key], depth)
        proof = Proof(leaf.goal, leaf.how, leaf.at, leaf.clause, leaf.bindings, children, detail)
        return frozen_root(proof)

    def explained(self, failure: Failure, depth: int) -> Failure:
        """A failure as run left it, explained one level down where it says only that the
        engine found no solution (a goal's clauses, the goal of an aggregate, a branch)."""
        detail = failure.detail
        if failure.how == "engine" and not detail.get(BELOW):
            return self.why_not(failure.goal, failure.at, depth)
        for key in ("condition", "then", "else", "failure"):
            if isinstance(detail.get(key), Failure):
                detail[key] = self.explained(detail[key], depth)
        if "branches" in detail:
            detail["branches"] = [self.explained(b, depth) for b in detail["branches"]]
        for body in failure.bodies:
            self.explain_stops(body, depth)
        return failure

    def explain_stops(self, body: BodyFailure, depth: int) -> None:
        """Why the first attempt kept stopped where it did, one level down (the others are
        shown with their bindings; a built-in's stop already says why)."""
        if not body.stops:
            return
        stop = body.stops[0]
        why = stop.why or Failure(stop.goal, "engine", stop.at)
        stop.why = self.explained(why, depth)

    def examine_forall(self, goal: Term, loc: Location | None, depth: int) -> Proof | Failure:
        """forall(C, A) fails on the first solution of C for which A fails (the engine's
        ``\\+ (C, \\+ A)``)."""
        checked = 0
        condition = self.opaque(goal[1], loc)
        for found in self.run(condition, loc, Outcome(), depth, Cut()):
            tries = self.run(self.opaque(goal[2], loc), loc, Outcome(), 0, Cut())
            if next(tries, None) is None:
                detail = {
                    "counterexample": self.opened(found, depth),
                    "failure": self.why_not(freeze(goal[2]), loc, depth),
                }
                return Failure(freeze(goal), "forall", loc, detail=detail)
            tries.close()
            checked += 1
        return Proof(freeze(goal), "forall", loc, detail={"solutions": checked})


# -- terms ----------------------------------------------------------------------------------
def rename(term: Term, mapping: dict[Var, Var]) -> Term:
    """A clause's stored term with fresh variables (its own stay unbound: the engine runs
    compiled code, never these terms)."""
    kind = type(term)
    if kind is Var:
        fresh = mapping.get(term)
        if fresh is None:
            fresh = mapping[term] = Var(term.name)
        return fresh
    if kind is tuple:
        return tuple([rename(t, mapping) for t in term])
    return term


def freeze(term: Term, mapping: dict[Var, Var] | None = None) -> Term:
    """A copy of a term as it stands now (bindings resolved, control constructs' places
    dropped); unbound variables become fresh ones, the same variable alike. Lists are
    copied in a loop (a trajectory is thousands of cells long)."""
    if mapping is None:
        mapping = {}
    term = deref(term)
    kind = type(term)
    if kind is Var:
        fresh = mapping.get(term)
        if fresh is None:
            fresh = mapping[term] = Var(term.name)
        return fresh
    if kind is not tuple:
        return term
    if term[0] == LOCATED and len(term) == 3 and type(term[2]) is Location:
        return freeze(term[1], mapping)
    if term[0] != CONS or len(term) != 3:
        return tuple([term[0], *[freeze(t, mapping) for t in term[1:]]])
    items: list[Term] = []
    while type(term) is tuple and term[0] == CONS and len(term) == 3:
        items.append(freeze(term[1], mapping))
        term = deref(term[2])
    tail = freeze(term, mapping)
    for item in reversed(items):
        tail = (CONS, item, tail)
    return tail


def freeze_proof(proof: Proof, mapping: dict[Var, Var] | None = None) -> Proof:
    """A proof as it stands now, with every term frozen (one mapping: shared variables stay
    shared). Needed wherever the bindings will be undone: a solution of findall/3, …"""
    if mapping is None:
        mapping = {}
    return Proof(
        freeze(proof.goal, mapping),
        proof.how,
        proof.at,
        proof.clause,
        {name: freeze(v, mapping) for name, v in proof.bindings.items()},
        [freeze_proof(child, mapping) for child in proof.children],
        freeze_detail(proof.detail, mapping),
    )


def freeze_detail(detail: dict[str, Any], mapping: dict[Var, Var]) -> dict[str, Any]:
    out = {}
    for key, value in detail.items():
        if isinstance(value, Proof):
            value = freeze_proof(value, mapping)
        elif key == "result":
            value = freeze(value, mapping)
        out[key] = value
    return out


def frozen_root(proof: Proof) -> Proof:
    """A proof whose goal and bindings are frozen now (its children are frozen already)."""
    mapping: dict[Var, Var] = {}
    proof.goal = freeze(proof.goal, mapping)
    proof.bindings = {name: freeze(v, mapping) for name, v in proof.bindings.items()}
    proof.detail = freeze_detail(proof.detail, mapping)
    return proof


def rebind(term: Term, instance: Term, trail: list[Var]) -> bool:
    """Bind the variables of ``term`` as ``instance`` (a copy of it at a solution, without
    the places of its control constructs' parts) has them."""
    mapping: dict[Var, Var] = {}
    if not unify(freeze(term, mapping), instance, trail):
        return False
    return all(unify(var, copy, trail) for var, copy in mapping.items())


def cuts_in_place(goal: Term) -> bool:
    """Whether a goal holds a ``!`` that cuts the clause it is in (through ``,``, ``;`` and
    the branches of ``->``), as the compiler finds it."""
    return with_cut_barrier(goal, 0, check=False) is not goal


def located(error: PrologError, loc: Location | None) -> RuleError:
    """A built-in's error at the goal's place, as the engine reports it uncaught."""
    return RuleError(error.kind, error.message, loc, error.formal)


def shallow(proof: Proof, mapping: dict[Var, Var]) -> Proof:
    """A proof's root as it stands now, without its children (the goals before a stop)."""
    return Proof(
        freeze(proof.goal, mapping),
        proof.how,
        proof.at,
        proof.clause,
        detail=freeze_detail(proof.detail, mapping),
    )


def conjunction(goal: Term) -> list[Term]:
    """The goals of ``(A, B)``, flattened."""
    out: list[Term] = []
    stack = [goal]
    while stack:
        g = deref(stack.pop())
        if type(g) is tuple and len(g) == 3 and g[0] == ",":
            stack.append(g[2])
            stack.append(g[1])
        else:
            out.append(g)
    return out


def comparison_detail(goal: Term, name: str) -> dict[str, Any]:
    """The values an arithmetic comparison compared, when a side is an expression."""
    if name not in COMPARISONS:
        return {}
    sides = [deref(goal[1]), deref(goal[2])]
    if all(type(s) is not tuple for s in sides):
        return {}
    try:
        return {"values": [evaluate(side) for side in sides]}
    except PrologError:  # the comparison itself raised it, at its place
        return {}


def shown_name(name: str) -> bool:
    return not name.startswith("_")


# -- the entry point ------------------------------------------------------------------------
def explain(
    program: Program,
    query: str,
    *,
    depth: int = DEFAULT_DEPTH,
    proofs: int = 10,
    examples: int = EXAMPLES,
    solutions: int = SOLUTIONS,
    steps: int | None = None,
    seconds: float | None = None,
    budget: Budget | None = None,
    describe: Describe | None = None,
) -> Explanation:
    """Explain a query: the proofs of its first ``proofs`` answers, or why it has none.

    ``depth`` user predicates are expanded below the query; ``examples`` attempts are kept
    per failed clause and ``solutions`` proofs per aggregate. ``steps`` and ``seconds`` (or
    a ``budget``, with its integer size limit) bound the whole explanation as they bound
    :meth:`Program.ask`: the goals run here and the steps of the engine's runs count, and
    a goal the engine runs has what remains. ``describe`` says what an IRI stands for (the
    knowledge base's events and objects). Calls to batched foreign predicates are answered
    in batches, as :meth:`Program.ask` answers them.
    """
    goal, names, loc = program.prepare(query)
    shown = {name: var for name, var in names.items() if shown_name(name)}
    limits = budget or Budget(steps, seconds)

    def run() -> Explanation:
        tracer = Tracer(program, depth, examples, solutions, limits)
        # The integer size limit of the arithmetic run here (the engine's runs enter it too).
        outer = arith.enter(arith.IntegerLimit(limits.digits, limits.raise_with("digits")))
        try:
            return traced(tracer)
        finally:
            arith.enter(outer)

    def traced(tracer: Tracer) -> Explanation:
        answers: list[dict[str, Any]] = []
        found: list[Proof] = []
        more = False
        out = Outcome()
        solutions = tracer.traced(goal, loc, depth, out)
        try:
            for proof in solutions:
                if len(found) == proofs:
                    more = True
                    break
                answers.append({name: to_python(var) for name, var in shown.items()})
                found.append(proof)
        except Waiting:  # computed values to come in a batch: gather this round's calls
            undo(tracer.trail, 0)
            gather = cast(Solved, tracer.engine.solve(copy_term(goal), loc, tracer.remaining()))
            for _ in zip(gather, range(proofs + 1), strict=False):
                pass  # as many answers as the explanation looks for
            gather.close()
            return Explanation(query, [], [], None, depth)
        finally:
            solutions.close()
            undo(tracer.trail, 0)
        return Explanation(query, answers, found, out.failure, depth, more)

    explanation = program.batched(goal, loc, run)
    if describe is not None:
        for iri in iris_of(explanation):
            info = describe(iri)
            if info is not None:
                explanation.entities[iri] = info
    return explanation


class Waiting(Exception):
    """The explanation met a call of a batched foreign predicate that a batch will answer
    (:meth:`Program.batched` runs it again then, :meth:`Tracer.check_misses`)."""


def iris_of(explanation: Explanation) -> list[IRI]:
    """Every IRI in the terms of an explanation, once, in order of appearance."""
    found: dict[IRI, None] = {}

    def term(t: Term) -> None:
        stack = [t]
        while stack:
            x = deref(stack.pop())
            if type(x) is IRI:
                found.setdefault(x)
            elif type(x) is tuple:
                stack.extend(reversed(x[1:]))

    def visit(node: Any) -> None:
        if isinstance(node, Proof):
            term(node.goal)
            for value in node.bindings.values():
                term(value)
            for child in node.children:
                visit(child)
            visit(node.detail)
        elif isinstance(node, Failure):
            term(node.goal)
            for body in node.bodies:
                for stop in body.stops:
                    term(stop.goal)
                    for value in stop.bindings.values():
                        term(value)
                    for before in stop.before:
                        visit(before)
                    visit(stop.why)
            visit(node.detail)
        elif isinstance(node, dict):
            for value in node.values():
                visit(value)
        elif isinstance(node, list):
            for value in node:
                visit(value)
        else:
            term(node)

    for proof in explanation.proofs:
        visit(proof)
    visit(explanation.failure)
    return list(found)


# -- checking a proof -----------------------------------------------------------------------
def verify(program: Program, proof: Proof) -> Proof | None:
    """Check a proof against the program: every clause node's goal is an instance of its
    clause's head and its children the instances of the clause's body goals; every other
    node holds when the fast engine runs it. None when all hold, else the first node that
    does not."""
    if proof.how == "clause":
        if not clause_fits(program, proof):
            return proof
        for child in proof.children:
            wrong = verify(program, child)
            if wrong is not None:
                return wrong
        return None
    if proof.how == "and":
        parts = conjunction(proof.goal)
        if len(parts) != len(proof.children) or not all(
            fits(part, child.goal) for part, child in zip(parts, proof.children, strict=True)
        ):
            return proof
        for child in proof.children:
            wrong = verify(program, child)
            if wrong is not None:
                return wrong
        return None
    return None if holds(program, proof.goal) else proof


def clause_fits(program: Program, proof: Proof) -> bool:
    goal = proof.goal
    name, args = (goal[0], goal[1:]) if type(goal) is tuple else (goal, ())
    predicate = program.db.find(name, len(args))
    if predicate is None or proof.clause not in predicate.places:
        return False
    index = predicate.places.index(proof.clause)
    renamed: dict[Var, Var] = {}
    frozen: dict[Var, Var] = {}  # one for the head and the body: their variables are shared
    head = [freeze(rename(a, renamed), frozen) for a in predicate.heads[index]]
    body = [freeze(rename(g, renamed), frozen) for g, _ in predicate.bodies[index]]
    trail: list[Var] = []
    try:
        return (
            len(body) == len(proof.children)
            and all(unify(a, h, trail) for a, h in zip(args, head, strict=True))
            and all(
                unify(g, child.goal, trail) for g, child in zip(body, proof.children, strict=True)
            )
        )
    finally:
        undo(trail, 0)


def fits(pattern: Term, instance: Term) -> bool:
    trail: list[Var] = []
    try:
        return unify(pattern, instance, trail)
    finally:
        undo(trail, 0)


def holds(program: Program, goal: Term) -> bool:
    """Whether the fast engine proves this instance of a goal (some solution unifies)."""
    copy = copy_term(goal)
    solutions = cast(Solved, program.engine.solve(copy, None, Budget()))
    try:
        return next(solutions, False) is not False
    finally:
        solutions.close()


__all__ = [
    "BodyFailure",
    "Explanation",
    "Failure",
    "Proof",
    "Stop",
    "Tracer",
    "explain",
    "verify",
]
