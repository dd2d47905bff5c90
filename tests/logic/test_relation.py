"""The relation boundary: a Python relation registered in a program answers like facts."""

from __future__ import annotations

from collections.abc import Mapping

import pytest

from vrdemo.logic import Program, RuleError
from vrdemo.logic.relation import Answers, FactRelation, Pattern, Relation, weaker
from vrdemo.logic.terms import Term

EDGES = [("a", "b"), ("b", "c"), ("a", "c"), ("c", "a")]


class Edges(Relation):
    """edge(X, Y) over a list, looked up forward only: X must be bound."""

    arity = 2
    argument_names = ("From", "To")

    def __init__(self) -> None:
        self.lookups: list[tuple[Pattern, tuple[Term, ...]]] = []

    def supports(self, pattern: Pattern) -> bool:
        return pattern[0]

    def estimate(self, pattern: Pattern, fixed: Mapping[int, Term] | None = None) -> float:
        return 1.0 if all(pattern) else 2.0

    def lookup(self, pattern: Pattern, key: tuple[Term, ...]) -> Answers:
        self.lookups.append((pattern, key))
        if pattern == (True, True):
            return [()] if key in EDGES else []
        return [(y,) for x, y in EDGES if x == key[0]]


def test_a_registered_relation_answers_in_its_order() -> None:
    program = Program.from_text("two(X, Z) :- edge(X, Y), edge(Y, Z).")
    edges = Edges()
    program.register("edge", edges)
    assert program.ask("edge(a, Y)") == [{"Y": "b"}, {"Y": "c"}]
    assert program.ask("two(a, Z)") == [{"Z": "c"}, {"Z": "a"}]
    assert program.ask("edge(a, c)") == [{}]
    assert program.ask("edge(a, a)") == []


def test_a_bound_argument_no_pattern_takes_is_checked_by_the_caller() -> None:
    edges = Edges()
    assert weaker(edges, (False, True)) is None
    assert weaker(edges, (True, True)) == (True, True)
    program = Program()
    program.register("edge", edges)
    with pytest.raises(RuleError, match=r"edge/2: From \(argument 1\) must be bound"):
        program.ask("edge(X, c)")


def test_facts_are_a_relation() -> None:
    program = Program.from_text("p(a, 1). p(b, 2). p(a, 3). p(a, 1).")
    facts = program.db.get("p", 2).facts()
    assert isinstance(facts, FactRelation)
    assert facts.lookup((True, False), ("a",)) == [(1,), (3,), (1,)]  # repeats kept
    assert facts.lookup((False, True), (1.0,)) == ()  # 1.0 does not unify with 1
    assert facts.estimate((True, False)) == 2.0
    assert program.db.get("p", 2).clause_terms()[0] == (("p", "a", 1), ())


def test_a_function_and_a_relation_are_registered_the_same_way() -> None:
    program = Program()
    program.register("double", lambda x, _: [(x, 2 * x)], "+-", names=("X", "Y"))
    assert program.ask("double(3, Y)") == [{"Y": 6}]
    assert program.ask("double(3, 6)") == [{}]
    with pytest.raises(RuleError, match=r"double/2: X \(argument 1\) must be bound"):
        program.ask("double(X, 6)")
    with pytest.raises(ValueError, match="already defined"):
        program.register("length", Edges())  # a built-in
