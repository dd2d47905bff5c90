"""Every built-in of docs/rules.md "Built-in predicates", with its answers (and their order)
and its edge cases."""

from __future__ import annotations

import math

import pytest
from answers import shown

from vrdemo.logic import Program


def ask(query: str, text: str = "") -> list[dict[str, object]]:
    """The answers, compound values as their text."""
    return [shown(answer) for answer in Program.from_text(text).ask(query)]


def values(query: str, var: str = "X", text: str = "") -> list[object]:
    return [answer[var] for answer in ask(query, text)]


def holds(query: str, text: str = "") -> bool:
    return bool(ask(query, text))


# -- unification and comparison -----------------------------------------------------------
@pytest.mark.parametrize(
    ("query", "expected"),
    [
        ("a = a", True),
        ("a = b", False),
        ("f(X, b) = f(a, Y)", True),
        ("f(X, X) = f(a, b)", False),
        ("[H|T] = [1, 2]", True),
        ("1 = 1.0", False),
        ('"a" = a', False),
        ("a \\= b", True),
        ("a \\= a", False),
        ("f(X) \\= f(1)", False),
        ("X == X", True),
        ("X == Y", False),
        ("f(a) == f(a)", True),
        ("1 == 1.0", False),
        ("X \\== Y", True),
        ("a \\== a", False),
    ],
)
def test_unification_and_identity(query: str, expected: bool) -> None:
    assert holds(query) is expected


def test_unification_binds_and_failed_unification_binds_nothing() -> None:
    assert ask("f(X, b) = f(a, Y)") == [{"X": "a", "Y": "b"}]
    assert ask("f(X, b) = f(a, c) ; X = none") == [{"X": "none"}]
    assert ask("X \\= a ; true") == [{"X": None}]  # \= never binds


@pytest.mark.parametrize(
    ("query", "expected"),
    [
        ("1 < 2", True),
        ("2 < 1", False),
        ("2 =< 2", True),
        ("3 =< 2", False),
        ("3 > 2.5", True),
        ("2 > 2", False),
        ("2 >= 2.0", True),
        ("1 >= 2", False),
        ("1 =:= 1.0", True),
        ("1 + 1 =:= 2", True),
        ("1 =:= 2", False),
        ("1 =\\= 2", True),
        ("1.0 =\\= 1", False),
        ("2 * 3 > 5", True),
    ],
)
def test_arithmetic_comparison_evaluates_both_sides(query: str, expected: bool) -> None:
    assert holds(query) is expected


# -- is/2 ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("expression", "value"),
    [
        ("1 + 2 * 3", 7),
        ("7 / 2", 3.5),
        ("8 / 2", 4),
        ("7.0 / 2", 3.5),
        ("7 // 2", 3),
        ("-7 // 2", -3),
        ("-7 mod 2", 1),
        ("7 mod -2", -1),
        ("-7 rem 2", -1),
        ("2 ** 3", 8),
        ("2 ** -1", 0.5),
        ("2 ^ 10", 1024),
        ("2.0 ** 2", 4.0),
        ("abs(-3)", 3),
        ("sign(-2.5)", -1.0),
        ("min(2, 3)", 2),
        ("max(2, 3.5)", 3.5),
        ("sqrt(16)", 4.0),
        ("truncate(-3.7)", -3),
        ("floor(-3.5)", -4),
        ("ceiling(2.1)", 3),
        ("round(2.5)", 3),
        ("round(-2.5)", -3),
        ("integer(2.5)", 3),
        ("float(3)", 3.0),
        ("5 >> 1", 2),
        ("1 << 4", 16),
        ("6 /\\ 3", 2),
        ("6 \\/ 3", 7),
        ("6 xor 3", 5),
        ("- (3)", -3),
        ("10 - 2 - 3", 5),
    ],
)
def test_is_evaluates(expression: str, value: object) -> None:
    (result,) = values(f"X is {expression}")
    assert result == value
    assert type(result) is type(value)


def test_is_with_bound_left_side_compares() -> None:
    assert holds("3 is 1 + 2")
    assert not holds("3.0 is 1 + 2")  # is unifies: 3.0 and 3 do not unify


def test_is_evaluates_bound_variables() -> None:
    assert values("Y = 4, X is Y * Y + 1") == [17]


def test_constants_pi_and_e() -> None:
    assert values("X is pi") == [math.pi]
    assert values("X is e") == [math.e]


# -- findall, aggregate_all, forall --------------------------------------------------------
SCORES = "s(ann, 3). s(bob, 5). s(cat, 5). s(dan, 1.5)."


def test_findall_collects_in_order_and_copies() -> None:
    assert values("findall(N-S, s(N, S), X)", text=SCORES) == [
        ["ann-3", "bob-5", "cat-5", "dan-1.5"]
    ]
    assert values("findall(N, fail, X)") == [[]]
    assert values("findall(Y, member(Y, [a, b]), X)") == [["a", "b"]]
    assert ask("findall(Y, member(Y, [a]), _), var(Y)") == [{"Y": None}]  # Y stays unbound


def test_findall_unifies_its_result() -> None:
    assert values("findall(Y, member(Y, [1, 2]), [X|_])") == [1]
    assert ask("findall(Y, member(Y, [1, 2]), [2])") == []


@pytest.mark.parametrize(
    ("spec", "result"),
    [
        ("count", 4),
        ("count(N)", 4),
        ("sum(S)", 14.5),
        ("max(S)", 5),
        ("min(S)", 1.5),
        ("bag(N)", ["ann", "bob", "cat", "dan"]),
        ("set(S)", [1.5, 3, 5]),
        ("max(S, N)", "max(5,bob)"),
        ("min(S, N)", "min(1.5,dan)"),
    ],
)
def test_aggregate_all(spec: str, result: object) -> None:
    assert values(f"aggregate_all({spec}, s(N, S), X)", text=SCORES) == [result]


@pytest.mark.parametrize(
    ("spec", "result"),
    [("count", [0]), ("sum(S)", [0]), ("bag(S)", [[]]), ("set(S)", [[]]), ("max(S)", [])],
)
def test_aggregate_all_of_no_solutions(spec: str, result: list[object]) -> None:
    assert values(f"aggregate_all({spec}, fail, X)") == result
    assert values(f"aggregate_all({spec}, s(nobody, S), X)", text=SCORES) == result


def test_aggregate_all_sum_of_integers_stays_integer() -> None:
    assert values("aggregate_all(sum(X), member(X, [1, 2, 3]), S)", "S") == [6]


def test_aggregate_all_set_sorts_and_removes_duplicates_in_standard_order() -> None:
    query = 'aggregate_all(set(X), member(X, [b, 2, "s", a, 1.0, 2, f(x), b]), S)'
    assert values(query, "S") == [[1.0, 2, "s", "a", "b", "f(x)"]]


def test_forall() -> None:
    assert holds("forall(member(X, [1, 2, 3]), X > 0)")
    assert not holds("forall(member(X, [1, -2, 3]), X > 0)")
    assert holds("forall(fail, fail)")
    assert ask("forall(member(X, [1]), true)") == [{"X": None}]  # binds nothing


# -- lists ---------------------------------------------------------------------------------
def test_length() -> None:
    assert values("length([a, b, c], X)") == [3]
    assert values("length([], X)") == [0]
    assert [len(x) for x in values("length(X, 2)")] == [2]  # type: ignore[arg-type]
    assert ask("length([a|T], 3), T = [b, c]") == [{"T": ["b", "c"]}]
    assert not holds("length([a], 2)")
    first = Program.from_text("").solve("length(L, N)")
    assert [next(first)["N"] for _ in range(4)] == [0, 1, 2, 3]


def test_member() -> None:
    assert values("member(X, [c, a, b, a])") == ["c", "a", "b", "a"]
    assert holds("member(b, [a, b])")
    assert not holds("member(z, [a, b])")
    assert not holds("member(_, [])")
    assert ask("member(f(X), [g(1), f(2), f(3)])") == [{"X": 2}, {"X": 3}]


def test_append() -> None:
    assert values("append([1, 2], [3], X)") == [[1, 2, 3]]
    assert ask("append(X, Y, [1, 2])") == [
        {"X": [], "Y": [1, 2]},
        {"X": [1], "Y": [2]},
        {"X": [1, 2], "Y": []},
    ]
    assert values("append(X, [c], [a, b, c])") == [["a", "b"]]
    assert not holds("append(_, [z], [a, b])")


def test_nth0() -> None:
    assert values("nth0(1, [a, b, c], X)") == ["b"]
    assert ask("nth0(I, [a, b, a], a)") == [{"I": 0}, {"I": 2}]
    assert ask("nth0(I, [x, y], E)") == [{"I": 0, "E": "x"}, {"I": 1, "E": "y"}]
    assert not holds("nth0(5, [a], _)")
    assert not holds("nth0(-1, [a], _)")


def test_last() -> None:
    assert values("last([1, 2, 3], X)") == [3]
    assert not holds("last([], _)")


def test_msort_keeps_duplicates_in_standard_order() -> None:
    query = 'msort([c, b, 2, "s", 1.0, f(a), 1, b, [x], g(a, b)], X)'
    assert values(query) == [[1.0, 1, 2, "s", "b", "b", "c", "f(a)", ["x"], "g(a,b)"]]
    assert values("msort([], X)") == [[]]


@pytest.mark.parametrize(
    "items",
    [
        ["b", "a", "c", "a"],  # atoms only, sorted natively
        [3, -1, 2, 3, 0],  # integers only, sorted natively
        [2, 1.0, 1, 2.0],  # a float before an integer of its value: by comparisons
        ['"b"', "a", '"a"'],  # strings before atoms
    ],
)
def test_sorting_atoms_or_integers_natively_is_the_standard_order(items: list[object]) -> None:
    from vrdemo.logic.order import sort_key, sorted_unique, standard_sorted
    from vrdemo.logic.terms import IRI, String

    terms = [String(t[1:-1]) if type(t) is str and t.startswith('"') else t for t in items]
    terms += [IRI("http://x.org/#b"), "http://x.org/#b", IRI("http://x.org/#a")]
    by_compare = sorted(terms, key=sort_key)
    assert standard_sorted(terms) == by_compare
    assert [type(t) for t in standard_sorted(terms)] == [type(t) for t in by_compare]  # stable
    unique = [
        t for i, t in enumerate(by_compare) if i == 0 or sort_key(by_compare[i - 1]) != sort_key(t)
    ]
    assert sorted_unique(terms) == unique


def test_between() -> None:
    assert values("between(1, 4, X)") == [1, 2, 3, 4]
    assert values("between(3, 2, X)") == []
    assert holds("between(1, 3, 2)")
    assert not holds("between(1, 3, 5)")
    lazy = Program.from_text("").solve("between(1, inf, X)")
    assert [next(lazy)["X"] for _ in range(3)] == [1, 2, 3]


# -- type tests ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("test", "yes", "no"),
    [
        ("var", ["_"], ["a", "1", "f(_)"]),
        ("nonvar", ["a", "1", "f(_)"], ["_"]),
        ("atom", ["a", "'A b'", "rdf:type"], ["1", '"a"', "f(a)", "[]", "_"]),
        ("number", ["1", "2.5", "-3"], ["a", '"1"', "_"]),
        ("integer", ["1", "-3"], ["1.0", "a"]),
        ("float", ["1.0"], ["1", "a"]),
        ("atomic", ["a", "1", '"s"', "[]"], ["f(a)", "[a]", "_"]),
        ("compound", ["f(a)", "[a]", "a-b"], ["a", "1", "[]", "_"]),
        ("callable", ["a", "f(a)"], ["1", "_", '"s"']),
        ("is_list", ["[]", "[a, b]"], ["[a|_]", "a", "_"]),
        ("string", ['"s"'], ["s", "1"]),
        ("ground", ["f(a, [b])", "a"], ["f(_)", "[a|_]"]),
    ],
)
def test_type_tests(test: str, yes: list[str], no: list[str]) -> None:
    assert [arg for arg in yes if not holds(f"{test}({arg})")] == []
    assert [arg for arg in no if holds(f"{test}({arg})")] == []
