"""Explanations (vrdemo.logic.explain): what a proof and a failure show (the goal each attempt
stopped at, with its values), budgets and errors. That the answers and proofs are the
engine's: test_explain_differential.py."""

from __future__ import annotations

import pytest

from vrdemo.logic import BudgetExceeded, Program, RuleError
from vrdemo.logic.explain import Explanation, Failure, Proof, explain, verify
from vrdemo.logic.explain_json import explanation_json

RULES = """
big(X) :- size(X, S), S > 10.
size(a, 3).
size(b, 12).
size(c, 7).

% two ways to be good: the second gets further
good(X) :- colour(X, red).
good(X) :- size(X, S), S > 5, shape(X, round).
colour(b, blue).
shape(c, square).

safe(X) :- size(X, _), \\+ risky(X).
risky(X) :- size(X, S), S * 2 > 10.

both(X) :- size(X, S), ( S > 5 -> shape(X, round) ; shape(X, square) ).
"""


@pytest.fixture
def program() -> Program:
    return Program.from_text(RULES, "rules.dl")


def test_a_failure_names_the_goal_that_stopped_it_with_its_values(program: Program) -> None:
    explanation = explain(program, "big(a)")
    assert not explanation.holds
    failure = explanation.failure
    assert isinstance(failure, Failure) and failure.how == "clause"
    (body,) = failure.bodies
    assert (body.goals, body.furthest, body.attempts) == (2, 1, 1)
    stop = body.stops[0]
    assert stop.goal_text == "3>10"
    assert stop.bindings == {"X": "a", "S": 3}
    assert [p.goal_text for p in stop.before] == ["size(a,3)"]
    assert explanation.culprit is stop
    assert stop.owner == "big/1"
    assert body.clause is not None and (body.clause.file, body.clause.line) == ("rules.dl", 2)


def test_the_clause_that_got_furthest_comes_first(program: Program) -> None:
    explanation = explain(program, "good(c)")
    assert explanation.failure is not None
    first, second = explanation.failure.bodies
    assert first.clause is not None and first.clause.line == 9  # the second clause
    assert (first.furthest, second.furthest) == (2, 0)
    assert explanation.culprit is not None
    assert explanation.culprit.goal_text == "shape(c,round)"
    why = explanation.culprit.why
    assert why is not None and why.how == "clause" and why.unmatched == 1


def test_attempts_are_counted_where_they_stopped(program: Program) -> None:
    explanation = explain(program, "good(X)")  # no X is good
    assert explanation.failure is not None
    best = explanation.failure.bodies[0]
    # size/2 gives a, b, c: a stops at S > 5, b and c reach shape/2
    assert (best.furthest, best.attempts, best.elsewhere) == (2, 2, {1: 1})
    assert [s.bindings["X"] for s in best.stops] == ["b", "c"]
    # several attempts stopped there: the condition is that goal, not one attempt's reason
    assert explanation.culprit is best.stops[0]


def test_a_negation_that_fails_shows_the_proof_of_what_held(program: Program) -> None:
    explanation = explain(program, "safe(b)")
    culprit = explanation.culprit
    assert culprit is not None and culprit.goal_text == "\\+risky(b)"
    assert culprit.why is not None and culprit.why.how == "not"
    proof = culprit.why.detail["proof"]
    assert proof.goal_text == "risky(b)"
    comparison = proof.children[-1]
    assert comparison.goal_text == "12*2>10"
    assert comparison.detail["values"] == [24, 10]


def test_if_then_else_explains_the_branch_taken(program: Program) -> None:
    explanation = explain(program, "both(b)")  # 12 > 5, but b is not round
    failure = explanation.culprit
    assert failure is not None and failure.why is not None
    assert failure.why.how == "if"
    assert isinstance(failure.why.detail["condition"], Proof)
    then = failure.why.detail["then"]
    assert isinstance(then, Failure) and then.goal_text == "shape(b,round)"
    held = explain(program, "both(X)")
    assert held.answers == [] and held.failure is not None


def test_a_proof_is_a_tree_of_the_goals_proved(program: Program) -> None:
    explanation = explain(program, "big(X)")
    assert explanation.answers == [{"X": "b"}]
    (proof,) = explanation.proofs
    assert proof.how == "clause" and proof.goal_text == "big(b)"
    assert proof.bindings == {"X": "b", "S": 12}
    assert [c.goal_text for c in proof.children] == ["size(b,12)", "12>10"]
    assert proof.children[0].how == "clause" and proof.children[1].how == "builtin"
    assert verify(program, proof) is None
    wrong = Proof(("big", "a"), "clause", None, proof.clause, {}, proof.children)
    assert verify(program, wrong) is wrong


def test_allen_relations_say_the_intervals_and_the_relation_that_holds() -> None:
    program = Program.from_text("p(A, B) :- comp_duringI(A, B).")
    explanation = explain(program, "p([1, 4], [2, 5])")
    culprit = explanation.culprit
    assert culprit is not None and culprit.why is not None
    assert culprit.why.how == "allen"
    assert culprit.why.detail["intervals"] == [[1, 4], [2, 5]]
    assert culprit.why.detail["holds"] == ["overlaps"]
    (proof,) = explain(program, "p([2, 3], [1, 5])").proofs
    assert proof.children[0].detail["holds"] == ["during"]


def test_foreign_predicates_say_what_they_returned() -> None:
    program = Program.from_text("flat(X) :- flip(X, F), F == @false.")

    def flip(x: object, f: object) -> list[tuple[object, bool]]:
        return [(x, x == "pancake")]

    program.register("flip", flip, "+-", names=("Thing", "Flipped"))
    explanation = explain(program, "flat(pancake)")
    culprit = explanation.culprit
    assert culprit is not None and culprit.goal_text == "@true== @false"
    assert culprit.before[0].how == "foreign"
    assert culprit.before[0].detail["returned"] == {"Flipped": True}
    # a bound output: what it returned all the same
    direct = explain(program, "flip(pancake, @false)")
    assert direct.failure is not None and direct.failure.detail["returned"] == [{"Flipped": True}]


def test_aggregates_keep_the_first_solutions_and_explain_none() -> None:
    program = Program.from_text(
        "n(1). n(2). n(3). n(4). n(5). n(6). n(7).\n"
        "total(S) :- aggregate_all(sum(X), n(X), S).\n"
        "least(M) :- aggregate_all(min(X), (n(X), X > 9), M).\n"
    )
    (proof,) = explain(program, "total(S)", solutions=3).proofs
    aggregate = proof.children[0]
    assert aggregate.how == "aggregate"
    assert aggregate.detail["solutions"] == 7 and len(aggregate.children) == 3
    explanation = explain(program, "least(M)")
    *_, (_, aggregate_stop), (body, last) = explanation.near_miss
    why = aggregate_stop.why
    assert why is not None and why.how == "aggregate" and why.detail["solutions"] == 0
    assert why.detail["failure"].how == "and"
    # each of the 7 attempts stopped at X > 9: the path ends there, at the first of them
    assert body is not None and body.attempts == 7 and last.goal_text == "1>9"


def test_the_depth_bounds_what_is_opened() -> None:
    program = Program.from_text(
        "down(0).\ndown(N) :- N > 0, M is N - 1, down(M).\ndeep(N) :- down(N), fail.\n"
    )
    (proof,) = explain(program, "down(100000)", depth=3).proofs  # the engine does the rest
    depth = 0
    while proof.how == "clause":
        depth += 1
        proof = proof.children[-1]
    assert depth == 3 and proof.how == "engine"
    explanation = explain(program, "deep(3)", depth=0)
    assert explanation.failure is not None and explanation.failure.how == "engine"
    with pytest.raises(ValueError, match="depth"):
        explain(program, "down(1)", depth=1000)


def test_budgets_are_kept_and_errors_point_at_their_goal() -> None:
    program = Program.from_text(
        "loop(N) :- M is N + 1, loop(M).\nbad(X) :- X is foo + 1.\n", "r.dl"
    )
    with pytest.raises(BudgetExceeded):
        explain(program, "loop(0)", steps=1000)
    with pytest.raises(BudgetExceeded):
        explain(program, "loop(0)", seconds=0.2)
    with pytest.raises(RuleError) as raised:
        explain(program, "bad(X)")
    assert raised.value.kind == "type error"
    assert raised.value.location is not None and raised.value.location.line == 2


def test_long_lists_are_copied_without_recursion() -> None:
    program = Program()
    points = list(range(50_000))
    program.add_fact("track", points)
    program.consult_text("long(L) :- track(L), length(L, N), N > 60000.")
    explanation = explain(program, "long(L)")
    assert explanation.culprit is not None
    assert explanation.culprit.goal_text == "50000>60000"
    assert len(str(explanation)) < 20_000  # printed cut short


def test_the_text_and_the_json_say_the_same(program: Program) -> None:
    explanation: Explanation = explain(program, "good(c)")
    text = str(explanation)
    assert "does not hold" in text and "shape(c,round)" in text and "rules.dl:9" in text
    data = explanation_json(explanation)
    assert data["holds"] is False
    assert data["path"][-1]["goal"] == "shape(c,round)"
    assert data["failure"]["bodies"][0]["clause"] == {"file": "rules.dl", "line": 9, "column": 1}
    held = explanation_json(explain(program, "big(X)"))
    assert held["answers"] == [{"X": "b"}]
    assert held["proofs"][0]["children"][1]["detail"] == {}
