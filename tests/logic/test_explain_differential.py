"""The reference interpreter of explanations (vrdemo.logic.explain) against the engine: for
the engine's test programs (test_differential's, ISO's control constructs among them) and
for generated programs of cuts, if-then-else, negation, catch/throw, call/N, findall/3,
bagof/3 and the rest, the solutions the tracer finds when it runs a goal in place are the
engine's, in the engine's order; every answer's proof is that answer's instance and checks
against the program; a goal without answers is explained as a failure; and an error is the
engine's."""

from __future__ import annotations

from itertools import islice
from typing import Any

import pytest
import test_differential as corpus
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vrdemo.logic import BudgetExceeded, Program, RuleError
from vrdemo.logic.engine import Budget
from vrdemo.logic.explain import (
    Outcome,
    Proof,
    Tracer,
    clause_fits,
    explain,
    freeze,
    term_text,
    verify,
)
from vrdemo.logic.variants import variant_key

MAX_SOLUTIONS = 12
STEPS = 100_000
DEPTHS = (0, 1, 2, 8)

CORPUS = [
    pytest.param(corpus.CONTROL, corpus.CONTROL_QUERIES, id="control-cut-catch"),
    pytest.param("", corpus.ISO_BUILTINS_QUERIES, id="iso-builtins"),
    pytest.param(corpus.LISTS, corpus.LIST_QUERIES, id="lists"),
    pytest.param(corpus.NEGATION, corpus.NEGATION_QUERIES, id="negation-if-then-else"),
    pytest.param(corpus.COLLECT, corpus.COLLECT_QUERIES, id="findall-aggregate_all"),
    pytest.param(corpus.RECURSION, corpus.RECURSION_QUERIES, id="recursion"),
    pytest.param(corpus.TABLING, corpus.TABLING_QUERIES, id="tabling"),
    pytest.param(corpus.TEXT, corpus.TEXT_QUERIES, id="text"),
    pytest.param(corpus.FACTS, corpus.FACT_QUERIES, id="facts"),
    pytest.param(
        "", corpus.ARITHMETIC_QUERIES + corpus.EQUALITY_QUERIES + corpus.TYPE_QUERIES, id="tests"
    ),
]

Solutions = list[tuple[Any, str]] | str
"""A goal's solutions (each instance as a variant key, and as text), or the kind of the
error that ended them ("budget" for a budget)."""


def engine_solutions(program: Program, query: str, limit: int = MAX_SOLUTIONS) -> Solutions:
    goal, _, loc = program.prepare(query)
    found: list[tuple[Any, str]] = []
    try:
        for _ in program.engine.solve(goal, loc, Budget(steps=STEPS, seconds=5)):
            instance = freeze(goal)
            found.append((variant_key(instance), term_text(instance)))
            if len(found) == limit:
                break
    except BudgetExceeded:
        return "budget"
    except RuleError as error:
        return error.kind
    return found


def traced_solutions(program: Program, query: str, depth: int) -> Solutions:
    """The solutions of the query run in place by the tracer, ``depth`` levels of clauses
    opened (what a proof shows), each proof's goal."""
    goal, _, loc = program.prepare(query)
    tracer = Tracer(program, depth, budget=Budget(steps=STEPS, seconds=5))
    found: list[tuple[Any, str]] = []
    solutions = tracer.traced(goal, loc, depth, Outcome())
    try:
        for proof in solutions:
            found.append((variant_key(proof.goal), term_text(proof.goal)))
            if len(found) == MAX_SOLUTIONS:
                break
    except BudgetExceeded:
        return "budget"
    except RuleError as error:
        return error.kind
    finally:
        solutions.close()
    return found


def engine_answers(program: Program, query: str) -> list[dict[str, Any]]:
    """The engine's answers, as :meth:`Program.ask` gives them."""
    goal, names, loc = program.prepare(query)
    budget = Budget(steps=STEPS, seconds=5)
    return list(islice(program.answers(goal, names, loc, budget), MAX_SOLUTIONS))


def shown(solutions: Solutions) -> Any:
    return solutions if isinstance(solutions, str) else [text for _, text in solutions]


def keys(solutions: Solutions) -> Any:
    return solutions if isinstance(solutions, str) else [key for key, _ in solutions]


def agree(program: Program, query: str, depth: int, alone: bool = True) -> None:
    """The tracer's solutions are the engine's; the explanation's proofs are its answers'
    instances and check against the program (``alone``: each leaf holds alone too, see
    :func:`verify`); no answer: a failure (not a goal that holds alone)."""
    expected = engine_solutions(program, query)
    if expected == "budget":
        return  # a query without end: nothing to compare
    traced = traced_solutions(program, query, depth)
    if traced == "budget":
        return  # the tracer's steps are counted otherwise: it may stop first
    assert keys(traced) == keys(expected), (query, depth, shown(traced), shown(expected))
    if isinstance(expected, str):
        return
    try:  # it looks for one answer more than it explains
        explanation = explain(
            program, query, depth=depth, proofs=MAX_SOLUTIONS, steps=STEPS, seconds=5
        )
    except RuleError as error:
        assert error.kind == engine_solutions(program, query, MAX_SOLUTIONS + 1), query
        return
    assert explanation.answers == engine_answers(program, query)[: len(explanation.answers)]
    assert len(explanation.answers) == len(expected) or explanation.more, query
    assert [variant_key(p.goal) for p in explanation.proofs] == keys(expected)[
        : len(explanation.proofs)
    ], query
    for proof in explanation.proofs:
        if alone and query not in NOT_STEADFAST:
            assert verify(program, proof) is None, (query, depth, proof)
        else:
            assert clauses_fit(program, proof), (query, depth, proof)
    assert explanation.holds == bool(expected)
    if not expected:
        assert explanation.failure is not None, query
        assert not explanation.failure.detail.get("holds alone"), query


def clauses_fit(program: Program, proof: Proof) -> bool:
    """Every clause node of a proof is an instance of its clause (head and body goals)."""
    if proof.how == "clause" and not clause_fits(program, proof):
        return False
    return all(clauses_fit(program, child) for child in proof.children)


# Answers whose instance fails when called alone: number_codes(N, " 42") gives N = 42 but
# number_codes(42, " 42") is false in the engine, as are atom_codes(text, "text"),
# atom_codes(a, [a]) and atom_chars('\x01', [1]) (SWI-Prolog: true, those it answers).
# Their proofs replay the call (what is checked above), but do not check alone (verify).
NOT_STEADFAST = {
    'atom_codes(A, "text")',
    "catch(atom_codes(A, [a]), error(E, _), true)",
    "catch(atom_chars(A, [1]), error(E, _), true)",
    'number_codes(N, "42")',
    'number_codes(N, " 42")',
    'number_codes(N, "-1.5e3")',
    'number_codes(N, "0x1F")',
}


@pytest.mark.parametrize("depth", DEPTHS)
@pytest.mark.parametrize(("text", "queries"), CORPUS)
def test_the_tracer_finds_the_engines_solutions(text: str, queries: list[str], depth: int) -> None:
    program = Program.from_text(text, "case.pl")
    for query in queries:
        agree(program, query, depth)


# -- generated programs -----------------------------------------------------------------------
FACTS = """
f(a). f(b). f(c).
g(b). g(c). g(d).
n(a, 1). n(b, 2). n(c, 3). n(b, 4).
"""

ATOMIC = [
    "f(X)",
    "g(X)",
    "f(Y)",
    "g(Y)",
    "n(X, Y)",
    "X = a",
    "X = b",
    "Y = c",
    "X == b",
    "X \\== c",
    "X = Y",
    "!",
    "true",
    "fail",
    "throw(oops)",
    "Y is 1 / 0",
    "q(X)",
    "q(Y)",
    "call(f, X)",
    "call(n(X), Y)",
]


def goals(depth: int) -> st.SearchStrategy[str]:
    """A body goal: an atomic one, or a control construct of goals."""
    atomic = st.sampled_from(ATOMIC)
    if depth == 0:
        return atomic
    inner = goals(depth - 1)
    two = st.tuples(inner, inner)
    return st.one_of(
        atomic,
        two.map(lambda ab: f"({ab[0]}, {ab[1]})"),
        two.map(lambda ab: f"({ab[0]} ; {ab[1]})"),
        st.tuples(inner, inner, inner).map(lambda c: f"({c[0]} -> {c[1]} ; {c[2]})"),
        two.map(lambda ab: f"({ab[0]} -> {ab[1]})"),
        inner.map(lambda a: f"\\+ {a}"),
        inner.map(lambda a: f"once({a})"),
        inner.map(lambda a: f"ignore({a})"),
        inner.map(lambda a: f"call(({a}))"),
        inner.map(lambda a: f"catch(({a}), E, (E == oops -> true ; fail))"),
        inner.map(lambda a: f"catch(({a}), error(T, _), Y = T)"),
        inner.map(lambda a: f"(findall(X, ({a}), L), member(X, L))"),
        inner.map(lambda a: f"aggregate_all(count, ({a}), Y)"),
        inner.map(lambda a: f"(bagof(X, ({a}), L), member(X, L))"),
        inner.map(lambda a: f"(setof(X, Y^({a}), L), member(X, L))"),
        two.map(lambda ab: f"forall(({ab[0]}), ({ab[1]}))"),
    )


GOALS = goals(2)


def clauses(name: str) -> st.SearchStrategy[str]:
    body = GOALS
    clause = st.one_of(
        body.map(lambda b: f"{name}(X) :- {b}."),
        st.tuples(body, st.sampled_from(["a", "b", "c"])).map(
            lambda c: f"{name}({c[1]}) :- {c[0]}."
        ),
        st.sampled_from([f"{name}(a).", f"{name}(d).", f"{name}(X) :- !, X = b."]),
    )
    return st.lists(clause, min_size=1, max_size=3).map("\n".join)


@st.composite
def programs(draw: st.DrawFn) -> tuple[str, str]:
    # q/1 calls only facts; p/1 calls q/1: no recursion, every query ends
    q = draw(clauses("q")).replace("q(X)", "f(X)").replace("q(Y)", "g(Y)")
    q = q.replace("f(X) :-", "q(X) :-").replace("f(a).", "q(a).").replace("f(d).", "q(d).")
    q = q.replace("f(X) :- !", "q(X) :- !")
    p = draw(clauses("p"))
    query = draw(st.sampled_from(["p(X)", "p(a)", "p(b)", "p(d)", "q(X)", "p(X), q(X)"]))
    return FACTS + q + "\n" + p + "\n", query


def settled(examples: int) -> settings:
    return settings(
        max_examples=examples,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )


@settled(100)
@given(programs(), st.sampled_from(DEPTHS))
def test_generated_programs_explain_as_the_engine_runs_them(
    case: tuple[str, str], depth: int
) -> None:
    check_generated(case, depth)


@pytest.mark.fuzz
@settled(3_000)
@given(programs(), st.sampled_from(DEPTHS))
def test_generated_programs_explain_as_the_engine_runs_them_long(
    case: tuple[str, str], depth: int
) -> None:
    check_generated(case, depth)


def check_generated(case: tuple[str, str], depth: int) -> None:
    text, query = case
    try:
        program = Program.from_text(text, "generated.pl")
    except RuleError:
        return  # a generated clause the language refuses (a singleton in a fact, …)
    # Generated bodies test and negate unbound variables that later goals bind: an
    # instance of such a goal need not hold alone, only the clauses must fit.
    agree(program, query, depth, alone=False)
