"""ISO's control constructs: cut, once/1, ignore/1, call/N, catch/3 and throw/1, bagof/3 and
setof/3 (with ``^``); and the engine's own errors caught as ISO error terms. Their answers
against SWI-Prolog are in test_differential.py; here what a rule author relies on."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from vrdemo.logic import Program, RuleError
from vrdemo.logic.terms import IRI, String
from vrdemo.logic.values import Compound


def ask(query: str, text: str = "") -> list[dict]:
    return Program.from_text(text, "x.dl").ask(query)


def test_cut_commits_to_a_clause_and_its_first_answer() -> None:
    text = "t(X) :- member(X, [1, 2, 3]), X > 1, !.\nt(9).\n"
    assert ask("t(X)", text) == [{"X": 2}]


def test_cut_is_local_to_call_and_to_the_condition() -> None:
    text = (
        "c(X) :- call((member(X, [1, 2]), !)) ; X = z.\n"
        "d(X, Y) :- ( member(X, [1, 2]), !, X > 0 -> Y = yes ; Y = no ).\n"
    )
    assert ask("c(X)", text) == [{"X": 1}, {"X": "z"}]
    assert ask("d(X, Y)", text) == [{"X": 1, "Y": "yes"}]


def test_cut_in_a_disjunction_cuts_the_clause() -> None:
    text = "u(X) :- ( member(X, [a, b]), ! ; X = c ).\nu(d).\n"
    assert ask("u(X)", text) == [{"X": "a"}]


def test_cut_in_a_query_cuts_the_query() -> None:
    assert ask("member(X, [1, 2, 3]), !") == [{"X": 1}]


def test_a_body_of_many_cuts_and_goals_compiles() -> None:
    body = ", ".join(["!", "true"] * 150)
    assert ask("p", f"p :- {body}.\n") == [{}]


def test_a_tabled_predicate_cannot_cut() -> None:
    with pytest.raises(RuleError) as info:
        Program.from_text(":- table p/1.\np(X) :- member(X, [1, 2]), !.\n", "x.dl")
    assert info.value.headline() == (
        "x.dl:2:1: permission error: a tabled predicate cannot cut: p/1"
    )


def test_once_and_ignore() -> None:
    assert ask("once(member(X, [a, b]))") == [{"X": "a"}]
    assert ask("ignore(fail)") == [{}]


def test_call_with_added_arguments() -> None:
    assert ask("G = member(X), call(G, [c, d])") == [
        {"G": Compound("member", ("c",)), "X": "c"},
        {"G": Compound("member", ("d",)), "X": "d"},
    ]


def test_catch_takes_the_engines_own_errors_as_iso_terms() -> None:
    answers = ask("catch(X is foo + 1, error(E, _), true)")
    assert answers == [
        {"X": None, "E": Compound("type_error", ("evaluable", Compound("/", ("foo", 0))))}
    ]
    assert ask("catch(atom_length(X, 3), error(E, _), true)") == [
        {"X": None, "E": "instantiation_error"}
    ]
    assert ask("catch(no_such_thing, error(existence_error(procedure, PI), _), true)") == [
        {"PI": Compound("/", ("no_such_thing", 0))}
    ]


def test_a_rule_guards_a_foreign_predicate() -> None:
    program = Program.from_text(
        "safe(X, R) :- catch(double(X, R), error(type_error(T, V), _), R = bad(T, V)).\n"
    )

    def double(x, _):  # type: ignore[no-untyped-def]
        if not isinstance(x, int):
            from vrdemo.logic.errors import type_error

            raise type_error("integer", x, "double/2")
        yield (x, 2 * x)

    program.register("double", double, "+-")
    assert program.ask("safe(2, R)") == [{"R": 4}]
    assert program.ask("safe(a, R)") == [{"R": Compound("bad", ("integer", "a"))}]


def test_catch_is_active_only_while_its_goal_runs() -> None:
    # The goal left a choice point; a throw after the catch/3 is not caught by it.
    with pytest.raises(RuleError) as info:
        ask("catch(member(X, [1, 2]), _, true), throw(late)")
    assert info.value.kind == "unhandled exception"
    assert info.value.message == "late"
    # Backtracking into the goal makes the catch/3 active again.
    text = "r(X) :- catch((member(X, [1, 2]), (X > 1 -> throw(two) ; true)), two, X = caught).\n"
    assert ask("r(X)", text) == [{"X": 1}, {"X": "caught"}]


def test_an_uncaught_error_term_is_reported_as_its_class() -> None:
    with pytest.raises(RuleError) as info:
        ask("throw(error(type_error(integer, a), context(foo/1, _)))")
    assert info.value.kind == "type error"
    assert info.value.message == "type_error(integer,a)"


def test_budgets_are_not_caught() -> None:
    program = Program.from_text("loop :- loop.\nq :- catch(loop, _, true).\n")
    with pytest.raises(RuleError) as info:
        program.ask("q", steps=10_000)
    assert info.value.kind == "resource error"


def test_bagof_and_setof_group_by_their_free_variables() -> None:
    text = "p(b, 1). p(a, 2). p(b, 3). p(a, 2).\n"
    assert ask("bagof(Y, p(X, Y), L)", text) == [
        {"Y": None, "X": "a", "L": [2, 2]},
        {"Y": None, "X": "b", "L": [1, 3]},
    ]
    assert ask("setof(Y, X^p(X, Y), L)", text) == [{"Y": None, "X": None, "L": [1, 2, 3]}]
    assert ask("bagof(Y, p(c, Y), L)", text) == []


ground_values = st.sampled_from(
    [1, 2, 1.0, 2.0, "a", "b", IRI("a"), String("a"), ("f", 1), ("f", "a")]
)


@given(st.lists(st.tuples(ground_values, ground_values), max_size=30), st.booleans())
def test_bags_of_ground_witnesses_are_the_groups_of_the_stable_sort(
    pairs: list[tuple[object, object]], as_set: bool
) -> None:
    """The groups of ground witnesses gathered by key, then sorted (one comparison per pair
    of groups), are those of the stable sort of every solution by its witness."""
    from vrdemo.logic.aggregate import ground_groups, sorted_groups

    items = [("-", ("v", w), t) for w, t in pairs]
    if items:
        assert ground_groups(items, as_set) == sorted_groups(items, as_set)


def test_cut_and_catch_over_a_long_conjunction() -> None:
    goals = ", ".join(f"_X{i} = {i}" for i in range(300))
    assert ask(f"catch(({goals}, !, throw(done)), done, true)") == [{}]
