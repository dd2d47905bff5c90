"""The generated functions of set-at-a-time plans (:mod:`vrdemo.logic.setwise`).

A plan for a call pattern becomes ``run(K, M, check)``: ``K`` the distinct keys asked (the
values of the bound arguments), ``M`` the memo of the query being run (a callee's answers per
key, shared by every call site), ``check`` the budget. It returns, for each key, the list of
its answers (the values of the free arguments), in Prolog's order. For ``p(X, Z) :- q(X, Y),
\\+ r(Y), s(Y, Z).`` called with X bound, in spirit::

    def run(K, M, check):
        OUT = [[] for _ in K]
        # p(X, Z) :- q(X, Y), \\+ r(Y), s(Y, Z).
        R1 = []
        for i, (x,) in enumerate(K):
            for (y,) in P0(x):                 # q/2 (facts): a prepared look-up
                R1.append((i, y))
        memo = M.setdefault(7, {})            # \\+ r(Y): every Y of the batch at once
        ...
        for i, y in R1:
            if memo[y]: continue
            for (z,) in P1(y):
                OUT[i].append((z,))
        return OUT

Rows are kept in lists only where a goal needs the whole batch (a call, a negation, an
aggregate, a computed predicate: a *stage* ends there) and after every :data:`MAX_LOOPS`
nested look-ups; in between, goals are nested loops over look-ups, one row at a time.
"""

from __future__ import annotations

import linecache
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from vrdemo.logic.arith import evaluate
from vrdemo.logic.builtins import DETERMINISTIC
from vrdemo.logic.codegen import SourceWriter
from vrdemo.logic.errors import PrologError, RuleError
from vrdemo.logic.relation import NOTHING, DenseIndex, exact_key
from vrdemo.logic.temporal import RELATIONS as ALLEN_RELATIONS
from vrdemo.logic.temporal import DenseIntervals, interval_of
from vrdemo.logic.terms import IRI, NAME_TYPES, String, Term, Var
from vrdemo.logic.variants import KEY_DEPTH, deeper_than

if TYPE_CHECKING:
    from vrdemo.logic.setwise import ClausePlan, Planner, PredicatePlan, Step

MAX_LOOPS = 14
"""The most nested loops in one stage (CPython compiles at most 20 nested blocks): a longer
pipeline is cut into stages whose rows are kept in a list."""

BREAKS = {"batch", "call", "not", "aggregate"}

MISS = object()  # not in a memo yet
ONE = ((),)  # a loop of one turn
NO_SPAN = (math.nan, math.nan)  # the start and end of a value without an interval
PLAIN_KEYS = frozenset({str, int, IRI})  # a value exact_key leaves as it is


def loops_of(step: Step) -> int:
    """The nested loops a step writes (a disjunction in place: its deepest branch, the loop
    of one turn around it, and the loop over its rows)."""
    if step.kind in ("lookup", "gen"):
        return 1
    if step.kind == "union":
        branches = step.data[0].clauses
        return 2 + max(sum(loops_of(s) for s in clause.steps) for clause in branches)
    return 0


def compile_plan(plan: PredicatePlan, planner: Planner) -> None:
    """Generate, compile and register ``plan.run`` (an if-then-else has its own)."""
    if plan.choice is not None:
        return
    writer = PlanWriter(plan, planner)
    source = writer.write()
    filename = f"<setwise {plan.label} #{plan.id}>"
    namespace: dict[str, Any] = {
        "NOTHING": NOTHING,
        "MISS": MISS,
        "ONE": ONE,
        "NO_SPAN": NO_SPAN,
        "PK": PLAIN_KEYS,
        "NT": NAME_TYPES,
        "EK": memo_key,
        "evaluate": evaluate,
        "PrologError": PrologError,
        "RuleError": RuleError,
        "Var": Var,
        "IRI": IRI,
        "String": String,
        **writer.consts,
    }
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    exec(compile(source, filename, "exec"), namespace)
    plan.run = namespace["run"]
    plan.source = source


class PlanWriter(SourceWriter):
    def __init__(self, plan: PredicatePlan, planner: Planner) -> None:
        super().__init__()
        self.plan = plan
        self.planner = planner
        self.names: dict[Var, str] = {}
        self.indent = 1
        self.loops = 0
        self.rows = ""  # the list the current stage's rows go to next, once it ends
        self.uses_interval = False
        # Only which answers each key has counts, not how many (a negation, a condition,
        # a set): a loop whose values nothing after it reads becomes a test, and once a row
        # is out, the loops that bind nothing it holds are left (a semi-join).
        self.distinct = plan.first_only or plan.distinct
        # the stage's open loops: their indent, what they bind, whether a goal inside them
        # may raise (then none of their turns may be skipped)
        self.open: list[OpenLoop] = []
        self.later: set[Var] = set()  # the variables read after the step being written
        self.rest: list[Step] = []  # the clause's steps from the one being written on
        # what is fetched once per binding of a variable in the open loops: an event's
        # interval (by the variable: its start and end expressions), a key's position in
        # dense tables (by its name and the positions')
        self.fetched: dict[Any, Any] = {}
        # the head's outputs while the last step is written: its loop's answers may be the
        # clause's answers as they are (extended to OUT[i]: then ``extended``)
        self.passed: list[Term] | None = None
        self.extended = False
        self.prelude: list[str] = []  # lines at the start of run
        self.table: Any = None  # the interval resolver's table, if it has one (when needed)
        self.batches: dict[int, tuple[str, list[Term]]] = {}  # a break's memo and its inputs
        # In a count (plan.counted), the last calls whose callees count their answers
        self.counting: dict[int, PredicatePlan] = {}

    def write(self) -> str:
        self.emit(0, "def run(K, M, check):")
        # a count's keys each have a number of answers, not a list of them
        self.emit(1, "OUT = [0] * len(K)" if self.plan.counted else "OUT = [[] for _ in K]")
        for clause in self.plan.clauses:
            self.clause(clause)
        self.emit(1, "return OUT")
        if self.uses_interval:  # the program's resolver of events' intervals, once a run,
            # and the intervals resolved in this query (a dict probe, not two calls, a test)
            self.lines.insert(1, f"    IV = {self.const(self.planner.interval)}()")
            self.lines.insert(2, "    IVM = M.setdefault('intervals', {})")
            self.lines.insert(3, f"    IVL = {self.const(listed_or_resolved)}(IV)")
            if isinstance(self.table, DenseIntervals):  # starts and ends by position
                self.lines.insert(4, f"    IVS = {self.const(self.table.starts)}")
                self.lines.insert(5, f"    IVE = {self.const(self.table.ends)}")
            elif self.table is not None:
                self.lines.insert(4, f"    IVT = {self.const(self.table)}")
        self.lines[1:1] = self.prelude
        return "\n".join(self.lines)

    # -- a clause ----------------------------------------------------------------------------
    def clause(self, clause: ClausePlan) -> None:
        from vrdemo.logic.setwise import variables

        self.names = {}
        self.emit(1, f"# {clause.text}")
        pattern = self.plan.pattern
        bound_args = [a for a, given in zip(clause.head, pattern, strict=True) if given]
        key_names = [self.fresh("k") for _ in bound_args]
        self.start_stage(f"i, ({''.join(f'{n}, ' for n in key_names)})", "enumerate(K)")
        for arg, name in zip(bound_args, key_names, strict=True):
            self.assign(arg, name)
        steps = clause.steps
        outputs = [a for a, given in zip(clause.head, pattern, strict=True) if not given]
        if self.plan.counted:  # the answers are counted, their values never made
            outputs = []
            callee = counted_call(self.plan, clause)
            if callee is not None:
                self.counting[id(steps[-1])] = self.planner.counting(callee)
        after = read_after(steps, outputs)
        self.passed, self.extended = None, False
        for n, step in enumerate(steps):
            self.rest = steps[n:]
            if step.kind in BREAKS or self.loops + loops_of(step) > MAX_LOOPS:
                self.end_stage([v for v in after[n] if v in self.names], step)
            self.later = after[n + 1]
            if n == len(steps) - 1 and not self.distinct:
                self.passed = outputs  # the last loop's answers may be the clause's
            self.step(step)
        self.passed = None
        if self.extended:
            return  # they were: OUT[i].extend(…) of them
        values = "".join(f"{self.expr(a)}, " for a in outputs)
        self.emit(self.indent, "OUT[i] += 1" if self.plan.counted else f"OUT[i].append(({values}))")
        if self.plan.first_only:  # a key's first answer ends it
            self.leave(set(), final=True)
        elif self.distinct:  # a set: each value once is enough
            self.leave(set(variables(outputs)))

    def start_stage(self, target: str, source: str) -> None:
        """A stage's outer loop; its rows, if it ends at a break, go to ``self.rows``."""
        self.rows = self.fresh("R")
        self.emit(1, f"{self.rows} = []")
        self.emit(1, f"for {target} in {source}:")
        self.indent, self.loops = 2, 0
        self.open, self.fetched = [], {}
        if self.plan.first_only:  # a key with its first answer needs no more rows
            self.emit(2, "if OUT[i]: continue")

    def end_stage(self, live: list[Var], step: Step) -> None:
        """End the stage: each row's live variables go to the stage's list; the next stage
        loops over it (after the break's batch, when ``step`` is a break)."""
        rows = self.rows
        # the positions found for the live values go with them (none probed again)
        found = [
            (v, fetched[1:], name)
            for v in live
            if keyed(v, self.rest)
            for fetched, name in self.fetched.items()
            if type(fetched) is tuple and fetched[0] == self.expr(v)
        ]
        values = "".join(f"{self.expr(v)}, " for v in live)
        values += "".join(f"{name}, " for _, _, name in found)
        self.emit(self.indent, f"{rows}.append((i, {values}))")
        if self.distinct:
            self.leave(set(live))
        self.emit(1, f"M['work'] += len({rows}); check(M['work'])")
        self.names = {v: self.fresh("v") for v in live}
        positions = [self.fresh("q") for _ in found]
        target = "i, " + "".join(f"{self.names[v]}, " for v in live)
        target += "".join(f"{name}, " for name in positions)
        if step.kind in BREAKS:
            self.batch(step, rows, target)
        self.start_stage(target, rows)
        for (v, of, _), name in zip(found, positions, strict=True):
            self.fetched[(self.names[v], *of)] = name

    # -- goals -------------------------------------------------------------------------------
    def step(self, step: Step) -> None:
        before = set(self.names)
        if step.raises:
            for loop in self.open:
                loop.raises = True
        getattr(self, f"step_{step.kind}")(step)
        if self.open:  # what the step bound varies with the innermost loop open
            self.open[-1].binds.update(v for v in self.names if v not in before)

    def leave(self, live: set[Var], final: bool = False) -> None:
        """After a row is out: leave the loops inside the innermost one that binds a
        variable of ``live`` (their other turns would repeat the row), but none with a goal
        inside that may raise (the top-down engine may meet the error on a turn skipped),
        unless ``final`` (a key's first answer: the engine stops there too). Each is left by
        ``break``, and ``for … else: continue`` after it passes an exhausted loop on to its
        outer loop's next turn, so that the rows that are not out cost no test."""
        start = 1 + max((n for n, loop in enumerate(self.open) if loop.binds & live), default=-1)
        if not final:
            start = max([start] + [n + 1 for n, loop in enumerate(self.open) if loop.raises])
        left = self.open[start:]
        if not left:
            return
        self.emit(self.indent, "break")
        for loop in reversed(left[1:]):
            self.emit(loop.indent, "else:")
            self.emit(loop.indent + 1, "continue")
            self.emit(loop.indent, "break")

    def step_fail(self, step: Step) -> None:
        self.emit(self.indent, "continue")

    def lookup_key(self, step: Step) -> tuple[list[str], str]:
        """The expressions of a look-up's bound values that are not fixed, and of its key
        as a prober takes it."""
        _, args, _, chosen, fixed = step.data[:5]
        keys = [self.expr(a) for i, a in enumerate(args) if chosen[i] and i not in fixed]
        return keys, "None" if not keys else keys[0] if len(keys) == 1 else f"({', '.join(keys)})"

    def probe(self, step: Step) -> str:
        """The expression of a look-up's answers for the row."""
        relation, _, _, chosen, fixed = step.data
        prober = self.const(relation.prober(chosen, fixed))
        keys, key = self.lookup_key(step)
        source = f"{prober}({key})"
        if not keys and relation.pure and not relation.may_raise:
            # the same answers for every row (spill_tolerance(Share)): once a run
            answers = self.fresh("C")
            self.prelude.append(f"    {answers} = {source}")
            return answers
        index = relation.index(chosen, fixed)
        if isinstance(index, DenseIndex) and len(keys) == 1:  # the key's entry at its position
            return f"{self.const(index.table)}[{self.position(index, key)}]"
        if index is not None and len(keys) == 1:  # a dict probe, no call, for the usual types
            mapping, types = self.const(index[0]), self.const(index[1])
            source = f"({mapping}.get({key}, NOTHING) if {key}.__class__ in {types} else {source})"
        return source

    def count(self, step: Step) -> str:
        """The expression of a look-up's number of answers for the row: the relation's count
        (a dict probe in its count index where it has one, for the usual types)."""
        relation, _, _, chosen, fixed = step.data[:5]
        keys, key = self.lookup_key(step)
        source = f"{self.const(relation.counter(chosen, fixed))}({key})"
        index = relation.count_index(chosen, fixed)
        if isinstance(index, DenseIndex) and len(keys) == 1:  # the key's count at its position
            return f"{self.const(index.table)}[{self.position(index, key)}]"
        if index is not None and len(keys) == 1:
            mapping, types = self.const(index[0]), self.const(index[1])
            source = f"({mapping}.get({key}, 0) if {key}.__class__ in {types} else {source})"
        return source

    def exists(self, step: Step) -> str:
        """The expression of whether a look-up has answers for the row: its count where the
        relation has a count index (no answers made), else its answers."""
        relation, _, _, chosen, fixed = step.data[:5]
        if relation.count_index(chosen, fixed) is not None:
            return self.count(step)
        return self.probe(step)

    def position(self, index: DenseIndex | DenseIntervals, key: str) -> str:
        """The key's position in a dense index's tables (-1 for none): found once per binding
        of the key's variable in the open loops, for every table of those positions."""
        fetched = (key, id(index.positions), index.types)
        name = self.fetched.get(fetched)
        if name is None:
            positions, types = self.const(index.positions), self.const(index.types)
            found = f"{positions}.get({key}, -1) if {key}.__class__ in {types} else -1"
            if not key.isidentifier():  # a constant: no variable to keep it for
                return f"({found})"
            name = self.fetched[fetched] = self.fresh("q")
            self.emit(self.indent, f"{name} = {found}")
        return name

    def step_absent(self, step: Step) -> None:
        source = self.exists(step)
        self.comment(step)
        self.guarded(self.indent, [f"if {source}: continue"], step)

    def step_count(self, step: Step) -> None:
        """``aggregate_all(count, G)`` of one look-up: the relation counts its answers."""
        value = self.fresh("n")
        self.comment(step)
        self.guarded(self.indent, [f"{value} = {self.count(step)}"], step)
        self.assign(step.args[0], value)

    def step_lookup(self, step: Step) -> None:
        relation, args, _, chosen, _ = step.data
        free = [a for i, a in enumerate(args) if not chosen[i]]
        if self.only_exists(free, relation.distinct):  # a test, not a loop
            source = self.exists(step)
            self.comment(step)
            self.emit(self.indent, f"if not {source}: continue")
            return
        if self.unread(free) and relation.count_index(chosen, step.data[4]) is not None:
            # only how many answers there are counts (each is a turn): counted, none made
            self.comment(step)
            self.loop("", [], count=self.count(step))
            return
        paired = self.paired(step, free)
        if paired is None:
            source = self.probe(step)
            self.comment(step)
            self.loop(source, free)
            return
        # each answer with its value's position: the joins after read that, no dict probe
        table, fetched = paired
        value, position = self.fresh("a"), self.fresh("q")
        self.comment(step)
        self.emit(self.indent, f"for ({value}, {position}) in {table}:")
        self.open.append(OpenLoop(self.indent))
        self.indent += 1
        self.loops += 1
        self.names[free[0]] = value
        self.fetched[(value, *fetched)] = position

    def paired(self, step: Step, free: list[Term]) -> tuple[str, tuple[Any, ...]] | None:
        """For a look-up of one key that binds one new variable which a later goal reads:
        the expression of its answers beside their values' positions
        (:meth:`Relation.paired`), and what those positions are of (the index's positions
        and types, as :meth:`position` keys them); None where the relation has no such
        table, or the loop's answers are the clause's as they are (the plain table's rows).
        A value that no later goal looks up by position is read all the same from the
        paired table: one table per predicate for every query, not a plain one beside."""
        relation, _, _, chosen, fixed = step.data
        if len(free) != 1 or type(free[0]) is not Var or free[0] in self.names:
            return None
        if free[0] not in self.later or (self.passed is not None and self.passes(free)):
            return None
        keys, key = self.lookup_key(step)
        if len(keys) != 1:
            return None
        index = relation.paired(chosen, fixed)
        if index is None:
            return None
        source = f"{self.const(index.table)}[{self.position(index, key)}]"
        return source, (id(index.positions), index.types)

    def only_exists(self, free: list[Term], distinct: bool) -> bool:
        """Whether a look-up's answers count only as being there or not: none of its free
        arguments is read after it (each a new variable, met once), and it answers once
        (every argument bound in a relation of distinct tuples) or the plan asks only which
        answers there are."""
        if not free:
            return distinct or self.distinct
        return self.distinct and self.unread(free)

    def passes(self, targets: list[Term]) -> bool:
        """Whether the last loop's answers are the clause's as they are: its targets the
        head's outputs, new variables in the same order (or, for a count, anything)."""
        outputs = self.passed or []
        if self.plan.counted:
            return self.unread(targets)
        return (
            len(targets) == len(outputs)
            and all(t is o for t, o in zip(targets, outputs, strict=True))
            and self.unread(targets, set(outputs))
        )

    def unread(self, targets: list[Term], read: set[Var] | None = None) -> bool:
        """Whether the values a loop gives its targets are never read: each target a new
        variable, met once, that no later goal reads."""
        new = {t for t in targets if type(t) is Var and t not in self.names}
        return len(new) == len(targets) and not new & (self.later - (read or set()))

    def step_union(self, step: Step) -> None:
        """A disjunction in place: each branch's rows (the values of the outputs) gathered in
        turn for this row, then a loop over them (Prolog's order: the first branch's answers,
        then the second's). A branch runs in a loop of one turn, so that its tests' ``continue``
        leaves the branch, not the row."""
        plan: PredicatePlan = step.data[0]
        outputs = [a for a, given in zip(step.args, plan.pattern, strict=True) if not given]
        rows = self.fresh("U")
        self.comment(step)
        self.emit(self.indent, f"{rows} = []")
        names, indent, loops = dict(self.names), self.indent, self.loops
        opened, fetched, later = list(self.open), dict(self.fetched), self.later
        passed, self.passed = self.passed, None  # a branch's rows go to its list
        for clause in plan.clauses:  # its head: the disjunction's own variables, bound here
            self.names, self.open, self.fetched = dict(names), list(opened), dict(fetched)
            self.emit(indent, "for _ in ONE:")
            self.indent, self.loops = indent + 1, loops + 1
            after = read_after(clause.steps, outputs)
            for n, branch_step in enumerate(clause.steps):
                self.later = after[n + 1]
                self.step(branch_step)
            values = "".join(f"{self.expr(a)}, " for a in outputs)
            self.emit(self.indent, f"{rows}.append(({values}))")
        self.names, self.indent, self.loops = names, indent, loops
        self.open, self.fetched, self.later, self.passed = opened, fetched, later, passed
        self.loop(rows, outputs)

    def step_gen(self, step: Step) -> None:
        from vrdemo.logic.setwise import row_solver, variables

        predicate, args, _ = step.data
        outputs = [i for i, a in enumerate(args) if any(v not in self.names for v in variables(a))]
        solver = self.const(row_solver(self.planner.solve, predicate, outputs, step.loc))
        values = [self.expr(a) if i not in outputs else "None" for i, a in enumerate(args)]
        self.comment(step)
        self.loop(f"{solver}({', '.join(values)})", [args[i] for i in outputs], step)

    def batch(self, step: Step, rows: str, target: str) -> None:
        """Between two stages: the break's answers for every distinct key of the rows."""
        from vrdemo.logic.setwise import TabledRelation

        memo = self.fresh("memo")
        if step.kind in ("call", "aggregate", "not"):
            plan: PredicatePlan = self.counting.get(id(step), step.data[0])
            inputs = self.break_inputs(step)
            memo_id: Any = plan.id if step.kind != "aggregate" else ("aggregate", plan.id)
            ask = [f"found = {self.const(plan)}.run(list(D.values()), M, check)"]
            if step.kind == "aggregate":
                finish = self.const(aggregate_finisher(step))
                ask.append(f"found = [{finish}(k, a) for k, a in zip(D.values(), found)]")
        else:
            relation, args, _, chosen, _ = step.data
            inputs = [a for i, a in enumerate(args) if chosen[i]]
            memo_id = ("relation", id(relation), chosen)
            ask = [f"found = {self.const(relation.lookup_batch)}({chosen!r}, list(D.values()))"]
            if isinstance(relation, TabledRelation):
                call = f"{self.const(relation.checked)}({chosen!r}, list(D.values()), M, check)"
                ask = [f"found = {call}"]
        tupled = f"({''.join(f'{self.expr(a)}, ' for a in inputs)})"
        self.emit(1, f"{memo} = M.setdefault({self.const(memo_id)}, {{}})")
        self.emit(1, "D = {}")
        self.emit(1, f"for {target} in {rows}:")
        self.emit(2, f"dk = {self.key(tupled, inputs)}")
        self.emit(2, f"if dk not in {memo} and dk not in D: D[dk] = {tupled}")
        self.emit(1, "if D:")
        self.guarded(2, ask, step)
        self.emit(2, f"for dk, a in zip(D, found): {memo}[dk] = a")
        self.batches[id(step)] = (memo, inputs)

    def key(self, tupled: str, inputs: list[Term]) -> str:
        """The memo key of a row's inputs (the tuple ``tupled``): :func:`exact_key`, but
        for one plain value the value itself, no call and no tuple (exact_key's keys are
        tuples: the two kinds never meet)."""
        if not inputs:
            return "()"
        if len(inputs) == 1 and type(inputs[0]) is Var:
            value = self.expr(inputs[0])
            return f"({value} if {value}.__class__ in PK else EK({tupled}))"
        return f"EK({tupled})"

    def memo_key(self, inputs: list[Term]) -> str:
        tupled = f"({''.join(f'{self.expr(a)}, ' for a in inputs)})"
        return self.key(tupled, inputs)

    def break_inputs(self, step: Step) -> list[Term]:
        if step.kind == "call":
            plan, args, _ = step.data[:3]
            return [a for a, given in zip(args, plan.pattern, strict=True) if given]
        return list(step.data[1])

    def step_call(self, step: Step) -> None:
        plan, args = step.data[0], step.data[1]
        memo, inputs = self.batches[id(step)]
        self.comment(step)
        free = [a for a, given in zip(args, plan.pattern, strict=True) if not given]
        answers = f"{memo}[{self.memo_key(inputs)}]"
        if id(step) in self.counting:  # the callee counted its answers
            self.emit(self.indent, f"OUT[i] += {answers}")
            self.passed, self.extended = None, True
            return
        if self.only_exists(free, False):
            self.emit(self.indent, f"if not {answers}: continue")
            return
        self.loop(answers, free)

    def step_batch(self, step: Step) -> None:
        relation, args, _, chosen, _ = step.data
        memo, inputs = self.batches[id(step)]
        self.comment(step)
        answers = f"{memo}[{self.memo_key(inputs)}]"
        free = [a for i, a in enumerate(args) if not chosen[i]]
        if self.only_exists(free, relation.distinct):
            self.emit(self.indent, f"if not {answers}: continue")
            return
        self.loop(answers, free)

    def step_not(self, step: Step) -> None:
        memo, inputs = self.batches[id(step)]
        self.comment(step)
        self.emit(self.indent, f"if {memo}[{self.memo_key(inputs)}]: continue")

    def step_aggregate(self, step: Step) -> None:
        memo, inputs = self.batches[id(step)]
        result = step.data[5]
        self.comment(step)
        value = self.fresh("g")
        self.emit(self.indent, f"{value} = {memo}[{self.memo_key(inputs)}]")
        self.emit(self.indent, f"if {value} is None: continue")
        self.assign(result, value)

    def step_test(self, step: Step) -> None:
        from vrdemo.logic.setwise import ALLEN_TESTS, same

        self.comment(step)
        name = step.goal[0]
        if name in ("==", "\\==") and not any(type(a) is tuple for a in step.args):
            # Python's == first (no call): two ground terms that unify are equal there too
            left, right = (self.expr(a) for a in step.args)
            equal = f"({left} == {right} and {self.const(same)}({left}, {right}))"
            self.emit(self.indent, f"if {'not ' if name == '==' else ''}{equal}: continue")
            return
        allen = ALLEN_TESTS.get(name)
        if allen is not None and all(type(a) is not tuple for a in step.args):
            self.allen(allen, step)
            return
        operator = ARITHMETIC.get(name)
        if operator is not None and step.data is DETERMINISTIC.get((name, 2)):
            # both sides evaluated (a number as it is), then Python's comparison: the
            # built-in's, without the goal's term
            left, right = (self.number(a) for a in step.args)
            self.guarded(self.indent, [f"if not ({left} {operator} {right}): continue"], step)
            return
        typed = TYPE_EXPRESSIONS.get(name)
        if typed is not None and step.data is DETERMINISTIC.get((name, 1)):
            # a type test of a bound value (ground: never a variable) in place, no call
            value = self.expr(step.args[0])
            value = value if value.isidentifier() else f"({value})"  # 1.__class__: (1)
            self.emit(self.indent, f"if not ({typed.format(value)}): continue")
            return
        function = self.const(step.data)
        code = [f"if not {function}({self.expr(step.goal)}, []): continue"]
        self.guarded(self.indent, code, step)

    def number(self, term: Term) -> str:
        """An expression of ``evaluate(term)``: a variable holding a number is that number."""
        value = self.expr(term)
        if type(term) is Var:
            kind = f"{value}.__class__"
            return f"({value} if {kind} is int or {kind} is float else evaluate({value}))"
        if type(term) is int or type(term) is float:
            return value
        return f"evaluate({value})"

    def allen(self, test: Any, step: Step) -> None:
        """An Allen relation between two events: their intervals (the program's resolver),
        then the relation's inequalities."""
        if not self.uses_interval:
            self.table = self.planner.intervals()
        self.uses_interval = True
        ends: list[str] = []
        for event in step.args:
            known = self.fetched.get(event) if type(event) is Var else None
            if known is not None:
                ends += known
                continue
            # fetched once per binding of the event, in the open loops: an event's interval
            # from the resolver; a [Start, End] list read as it is (or its error raised),
            # never a key (a long list could not be hashed)
            value, where = self.expr(event), repr(f"{step.goal[0]}/2")
            listed = f"IVL({value}, {where})"
            if isinstance(self.table, DenseIntervals):  # at the position the joins found
                at = self.position(self.table, value)
                start, end = self.fresh("t"), self.fresh("t")
                names = f"{value}.__class__ in NT"
                self.emit(self.indent, f"if {names}: {start} = IVS[{at}]; {end} = IVE[{at}]")
                self.emit(self.indent, f"else: {start}, {end} = {listed} or NO_SPAN")
                self.emit(self.indent, f"if {start} != {start}: continue")  # NaN: none
                pair = [start, end]
            else:
                name = self.fresh("iv")
                if self.table is not None:  # the resolver's table: one probe
                    names = f"{value}.__class__ in NT"
                    self.emit(self.indent, f"{name} = IVT.get({value}) if {names} else {listed}")
                else:
                    self.emit(self.indent, f"if {value}.__class__ is tuple: {name} = {listed}")
                    self.emit(self.indent, f"else: {name} = IVM.get({value}, MISS)")
                    fetch = f"{name} = IVM[{value}] = IV({value})"
                    self.emit(self.indent, f"if {name} is MISS: {fetch}")
                self.emit(self.indent, f"if {name} is None: continue")
                pair = [f"{name}[0]", f"{name}[1]"]
            if type(event) is Var:
                self.fetched[event] = pair
            ends += pair
        inline = ALLEN_EXPRESSIONS.get(step.goal[0])
        check = inline.format(*ends) if inline else f"{self.const(test)}({', '.join(ends)})"
        self.emit(self.indent, f"if not ({check}): continue")

    def step_is(self, step: Step) -> None:
        left, right = step.args
        value = self.fresh("n")
        self.comment(step)
        self.guarded(self.indent, [f"{value} = evaluate({self.expr(right)})"], step)
        self.assign(left, value)

    def step_unify(self, step: Step) -> None:
        from vrdemo.logic.setwise import variables

        left, right = step.args
        self.comment(step)
        known_left = all(v in self.names for v in variables(left))
        known_right = all(v in self.names for v in variables(right))
        if known_right:
            self.assign(left, self.expr(right))
        elif known_left:
            self.assign(right, self.expr(left))
        else:
            self.general_match(("=", left, right), None)

    def step_det(self, step: Step) -> None:
        self.comment(step)
        self.general_match(step.goal, step.data, step)

    # -- pieces ------------------------------------------------------------------------------
    def comment(self, step: Step) -> None:
        from vrdemo.logic.setwise import goal_text

        where = f"{step.loc.file}:{step.loc.line}: " if step.loc is not None else ""
        self.emit(self.indent, f"# {where}{goal_text(step.goal)}")

    def guarded(self, indent: int, code: list[str], step: Step) -> None:
        """Code that may raise: a PrologError names the goal's place."""
        if step.loc is None or not step.raises:
            for line in code:
                self.emit(indent, line)
            return
        self.emit(indent, "try:")
        for line in code:
            self.emit(indent + 1, line)
        self.emit(indent, "except PrologError as error:")
        self.emit(indent + 1, f"raise RuleError(error.kind, error.message, {self.const(step.loc)})")

    def loop(
        self, source: str, targets: list[Term], step: Step | None = None, count: str = ""
    ) -> None:
        """``for`` over answers (tuples of the targets' values), binding new variables and
        checking the others; with ``count`` (an expression of their number), over as many
        turns as there are answers, none made."""
        if (
            self.passed is not None
            and step is None
            and (not count or self.plan.counted)
            and self.passes(targets)
        ):
            if self.plan.counted:
                self.emit(self.indent, f"OUT[i] += {count or f'len({source})'}")
            else:
                self.emit(self.indent, f"OUT[i].extend({source})")
            self.passed, self.extended = None, True
            return
        if count:  # most keys have one answer: a loop of one turn, no range made
            value = self.fresh("n")
            self.emit(self.indent, f"{value} = {count}")
            source = f"(ONE if {value} == 1 else range({value}))"
        parts = [self.fresh("a") for _ in targets]
        target = f"({''.join(f'{p}, ' for p in parts)})"
        if self.unread(targets):  # the answers only counted
            parts, targets, target = [], [], "_"
        if step is not None and step.raises and step.loc is not None:
            answers = self.fresh("A")
            self.guarded(self.indent, [f"{answers} = list({source})"], step)
            source = answers
        self.emit(self.indent, f"for {target} in {source}:")
        self.open.append(OpenLoop(self.indent))
        self.indent += 1
        self.loops += 1
        for term, part in zip(targets, parts, strict=True):
            self.assign(term, part)

    def assign(self, term: Term, value: str) -> None:
        """Bind ``term``'s new variables to the value named ``value``, or check it."""
        from vrdemo.logic.setwise import variables

        if type(term) is Var and term not in self.names:
            self.names[term] = value
            return
        new = [v for v in variables(term) if v not in self.names]
        if not new:
            same = self.const(_same())
            self.emit(self.indent, f"if not {same}({value}, {self.expr(term)}): continue")
            return
        # a compound with new variables in it ([C|Cs] in a head): taken apart in place
        # (the value is ground: its functor, then each argument in turn)
        whole = self.fresh("s")
        self.emit(self.indent, f"{whole} = {value}")
        shape = f"{whole}.__class__ is tuple and len({whole}) == {len(term)}"
        self.emit(self.indent, f"if not ({shape} and {whole}[0] == {term[0]!r}): continue")
        for k, arg in enumerate(term[1:], start=1):
            if type(arg) is Var and arg not in self.names:
                self.names[arg] = part = self.fresh("s")
                self.emit(self.indent, f"{part} = {whole}[{k}]")
            else:
                self.assign(arg, f"{whole}[{k}]")

    def general_match(
        self, goal: Term, function: Any, step: Step | None = None, value: str | None = None
    ) -> None:
        """Unification (or a deterministic built-in) with new variables in it: run on a
        term built with fresh variables, then read their values."""
        from vrdemo.logic.setwise import variables

        known = [v for v in variables(goal) if v in self.names]
        new = [v for v in variables(goal) if v not in self.names]
        caller = self.const(binder(goal, known, new, function))
        result = self.fresh("m")
        known_values = "".join(f"{self.names[v]}, " for v in known)
        code = [f"{result} = {caller}(({known_values}), {value or 'None'})"]
        if step is not None:
            self.guarded(self.indent, code, step)
        else:
            for line in code:
                self.emit(self.indent, line)
        self.emit(self.indent, f"if {result} is None: continue")
        for k, var in enumerate(new):
            self.names[var] = f"{result}[{k}]"

    def match(self, pattern: Term, name: str) -> None:
        self.assign(pattern, name)

    def expr(self, term: Term) -> str:
        """An expression building a ground term from the bound variables."""
        if type(term) is Var:
            return self.names[term]
        if type(term) is tuple:
            from vrdemo.logic.setwise import variables

            if variables(term):
                parts = [repr(term[0])] + [self.expr(a) for a in term[1:]]
                return "(" + "".join(f"{p}, " for p in parts) + ")"
        return self.const(term)


ARITHMETIC = {"<": "<", ">": ">", "=<": "<=", ">=": ">=", "=:=": "==", "=\\=": "!="}
"""The arithmetic comparisons, as Python writes them (vrdemo.logic.builtins.arith_test)."""

TYPE_EXPRESSIONS = {
    "atom": "({0}.__class__ is str and {0} != '[]' or {0}.__class__ is IRI)",
    "atomic": "{0}.__class__ is not tuple",
    "callable": "({0}.__class__ is tuple or {0}.__class__ is str and {0} != '[]'"
    " or {0}.__class__ is IRI)",
    "compound": "{0}.__class__ is tuple",
    "number": "({0}.__class__ is int or {0}.__class__ is float)",
    "integer": "{0}.__class__ is int",
    "float": "{0}.__class__ is float",
    "string": "{0}.__class__ is String",
    "nonvar": "True",
    "var": "False",
    "ground": "True",
}
"""The type tests (vrdemo.logic.builtins) written in place over a value ``{0}`` of the rows,
which is ground (the set-at-a-time evaluator binds no variable to a term with one in it)."""

ALLEN_EXPRESSIONS = {
    "before": "{1} < {2}",
    "after": "{3} < {0}",
    "meets": "{1} == {2}",
    "met_by": "{3} == {0}",
    "overlaps": "{0} < {2} < {1} < {3}",
    "overlapped_by": "{2} < {0} < {3} < {1}",
    "starts": "{0} == {2} and {1} < {3}",
    "started_by": "{0} == {2} and {3} < {1}",
    "during": "{2} < {0} and {1} < {3}",
    "contains": "{0} < {2} and {3} < {1}",
    "finishes": "{1} == {3} and {2} < {0}",
    "finished_by": "{1} == {3} and {0} < {2}",
    "equals": "{0} == {2} and {1} == {3}",
}
"""The Allen relations' tests (vrdemo.logic.temporal.RELATIONS) written in place, over the
two intervals' ends ``{0}``, ``{1}`` (the first event's start, end) and ``{2}``, ``{3}``: no
call per pair. Keyed by the short name and by the comp_…I name."""
ALLEN_EXPRESSIONS |= {
    long: ALLEN_EXPRESSIONS[short] for short, (long, _) in ALLEN_RELATIONS.items()
}


def listed_or_resolved(
    resolve: Callable[[Term], tuple[float, float] | None],
) -> Callable[[Term, str], tuple[float, float] | None]:
    """The interval of an Allen relation's argument as its built-in reads it: a
    ``[Start, End]`` list as it is (a type error for another list), an event by ``resolve``."""
    return lambda term, where: interval_of(term, resolve, where)


def memo_key(values: tuple[Term, ...]) -> Any:
    """:func:`exact_key` of a row's inputs that are not all plain values. A term nested
    deeper than :data:`~vrdemo.logic.variants.KEY_DEPTH` (a list of that many elements)
    raises RecursionError, and the top-down engine runs the query (a rule that walks a long
    list would pay a key per tail here: it is the engine's there)."""
    if any(value.__class__ is tuple and deeper_than(value, KEY_DEPTH) for value in values):
        raise RecursionError("a term nested too deeply for a memo key")
    return exact_key(values)


class OpenLoop:
    """A loop of the stage being written (see :meth:`PlanWriter.leave`)."""

    __slots__ = ("binds", "indent", "raises")

    def __init__(self, indent: int) -> None:
        self.indent = indent
        self.binds: set[Var] = set()
        self.raises = False


def keyed(var: Var, steps: list[Step]) -> bool:
    """Whether one of ``steps`` may look ``var`` up by its position: the one key of a
    look-up (its answers, count or test), or an event of an Allen relation (the store's
    intervals are by position). Only then is a value's position worth carrying on to the
    next stage."""
    from vrdemo.logic.setwise import ALLEN_TESTS

    for step in steps:
        if step.kind in ("lookup", "absent", "count"):
            _, args, _, chosen, fixed = step.data[:5]
            keys = [a for i, a in enumerate(args) if chosen[i] and i not in fixed]
            if len(keys) == 1 and keys[0] is var:
                return True
        allen = step.kind == "test" and step.goal[0] in ALLEN_TESTS
        if allen and any(a is var for a in step.args):
            return True
    return False


def counted_call(plan: PredicatePlan, clause: ClausePlan) -> PredicatePlan | None:
    """In a count, the callee of a clause's last goal when it is a call whose free arguments
    are distinct variables (nothing reads them): that callee may count its own answers
    (``aggregate_all(count, within(Ep, _), N)``, the recursion of ``within/2`` counted level
    by level), none kept. None for anything else."""
    last = clause.steps[-1] if clause.steps else None
    if not plan.counted or last is None or last.kind != "call":
        return None
    callee: PredicatePlan = last.data[0]
    if callee.choice is not None or callee.first_only or callee.distinct:
        return None
    free = [a for a, given in zip(last.data[1], callee.pattern, strict=True) if not given]
    fresh = {a for a in free if type(a) is Var}
    return callee if len(fresh) == len(free) else None


def read_after(steps: list[Step], outputs: list[Term]) -> list[set[Var]]:
    """For each step (and after the last), the variables the steps from it on or the
    outputs read."""
    from vrdemo.logic.setwise import variables

    after = [set(variables(outputs))]
    for step in reversed(steps):
        after.append(after[-1] | set(variables(step.goal)) | set(step.arg_vars))
    after.reverse()
    return after


def _same() -> Any:
    from vrdemo.logic.setwise import same

    return same


def binder(goal: Term, known: list[Var], new: list[Var], function: Any) -> Any:
    """``bind(known_values, value)``: the values of ``new`` after unifying (or, with a
    ``function``, calling the built-in on) ``goal`` with ``known`` bound and
    ``('$value',)`` standing for ``value``; None when it fails."""
    from vrdemo.logic.setwise import replace
    from vrdemo.logic.terms import is_ground
    from vrdemo.logic.unify import undo, unify
    from vrdemo.logic.variants import resolve

    def bind(known_values: tuple[Term, ...], value: Term) -> tuple[Term, ...] | None:
        mapping: dict[Any, Term] = dict(zip(known, known_values, strict=True))
        fresh = {v: Var(v.name) for v in new}
        mapping.update(fresh)
        term = fill(replace(goal, mapping), value)
        trail: list[Var] = []
        ok = unify(term[1], term[2], trail) if function is None else function(term, trail)
        if not ok:
            return None
        values = tuple(resolve(fresh[v]) for v in new)
        if not all(is_ground(v) for v in values):
            raise PrologError("instantiation error", "a variable is left unbound here")
        undo(trail, 0)
        return values

    return bind


def fill(term: Term, value: Term) -> Term:
    if term == ("$value",):
        return value
    if type(term) is tuple:
        return (term[0], *[fill(a, value) for a in term[1:]])
    return term


def aggregate_finisher(step: Step) -> Any:
    """``finish(key, answers)``: the aggregate's value for one key (None: it fails)."""
    from vrdemo.logic.setwise import variables

    plan, inputs, outputs, collected, finish, _ = step.data[:6]
    if plan.counted:  # count: the plan counted each key's answers
        return lambda key, answers: answers
    if type(collected) is Var and collected in outputs:  # sum(W), bag(X): one column
        column = outputs.index(collected)
        return lambda key, answers: finish([answer[column] for answer in answers])
    if not variables(collected):  # sum(1), bag(a)
        return lambda key, answers: finish([collected] * len(answers))
    build = template_builder(collected, inputs, outputs)

    def finish_key(key: tuple[Term, ...], answers: list[tuple[Term, ...]]) -> Term | None:
        return finish([build(key, answer) for answer in answers])

    return finish_key


def template_builder(template: Term, inputs: list[Var], outputs: list[Var]) -> Any:
    """``build(key, answer)``: the template with its variables replaced by the key's values
    (``inputs``) and the answer's (``outputs``), as a generated expression (a variable in
    neither stays as it is)."""
    from vrdemo.logic.setwise import replace, variables

    consts: dict[str, Any] = {}

    def const(value: Any) -> str:
        consts[f"C{len(consts)}"] = value
        return f"C{len(consts) - 1}"

    def expr(term: Term) -> str:
        if type(term) is Var and term in outputs:
            return f"a[{outputs.index(term)}]"
        if type(term) is Var and term in inputs:
            return f"k[{inputs.index(term)}]"
        if type(term) is tuple and variables(term):
            parts = [const(term[0])] + [expr(a) for a in term[1:]]
            return "(" + "".join(f"{p}, " for p in parts) + ")"
        return const(term)

    def by_replacing(key: tuple[Term, ...], answer: tuple[Term, ...]) -> Term:
        mapping = dict(zip(inputs, key, strict=True))
        mapping.update(zip(outputs, answer, strict=True))
        return replace(template, mapping)

    try:
        return eval(compile(f"lambda k, a: {expr(template)}", "<template>", "eval"), consts)
    except (RecursionError, MemoryError, SyntaxError):  # nested too deeply to compile
        return by_replacing
