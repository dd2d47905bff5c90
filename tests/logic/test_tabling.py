"""Tabled predicates: set semantics, termination on left and mutual recursion, long chains."""

from __future__ import annotations

from vrdemo.logic import Program


def answer_set(program: Program, query: str, *names: str) -> set[tuple[object, ...]]:
    return {tuple(a[n] for n in names) for a in program.ask(query)}


CYCLE = """
:- table path/2.
path(X, Y) :- edge(X, Y).
path(X, Y) :- path(X, Z), edge(Z, Y).
edge(a, b). edge(b, c). edge(c, a). edge(c, d).
"""


def test_left_recursion_terminates_on_a_cycle() -> None:
    program = Program.from_text(CYCLE)
    assert answer_set(program, "path(a, Y)", "Y") == {("a",), ("b",), ("c",), ("d",)}
    assert answer_set(program, "path(d, Y)", "Y") == set()
    assert len(program.ask("path(X, Y)")) == 12  # a, b, c reach all four; d reaches none


def test_answers_are_a_set() -> None:
    text = """
    :- table p/1.
    p(X) :- member(X, [b, a, b, c, a, a]).
    p(a).
    """
    answers = [a["X"] for a in Program.from_text(text).ask("p(X)")]
    assert sorted(answers) == ["a", "b", "c"]


def test_bound_and_unbound_calls_agree() -> None:
    program = Program.from_text(CYCLE)
    everything = answer_set(program, "path(X, Y)", "X", "Y")
    for x in "abcd":
        assert answer_set(program, f"path({x}, Y)", "Y") == {
            (y,) for (x2, y) in everything if x2 == x
        }


def test_right_recursion_and_double_recursion() -> None:
    text = """
    :- table r/2, d/2.
    r(X, Y) :- e(X, Y).
    r(X, Y) :- e(X, Z), r(Z, Y).
    d(X, Y) :- e(X, Y).
    d(X, Y) :- d(X, Z), d(Z, Y).
    e(1, 2). e(2, 3). e(3, 1). e(3, 4).
    """
    program = Program.from_text(text)
    expected = {(x, y) for x in (1, 2, 3) for y in (1, 2, 3, 4)}
    assert answer_set(program, "r(X, Y)", "X", "Y") == expected
    assert answer_set(program, "d(X, Y)", "X", "Y") == expected


def test_mutual_recursion() -> None:
    text = """
    :- table even/1, odd/1.
    even(0).
    even(N) :- odd(M), M < 20, N is M + 1.
    odd(N) :- even(M), M < 20, N is M + 1.
    """
    program = Program.from_text(text)
    assert answer_set(program, "even(X)", "X") == {(n,) for n in range(0, 21, 2)}
    assert answer_set(program, "odd(X)", "X") == {(n,) for n in range(1, 21, 2)}


def test_mutual_left_recursion_through_two_predicates() -> None:
    text = """
    :- table a/2, b/2.
    a(X, Y) :- b(X, Y).
    a(X, Y) :- b(X, Z), e(Z, Y).
    b(X, Y) :- e(X, Y).
    b(X, Y) :- a(X, Z), e(Z, Y).
    e(1, 2). e(2, 3). e(3, 1).
    """
    program = Program.from_text(text)
    everything = {(x, y) for x in (1, 2, 3) for y in (1, 2, 3)}
    assert answer_set(program, "a(X, Y)", "X", "Y") == everything
    assert answer_set(program, "b(1, Y)", "Y") == {(1,), (2,), (3,)}


# Three mutually recursive tables, each rule ending in `true` (not Datalog, so top-down).
# Before each waiting table was refilled at most once per pass of its leader, every call of
# a waiting table ran its clauses again: this took over a million steps (7 s) for 20 answers.
NESTED_GROUP = """
:- table t0/2, t1/2, t2/2.
e(4, 0). e(2, 4). e(2, 2). e(3, 2). e(1, 0). e(0, 3). e(3, 0).
t0(X, Y) :- e(X, Y).
t0(X, Y) :- t0(X, Z0), t2(Z0, Z1), t0(Z1, Y), X \\== Y, true.
t0(X, Y) :- t0(X, Z0), e(Z0, Y), X =:= Y, true.
t1(X, Y) :- e(X, Y).
t1(X, Y) :- t1(X, Z0), t0(Z0, Z1), t2(Z1, Y), X \\== Y, true.
t2(X, Y) :- e(X, Y).
t2(X, Y) :- t0(X, Z0), t0(Z0, Y), true.
"""


def test_a_group_of_mutually_recursive_tables_fills_each_once_per_pass() -> None:
    top_down = Program.from_text(NESTED_GROUP)
    datalog = Program.from_text(NESTED_GROUP.replace(", true.", "."))  # set-at-a-time
    for query in ("t0(X, Y)", "t1(X, Y)", "t2(X, Y)", "t1(2, Y)"):
        expected = {tuple(sorted(a.items())) for a in datalog.ask(query)}
        assert expected
        got = {tuple(sorted(a.items())) for a in top_down.ask(query, steps=50_000)}
        assert got == expected, query


def test_same_generation_with_a_symmetric_rule() -> None:
    text = """
    :- table sg/2.
    sg(X, X) :- person(X).
    sg(X, Y) :- sg(Y, X).
    sg(X, Y) :- parent(X, P), sg(P, Q), parent(Y, Q).
    person(ann). person(bob). person(cat). person(dan).
    parent(bob, ann). parent(cat, ann). parent(dan, bob).
    """
    program = Program.from_text(text)
    pairs = answer_set(program, "sg(X, Y)", "X", "Y")
    assert ("bob", "cat") in pairs
    assert ("cat", "bob") in pairs
    assert ("dan", "cat") not in pairs
    assert all((y, x) in pairs for x, y in pairs)


def test_tabled_predicate_used_under_negation_and_findall() -> None:
    program = Program.from_text(
        CYCLE + "unreachable(X, Y) :- edge(X, _), edge(Y, _), \\+ path(X, Y).\n"
    )
    assert program.ask("unreachable(X, Y)") == []
    assert program.ask("\\+ path(d, a)") == [{}]
    (answer,) = program.ask("findall(Y, path(c, Y), L), msort(L, S)")
    assert answer["S"] == ["a", "b", "c", "d"]


def test_long_chain_left_recursion() -> None:
    edges = "".join(f"edge({i}, {i + 1}).\n" for i in range(2000))
    program = Program.from_text(
        CYCLE.replace("edge(a, b). edge(b, c). edge(c, a). edge(c, d).", edges)
    )
    assert program.ask("aggregate_all(count, path(0, _), N)") == [{"N": 2000}]
    assert program.ask("path(0, 2000)") == [{}]


def test_long_chain_right_recursion() -> None:
    text = ":- table r/2.\nr(X, Y) :- e(X, Y).\nr(X, Y) :- e(X, Z), r(Z, Y).\n"
    program = Program.from_text(text + "".join(f"e({i}, {i + 1}).\n" for i in range(500)))
    assert program.ask("aggregate_all(count, r(0, _), N)") == [{"N": 500}]
    assert program.ask("aggregate_all(count, r(250, _), N)") == [{"N": 250}]


def test_tables_are_renewed_when_facts_are_added() -> None:
    program = Program.from_text(CYCLE)
    assert answer_set(program, "path(d, Y)", "Y") == set()
    program.add_fact("edge", "d", "e")
    assert answer_set(program, "path(d, Y)", "Y") == {("e",)}


def test_tabled_answers_with_compound_and_mixed_values() -> None:
    text = """
    :- table t/1.
    t(f(1)). t(f(1.0)). t("s"). t(s). t([a]). t(f(1)).
    """
    answers = Program.from_text(text).ask("t(X)")
    assert sorted(map(str, (a["X"] for a in answers))) == sorted(
        ["f(1)", "f(1.0)", "s", "s", "['a']"]
    )
    assert len(answers) == 5  # 1 and 1.0, "s" and s are different answers
