"""Clause compilation: each clause becomes a Python function that unifies its head and
returns the continuation of its body.

A clause ``app([H|T], L, [H|R]) :- app(T, L, R).`` becomes, in spirit::

    def clause(goal, loc, cont, trail, chps):
        _, a1, a2, a3 = goal
        x = a1 …               # first argument: match a list cell, or bind a fresh one
        …
        return (P_app, ('app', T, L, R), L_app, cont)

so that calling a clause costs one Python call, no renaming of a stored clause and no
allocation beyond the terms the head really builds. A first occurrence of a head variable is
an alias of the call's argument; a repeated one is a call to :func:`unify`; a constant or a
compound in the head is matched in place when the argument is bound, and built when it is an
unbound variable (the WAM's read and write modes). Body goals become continuation frames
``(predicate, goal, location, next)``; ground subterms are built once, at compile time.

A clause returns :data:`FAIL` when its head does not unify. Bindings made before the failure
stay on the trail; the engine undoes them.

``chps`` is the engine's stack of choice points, as it is when the clause is called: its
height is the clause's cut barrier. A clause with a cut takes it (``cut = len(chps)``) and
its ``!`` become frames ``'$cut_to'(cut)``, also inside the ``,``, ``;`` and ``->`` of its
body (:func:`with_cut_barrier`), so that a cut removes exactly the choice points made since
its clause was called, the other clauses' included.

Ground facts do not need code: :func:`fact_clause` matches them with a small closure, so a
predicate of 100,000 facts loads without running the Python compiler 100,000 times.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from vrdemo.logic.codegen import SourceWriter
from vrdemo.logic.errors import Location, PrologError
from vrdemo.logic.terms import String, Term, Var, deref, is_ground
from vrdemo.logic.unify import unify
from vrdemo.logic.variants import copy_term

FAIL = False
"""What a clause function returns when its head does not unify."""

ClauseFn = Callable[[tuple[Any, ...] | str, Location | None, Any, list[Var], list[Any]], Any]

LOCATED = "$at"
"""The functor of ``(LOCATED, Goal, Location)``: a goal inside a control construct of a
clause body (``;``, ``->``, ``\\+``, findall/3, …) with the place it is written, so that an
error in it points at it and not at the construct (see :meth:`Engine.call_term`)."""

CUT_TO = "$cut_to"
"""``'$cut_to'(Height)``: remove the choice points above ``Height`` (what a cut becomes)."""

IN_PLACE = (",", ";")
"""Control constructs whose goals run in place: a cut in them is their clause's cut."""
CONDITIONAL = ("->", "*->")
"""``Cond -> Then``: a cut in ``Then`` is the clause's, a cut in ``Cond`` is local to it."""


def with_cut_barrier(goal: Term, barrier: Any, check: bool = True) -> Term:
    """``goal`` with each ``!`` that runs in place (through ``,``, ``;`` and the then-branch
    of ``->``) replaced by ``'$cut_to'(barrier)``; the same term when it has none. Each part
    must be callable: ``call((fail, 1))`` is ISO's type error, before anything runs
    (``check``). A walk by explicit stack: a body can be a conjunction of 100,000 goals."""
    t = goal
    while type(t) is Var and t.ref is not None:
        t = t.ref
    if type(t) is str:
        return (CUT_TO, barrier) if t == "!" else goal
    if (
        type(t) is not tuple
        or len(t) != 3
        or not (t[0] in IN_PLACE or t[0] in CONDITIONAL or t[0] == LOCATED)
    ):
        return goal  # the most frequent: a plain goal (call_term checks it)
    cuts = False
    stack: list[tuple[Term, bool]] = [(t, True)]
    while stack:
        t, in_place = stack.pop()
        while type(t) is Var and t.ref is not None:
            t = t.ref
        tt = type(t)
        if tt is tuple:
            if len(t) == 3 and (t[0] in IN_PLACE or t[0] == LOCATED):
                stack.append((t[1], in_place))
                if t[0] != LOCATED:
                    stack.append((t[2], in_place))
            elif len(t) == 3 and t[0] in CONDITIONAL:
                stack.append((t[1], False))
                stack.append((t[2], in_place))
        elif tt is str:
            cuts = cuts or (in_place and t == "!")
        elif tt is not Var and check:
            from vrdemo.logic.writer import format_term

            plain = without_places(goal)
            raise PrologError(
                "type error",
                f"a goal must be callable, found {format_term(t)} in ({format_term(plain)})",
                ("type_error", "callable", plain),
            )
    return replace_cuts(goal, barrier) if cuts else goal


def without_places(goal: Term) -> Term:
    """A goal as the user wrote it: each ``(LOCATED, G, Where)`` in it as G, however deep
    (control constructs put them in the goals of ``\\+``, ``findall/3``, … too). For error
    messages only: it rebuilds every compound."""
    built: list[Term] = []
    tasks: list[tuple[bool, Term]] = [(False, goal)]
    while tasks:
        assemble, t = tasks.pop()
        if assemble:
            n = len(t) - 1
            built[len(built) - n :] = [(t[0], *built[len(built) - n :])]
            continue
        while type(t) is Var and t.ref is not None:
            t = t.ref
        if type(t) is tuple and len(t) == 3 and t[0] == LOCATED:
            tasks.append((False, t[1]))
        elif type(t) is tuple and len(t) > 1:
            tasks.append((True, t))
            tasks.extend((False, a) for a in reversed(t[1:]))
        else:
            built.append(t)
    return built[0]


def replace_cuts(goal: Term, barrier: Any) -> Term:
    """The rebuilding half of :func:`with_cut_barrier` (by explicit stack, post order)."""
    built: list[Term] = []
    tasks: list[tuple[bool, Term, bool]] = [(False, goal, True)]
    while tasks:
        assemble, t, in_place = tasks.pop()
        if assemble:
            right = built.pop()
            left = built.pop()
            built.append((t[0], left, right))
            continue
        while type(t) is Var and t.ref is not None:
            t = t.ref
        if type(t) is tuple and len(t) == 3 and t[0] == LOCATED:
            tasks.append((True, t, in_place))
            tasks.append((False, t[2], False))  # the location: a constant, kept
            tasks.append((False, t[1], in_place))
        elif type(t) is tuple and len(t) == 3 and (t[0] in IN_PLACE or t[0] in CONDITIONAL):
            tasks.append((True, t, in_place))
            tasks.append((False, t[2], in_place))
            tasks.append((False, t[1], in_place and t[0] in IN_PLACE))
        elif in_place and type(t) is str and t == "!":
            built.append((CUT_TO, barrier))
        else:
            built.append(t)
    return built[0]


class ClauseCompiler(SourceWriter):
    """Generates the source of one clause function and executes it in a private namespace."""

    def __init__(self, resolve: Callable[[str, int], object]) -> None:
        super().__init__()
        self.resolve = resolve  # (name, arity) -> Predicate, created on first reference
        self.names: dict[str, str] = {}  # clause variable id -> Python local name
        self.barrier = Var("$cut")  # stands for the clause's cut barrier in its body's terms
        self.cuts = False  # whether the clause compiled last has a cut

    # -- entry point ------------------------------------------------------------------------
    def compile(
        self,
        head: Term,
        body: list[tuple[Term, Location | None]],
        name: str = "clause",
    ) -> ClauseFn:
        goals = [(with_cut_barrier(goal, self.barrier, check=False), loc) for goal, loc in body]
        self.cuts = any(new is not old for (new, _), (old, _) in zip(goals, body, strict=True))
        if not fits_compiler([head, *[goal for goal, _ in goals]]):
            return generic_clause(head, goals, self.resolve, self.barrier)
        self.lines = ["def clause(goal, loc, cont, trail, chps):"]
        seen: set[int] = {id(self.barrier)}
        if self.cuts:
            self.emit(1, "cut = len(chps)")
        if type(head) is tuple:
            arity = len(head) - 1
            params = ", ".join(f"a{i}" for i in range(1, arity + 1))
            self.emit(1, f"_, {params}{',' if arity == 1 else ''} = goal")
            for i in range(1, arity + 1):
                self.match(f"a{i}", head[i], seen, 1)
        self.emit(1, f"return {self.body(goals, seen)}")
        namespace: dict[str, object] = {
            "Var": Var,
            "String": String,
            "deref": deref,
            "unify": unify,
            "FAIL": FAIL,
            **self.consts,
        }
        source = "\n".join(self.lines)
        exec(compile(source, f"<{name}>", "exec"), namespace)
        function = namespace["clause"]
        function.__qualname__ = name  # type: ignore[attr-defined]
        return function  # type: ignore[return-value]

    # -- helpers ----------------------------------------------------------------------------
    def var_name(self, var: Var) -> str:
        key = str(id(var))
        if key not in self.names:
            self.names[key] = f"v{len(self.names)}"
        return self.names[key]

    # -- head: match (read mode) or build (write mode) ----------------------------------------
    def match(self, expr: str, pattern: Term, seen: set[int], indent: int) -> None:
        """Emit code that unifies the value of ``expr`` with the head pattern."""
        if type(pattern) is Var:
            if pattern.name == "_" and id(pattern) not in seen:
                seen.add(id(pattern))
                return
            name = self.var_name(pattern)
            if id(pattern) in seen:
                self.emit(indent, f"if not unify({name}, {expr}, trail): return FAIL")
            else:
                seen.add(id(pattern))
                self.emit(indent, f"{name} = {expr}")
            return
        x = self.fresh()
        self.emit(indent, f"{x} = {expr}")
        self.emit(indent, f"if type({x}) is Var: {x} = deref({x})")
        if type(pattern) is tuple and is_ground(pattern):
            const = self.const(pattern)
            self.emit(indent, f"if type({x}) is Var: {x}.ref = {const}; trail.append({x})")
            self.emit(indent, f"elif not unify({x}, {const}, trail): return FAIL")
            return
        if type(pattern) is not tuple:
            const = self.const(pattern)
            self.emit(indent, f"if type({x}) is Var: {x}.ref = {const}; trail.append({x})")
            if isinstance(pattern, String):
                self.emit(indent, f"elif type({x}) is not String or {x} != {const}: return FAIL")
            elif isinstance(pattern, str):  # an atom or an IRI: equal to either, not to a string
                self.emit(indent, f"elif {x} != {const} or type({x}) is String: return FAIL")
            else:
                kind = type(pattern).__name__
                self.emit(indent, f"elif type({x}) is not {kind} or {x} != {const}: return FAIL")
            return
        arity = len(pattern) - 1
        self.emit(indent, f"if type({x}) is tuple:")
        self.emit(
            indent + 1,
            f"if len({x}) != {arity + 1} or {x}[0] != {pattern[0]!r}: return FAIL",
        )
        read_seen = set(seen)
        for i in range(1, arity + 1):
            self.match(f"{x}[{i}]", pattern[i], read_seen, indent + 1)
        self.emit(indent, f"elif type({x}) is Var:")
        built = self.build(pattern, seen, indent + 1)
        self.emit(indent + 1, f"{x}.ref = {built}; trail.append({x})")
        self.emit(indent, "else: return FAIL")

    def build(self, term: Term, seen: set[int], indent: int) -> str:
        """An expression that builds ``term``; emits creation of its first-seen variables."""
        if term is self.barrier:
            return "cut"
        if type(term) is Var:
            name = self.var_name(term)
            if id(term) not in seen:
                seen.add(id(term))
                self.emit(indent, f"{name} = Var({term.name!r})")
            return name
        if type(term) is not tuple:
            return self.const(term)
        if is_ground(term):
            return self.const(term)
        parts = [repr(term[0])] + [self.build(arg, seen, indent) for arg in term[1:]]
        return f"({', '.join(parts)})"

    # -- body: a chain of continuation frames ----------------------------------------------
    def body(self, goals: list[tuple[Term, Location | None]], seen: set[int]) -> str:
        frames = []
        for goal, loc in goals:
            name, arity = (goal[0], len(goal) - 1) if type(goal) is tuple else (goal, 0)
            predicate = self.const(self.resolve(name, arity))
            # No location (library clauses): the frame takes the caller's, so that an error
            # inside a library predicate points at the user's call.
            location = "loc" if loc is None else self.const(loc)
            frames.append((predicate, self.build(goal, seen, 1), location))
        # One statement per frame, innermost first: a long body nests no expression.
        self.emit(1, "frame = cont")
        for predicate, built, location in reversed(frames):
            self.emit(1, f"frame = ({predicate}, {built}, {location}, frame)")
        return "frame"


def fits_compiler(terms: list[Term]) -> bool:
    """Whether the clause compiler's source for these terms stays within what Python
    compiles: a head matched one nested block per level, a term built as one nested
    expression (Python allows 100 levels of blocks and 200 of parentheses)."""
    budget = MAX_COMPILED_NODES
    stack = [(t, 1) for t in terms]
    while stack:
        t, depth = stack.pop()
        while type(t) is Var and t.ref is not None:
            t = t.ref
        if type(t) is tuple:
            budget -= len(t)
            if budget < 0 or depth > MAX_COMPILED_DEPTH:
                return False
            stack.extend((a, depth + 1) for a in t[1:])
    return True


MAX_COMPILED_NODES = 4000
MAX_COMPILED_DEPTH = 40


def generic_clause(
    head: Term,
    goals: list[tuple[Term, Location | None]],
    resolve: Callable[[str, int], object],
    barrier: Var,
) -> ClauseFn:
    """A clause too big or too deep for the compiler (:func:`fits_compiler`): at each call
    renamed as one term (its cut barrier bound while it is copied), its head unified with
    the call and its body made into frames, by the walkers that do not recurse."""
    predicates = []
    for goal, _ in goals:
        name, arity = (goal[0], len(goal) - 1) if type(goal) is tuple else (goal, 0)
        predicates.append(resolve(name, arity))
    places = [where for _, where in goals]
    template = ("$clause", head, *[goal for goal, _ in goals])
    last = len(goals) + 1

    def clause(goal: Any, loc: Location | None, cont: Any, trail: list[Var], chps: Any) -> Any:
        barrier.ref = len(chps)
        try:
            renamed = copy_term(template)
        finally:
            barrier.ref = None
        if not unify(renamed[1], goal, trail):
            return FAIL
        for i in range(last, 1, -1):
            where = places[i - 2]
            cont = (predicates[i - 2], renamed[i], loc if where is None else where, cont)
        return cont

    return clause


def fact_clause(args: tuple[Term, ...]) -> ClauseFn:
    """A clause function for a ground fact with these arguments (no code generation)."""
    pairs = tuple(enumerate(args, start=1))

    def fact(goal: Any, loc: Location | None, cont: Any, trail: list[Var], chps: Any) -> Any:
        for i, value in pairs:
            x = goal[i]
            while type(x) is Var:
                ref = x.ref
                if ref is None:
                    x.ref = value
                    trail.append(x)
                    break
                x = ref
            else:
                if (x != value or type(x) is not type(value)) and not unify(x, value, trail):
                    return FAIL
        return cont

    return fact
