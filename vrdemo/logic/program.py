"""A rule program: consult rule files, ask queries, add facts and foreign predicates.

    >>> from vrdemo.logic import Program
    >>> p = Program.from_text("edge(a, b). edge(b, c). path(X, Y) :- edge(X, Y).")
    >>> p.ask("path(a, Y)")
    [{'Y': 'b'}]

Loading turns each clause into a compiled clause function (:mod:`vrdemo.logic.compiler`)
in the clause database; asking parses the query, checks that every predicate it can reach
is defined (so a typo is reported at its line and column before anything runs), and runs
it on the engine.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from vrdemo.logic import arith, builtins, temporal
from vrdemo.logic.compiler import ClauseCompiler, fact_clause
from vrdemo.logic.database import (
    CONTROL,
    DET,
    NONDET,
    RELATION,
    TABLED,
    UNDEFINED,
    Database,
    Predicate,
)
from vrdemo.logic.engine import LOCATED, Budget, Engine, install_control
from vrdemo.logic.errors import Location, PrologError, RuleError
from vrdemo.logic.memory import collector_paused
from vrdemo.logic.parser import GroundFact, Node, Parser, Struct, VarNode
from vrdemo.logic.relation import ForeignRelation, Relation
from vrdemo.logic.setwise import Setwise
from vrdemo.logic.terms import BUILTIN_PREFIXES, IRI, Term, Var, deref, is_ground
from vrdemo.logic.values import Unbound, converted, ground_to_python, to_term
from vrdemo.logic.writer import format_term

Answer = dict[str, Any]
ForeignFunction = Callable[..., Iterable[Sequence[Any]]]
BatchFunction = Callable[[list[tuple[Any, ...]]], Sequence[Iterable[Sequence[Any]]]]
Run = TypeVar("Run")

# Goals whose arguments are themselves goals, and which arguments: for the static checks.
META_ARGUMENTS = {
    (",", 2): (1, 2),
    (";", 2): (1, 2),
    ("->", 2): (1, 2),
    ("\\+", 1): (1,),
    ("not", 1): (1,),
    ("call", 1): (1,),
    ("findall", 3): (2,),
    ("aggregate_all", 3): (2,),
    ("forall", 2): (1, 2),
    ("once", 1): (1,),
    ("ignore", 1): (1,),
    ("catch", 3): (1, 3),
    ("bagof", 3): (2,),
    ("setof", 3): (2,),
    ("^", 2): (2,),
}


TERM, GOAL, LOCATED_GOAL = range(3)  # how Program.build reads a syntax tree


@dataclass(frozen=True)
class Query:
    """A ``?- Goal.`` of a rule file: its text and where it stands."""

    text: str
    goal: Node
    location: Location


class Program:
    """Clauses, directives and queries of one or more rule sources, ready to be asked."""

    def __init__(self) -> None:
        self.db = Database()
        install_control(self.db)
        self.engine = Engine(self.db)
        self.calls: dict[Predicate, list[tuple[Predicate, Location | None]]] = {}
        self.setwise = Setwise(
            self.engine, self.calls, lambda: self.interval_resolver, self.interval_table
        )
        self.prefixes: dict[str, str] = dict(BUILTIN_PREFIXES)  # prefix -> namespace
        self.namespaces: dict[str, str] = {}  # namespace -> prefix, of its declarations
        self.queries: list[Query] = []
        self.foreign: dict[Predicate, Relation] = {}  # the registered predicates
        self.interval_resolver: temporal.Resolver = temporal.no_events
        # a resolver and its table (event -> interval, exact for atoms and IRIs), when the
        # knowledge base has one: the set-at-a-time evaluator probes the table
        self.interval_tables: tuple[temporal.Resolver, Callable[[], temporal.IntervalTable]] | None
        self.interval_tables = None
        self.builtin_names: set[tuple[str, int]] = set()
        self.included: set[Path] = set()
        self.cutting: set[Predicate] = set()  # predicates with a cut in a clause
        self.warnings: list[RuleError] = []  # things worth a look that are not errors
        self.install_builtins()

    # -- construction -----------------------------------------------------------------------
    @classmethod
    def from_text(cls, text: str, name: str = "<string>") -> Program:
        program = cls()
        program.consult_text(text, name)
        return program

    @classmethod
    def from_file(cls, path: str | Path) -> Program:
        program = cls()
        program.consult(path)
        return program

    def install_builtins(self) -> None:
        for (name, arity), det_function in builtins.DETERMINISTIC.items():
            self.define_builtin(name, arity, DET, det_function)
        for (name, arity), nondet_function in builtins.NONDETERMINISTIC.items():
            self.define_builtin(name, arity, NONDET, nondet_function)
        for short, (long, test) in temporal.RELATIONS.items():
            for name in (short, long):
                relation = temporal.relation(name, test, lambda: self.interval_resolver)
                self.define_builtin(name, 2, DET, relation)
        self.builtin_names |= {(p.name, p.arity) for p in self.db if p.kind == CONTROL}
        self.consult_text(builtins.LIBRARY, "<library>", library=True)

    def define_builtin(self, name: str, arity: int, kind: int, function: Any) -> None:
        predicate = self.db.get(name, arity)
        predicate.kind = kind
        predicate.function = function
        self.builtin_names.add((name, arity))

    # -- consulting -------------------------------------------------------------------------
    def consult(self, path: str | Path) -> None:
        """Load a rule file (``.dl``). A file consulted is also one included: a later
        ``:- include`` of it (common.dl, consulted before pancake.dl) adds nothing again."""
        path = Path(path)
        try:
            data = path.read_bytes()
        except OSError as error:
            raise RuleError("error", f"cannot read {path}: {error.strerror}") from None
        self.included.add(path.resolve())
        self.consult_text(rule_text(data, str(path)), str(path))

    def consult_text(
        self, text: str, name: str = "<string>", library: bool = False, _including: tuple = ()
    ) -> None:
        parser = Parser(text, name, self.prefixes)
        for node, start, end in parser.clauses():
            if isinstance(node, GroundFact):
                self.add_ground_fact(node, library)
            else:
                self.add_node(node, text[start:end], name, library, _including)
        if not library:
            self.changed()

    def add_node(self, node: Node, text: str, file: str, library: bool, including: tuple) -> None:
        if isinstance(node, Struct) and node.name in (":-", "?-") and not node.args:
            what = "a query" if node.name == "?-" else "a directive"
            raise RuleError("syntax error", f"{what} needs a goal after '{node.name}'", node.loc)
        if isinstance(node, Struct) and node.name == ":-" and len(node.args) == 1:
            self.directive(node.args[0], node.loc, file, including)
        elif isinstance(node, Struct) and node.name == "?-" and len(node.args) == 1:
            goal_text = " ".join(text.removeprefix("?-").split())  # one line, as typed
            self.queries.append(Query(goal_text, node.args[0], node.loc))
        elif isinstance(node, Struct) and node.name == ":-" and len(node.args) == 2:
            self.add_clause(node.args[0], node.args[1], library)
        else:
            self.add_clause(node, None, library)

    def directive(self, node: Node, loc: Location, file: str, including: tuple) -> None:
        if not isinstance(node, Struct):
            raise RuleError("syntax error", "a directive must be a goal", loc)
        if node.name == "prefix" and len(node.args) == 2:
            prefix, namespace = node.args
            if not (isinstance(prefix, Struct) and not prefix.args):
                raise RuleError("syntax error", "prefix/2: the prefix must be an atom", node.loc)
            if not (isinstance(namespace, Struct) and not namespace.args):
                raise RuleError("syntax error", "prefix/2: the IRI must be a quoted atom", node.loc)
            self.prefixes[prefix.name] = namespace.name
            self.namespaces.setdefault(namespace.name, prefix.name)
        elif node.name == "table" and len(node.args) == 1:
            for spec in conjuncts(node.args[0]):
                predicate = self.indicator(spec, node.loc)
                if (predicate.name, predicate.arity) in self.builtin_names:
                    raise RuleError(
                        "permission error",
                        f"cannot table built-in predicate {predicate.indicator}",
                        node.loc,
                    )
                if predicate in self.cutting:
                    self.check_cut_allowed(predicate, node.loc, tabling=True)
                predicate.kind = TABLED
        elif node.name == "include" and len(node.args) == 1:
            self.include(node.args[0], node.loc, file, including)
        else:
            arity = len(node.args)
            raise RuleError("syntax error", f"unknown directive {node.name}/{arity}", node.loc)

    def check_cut_allowed(self, predicate: Predicate, loc: Location, tabling: bool = False) -> None:
        """A tabled predicate's clauses cannot cut: a table is filled with all the answers
        of its clauses, and a cut would leave it incomplete."""
        if tabling or predicate.kind == TABLED:
            raise RuleError(
                "permission error", f"a tabled predicate cannot cut: {predicate.indicator}", loc
            )

    def indicator(self, spec: Node, loc: Location) -> Predicate:
        if (
            isinstance(spec, Struct)
            and spec.name == "/"
            and isinstance(spec.args[0], Struct)
            and not spec.args[0].args
            and type(spec.args[1]) is int
        ):
            if spec.args[1] < 0:
                raise RuleError(
                    "syntax error", f"table: the arity must be 0 or more, not {spec.args[1]}", loc
                )
            return self.db.get(spec.args[0].name, spec.args[1])
        raise RuleError("syntax error", "table: expected Name/Arity", loc)

    def include(self, node: Node, loc: Location, file: str, including: tuple) -> None:
        if not (isinstance(node, Struct) and not node.args):
            raise RuleError("syntax error", "include/1: expected a file name in quotes", loc)
        base = Path(file).parent if not file.startswith("<") else Path.cwd()
        path = (base / node.name).resolve()
        if path.suffix != ".dl":
            raise RuleError(
                "error", f"include/1: only rule files (.dl) can be included: {node.name}", loc
            )
        if str(path) in including or str(Path(file).resolve()) == str(path):
            raise RuleError("error", f"include/1: {node.name} includes itself", loc)
        if path in self.included:  # e.g. common.dl, from two rule files of one program
            return
        self.included.add(path)
        try:
            data = path.read_bytes()
        except OSError as error:
            raise RuleError(
                "error", f"include/1: cannot read {node.name}: {error.strerror}", loc
            ) from None
        shown = str(Path(file).parent / node.name) if not file.startswith("<") else node.name
        text = rule_text(data, shown)
        self.consult_text(
            text, shown, _including=(*including, str(Path(file).resolve()), str(path))
        )

    # -- clauses ----------------------------------------------------------------------------
    def add_ground_fact(self, fact: GroundFact, library: bool) -> None:
        """A ground fact as the parser's fast paths read it: no syntax tree, no
        variables to check, no code to generate."""
        arity = len(fact.args)
        if (fact.name, arity) in self.builtin_names and not library:
            raise RuleError(
                "permission error",
                f"cannot redefine built-in predicate {fact.name}/{arity}",
                fact.loc,
            )
        predicate = self.db.get(fact.name, arity)
        if predicate not in self.calls:
            self.calls[predicate] = []
        predicate.add_clause(fact_clause(fact.args), fact.args, (), fact.loc)
        if predicate.defined_at is None:
            predicate.defined_at = fact.loc

    def add_clause(self, head_node: Node, body_node: Node | None, library: bool = False) -> None:
        variables: dict[str, Var] = {}
        if not isinstance(head_node, Struct):
            loc = head_node.loc if isinstance(head_node, VarNode) else None
            raise RuleError("syntax error", "a clause head must be an atom or a compound", loc)
        head = self.term(head_node, variables)
        name, arity = head_node.name, len(head_node.args)
        if (name, arity) in self.builtin_names and not library:
            raise RuleError(
                "permission error",
                f"cannot redefine built-in predicate {name}/{arity}",
                head_node.loc,
            )
        predicate = self.db.get(name, arity)
        body: list[tuple[Term, Location | None]] = []
        calls = self.calls.setdefault(predicate, [])
        if body_node is not None:
            for goal_node in conjuncts(body_node):
                goal, where = self.body_goal(goal_node, variables, calls, head_node.loc, library)
                body.append((goal, None if library else where))
        if library:
            self.builtin_names.add((name, arity))
        if not body and is_ground(head):
            clause = fact_clause(head[1:] if arity else ())
        else:
            compiler = ClauseCompiler(self.db.get)
            clause = compiler.compile(head, body, f"{name}/{arity}")
            if compiler.cuts:
                self.check_cut_allowed(predicate, head_node.loc)
                self.cutting.add(predicate)
        predicate.add_clause(clause, head[1:] if arity else (), tuple(body), head_node.loc)
        if predicate.defined_at is None:
            predicate.defined_at = head_node.loc
        if not library:
            self.warn_singletons(head_node, body_node, f"{name}/{arity}")

    def warn_singletons(self, head: Node, body: Node | None, indicator: str) -> None:
        """A named variable that occurs once in a clause is most often a typo (``Ep`` for
        ``EP``): say where, as SWI-Prolog does. Names starting with ``_`` are meant."""
        seen: dict[str, list[VarNode]] = {}
        stack: list[Node] = [head] if body is None else [head, body]
        while stack:
            node = stack.pop()
            if isinstance(node, VarNode):
                seen.setdefault(node.name, []).append(node)
            elif isinstance(node, Struct):
                stack.extend(node.args)
        for name, nodes in sorted(seen.items(), key=lambda item: item[1][0].loc.line):
            if len(nodes) == 1 and not name.startswith("_"):
                self.warnings.append(
                    RuleError("warning", f"singleton variable {name} in {indicator}", nodes[0].loc)
                )

    def body_goal(
        self,
        node: Node,
        variables: dict[str, Var],
        calls: list[tuple[Predicate, Location | None]],
        clause_at: Location,
        library: bool = False,
    ) -> tuple[Term, Location | None]:
        """A body goal as a term, recording the predicates it calls for the static check.
        Goals inside its control constructs carry their places, except in the library (an
        error there is reported at the user's call)."""
        if isinstance(node, VarNode):
            return ("call", self.term(node, variables)), node.loc
        if not isinstance(node, Struct):  # a number, a string or an IRI: no place of its own
            what = format_term(node)
            raise RuleError("type error", f"a goal must be callable, found {what}", clause_at)
        self.record_calls(node, calls)
        return (self.term(node, variables) if library else self.goal(node, variables)), node.loc

    def record_calls(self, node: Node, calls: list[tuple[Predicate, Location | None]]) -> None:
        """The predicates a goal calls, with where: its own and those of the goals inside
        its control constructs. The goal of catch/3 is not looked into: it may call an
        unknown predicate on purpose, to catch the existence error."""
        stack = [node]
        while stack:
            node = stack.pop()
            if not isinstance(node, Struct):
                continue
            key = (node.name, len(node.args))
            calls.append((self.db.get(*key), node.loc))
            positions = META_ARGUMENTS.get(key, ())
            stack.extend(
                node.args[i - 1]
                for i in reversed(positions)
                if not (key == ("catch", 3) and i == 1)
            )

    def goal(self, node: Node, variables: dict[str, Var]) -> Term:
        """The term of a goal: as :meth:`term`, but each goal written inside a control
        construct (an argument of META_ARGUMENTS) is wrapped as ``(LOCATED, goal, where)``,
        which the engine unwraps when it calls it, to report an error in it at its place.
        ``,``, ``;`` and ``->`` stay bare: the engine looks into them (``;`` for ``->``)."""
        return self.build(node, variables, GOAL)

    def term(self, node: Node, variables: dict[str, Var]) -> Term:
        """The engine term for a syntax tree; variables by name, ``_`` always fresh."""
        return self.build(node, variables, TERM)

    def build(self, root: Node, variables: dict[str, Var], mode: int) -> Term:
        """:meth:`term` or :meth:`goal` of a syntax tree, by an explicit stack (post
        order): a tree is as deep as its text, and a text can nest 100,000 deep."""
        values: list[Term] = []
        tasks: list[tuple[bool, Node, int]] = [(False, root, mode)]
        while tasks:
            assemble, node, mode = tasks.pop()
            if assemble:
                assert isinstance(node, Struct)
                n = len(node.args)
                term: Term = (node.name, *values[len(values) - n :])
                del values[len(values) - n :]
                if mode == LOCATED_GOAL and not (node.name in (",", ";", "->") and n == 2):
                    term = (LOCATED, term, node.loc)
                values.append(term)
            elif isinstance(node, VarNode):
                known = variables.get(node.name) if node.name != "_" else None
                var = known if known is not None else Var(node.name)
                if known is None and node.name != "_":
                    variables[node.name] = var
                values.append((LOCATED, var, node.loc) if mode == LOCATED_GOAL else var)
            elif isinstance(node, Struct) and not node.args:
                values.append((LOCATED, node.name, node.loc) if mode == LOCATED_GOAL else node.name)
            elif isinstance(node, Struct):
                positions = META_ARGUMENTS.get((node.name, len(node.args))) if mode else None
                if node.name == "call" and isinstance(node.args[0], VarNode):
                    positions = None  # call(G) is where G is called from
                tasks.append((True, node, mode))
                for i in range(len(node.args), 0, -1):
                    inner = LOCATED_GOAL if positions is not None and i in positions else TERM
                    tasks.append((False, node.args[i - 1], inner))
            else:
                values.append(node)  # a number or a string: the engine's type error names it
        return values[0]

    # -- facts and foreign predicates --------------------------------------------------------
    def add_fact(self, name: str, *args: Any) -> None:
        """Add the fact ``name(args...)``; Python values become terms (see values.py)."""
        self.add_facts(name, [args])

    def add_facts(self, name: str, rows: Iterable[Sequence[Any]]) -> None:
        """Add many facts of one predicate, in order."""
        for row in rows:
            terms = tuple(to_term(value) for value in row)
            predicate = self.db.get(name, len(terms))
            if (name, len(terms)) in self.builtin_names:
                raise RuleError(
                    "permission error", f"cannot add facts to built-in {name}/{len(terms)}"
                )
            clause = (
                fact_clause(terms)
                if is_ground((name, *terms))
                else ClauseCompiler(self.db.get).compile((name, *terms), [], name)
            )
            predicate.add_clause(clause, terms)
        self.changed()

    def register(
        self,
        name: str,
        function: ForeignFunction | Relation,
        mode: str | None = None,
        *,
        names: Sequence[str] | None = None,
        batch: BatchFunction | None = None,
    ) -> None:
        """Register a Python function, or a :class:`~vrdemo.logic.relation.Relation`, as the
        predicate ``name/arity``: the one way to add a predicate from Python.

        For a function, ``mode`` has one character per argument: ``+`` must be bound when
        called, ``-`` is an output, ``?`` may be either. ``function(*args)`` receives the
        arguments as Python values (None for unbound ones) and yields one sequence of
        ``len(mode)`` values per answer, which are unified with the arguments. ``batch``, if
        given, answers many calls at once: it receives a list of argument tuples and returns
        one answer iterable for each; :meth:`ask` uses it to answer all the calls of a query in
        few round trips. A relation brings its own patterns, estimates and batches.
        """
        if isinstance(function, Relation):
            relation = function
        else:
            if mode is None or set(mode) - set("+-?"):
                raise ValueError(f"mode of {name}: use only +, - and ?")
            relation = ForeignRelation(name, function, mode, names, batch)
        arity = relation.arity
        predicate = self.db.get(name, arity)
        if predicate.kind not in (UNDEFINED, RELATION) or (
            (name, arity) in self.builtin_names and predicate not in self.foreign
        ):
            raise ValueError(f"{name}/{arity} is already defined")
        relation.name = name
        self.foreign[predicate] = relation
        predicate.kind = RELATION
        predicate.relation = relation
        predicate.function = relation.solver()
        self.builtin_names.add((name, arity))
        self.changed()

    def interval_table(self) -> temporal.IntervalTable | None:
        """The interval resolver's table, when the one given with it is the resolver now."""
        if self.interval_tables is None or self.interval_tables[0] != self.interval_resolver:
            return None
        return self.interval_tables[1]()

    def changed(self) -> None:
        """Clauses or predicates were added: tables and set-at-a-time plans are made again."""
        self.engine.clear_tables()
        self.setwise.reset()

    # -- asking -----------------------------------------------------------------------------
    def solve(
        self,
        query: str,
        *,
        steps: int | None = None,
        seconds: float | None = None,
        budget: Budget | None = None,
    ) -> Iterator[Answer]:
        """The answers of a query, lazily, one dict of variable name to value each. Its
        limits: ``steps`` and ``seconds``, or a whole :class:`Budget`."""
        goal, names, loc = self.prepare(query)
        return self.answers(goal, names, loc, budget or Budget(steps, seconds))

    def ask(
        self,
        query: str,
        *,
        steps: int | None = None,
        seconds: float | None = None,
        budget: Budget | None = None,
    ) -> list[Answer]:
        """All answers of a query (any goal text, as at a Prolog prompt).

        Calls to foreign predicates with a batched form are answered in batches: the query is
        run, the calls it could not answer yet are collected and answered together, and the
        query is run again, until a run needs nothing new (the answers are those of that run,
        so the order and the values are exactly those of running one call at a time).
        """
        goal, names, loc = self.prepare(query)
        return self.ask_goal(goal, names, loc, budget or Budget(steps, seconds))

    def ask_goal(
        self, goal: Term, names: dict[str, Var], loc: Location | None, budget: Budget
    ) -> list[Answer]:
        try:
            found, budget = self.ask_setwise(goal, names, loc, budget)
            if found is not None:
                return found
            return self.batched(goal, loc, lambda: list(self.answers(goal, names, loc, budget)))
        finally:
            # the set-at-a-time tables' answers kept, compact, and their states let go
            # before a collection walks them (made with the collector paused, still young)
            with collector_paused():
                self.engine.sets.settle()

    def batched(self, goal: Term, loc: Location | None, run: Callable[[], Run]) -> Run:
        """``run()``, which runs ``goal`` to its end, with the goal's calls to batched foreign
        predicates answered in batches (see :meth:`ask`): repeated until a run needs nothing
        new, and that run's result returned. Without batched predicates, one plain run."""
        batched = [
            relation
            for p in self.reachable(goal)
            if isinstance(relation := self.foreign.get(p), ForeignRelation) and relation.batched
        ]
        if not batched:
            return run()
        query_vars = variables_of(goal)
        for relation in batched:
            relation.cache = {}
        try:
            while True:
                # A finished run can leave the query's variables bound (the engine forgets
                # bindings that no choice point can undo): unbind them so each run is the query.
                for var in query_vars:
                    var.ref = None
                for relation in batched:
                    relation.misses = {}
                self.engine.clear_tables()  # a run with misses must not leave tables behind
                result = run()
                missed = [relation for relation in batched if relation.misses]
                if not missed:
                    return result
                try:
                    for relation in missed:
                        relation.answer_misses()
                except PrologError as error:  # raised outside the engine: name the query
                    raise RuleError(error.kind, error.message, loc) from None
        finally:
            if any(relation.misses for relation in batched):
                self.engine.clear_tables()
            for relation in batched:
                relation.cache = None
                relation.misses = {}

    def ask_setwise(
        self, goal: Term, names: dict[str, Var], loc: Location | None, budget: Budget
    ) -> tuple[list[Answer] | None, Budget]:
        """All answers of a query evaluated set-at-a-time, or None when it is not for that
        evaluator (:mod:`vrdemo.logic.setwise`): the same answers, in the same order, as the
        engine's, with every computed predicate's calls gathered in one batch per goal; and
        the budget left for the top-down engine (the time not spent here).

        An error (the step budget run out included) gives None too: the top-down engine then
        runs the query and decides. Set-at-a-time, a negation or a condition is evaluated for all
        its answers where the engine stops at the first, and the rows of a batch are met in
        another order than the engine's, so an error met here may not be the engine's, or
        may be one the engine never meets; the engine's is the answer."""
        self.setwise.prepare()
        deadline = None if budget.seconds is None else time.monotonic() + budget.seconds

        def check(work: int) -> None:
            self.engine.check_budget(budget, work, deadline, loc)

        outer = arith.enter(arith.IntegerLimit(budget.digits, budget.raise_with("digits")))
        failed = False
        self.setwise.limits = (budget, deadline)
        try:
            with collector_paused():  # rows of tuples, no cycles: refcounting frees them
                rows = self.setwise.query(goal, names, check)
        except (PrologError, RuleError, RecursionError):
            rows, failed = None, True
        finally:
            arith.enter(outer)
            self.setwise.limits = None
        if rows is None:
            if deadline is None or not failed:  # not for this evaluator: nothing ran
                return None, budget
            left = deadline - time.monotonic()
            if left <= 0:
                self.engine.check_budget(budget, 0, deadline, loc)  # raises: time is up
            return None, Budget(budget.steps, left, budget.digits, budget.hint, budget.given)
        shown = [(name, var) for name, var in names.items() if not name.startswith("_")]
        with collector_paused():  # the answers' values: as many objects, and no cycles
            answers = [
                {name: ground_to_python(row[var]) if var in row else None for name, var in shown}
                for row in rows
            ]
        return answers, budget

    def explain(self, query: str) -> str:
        """Which evaluator runs a query and each predicate it reaches, and why (the text of
        ``vrdemo query --explain-plan``)."""
        goal, names, _ = self.prepare(query)
        return self.explain_goal(goal, names)

    def explain_query(self, query: Query) -> str:
        """:meth:`explain` of a ``?-`` query of a rule file."""
        variables: dict[str, Var] = {}
        goal = self.goal(query.goal, variables)
        self.check_defined(query.goal, query.location)
        return self.explain_goal(goal, variables)

    def explain_goal(self, goal: Term, names: dict[str, Var]) -> str:
        self.setwise.prepare()
        return self.setwise.explain(goal, names, self.reachable(goal))

    def run_goal(
        self,
        goal: Node,
        loc: Location,
        *,
        steps: int | None = None,
        seconds: float | None = None,
        budget: Budget | None = None,
    ) -> list[Answer]:
        """All answers of a parsed query of a rule file (see :attr:`queries`)."""
        variables: dict[str, Var] = {}
        term = self.goal(goal, variables)
        self.check_defined(goal, loc)
        return self.ask_goal(term, variables, loc, budget or Budget(steps, seconds))

    def answers(
        self, goal: Term, names: dict[str, Var], loc: Location | None, budget: Budget
    ) -> Iterator[Answer]:
        """The answers of a goal, each converted to Python values; the conversion is charged
        to the budget as steps (one a compound or a list cell), so that answers that grow
        faster than the steps making them (``length(L, N)``) are bounded too."""
        shown = {name: var for name, var in names.items() if not name.startswith("_")}
        self.setwise.prepare()
        solutions = self.engine.solve(goal, loc, budget)
        work: int | None = None
        try:
            while True:
                try:
                    solutions.send(work)
                except StopIteration:
                    return
                answer = {}
                work = 0
                variables = {
                    v: Unbound(n) for n, var in shown.items() if type(v := deref(var)) is Var
                }
                try:
                    for name, var in shown.items():
                        answer[name], size = converted(var, variables)
                        work += size
                except MemoryError:  # an answer too big to convert: the engine's own error
                    raise RuleError(
                        "resource error", "an answer ran out of memory", loc, "resource_error"
                    ) from None
                yield answer
        finally:
            solutions.close()

    def prepare(self, query: str) -> tuple[Term, dict[str, Var], Location]:
        parser = Parser(query, "<query>", self.prefixes)
        node = parser.parse_query()
        variables: dict[str, Var] = {}
        goal = self.goal(node, variables)
        loc = node.loc if isinstance(node, Struct | VarNode) else Location("<query>", 1, 1, query)
        self.check_defined(node, loc)
        return goal, variables, loc

    # -- static checks ------------------------------------------------------------------------
    def check_defined(self, node: Node, loc: Location) -> None:
        """Every predicate the goal can reach must be defined: report the first call of an
        unknown one where it is written."""
        calls: list[tuple[Predicate, Location | None]] = []
        if isinstance(node, Struct):
            self.record_calls(node, calls)
        seen: set[Predicate] = set()
        while calls:
            predicate, where = calls.pop(0)
            if predicate in seen:
                continue
            seen.add(predicate)
            if predicate.kind == UNDEFINED:
                raise self.engine.unknown(predicate.name, predicate.arity, where or loc)
            calls.extend(self.calls.get(predicate, ()))

    def reachable(self, goal: Term) -> set[Predicate]:
        found: set[Predicate] = set()
        todo = [self.predicate_of(goal)]
        todo += [self.db.get(*k) for k in self.goal_keys(goal)]
        while todo:
            predicate = todo.pop()
            if predicate is None or predicate in found:
                continue
            found.add(predicate)
            todo.extend(p for p, _ in self.calls.get(predicate, ()))
        return found

    def goal_keys(self, goal: Term) -> list[tuple[str, int]]:
        keys: list[tuple[str, int]] = []
        stack = [goal]
        while stack:
            g = stack.pop()
            if type(g) is tuple and g[0] == LOCATED:
                stack.append(g[1])
            elif type(g) is tuple:
                key = (g[0], len(g) - 1)
                keys.append(key)
                stack.extend(g[i] for i in META_ARGUMENTS.get(key, ()))
            elif type(g) is str:
                keys.append((g, 0))
        return keys

    def predicate_of(self, goal: Term) -> Predicate | None:
        if type(goal) is tuple:
            return self.db.find(goal[0], len(goal) - 1)
        if type(goal) is str:
            return self.db.find(goal, 0)
        return None


def rule_text(data: bytes, name: str) -> str:
    """The text of a rule file, which must be UTF-8: else a syntax error at the first byte
    that is not (its line and column counted in the text before it)."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        before = data[: error.start].decode("utf-8")
        line = before.count("\n") + 1
        column = len(before) - (before.rfind("\n") + 1) + 1
        where = Location(name, line, column, before + "\n")
        byte = data[error.start]
        raise RuleError(
            "syntax error", f"the file is not UTF-8 text (byte 0x{byte:02x})", where
        ) from None


def variables_of(term: Term) -> list[Var]:
    """The variables written in a term (not following bindings), each once."""
    found: dict[int, Var] = {}
    stack = [term]
    while stack:
        t = stack.pop()
        if type(t) is Var:
            found.setdefault(id(t), t)
        elif type(t) is tuple:
            stack.extend(t[1:])
    return list(found.values())


def conjuncts(node: Node) -> list[Node]:
    """The goals of a conjunction ``a, b, c`` in order."""
    out: list[Node] = []
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, Struct) and n.name == "," and len(n.args) == 2:
            stack.append(n.args[1])
            stack.append(n.args[0])
        else:
            out.append(n)
    return out


__all__ = ["IRI", "Answer", "Program", "Query"]
