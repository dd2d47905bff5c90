"""The prover: a loop over continuation frames and a stack of choice points.

The state of a proof is three things:

* ``cont``: what is left to prove, a linked list of frames ``(predicate, goal, location,
  next)``; ``None`` means nothing is left (a solution).
* ``chps``: the choice points, the places to resume on failure, newest last.
* ``trail``: the variables bound so far, so that failure can unbind them.

One turn of the loop takes the first frame and runs its goal: a user predicate's matching
clauses (the first that unifies continues; if others remain, a choice point remembers them),
a built-in, or a control construct. Failure pops the newest choice point and resumes there.
Nothing recurses in Python, so a proof can be a million calls deep; a last call reuses its
caller's continuation, so deterministic recursion runs in constant frame space.

Control constructs are choice points too: if-then-else and negation remember the height of
the choice stack and cut back to it; findall/aggregate_all collect solutions until their
goal fails back to a marker choice point. The cut is ISO's: a clause is called with the
height of the choice stack (its cut barrier), and ``!`` cuts back to it; a meta-call
(``call/1``, the condition of if-then-else, ``\\+``, findall/3, catch/3) is opaque to
cut, its own barrier put into the goal's cuts when it is called (:func:`with_cut_barrier`);
``,`` and ``;`` are transparent. ``catch/3`` is a choice point that the handler of an error
looks for (:meth:`Engine.recover`); it is active while its goal runs, a binding on the trail
marking its exit, so that backtracking into the goal makes it active again.

Tabled predicates whose program is Datalog are evaluated set-at-a-time
(:mod:`vrdemo.logic.seminaive`); the others are evaluated here, top down (see
:meth:`Engine.call_tabled`). Either way a complete table's answers are read back by a choice
point (:meth:`Engine.next_answer`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Generator
from typing import Any

from vrdemo.logic import arith, memory
from vrdemo.logic.aggregate import aggregate_spec, bags
from vrdemo.logic.compiler import LOCATED, with_cut_barrier
from vrdemo.logic.database import (
    CONTROL,
    DET,
    NONDET,
    RELATION,
    TABLED,
    UNDEFINED,
    USER,
    Database,
)
from vrdemo.logic.errors import (
    BudgetExceeded,
    Location,
    PrologError,
    RuleError,
    kind_of,
)
from vrdemo.logic.seminaive import SetTables
from vrdemo.logic.terms import CONS, IRI, NIL, String, Term, Var, deref, variables_in
from vrdemo.logic.unify import undo, unify
from vrdemo.logic.variants import copy_term, is_plain, resolve, variant_key, variant_of
from vrdemo.logic.writer import format_term

# Choice point kinds: the first element of each choice point tuple.
CP_CLAUSES, CP_RESUME, CP_ITER, CP_COLLECT, CP_TABLE_PASS, CP_ANSWERS, CP_CATCH = range(7)

# Control opcodes (Predicate.opcode of CONTROL predicates).
(
    OP_TRUE,
    OP_FAIL,
    OP_AND,
    OP_OR,
    OP_IF_THEN,
    OP_NOT,
    OP_CALL,
    OP_FINDALL,
    OP_AGGREGATE,
    OP_FORALL,
    OP_CUT_TO,
    OP_CUT_FAIL,
    OP_COLLECT,
    OP_ADD_ANSWER,
    OP_CALL_HERE,
    OP_CALL_N,
    OP_ONCE,
    OP_IGNORE,
    OP_CATCH,
    OP_EXIT_CATCH,
    OP_THROW,
    OP_BAGOF,
    OP_CARET,
) = range(23)

DECLINED = object()
"""What :meth:`Engine.call_setwise` returns for a call the set-at-a-time evaluator leaves to
the clauses (a continuation may be None: the end of the query)."""

CHECK_EVERY = 4096  # steps between budget checks (and trail trimming), at most
CHECK_SECONDS = 0.05
"""The time aimed at between two budget checks: steps are counted, and when they run slow
(big arithmetic, long sorts) the checks come after fewer of them, down to every step, so
that a time budget is kept to about one step's time (:func:`next_interval`)."""

DEFAULT_DIGITS = 100_000
"""The default bound on an integer's size, in decimal digits: a result past it is a resource
error before it is computed (``X is 2 ** (2 ** 40)`` would take hours and all memory)."""


def next_interval(interval: int, elapsed: float) -> int:
    """The steps until the next budget check, from the last interval and the time it took:
    about :data:`CHECK_SECONDS` of steps, at least 1, at most :data:`CHECK_EVERY`, and at
    most twice the last (a burst of fast steps does not undo the pace at once)."""
    if elapsed <= 0:
        return min(CHECK_EVERY, interval * 2)
    paced = int(interval * CHECK_SECONDS / elapsed)
    return max(1, min(CHECK_EVERY, interval * 2, paced))


class Budget:
    """Limits for one query: at most ``steps`` inferences, at most ``seconds`` of wall time,
    integers of at most ``digits`` decimal digits (None: no limit; ``digits`` defaults to
    :data:`DEFAULT_DIGITS`). ``hint`` says how a user raises them (``--steps``), for the
    error that reports one exceeded; ``given``, the time budget as the user gave it, when
    ``seconds`` is what is left of it (the query run again after the set-at-a-time
    evaluator met an error): the error names the budget given."""

    def __init__(
        self,
        steps: int | None = None,
        seconds: float | None = None,
        digits: int | None = DEFAULT_DIGITS,
        hint: Callable[[str], str] | None = None,
        given: float | None = None,
    ) -> None:
        if steps is not None and (type(steps) is not int or steps < 1):
            raise ValueError(f"a step budget must be a whole number of at least 1, not {steps}")
        if seconds is not None and not (
            isinstance(seconds, int | float) and math.isfinite(seconds) and seconds > 0
        ):
            raise ValueError(f"a time budget must be a number of seconds above 0, not {seconds}")
        if digits is not None and (type(digits) is not int or digits < 1):
            raise ValueError(f"an integer size limit must be at least 1 digit, not {digits}")
        self.steps = steps
        self.seconds = seconds
        self.digits = digits
        self.hint = hint
        self.given = seconds if given is None else given

    def raise_with(self, limit: str) -> str:
        """How to raise a limit (``steps``, ``seconds``, ``digits``): the API's keyword,
        unless the caller said otherwise (the CLI names its option)."""
        if self.hint is not None:
            return self.hint(limit)
        return f"raise it with {limit}=…"


class Table:
    """The answers of one variant of a tabled call, kept as a set and in order of arrival."""

    __slots__ = (
        "answers",
        "complete",
        "depth",
        "evaluating",
        "filled",
        "keys",
        "leader",
        "open_answers",
    )

    def __init__(self, depth: int) -> None:
        self.answers: list[Term] = []
        self.keys: set[Any] = set()
        self.complete = False
        self.evaluating = True
        self.depth = depth  # position on the stack of tables being evaluated
        self.leader = depth  # the oldest table this one's answers depend on
        self.open_answers = 0  # answers with variables in them
        self.filled = -1  # the leader pass (Engine.passes) that last ran its clauses

    @classmethod
    def of(cls, answers: list[Any]) -> Table:
        """A complete table of ground answers found otherwise (set-at-a-time)."""
        table = cls(0)
        table.answers = answers
        table.complete = True
        table.evaluating = False
        return table


class Engine:
    """Runs goals against a :class:`Database`."""

    def __init__(self, database: Database) -> None:
        self.db = database
        self.tables: dict[Any, Table] = {}
        self.table_stack: list[Table] = []
        self.consumed: list[tuple[Table, int]] = []  # incomplete tables read to their end
        self.pending: list[Table] = []  # filled, incomplete tables waiting for their leader
        self.passes = 0  # leader passes begun: a waiting table is refilled once in each
        self.control = {f"{n}/{a}": database.get(n, a) for n, a in CONTROL_PREDICATES}
        self.call_predicate = self.control["call/1"]
        self.call_here = self.control["$call/1"]  # a goal called in place: transparent to cut
        self.sets = SetTables(database.find)  # Datalog-shaped tabled predicates
        # The running query's budget, deadline, steps and place, while a tabled call is
        # evaluated set-at-a-time; and the work that evaluation did (counted as steps).
        self.limits: tuple[Budget, float | None, int, Location | None] = (Budget(), None, 0, None)
        self.work = 0
        self.spent = 0  # the steps of the runs ended so far (explanations count them)
        self.memory_checked = 0.0  # when check_budget last read the memory use

    # -- entry ------------------------------------------------------------------------------
    def solve(
        self, goal: Term, loc: Location | None = None, budget: Budget | None = None
    ) -> Generator[None, int | None, None]:
        """Prove ``goal``; yields once per solution, with the goal's variables bound. The
        caller may send the steps its own work on a solution took, charged to ``budget``."""
        start = (self.call_predicate, ("call", goal), loc, None)
        try:
            yield from self.run(start, budget or Budget())
        finally:
            self.abandon_incomplete_tables()

    def run(self, cont: Any, budget: Budget) -> Generator[None, int | None, None]:
        trail: list[Var] = []
        chps: list[tuple[Any, ...]] = []
        steps = 0
        check_at = interval = 16  # the first checks come early, then the pace sets them
        checked = time.monotonic()
        deadline = None if budget.seconds is None else checked + budget.seconds
        loc: Location | None = None
        predicate: Any = None
        limit = arith.IntegerLimit(budget.digits, budget.raise_with("digits"))
        outer = arith.enter(limit)  # this query's integer size limit, while it runs
        try:
            while True:
                try:
                    # --- forward: run the first frame -------------------------------------
                    while cont is not None:
                        predicate, goal, loc, cont = cont
                        kind = predicate.kind
                        steps += 1
                        if steps >= check_at:
                            now = time.monotonic()
                            interval = next_interval(interval, now - checked)
                            check_at, checked = steps + interval, now
                            self.check_budget(budget, steps, deadline, loc)
                            if not chps:
                                trail.clear()  # nothing can undo these bindings any more
                        if kind is USER:
                            if predicate.setwise is not None:  # set-at-a-time, if it takes it
                                self.limits = (budget, deadline, steps, loc)
                                found = self.call_setwise(predicate, goal, cont, trail, chps)
                                if found is not DECLINED:
                                    steps += self.work
                                    self.work = 0
                                    if found is False:
                                        break
                                    cont = found
                                    continue
                            clauses = predicate.select(goal)
                            n = len(clauses)
                            if n == 1:
                                cont = clauses[0](goal, loc, cont, trail, chps)
                                if cont is False:
                                    break
                                continue
                            if n == 0:
                                break
                            cont = self.try_clauses(clauses, goal, loc, cont, trail, chps)
                            if cont is False:
                                break
                            continue
                        if kind is DET:
                            if not predicate.function(goal, trail):
                                break
                            continue
                        if kind is CONTROL:
                            op = predicate.opcode
                            if op is OP_COLLECT:  # the end of a collection's inner loop
                                goal[1].append(copy_term(goal[2]))
                                break
                            cont = self.run_control(op, goal, loc, cont, trail, chps)
                            if cont is False:
                                break
                            continue
                        if kind is NONDET or kind is RELATION:  # relation.solve_goal
                            mark = len(trail)
                            answers = predicate.function(goal, trail)
                            if next(answers, False) is False:
                                undo(trail, mark)
                                break
                            chps.append((CP_ITER, mark, answers, cont))
                            continue
                        if kind is TABLED:
                            self.limits = (budget, deadline, steps, loc)
                            cont = self.call_tabled(predicate, goal, loc, cont, trail, chps)
                            steps += self.work
                            self.work = 0
                            if cont is False:
                                break
                            continue
                        raise self.unknown(predicate.name, predicate.arity, loc)
                    else:
                        arith.enter(outer)
                        charge = yield None  # the steps the caller's work on it cost
                        arith.enter(limit)
                        if charge:
                            steps += charge
                    # --- backward: resume the newest choice point --------------------------
                    cont = False
                    while cont is False:
                        if not chps:
                            return
                        steps += 1
                        if steps >= check_at:
                            now = time.monotonic()
                            interval = next_interval(interval, now - checked)
                            check_at, checked = steps + interval, now
                            self.check_budget(budget, steps, deadline, loc)
                        cp = chps[-1]
                        if cp[0] is not CP_ANSWERS:
                            cont = self.resume(chps, trail)
                            continue
                        # The most frequent: a table reader's next ground answer, when
                        # nothing but the last answer's bindings of the call's variables is
                        # on the trail above its mark: binding them again is undoing them.
                        table = cp[2]
                        i = cp[5]
                        variables = cp[3]
                        if (
                            len(trail) == cp[1] + len(variables)
                            and i < len(table.answers)
                            and not table.open_answers
                        ):
                            values = table.answers[i]
                            n = len(variables)
                            if n == 1:
                                variables[0].ref = values[0]
                            elif n == 2:
                                var, other = variables
                                var.ref, other.ref = values
                            else:
                                for var, value in zip(variables, values, strict=False):
                                    var.ref = value
                            cp[5] = i + 1  # type: ignore[index]
                            cont = cp[4]
                        else:
                            cont = self.next_answer(cp, chps, trail)  # type: ignore[arg-type]
                except BudgetExceeded:
                    raise
                except PrologError as error:
                    context = (
                        ("/", predicate.name, predicate.arity) if predicate is not None else Var()
                    )
                    ball = ("error", error.formal, ("context", context, String(error.message)))
                    uncaught = RuleError(error.kind, error.message, loc, error.formal)
                    cont = self.recover(ball, uncaught, trail, chps)
                except Thrown as thrown:
                    cont = self.recover(thrown.ball, uncaught_ball(thrown.ball, loc), trail, chps)
                except RuleError as error:
                    if error.formal is None:
                        raise
                    ball = ("error", error.formal, ("context", Var(), String(error.message)))
                    cont = self.recover(ball, error, trail, chps)
                except RecursionError:
                    raise RuleError(
                        "resource error", "a term is nested too deeply to handle", loc
                    ) from None
                except MemoryError:
                    del chps[:], trail[:]  # free what the query held before reporting it
                    cont = None
                    raise RuleError(
                        "resource error", "the query ran out of memory", loc, "resource_error"
                    ) from None
        finally:
            arith.enter(outer)
            self.spent += steps

    def recover(
        self, ball: Term, uncaught: RuleError, trail: list[Var], chps: list[tuple[Any, ...]]
    ) -> Any:
        """After an error: the recovery of the newest active catch/3 whose catcher unifies
        with the ball, with the choice points and bindings made since that catch/3 undone;
        ``uncaught`` if no catch/3 takes it. A catch/3 whose goal started a tabled
        evaluation still running does not: the tables' state would be lost with it."""
        ball = copy_term(ball)  # before bindings are undone: they are part of the ball
        i = len(chps)
        while i:
            i -= 1
            cp = chps[i]
            if cp[0] is CP_TABLE_PASS:
                break
            if cp[0] is not CP_CATCH or cp[5].ref is not None:
                continue
            undo(trail, cp[1])
            del chps[i:]
            mark = len(trail)
            if unify(cp[2], ball, trail):
                return self.call_opaque(cp[3], cp[6], cp[4], chps)
            undo(trail, mark)
        raise uncaught

    def check_budget(
        self, budget: Budget, steps: int, deadline: float | None, loc: Location | None
    ) -> None:
        if budget.steps is not None and steps > budget.steps:
            raise BudgetExceeded(
                "resource error",
                f"the query ran past its budget of {budget.steps} steps"
                f" ({budget.raise_with('steps')})",
                loc,
                "resource_error",
            )
        now = time.monotonic()
        if deadline is not None and now > deadline:
            raise BudgetExceeded(
                "resource error",
                f"the query ran past its time budget of {budget.given:g} s"
                f" ({budget.raise_with('seconds')})",
                loc,
                "resource_error",
            )
        if now - self.memory_checked > memory.EVERY:
            self.memory_checked = now
            if (used := memory.over_limit()) is not None:  # stop while it can be told
                raise BudgetExceeded(
                    "resource error", f"the query ran out of memory: {used}", loc, "resource_error"
                )

    def unknown(self, name: str, arity: int, loc: Location | None) -> RuleError:
        formal = ("existence_error", "procedure", ("/", name, arity))
        return RuleError("existence error", f"unknown predicate {name}/{arity}", loc, formal)

    # -- backtracking -----------------------------------------------------------------------
    def resume(self, chps: list[tuple[Any, ...]], trail: list[Var]) -> Any:
        """Resume the newest choice point: the next continuation, or False to fail further."""
        cp = chps[-1]
        kind = cp[0]
        undo(trail, cp[1])
        if kind is CP_CLAUSES:
            # Off the stack while a clause runs: its cut barrier is the height without it.
            chps.pop()
            _, mark, goal, loc, cont, clauses, i = cp
            n = len(clauses)
            while i < n:
                result = clauses[i](goal, loc, cont, trail, chps)
                i += 1
                if result is not False:
                    if i < n:
                        chps.append((CP_CLAUSES, mark, goal, loc, cont, clauses, i))
                    return result
                undo(trail, mark)
            return False
        if kind is CP_ITER:
            if next(cp[2], False) is False:
                undo(trail, cp[1])
                chps.pop()
                return False
            return cp[3]
        if kind is CP_RESUME:
            chps.pop()
            return cp[2]
        if kind is CP_COLLECT:
            chps.pop()
            _, _, results, finish, target, cont, loc = cp
            try:
                value = finish(results)
            except PrologError as error:  # at the aggregate's call, not the goal's last frame
                raise RuleError(error.kind, error.message, loc, error.formal) from None
            if value is None or not unify(target, value, trail):
                return False
            return cont
        if kind is CP_CATCH:
            chps.pop()
            return False
        if kind is CP_TABLE_PASS:
            chps.pop()
            return self.end_pass(cp, trail, chps)
        raise AssertionError(f"unknown choice point kind {kind}")

    # -- control constructs -----------------------------------------------------------------
    def run_control(
        self,
        op: int,
        goal: Any,
        loc: Location | None,
        cont: Any,
        trail: list[Var],
        chps: list[tuple[Any, ...]],
    ) -> Any:
        # The most frequent first: the end of tabling's inner loop (collections end in run).
        if op == OP_ADD_ANSWER:
            self.add_answer(goal[1], goal[2])
            return False
        if op == OP_CALL_HERE:
            return self.call_term(goal[1], loc, cont)
        if op == OP_AND:
            return self.call_term(goal[1], loc, self.call_later(goal[2], loc, cont))
        if op == OP_CUT_TO:
            del chps[goal[1] :]
            return cont
        if op == OP_OR:
            left = deref(goal[1])
            if type(left) is tuple and len(left) == 3 and left[0] == "->":
                return self.if_then_else(left[1], left[2], goal[2], loc, cont, trail, chps)
            chps.append((CP_RESUME, len(trail), self.call_later(goal[2], loc, cont)))
            return self.call_term(left, loc, cont)
        if op == OP_CALL:
            return self.call_opaque(goal[1], loc, cont, chps)
        if op == OP_IF_THEN:
            return self.if_then_else(goal[1], goal[2], "fail", loc, cont, trail, chps)
        if op == OP_NOT:
            height = len(chps)
            chps.append((CP_RESUME, len(trail), cont))
            fail_after = (self.control["$cut_fail/1"], ("$cut_fail", height), loc, None)
            return self.call_opaque(goal[1], loc, fail_after, chps)
        if op == OP_CUT_FAIL:
            del chps[goal[1] :]
            return False
        if op == OP_TRUE:
            return cont
        if op == OP_FAIL:
            return False
        if op == OP_FINDALL:
            return self.collect(goal[1], goal[2], list_of, goal[3], loc, cont, trail, chps)
        if op == OP_AGGREGATE:
            template, finish = aggregate_spec(goal[1])
            return self.collect(template, goal[2], finish, goal[3], loc, cont, trail, chps)
        if op == OP_FORALL:
            # forall(C, A) is \+ (C, \+ A)
            return self.call_term(("\\+", (",", goal[1], ("\\+", goal[2]))), loc, cont)
        if op == OP_ONCE:
            return self.if_then_else(goal[1], "true", "fail", loc, cont, trail, chps)
        if op == OP_IGNORE:
            return self.if_then_else(goal[1], "true", "true", loc, cont, trail, chps)
        if op == OP_CALL_N:
            return self.call_opaque(added_arguments(goal), loc, cont, chps)
        if op == OP_CATCH:
            exited = Var("$exited")
            chps.append((CP_CATCH, len(trail), goal[2], goal[3], cont, exited, loc))
            exit_frame = (self.control["$exit_catch/1"], ("$exit_catch", exited), loc, cont)
            return self.call_opaque(goal[1], loc, exit_frame, chps)
        if op == OP_EXIT_CATCH:
            top = chps[-1] if chps else (None,)
            if top[0] is CP_CATCH and top[5] is goal[1]:
                chps.pop()  # the goal left no choice point: the catch/3 is over
            else:  # until backtracking into the goal undoes this binding
                goal[1].ref = "exited"
                trail.append(goal[1])
            return cont
        if op == OP_THROW:
            ball = deref(goal[1])
            if type(ball) is Var:
                raise PrologError(
                    "instantiation error", "throw/1: the ball must be bound", "instantiation_error"
                )
            raise Thrown(copy_term(ball))
        if op == OP_BAGOF:
            return self.bagof(goal, loc, cont, trail, chps)
        if op == OP_CARET:  # V^G outside bagof/setof: G
            return self.call_opaque(goal[2], loc, cont, chps)
        raise AssertionError(f"unknown control opcode {op}")

    def if_then_else(
        self,
        condition: Term,
        then: Term,
        otherwise: Term,
        loc: Location | None,
        cont: Any,
        trail: list[Var],
        chps: list[tuple[Any, ...]],
    ) -> Any:
        height = len(chps)
        chps.append((CP_RESUME, len(trail), self.call_later(otherwise, loc, cont)))
        then_cont = self.call_later(then, loc, cont)
        commit = (self.control["$cut_to/1"], ("$cut_to", height), loc, then_cont)
        return self.call_opaque(condition, loc, commit, chps)

    def collect(
        self,
        template: Term,
        goal: Term,
        finish: Callable[[list[Term]], Term | None],
        target: Term,
        loc: Location | None,
        cont: Any,
        trail: list[Var],
        chps: list[tuple[Any, ...]],
    ) -> Any:
        """Run ``goal`` to exhaustion, copying ``template`` at each solution; then unify
        ``finish(copies)`` with ``target`` and go on with ``cont``."""
        results: list[Term] = []
        chps.append((CP_COLLECT, len(trail), results, finish, target, cont, loc))
        gather = (self.control["$collect/2"], ("$collect", results, template), loc, None)
        return self.call_opaque(goal, loc, gather, chps)

    def bagof(
        self, goal: Any, loc: Location | None, cont: Any, trail: list[Var], chps: list[Any]
    ) -> Any:
        """bagof/3 and setof/3: the solutions are collected as ``Witness-Template`` pairs,
        the witness being the goal's free variables (neither in the template nor bound by
        ``^``); each group of solutions with the same witness is then one answer (see
        :func:`vrdemo.logic.aggregate.bags`), enumerated by member/2."""
        _, template, inner, result = goal
        witness, inner = free_variables(template, inner)
        groups = Var("Groups")
        member = self.db.get("member", 2)
        pick = (member, ("member", ("-", witness, result), groups), loc, cont)
        finish = bags(goal[0] == "setof")
        pair = ("-", witness, template)
        return self.collect(pair, inner, finish, groups, loc, pick, trail, chps)

    def call_later(self, term: Term, loc: Location | None, cont: Any) -> Any:
        """A frame that calls ``term`` when it is reached (not before: it may be unbound
        now), in place: transparent to cut (a branch of ``;``, the rest of a ``,``)."""
        return (self.call_here, ("$call", term), loc, cont)

    def call_opaque(self, term: Term, loc: Location | None, cont: Any, chps: list[Any]) -> Any:
        """The frame that calls a goal as call/1 does: a cut in it cuts to here."""
        return self.call_term(with_cut_barrier(term, len(chps)), loc, cont)

    def call_term(self, term: Term, loc: Location | None, cont: Any) -> Any:
        """The frame that calls a goal given as a term (the meta-call). A goal written inside
        a control construct comes as ``(LOCATED, goal, location)``: it runs at its own place."""
        if type(term) is tuple and term[0] == LOCATED and type(term[-1]) is Location:
            term, loc = term[1], term[2]
        while type(term) is Var:
            if term.ref is None:
                raise RuleError(
                    "instantiation error",
                    "a goal to call must be bound",
                    loc,
                    "instantiation_error",
                )
            term = term.ref
        if type(term) is tuple:
            name, arity = term[0], len(term) - 1
        elif type(term) is str:
            name, arity = term, 0
        else:
            what = format_term(term)
            formal = ("type_error", "callable", term)
            raise RuleError("type error", f"a goal must be callable, found {what}", loc, formal)
        predicate = self.db.find(name, arity)
        if predicate is None or predicate.kind == UNDEFINED:
            raise self.unknown(name, arity, loc)
        return (predicate, term, loc, cont)

    # -- tabling ----------------------------------------------------------------------------
    # A call to a tabled predicate looks up the table of its variant (the call up to variable
    # renaming). A complete table answers from its list. A new table of a Datalog program is
    # filled set-at-a-time (seminaive.py). Any other new table is filled by a "pass":
    # the clauses run with a continuation that adds each solution to the table and fails,
    # until a marker choice point ends the pass. Recursive calls to a table being filled read
    # its answers as they arrive; when such a reader finished before the table stopped
    # growing, another pass is run, until a pass adds nothing that was not seen (a fixpoint).
    # Tables that depend on each other complete together, when their oldest one (the
    # leader) reaches its fixpoint; until then a member waits, filled but incomplete, and
    # is refilled at most once per pass of the leader (later calls in the same pass read
    # what it has, and the leader's next pass catches what they missed).
    def call_tabled(
        self,
        predicate: Any,
        goal: Any,
        loc: Location | None,
        cont: Any,
        trail: list[Var],
        chps: list[tuple[Any, ...]],
    ) -> Any:
        key, variables = variant_of(goal)
        table = self.tables.get(key)
        if table is not None and (
            table.complete or table.evaluating or table.filled == self.passes
        ):
            if not table.complete:  # a recursive call: everything above depends on its group
                leader = table.depth if table.evaluating else table.leader
                for above in self.table_stack[leader + 1 :]:
                    above.leader = min(above.leader, leader)
            return self.answers_from(table, variables, cont, trail, chps)
        if table is None:
            found = self.sets.answers(predicate, goal, self.check_work)
            if found is not None:  # a Datalog program: evaluated set-at-a-time
                table = self.tables[key] = Table.of(found[0])
                self.work = found[1]
                return self.answers_from(table, variables, cont, trail, chps)
            table = self.tables[key] = Table(len(self.table_stack))
        else:  # incomplete and idle: part of a group still being completed; refill it, once
            table.evaluating = True  # in this pass of the leader (its readers see the rest
            table.depth = table.leader = len(self.table_stack)  # in the next pass)
        table.filled = self.passes
        self.table_stack.append(table)
        return self.start_pass(predicate, table, goal, variables, loc, cont, trail, chps)

    def call_setwise(
        self, predicate: Any, goal: Any, cont: Any, trail: list[Var], chps: list[tuple[Any, ...]]
    ) -> Any:
        """A user predicate's call answered set-at-a-time (:mod:`vrdemo.logic.setwise`): its
        answers read back like a table's (the continuation, or False); :data:`DECLINED`
        when that evaluator does not take it, or meets an error (the clauses then run)."""
        try:
            found = predicate.setwise.answers(predicate, goal, self.check_work)
        except BudgetExceeded:
            raise
        except (PrologError, RuleError, RecursionError):  # the clauses decide (Program.ask_setwise)
            return DECLINED
        if found is None:
            return DECLINED
        answers, self.work = found
        if not answers:
            return False
        args = goal[1:] if type(goal) is tuple else ()
        variables = tuple(v for v in map(deref, args) if type(v) is Var)
        return self.answers_from(Table.of(answers), variables, cont, trail, chps)

    def check_work(self, work: int) -> None:
        """The budget check of a set-at-a-time evaluation that has read ``work`` tuples."""
        budget, deadline, steps, loc = self.limits
        self.check_budget(budget, steps + work, deadline, loc)

    def start_pass(
        self,
        predicate: Any,
        table: Table,
        goal: Any,
        variables: tuple[Var, ...],
        loc: Location | None,
        cont: Any,
        trail: list[Var],
        chps: list[tuple[Any, ...]],
    ) -> Any:
        chps.append(
            (
                CP_TABLE_PASS,
                len(trail),
                predicate,
                table,
                goal,
                variables,
                loc,
                cont,
                len(self.consumed),
                len(self.pending),
            )
        )
        add = (self.control["$add_answer/2"], ("$add_answer", table, variables), loc, None)
        return self.try_clauses(predicate.select(goal), goal, loc, add, trail, chps)

    def try_clauses(
        self,
        clauses: list[Any],
        goal: Any,
        loc: Location | None,
        cont: Any,
        trail: list[Var],
        chps: list[tuple[Any, ...]],
    ) -> Any:
        """The first clause whose head unifies; a choice point keeps the rest."""
        mark = len(trail)
        n = len(clauses)
        i = 0
        while i < n:
            result = clauses[i](goal, loc, cont, trail, chps)
            i += 1
            if result is not False:
                if i < n:
                    chps.append((CP_CLAUSES, mark, goal, loc, cont, clauses, i))
                return result
            undo(trail, mark)
        return False

    def end_pass(self, cp: tuple[Any, ...], trail: list[Var], chps: list[tuple[Any, ...]]) -> Any:
        _, _, predicate, table, goal, variables, loc, cont, consumed_from, pending_from = cp
        if table.leader == table.depth:
            readers = self.consumed[consumed_from:]
            del self.consumed[consumed_from:]
            if any(len(t.answers) > seen for t, seen in readers):
                self.passes += 1
                table.filled = self.passes
                return self.start_pass(predicate, table, goal, variables, loc, cont, trail, chps)
            for member in self.pending[pending_from:]:
                member.complete = True
            del self.pending[pending_from:]
            table.complete = True
            table.evaluating = False
            self.table_stack.pop()
        else:
            table.evaluating = False
            self.table_stack.pop()
            self.pending.append(table)
            if self.table_stack:
                parent = self.table_stack[-1]
                parent.leader = min(parent.leader, table.leader)
        return self.answers_from(table, variables, cont, trail, chps)

    # An answer is the tuple of values of the call's variables (its answer substitution).
    # Ground answers are stored as they are and are their own key; others are stored as a
    # copy, renamed apart again each time they are read.
    def add_answer(self, table: Table, variables: tuple[Var, ...]) -> None:
        items = []
        plain = True  # only integers, atoms and ground compounds of them: the key is the tuple
        for value in variables:
            while type(value) is Var:
                ref = value.ref
                if ref is None:
                    plain = False
                    break
                value = ref
            kind = type(value)
            if kind is tuple:
                value = resolve(value)
                plain = plain and is_plain(value)
            elif kind is not int and kind is not str and kind is not IRI:
                plain = False
            items.append(value)
        values = tuple(items)
        # Keyed as one compound: variant_key takes a tuple's first item for a functor name and
        # would leave the first value untagged (1.0 and 1, "s" and s would be one answer).
        key = values if plain else variant_key(("answer", *values))
        if key not in table.keys:
            table.keys.add(key)
            table.answers.append(values)
            if key is not values:
                table.open_answers += 1

    def answers_from(
        self,
        table: Table,
        variables: tuple[Var, ...],
        cont: Any,
        trail: list[Var],
        chps: list[tuple[Any, ...]],
    ) -> Any:
        # A list, not a tuple: the reader's position is its last item, moved in place.
        cp = [CP_ANSWERS, len(trail), table, variables, cont, 0]
        chps.append(cp)  # type: ignore[arg-type]
        return self.next_answer(cp, chps, trail)

    def next_answer(self, cp: list[Any], chps: list[tuple[Any, ...]], trail: list[Var]) -> Any:
        """Undo the reader's last answer and bind the call's variables to its next one (the
        engine loop rebinds ground answers itself when it can)."""
        undo(trail, cp[1])
        table = cp[2]
        answers = table.answers
        i = cp[5]
        if i < len(answers):
            values = answers[i]
            if table.open_answers:
                values = copy_term(values)
            variables = cp[3]
            for var, value in zip(variables, values, strict=True):
                var.ref = value  # the call's variables are distinct and unbound here
            trail.extend(variables)
            cp[5] = i + 1
            return cp[4]
        chps.pop()
        if not table.complete:
            self.consumed.append((table, len(answers)))
        return False

    def abandon_incomplete_tables(self) -> None:
        """After an error or an abandoned query, forget tables that were never completed."""
        if self.table_stack or any(not t.complete for t in self.tables.values()):
            self.tables = {k: t for k, t in self.tables.items() if t.complete}
            self.table_stack.clear()
            self.consumed.clear()
            self.pending.clear()

    def clear_tables(self) -> None:
        self.tables.clear()
        self.sets.clear()
        self.table_stack.clear()
        self.consumed.clear()
        self.pending.clear()


# -- terms helpers used by the engine -------------------------------------------------------
class Thrown(Exception):
    """A ball thrown by throw/1, on its way to a catch/3 (or to the user, uncaught)."""

    def __init__(self, ball: Term) -> None:
        super().__init__()
        self.ball = ball


def uncaught_ball(ball: Term, loc: Location | None) -> RuleError:
    """The error a thrown ball is when no catch/3 takes it: ``error(Formal, Context)`` is
    reported as its class of error, anything else as an unhandled exception."""
    ball = deref(ball)
    if type(ball) is tuple and ball[0] == "error" and len(ball) == 3:
        formal = deref(ball[1])
        context = deref(ball[2])
        message = format_term(formal)
        if type(context) is tuple and len(context) == 3 and type(deref(context[2])) is String:
            message = str.__str__(deref(context[2]))
        return RuleError(kind_of(formal), message, loc, formal, ball)
    return RuleError("unhandled exception", format_term(ball), loc, None, ball)


def added_arguments(goal: Any) -> Term:
    """The goal of ``call(G, A1, …, An)``: G with the arguments added."""
    inner = deref(goal[1])
    if type(inner) is tuple and inner[0] != LOCATED:
        return (*inner, *goal[2:])
    if type(inner) is str:
        return (inner, *goal[2:])
    if type(inner) is Var:
        raise PrologError(
            "instantiation error", "call/N: the goal must be bound", "instantiation_error"
        )
    what = format_term(inner)
    raise PrologError(
        "type error",
        f"call/N: expected a callable, found {what}",
        ("type_error", "callable", inner),
    )


def free_variables(template: Term, goal: Term) -> tuple[Term, Term]:
    """The witness of bagof/setof (``v(V1, …)`` of the goal's variables that are neither in
    the template nor bound by ``V^``, in order of appearance) and the goal without ``^``."""
    bound: set[Var] = set(variables_in(template))
    inner = deref(goal)
    where = None
    while True:
        if type(inner) is tuple and inner[0] == LOCATED and len(inner) == 3:
            where = inner[2]
            inner = deref(inner[1])
        elif type(inner) is tuple and inner[0] == "^" and len(inner) == 3:
            bound.update(variables_in(inner[1]))
            inner = deref(inner[2])
        else:
            break
    free = [v for v in variables_in(inner) if v not in bound]
    witness = ("v", *free) if free else "v"
    return witness, inner if where is None else (LOCATED, inner, where)


def list_of(items: list[Term]) -> Term:
    result: Term = NIL
    for item in reversed(items):
        result = (CONS, item, result)
    return result


CONTROL_PREDICATES = [
    ("true", 0),
    ("fail", 0),
    ("false", 0),
    (",", 2),
    (";", 2),
    ("->", 2),
    ("\\+", 1),
    ("not", 1),
    ("call", 1),
    ("findall", 3),
    ("aggregate_all", 3),
    ("forall", 2),
    ("$cut_to", 1),
    ("$cut_fail", 1),
    ("$collect", 2),
    ("$add_answer", 2),
    ("$call", 1),
    *[("call", n) for n in range(2, 9)],
    ("!", 0),
    ("once", 1),
    ("ignore", 1),
    ("catch", 3),
    ("$exit_catch", 1),
    ("throw", 1),
    ("bagof", 3),
    ("setof", 3),
    ("^", 2),
]
CONTROL_OPCODES = {
    "true/0": OP_TRUE,
    "fail/0": OP_FAIL,
    "false/0": OP_FAIL,
    ",/2": OP_AND,
    ";/2": OP_OR,
    "->/2": OP_IF_THEN,
    "\\+/1": OP_NOT,
    "not/1": OP_NOT,
    "call/1": OP_CALL,
    "findall/3": OP_FINDALL,
    "aggregate_all/3": OP_AGGREGATE,
    "forall/2": OP_FORALL,
    "$cut_to/1": OP_CUT_TO,
    "$cut_fail/1": OP_CUT_FAIL,
    "$collect/2": OP_COLLECT,
    "$add_answer/2": OP_ADD_ANSWER,
    "$call/1": OP_CALL_HERE,
    **{f"call/{n}": OP_CALL_N for n in range(2, 9)},
    "!/0": OP_TRUE,  # a cut is compiled into its clause ($cut_to); call(!) is true
    "once/1": OP_ONCE,
    "ignore/1": OP_IGNORE,
    "catch/3": OP_CATCH,
    "$exit_catch/1": OP_EXIT_CATCH,
    "throw/1": OP_THROW,
    "bagof/3": OP_BAGOF,
    "setof/3": OP_BAGOF,
    "^/2": OP_CARET,
}


def install_control(database: Database) -> None:
    """Mark the control constructs in a fresh database."""
    for name, arity in CONTROL_PREDICATES:
        predicate = database.get(name, arity)
        predicate.kind = CONTROL
        predicate.opcode = CONTROL_OPCODES[f"{name}/{arity}"]


__all__ = ["TABLED", "USER", "Budget", "Engine", "install_control"]
