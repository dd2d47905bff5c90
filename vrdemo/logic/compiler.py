"""Clause compilation: each clause becomes a Python function that unifies its head and
returns the continuation of its body.

A clause ``app([H|T], L, [H|R]) :- app(T, L, R).`` becomes, in spirit::

    def clause(goal, loc, cont, trail):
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

Ground facts do not need code: :func:`fact_clause` matches them with a small closure, so a
predicate of 100,000 facts loads without running the Python compiler 100,000 times.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from vrdemo.logic.codegen import SourceWriter
from vrdemo.logic.errors import Location
from vrdemo.logic.terms import String, Term, Var, deref, is_ground
from vrdemo.logic.unify import unify

FAIL = False
"""What a clause function returns when its head does not unify."""

ClauseFn = Callable[[tuple[Any, ...] | str, Location | None, Any, list[Var]], Any]


class ClauseCompiler(SourceWriter):
    """Generates the source of one clause function and executes it in a private namespace."""

    def __init__(self, resolve: Callable[[str, int], object]) -> None:
        super().__init__()
        self.resolve = resolve  # (name, arity) -> Predicate, created on first reference
        self.names: dict[str, str] = {}  # clause variable id -> Python local name

    # -- entry point ------------------------------------------------------------------------
    def compile(
        self,
        head: Term,
        body: list[tuple[Term, Location | None]],
        name: str = "clause",
    ) -> ClauseFn:
        self.lines = ["def clause(goal, loc, cont, trail):"]
        seen: set[int] = set()
        if type(head) is tuple:
            arity = len(head) - 1
            params = ", ".join(f"a{i}" for i in range(1, arity + 1))
            self.emit(1, f"_, {params}{',' if arity == 1 else ''} = goal")
            for i in range(1, arity + 1):
                self.match(f"a{i}", head[i], seen, 1)
        self.emit(1, f"return {self.body(body, seen)}")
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
        expr = "cont"
        for predicate, built, location in reversed(frames):
            expr = f"({predicate}, {built}, {location}, {expr})"
        return expr


def fact_clause(args: tuple[Term, ...]) -> ClauseFn:
    """A clause function for a ground fact with these arguments (no code generation)."""
    pairs = tuple(enumerate(args, start=1))

    def fact(goal: Any, loc: Location | None, cont: Any, trail: list[Var]) -> Any:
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
