"""The set-at-a-time evaluator gives the top-down engine's answers, in the same order.

Every query is asked twice: by ``Program.ask`` (set-at-a-time where the analysis takes it) and
by the top-down engine alone (the reference). Generated programs (hypothesis) cover joins,
comparisons, negation, aggregates, if-then-else and disjunction over generated facts.
"""

from __future__ import annotations

import linecache
import traceback
from collections.abc import Sequence
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from top_down import top_down

from vrdemo.logic import Program, RuleError


def setwise(program: Program, query: str) -> list[dict[str, Any]]:
    goal, names, loc = program.prepare(query)
    from vrdemo.logic.engine import Budget

    found, _ = program.ask_setwise(goal, names, loc, Budget())
    assert found is not None, program.explain(query)
    return found


FACTS = """
edge(a, b). edge(b, c). edge(a, c). edge(c, d). edge(d, a). edge(b, b).
label(a, 1). label(b, 2). label(c, 2). label(d, 3.0). label(e, "s").
start(a, 0.5, 2). start(b, 1, 4). start(c, 3, 5). start(d, 6, 7).
"""

RULES = (
    FACTS
    + """
two(X, Z) :- edge(X, Y), edge(Y, Z).
loopy(X) :- edge(X, X).
weight(X, W) :- label(X, L), W is L * 2.
heavy(X) :- weight(X, W), W > 3.
no_out(X) :- label(X, _), \\+ edge(X, _).
out_count(X, N) :- label(X, _), aggregate_all(count, edge(X, _), N).
out_sum(X, S) :- label(X, _), aggregate_all(sum(L), (edge(X, Y), label(Y, L)), S).
out_bag(X, B) :- label(X, _), aggregate_all(bag(Y), edge(X, Y), B).
out_set(X, B) :- label(X, _), aggregate_all(set(Y-L), (edge(X, Y), label(Y, L)), B).
out_max(X, M) :- label(X, _), aggregate_all(max(L), (edge(X, Y), label(Y, L)), M).
out_witness(X, M) :- label(X, _), aggregate_all(max(L, Y), (edge(X, Y), label(Y, L)), M).
firsts(X, L) :- label(X, _), findall(Y, two(X, Y), L).
first_next(X, Y) :- label(X, _), ( edge(X, Y) -> true ; Y = none ).
either(X, Y) :- ( edge(X, Y) ; label(X, Y) ).
kind(X, K) :- label(X, L), ( integer(L) -> K = int ; float(L) -> K = float ; K = other ).
all_labelled(X) :- label(X, _), forall(edge(X, Y), label(Y, _)).
before_next(X, Y) :- edge(X, Y), start(X, S1, E1), start(Y, S2, _), E1 < S2, S1 < E1.
during_list(X, Y) :- start(X, A, B), start(Y, C, D), during([A, B], [C, D]).
pair(X-Y) :- edge(X, Y).
size(X, N) :- firsts(X, L), length(L, N).
member_of(X, Y) :- firsts(X, L), member(Y, L).
total([], 0).
total([X|Xs], S) :- label(X, L), total(Xs, S0), S is S0 + L.
numbers_total(T) :- findall(X, (label(X, L), number(L)), Xs), total(Xs, T).
labels_total(T) :- findall(X, label(X, _), Xs), total(Xs, T).
products([], 0).
products([X-Y|Ps], S) :- label(X, A), label(Y, B), products(Ps, S0), S is S0 + A * B.
edges_product(S) :- findall(X-Y, (edge(X, Y), X \\== Y), Ps), products(Ps, S).
kids_set(X, L) :- label(X, _), setof(Y, edge(X, Y), L).
kids_bag(X, L) :- label(X, _), bagof(Y, edge(X, Y), L).
grandkids(X, L) :- label(X, _), setof(Z, Y^(edge(X, Y), edge(Y, Z)), L).
no_kids(X) :- label(X, _), setof(Y, edge(X, Y), []).
kids_of_any(X, L) :- setof(Y, edge(X, Y), L).
halves(X, L) :- label(X, W), setof(H, Y^(edge(X, Y), H is 1 / (W - 2)), L).
"""
)

QUERIES = [
    "two(X, Z)",
    "two(a, Z)",
    "two(X, c)",
    "loopy(X)",
    "weight(X, W)",
    "heavy(X)",
    "no_out(X)",
    "out_count(X, N)",
    "out_sum(X, S)",
    "out_bag(X, B)",
    "out_set(X, B)",
    "out_max(X, M)",
    "out_witness(X, M)",
    "firsts(X, L)",
    "first_next(X, Y)",
    "either(X, Y)",
    "kind(X, K)",
    "all_labelled(X)",
    "before_next(X, Y)",
    "during_list(X, Y)",
    "pair(P)",
    "pair(a-Y)",
    "size(X, N)",
    "member_of(X, Y)",
    "edge(X, Y), \\+ edge(Y, X)",
    "findall(X-Y, (edge(X, Y), X @< Y), L)",
    "aggregate_all(count, two(_, _), N)",
    "label(X, L), L =:= 2",
    "label(X, L), L == 2",
    'label(X, "s")',
    "label(X, 3)",
    "label(X, 3.0)",
    "numbers_total(T)",
    "labels_total(T)",
    "edges_product(S)",
    "total([a, b, c], S)",
    "products([a-b, c-d], S)",
    # setof/bagof where their free variables are bound: one group (an aggregate that fails
    # on [])
    "kids_set(X, L)",
    "kids_bag(X, L)",
    "grandkids(X, L)",
    "no_kids(X)",
    "label(X, _), bagof(Y, edge(X, Y), [b|T])",
    "label(X, _), setof(Y-W, (edge(X, Y), label(Y, W)), L)",
    # grouped by their free variables unbound here: a group per value, in standard order
    "kids_of_any(X, L)",
    "setof(X, label(X, _), L)",  # the anonymous variable is free: a group per label
    "bagof(Y, edge(X, Y), L)",
    "bagof(X, label(X, L), Xs)",  # 1, 2 (b and c), 3.0, "s": numbers, then the string
    "bagof(L, label(X, L), Ls)",
    "setof(Y, X^edge(X, Y), L)",
    "bagof(Z, (edge(X, Y), edge(Y, Z)), L)",  # grouped by X and Y
    "label(X, _), bagof(Z, (edge(X, Y), edge(Y, Z)), L)",  # by Y, for each X
    "bagof(Y, edge(X, Y), [b|T])",
    "bagof(Y, (edge(X, Y), X == e), L)",  # no answer: no group, it fails
    "setof(X-Y, edge(X, Y), L)",
    # nested: each group of the inner bagof in the outer's goal
    "setof(N-X, Y^Ys^(bagof(Y, edge(X, Y), Ys), length(Ys, N)), L)",
    "bagof(X, Y^Ys^(bagof(Y, edge(X, Y), Ys), length(Ys, N)), L)",  # by N, inner by X
    "X^edge(X, Y)",  # V^G outside bagof/setof is G
    # atom_concat/3 in each mode, row by row by the built-in's own function
    "label(X, L), atom_concat(X, L, Y)",  # numbers and a string as text
    "label(X, _), atom_concat(a, R, X)",
    "label(X, _), atom_concat(P, c, X)",
    "label(X, _), atom_concat(X, X, Y), atom_concat(P, S, Y)",  # every split
    "label(X, _), atom_concat(X, b, ab)",
    "between(1, 3, N), between(N, 3, M)",
]


def outcome(run: Any) -> Any:
    """The answers, or the error raised (its kind and message: the places may differ when
    the set-at-a-time evaluator meets a bad row before the top-down engine does)."""
    try:
        return run()
    except RuleError as error:
        return ("error", error.kind, error.message)


@pytest.mark.parametrize("query", QUERIES)
def test_the_answers_of_the_top_down_engine_in_its_order(query: str) -> None:
    program = Program.from_text(RULES)
    expected = outcome(lambda: top_down(program, query))
    assert outcome(lambda: setwise(program, query)) == expected
    assert outcome(lambda: program.ask(query)) == expected


@pytest.mark.parametrize(
    "query",
    [
        "kids_of_any(X, L)",  # X is free in setof/3's goal: a group per X
        "setof(X, label(X, _), L)",  # so is the anonymous variable: a group per label
        "halves(X, L)",  # set-at-a-time, until the division by zero
    ],
)
def test_setof_grouping_by_a_free_variable_and_its_errors_are_the_engines(query: str) -> None:
    program = Program.from_text(RULES)
    assert outcome(lambda: program.ask(query)) == outcome(lambda: top_down(program, query))
    plan = program.explain(query)
    assert plan.splitlines()[0].endswith(": set-at-a-time")
    if query != "halves(X, L)":
        assert "[grouped by " in plan and "[each group in turn, in the standard order of " in plan


def test_a_built_in_s_error_on_a_row_is_the_engines() -> None:
    program = Program.from_text(RULES)
    query = "edge(X, Y), atom_concat(X, f(Y), Z)"
    expected = outcome(lambda: top_down(program, query))
    assert expected[0] == "error"
    assert outcome(lambda: program.ask(query)) == expected


@pytest.mark.parametrize(
    "query",
    [
        # the inner template's variable stays free in the outer's goal (unbound: a
        # witness with a variable), which only the top-down engine groups
        "setof(X-Ls, setof(Y, edge(X, Y), Ls), L)",
        "bagof(N, Y^(edge(X, Y), bagof(Z, edge(Y, Z), Zs), length(Zs, N)), L)",
        "bagof(X, member(X, [Y, Z, Y]), L)",
    ],
)
def test_a_group_whose_witness_is_not_ground_is_the_top_down_engines(query: str) -> None:
    program = Program.from_text(RULES)
    assert outcome(lambda: program.ask(query)) == outcome(lambda: top_down(program, query))


RECURSIVE = """
path(X, Y) :- edge(X, Y).
path(X, Y) :- edge(X, Z), path(Z, Y).
"""

DAG = "edge(a, b). edge(b, c). edge(a, d). edge(d, c). edge(c, e). edge(b, e).\n"


@pytest.mark.parametrize(
    "query",
    [
        "path(a, Y)",
        "path(X, e)",
        "path(X, Y)",
        "findall(X-N, (edge(X, _), aggregate_all(count, path(X, _), N)), L)",
        "edge(X, _), \\+ path(X, c)",
    ],
)
def test_a_predicate_that_calls_itself_is_set_at_a_time(query: str) -> None:
    program = Program.from_text(DAG + RECURSIVE)
    assert "path/2 (" in program.explain(query)  # planned, for each pattern it is called with
    assert program.ask(query) == top_down(program, query)  # the same answers, in order


def test_a_cycle_in_the_data_is_the_top_down_engines_to_decide() -> None:
    program = Program.from_text(FACTS + RECURSIVE)  # edge/2 has a cycle
    # a first answer is enough: the engine finds it (the plan recurses without end)
    assert program.ask("\\+ path(a, d)") == []
    # all answers: only a budget stops the engine, and the same budget stops it
    with pytest.raises(RuleError, match="budget of 5000 steps"):
        program.ask("path(a, Y), Y == d", steps=5000)


def test_recursion_through_another_predicate_is_left_to_the_top_down_engine() -> None:
    program = Program.from_text(
        DAG + "path(X, Y) :- edge(X, Y).\npath(X, Y) :- edge(X, Z), via(Z, Y).\n"
        "via(Z, Y) :- path(Z, Y).\nvia(Z, Y) :- edge(Y, Z)."
    )
    assert "path/2: top-down: recursive" in program.explain("path(a, Y)")
    assert program.ask("path(a, Y)") == top_down(program, "path(a, Y)")


def test_computed_predicates_are_asked_once_per_goal_with_every_key() -> None:
    batches: list[list[tuple[Any, ...]]] = []

    def double(calls: list[tuple[Any, ...]]) -> Sequence[Sequence[tuple[Any, ...]]]:
        batches.append(list(calls))
        return [[(x, 2 * x)] for x, _ in calls]

    program = Program.from_text(
        FACTS + "doubled(X, D) :- label(X, L), integer(L), double(L, D).\n"
        "both(X, D) :- doubled(X, D), double(D, _)."
    )
    program.register("double", lambda x, y: double([(x, y)])[0], "+-", batch=double)
    assert program.ask("both(X, D)") == [
        {"X": "a", "D": 2},
        {"X": "b", "D": 4},
        {"X": "c", "D": 4},
    ]
    # each distinct key once in the query: double(2, _) is known from the first batch
    assert batches == [[(1, None), (2, None)], [(4, None)]]


def test_a_body_is_reordered_only_where_order_cannot_show() -> None:
    program = Program.from_text(
        FACTS + "big(X) :- label(X, _), edge(_, Y), label(Y, _), edge(X, Y).\n"
        "has_big(X) :- label(X, _), ( big(X) -> true ; fail )."
    )
    text = program.explain("has_big(X)")
    # Under the if-then-else's condition (it binds nothing used after it), edge(X, Y) with
    # X bound is looked up before the scan of every edge.
    condition = text[text.index("if big(X)") :]
    assert condition.index("edge(X,Y)") < condition.index("edge(_")
    assert program.ask("has_big(X)") == top_down(program, "has_big(X)")
    # An ordered context keeps the written order.
    ordered = program.explain("findall(X, big(X), L)")
    assert "in the written order" in ordered


def test_an_error_names_the_goal_that_raised_it() -> None:
    program = Program.from_text(FACTS + "bad(X, W) :- label(X, L),\n    W is L + foo.", "x.dl")
    with pytest.raises(RuleError, match=r"x.dl:6:7: type error"):
        program.ask("bad(X, W)")


def test_the_generated_code_shows_the_rule_it_came_from() -> None:
    program = Program.from_text(FACTS + "w(X, W) :- label(X, L), W is L * 2.")
    assert program.ask("w(a, W)") == [{"W": 2}]
    goal, names, _ = program.prepare("w(a, W)")
    program.setwise.prepare()
    plan, _ = program.setwise.query_plan(goal, names)
    sources = [p.source for p in [plan]]
    assert "# ?-: w(a,W)" in sources[0]
    assert "W is L*2" in sources[0]
    filename = plan.run.__code__.co_filename
    assert linecache.getlines(filename)[0].startswith("def run(")
    # a traceback through it shows the lines
    try:
        plan.run(None, {}, lambda work: None)  # type: ignore[arg-type]
    except TypeError:
        assert "for i, ()" in traceback.format_exc() or "OUT = " in traceback.format_exc()


def test_explain_plan_names_the_evaluator_of_every_predicate() -> None:
    program = Program.from_text(
        RULES + "path(X, Y) :- edge(X, Y).\npath(X, Y) :- edge(X, Z), via(Z, Y).\n"
        "via(Z, Y) :- path(Z, Y).\nvia(Z, Y) :- label(Z, Y).\n"
        "reach(X, Y) :- label(X, _), path(X, Y)."
    )
    text = program.explain("two(X, Z), reach(X, _)")
    assert text.startswith("query two(X,Z),reach(X,_")
    assert "top-down" in text.splitlines()[0]
    assert "path/2: top-down: recursive" in text
    assert "reach/2: top-down: in reach(X,Y) :- label(X,_), path(X,Y). calls path/2" in text
    text = program.explain("out_count(X, N)")
    assert "set-at-a-time" in text.splitlines()[0]
    assert "out_count/2: inlined" in text


def test_the_part_of_a_negation_that_one_key_decides_is_shared() -> None:
    # For every (X, Y), \+ (edge(X, V), edge(V, W), red(W), W @< Y): the join from X is the
    # same for every Y of that X, and the red W below Y the same for every X of that Y; one of
    # them runs once per distinct value (a "shared" call), the rest per key.
    program = Program.from_text(
        GRAPH + "far(X, Y) :- edge(X, _), edge(_, Y), \\+ (edge(X, V), edge(V, W), red(W), W @< Y)."
    )
    text = program.explain("far(X, Y)")
    negation = text[text.index("\\+ edge(X,V)") :]
    assert "[shared, once per distinct " in negation
    assert "\nshared " in negation
    assert program.ask("far(X, Y)") == top_down(program, "far(X, Y)")


GRAPH = "".join(f"edge(n{i}, n{j}).\n" for i in range(30) for j in range(i + 1, i + 4))
GRAPH += "".join(f"red(n{i}).\n" for i in range(0, 30, 10))


def test_a_shared_part_keeps_the_written_order_where_order_shows() -> None:
    program = Program.from_text(
        GRAPH + "later(X, Y, L) :- edge(X, Y), findall(W, (edge(X, V), edge(V, W), W @> n2, "
        "W @< n7, W @> Y), L).\nfirst(X, Y, L) :- edge(X, Y), findall(W, (Y @< n5, "
        "edge(X, V), edge(V, W), W @> n2, W @< n7), L)."
    )
    assert "shared" in program.explain("later(X, Y, L)")  # the shared goals come first
    assert "shared" not in program.explain("first(X, Y, L)")  # W @> Y first: not moved
    for query in ("later(X, Y, L)", "first(X, Y, L)"):
        assert program.ask(query) == top_down(program, query)


# -- generated programs --------------------------------------------------------------------
NODES = ["a", "b", "c", "d"]
fact_rows = st.lists(st.tuples(st.sampled_from(NODES), st.sampled_from(NODES)), max_size=10)
numbers = st.lists(st.tuples(st.sampled_from(NODES), st.integers(0, 4)), max_size=6)

GOALS = [
    "e(X, Y)",
    "e(Y, Z)",
    "e(X, Z)",
    "e(Z, X)",
    "n(X, N)",
    "n(Y, M)",
    "n(Z, N)",
    "X \\== Y",
    "X == Z",
    "N < M",
    "N >= 2",
    "\\+ e(Y, X)",
    "\\+ n(Y, _)",
    "aggregate_all(count, e(X, _), C)",
    "aggregate_all(sum(K), n(_, K), S)",
    "( e(Y, X) -> true ; Z = none )",
    "( e(Y, V) -> true ; V = none )",
    "( n(Y, V), V > 1 -> W = V ; W = 0 )",
    "( n(X, N) ; n(Y, N) )",
    "findall(W, e(X, W), L)",
    "Y = b",
    "K2 is N + 1",
    # correlated on two keys: a part that one of them decides may be shared
    "\\+ ( e(X, V), e(V, W), W == Y )",
    "aggregate_all(count, (e(Y, V), n(V, K), n(X, K)), C)",
    "findall(V-K, (e(X, V), n(V, K), e(V, Y)), L)",
    "( e(X, V), e(V, Y) -> W = V ; W = none )",
    # disjunctions written in place: branches of loops and tests, under a negation too
    "( e(Y, V), V \\== X ; V = Y ), n(V, _)",
    "\\+ ( e(Y, X) ; e(X, X) )",
    "( e(Y, Z), e(Z, X) ; fail ; e(Z, Y) )",
    # only which answers count (a set, a negation, a condition): loops whose values nothing
    # reads become tests, and a row out leaves them; an error on a turn left must still show
    "aggregate_all(set(V), (e(X, V), e(V, _), e(_, V)), L)",
    "aggregate_all(set(V), (e(X, V), n(V, K), _ is 4 / K), L)",
    "aggregate_all(max(K), (e(X, V), n(V, K), e(V, _)), Top)",
    "\\+ ( e(Y, V), n(V, K), 4 / K > 1 )",
    "( e(Y, V), e(V, _), e(_, V) -> true ; V = none )",
    "aggregate_all(count, (e(X, V), e(V, _)), C)",
    # a count of one look-up, by the relation (facts may repeat); not where a variable repeats
    "aggregate_all(count, e(_, Y), C)",
    "aggregate_all(count, e(V, V), C)",
    # once/1 and ignore/1: (G -> true), (G -> true ; true)
    "once(e(Y, V)), n(V, _)",
    "once(( e(Y, V), n(V, K) )), K > 0",
    "ignore(e(Y, X))",
    # a recursion's answers counted level by level, none kept
    "aggregate_all(count, above(X, _), C)",
    "aggregate_all(count, (e(Y, V), above(V, _)), C)",
    "aggregate_all(count, (above(X, V), n(V, _)), C)",
    # recursion over a list, its head taken apart: [_|T], [_-W|T]
    "findall(V, e(X, V), L), len_of(L, K)",
    "findall(V-W, (e(X, V), n(V, W)), L), sum_w(L, S)",
    # setof/bagof, their free variables bound or not (then grouped by the top-down engine)
    "setof(V, e(X, V), L)",
    "bagof(V, K^(e(Y, V), n(V, K)), L)",
    "setof(K-V, (e(X, V), n(V, K)), L)",
    "bagof(V, (e(X, V), n(V, K)), L)",
]


@st.composite
def programs(draw: Any) -> tuple[str, str]:
    edges = draw(fact_rows)
    weights = draw(numbers)
    facts = "".join(f"e({x}, {y}).\n" for x, y in edges) + "".join(
        f"n({x}, {v}).\n" for x, v in weights
    )
    facts += "e(zz, zz).\nn(zz, 0).\n"  # every predicate defined
    facts += "len_of([], 0).\nlen_of([_|T], N) :- len_of(T, M), N is M + 1.\n"
    facts += "sum_w([], 0).\nsum_w([_-W|T], S) :- sum_w(T, S0), S is S0 + W.\n"
    # a recursion over an order (no cycle), its answers repeated where paths are
    facts += "up(X, Y) :- e(X, Y), X @< Y.\nabove(X, Y) :- up(X, Y).\n"
    facts += "above(X, Y) :- up(X, Z), above(Z, Y).\n"
    body = draw(st.lists(st.sampled_from(GOALS), min_size=1, max_size=5))
    head_vars = draw(st.sampled_from(["X", "X, Y", "Y, Z", "X, N"]))
    rule = f"r({head_vars}) :- e(X, Y), {', '.join(body)}.\n"
    return facts + rule, f"r({head_vars})"


@given(programs(), st.booleans())
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_generated_rule_bodies_give_the_answers_of_the_top_down_engine(
    case: tuple[str, str], split: bool
) -> None:
    text, query = case
    program = Program.from_text(text)
    expected = outcome(lambda: top_down(program, query))
    with always_split(split):  # tiny facts: the estimates alone would rarely split
        assert outcome(lambda: program.ask(query)) == expected
        assert outcome(lambda: list(program.solve(query))) == expected  # called by the engine


def always_split(force: bool) -> Any:
    """Every split the analysis can make taken (or as the estimates decide)."""
    from unittest import mock

    from vrdemo.logic import setwise as module

    return mock.patch.object(module, "SPLIT_GAIN", 1e12 if force else module.SPLIT_GAIN)


# -- generated programs over generated RDF graphs ---------------------------------------------
SUBJECTS = ["a", "b", "c", "d"]
KNOWROB = "http://knowrob.org/kb/knowrob.owl#"
triple_rows = st.lists(
    st.tuples(st.sampled_from(SUBJECTS), st.sampled_from(["p", "q"]), st.sampled_from(SUBJECTS)),
    max_size=12,
)
typings = st.lists(st.tuples(st.sampled_from(SUBJECTS), st.sampled_from(["C", "D"])), max_size=5)
weights = st.lists(st.tuples(st.sampled_from(SUBJECTS), st.integers(0, 3)), max_size=5)
spans = st.lists(
    st.tuples(st.sampled_from(SUBJECTS), st.integers(0, 4), st.integers(1, 4)), max_size=4
)

RDF_GOALS = [
    "rdf_has(Y, x:p, Z)",
    "rdf_has(X, x:q, Z)",
    "rdf_has(Z, x:p, X)",
    "rdf_has(Y, x:w, N)",
    "rdf_has(Z, x:w, M)",
    "rdfs_individual_of(Y, x:Top)",
    "rdfs_individual_of(Z, x:D)",
    "\\+ rdf_has(Y, x:q, X)",
    "\\+ rdfs_individual_of(Y, x:C)",
    "Y \\== Z",
    "N < M",
    "aggregate_all(count, rdf_has(Y, x:p, _), C)",
    "aggregate_all(max(W), rdf_has(_, x:w, W), Top)",
    "aggregate_all(bag(V), rdf_has(X, x:p, V), B)",
    "findall(V, (rdf_has(Y, _, V), rdfs_individual_of(V, x:C)), L)",
    "( rdf_has(Y, x:q, Z) -> true ; Z = none )",
    "( rdf_has(Y, x:w, V), V > 1 -> true ; V = 0 )",
    "\\+ ( rdf_has(Y, x:p, V), rdfs_individual_of(V, x:D) )",
    "( rdf_has(Y, x:p, Z) ; rdf_has(Z, x:q, Y) )",
    "\\+ ( rdf_has(X, x:q, V), rdfs_individual_of(V, x:C), rdf_has(V, x:p, Y) )",
    "aggregate_all(count, (rdf_has(Y, x:p, V), rdfs_individual_of(V, x:Top), V \\== X), K)",
    "( rdfs_individual_of(Y, x:C) ; rdfs_individual_of(Y, x:D) )",
    "aggregate_all(set(V), (rdf_has(Y, x:p, V), rdf_has(V, _, _)), L)",
    "\\+ ( rdf_has(Y, x:p, V), rdf_has(V, x:w, W), 2 / W > 1 )",
    "aggregate_all(count, (rdf_has(Y, x:p, V), rdf_has(V, x:q, _)), K)",
    # a count of one look-up from the store's columns, by subject or by object
    "aggregate_all(count, rdf_has(_, x:p, Y), C)",
    "aggregate_all(count, rdf_has(Z, x:q, _), C)",
    "aggregate_all(count, rdf_has(V, x:p, V), C)",
    "aggregate_all(count, rdf_has(_, x:w, 2), C)",
    # tests and turns by the store's counts (the answers nothing reads: none made)
    "\\+ rdf_has(Y, x:q, _)",
    "rdf_has(Z, x:w, _)",
    "aggregate_all(sum(M), (rdf_has(Y, x:p, V), rdf_has(V, x:q, _), rdf_has(V, x:w, M)), S)",
    "\\+ ( rdf_has(Y, x:p, V), rdf_has(_, x:q, V) )",
    "once(rdf_has(Z, x:q, V)), rdf_has(V, x:w, _)",
    # Allen relations between events (their intervals by position) and with a list
    "comp_beforeI(Y, Z)",
    "comp_overlapsI(X, Y)",
    "comp_duringI(Y, [1.0, 6.0])",
    "\\+ comp_afterI(Z, X)",
    "rdf_has(Y, x:p, V), comp_meetsI(V, Y)",
    # type tests in place
    "rdf_has(Y, _, V), atom(V)",
    "rdf_has(Y, x:w, V), \\+ integer(V)",
    "rdf_has(Z, P, _), callable(P), atomic(Z)",
]


@st.composite
def graph_programs(draw: Any) -> tuple[str, str, str, bool]:
    lines = [
        "@prefix x: <http://x.org/#> .",
        "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .",
    ]
    lines += ["x:C rdfs:subClassOf x:Top .", "x:D rdfs:subClassOf x:C ."]
    lines += [f"x:{s} x:{p} x:{o} ." for s, p, o in draw(triple_rows)]
    lines += [f"x:{s} a x:{c} ." for s, c in draw(typings)]
    lines += [f"x:{s} x:w {v} ." for s, v in draw(weights)]
    lines += [
        f"x:{s} <{KNOWROB}startTime> {a}.0 ; <{KNOWROB}endTime> {a + d}.0 ."
        for s, a, d in draw(spans)
    ]
    body = draw(st.lists(st.sampled_from(RDF_GOALS), min_size=1, max_size=5))
    head = draw(st.sampled_from(["X", "X, Y", "Y, Z", "X, N"]))
    rules = (
        f":- prefix(x, 'http://x.org/#').\nr({head}) :- rdf_has(X, x:p, Y), {', '.join(body)}.\n"
    )
    return "\n".join(lines) + "\n", rules, f"r({head})", draw(st.booleans())


@given(graph_programs())
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_generated_rule_bodies_over_generated_graphs(
    tmp_path_factory: pytest.TempPathFactory, case: tuple[str, str, str, bool]
) -> None:
    from vrdemo.kb import KnowledgeBase

    graph, rules, query, split = case
    path = tmp_path_factory.mktemp("graph") / "graph.ttl"
    path.write_text(graph)
    kb = KnowledgeBase()
    kb.load_experiments(path)
    kb.program.consult_text(rules, "r.dl")
    program = kb.program
    expected = outcome(lambda: top_down(program, query))
    with always_split(split):
        assert outcome(lambda: program.ask(query)) == expected
        assert outcome(lambda: list(program.solve(query))) == expected


@given(st.lists(st.integers(0, 3), min_size=4, max_size=4))
def test_the_allen_relations_written_in_place_are_the_library_s(ends: list[int]) -> None:
    from vrdemo.logic.setwise_code import ALLEN_EXPRESSIONS
    from vrdemo.logic.temporal import RELATIONS

    for short, (long, test) in RELATIONS.items():
        for name in (short, long):
            written = ALLEN_EXPRESSIONS[name].format(*(f"e[{k}]" for k in range(4)))
            assert eval(written, {"e": ends}) == test(*ends), name


def test_recursion_over_a_list_is_set_at_a_time_and_a_long_list_the_engines() -> None:
    program = Program.from_text(
        RULES + "long(N) :- findall(X, between(1, 3000, X), L), total_of(L, N).\n"
        "total_of([], 0).\ntotal_of([X|Xs], S) :- total_of(Xs, S0), S is S0 + X.\n"
    )
    assert "total/2 (bf): set-at-a-time" in program.explain("labels_total(T)")
    assert program.ask("numbers_total(T)") == top_down(program, "numbers_total(T)")
    # a key deeper than a memo key may be: the top-down engine runs the query
    assert program.ask("long(N)") == [{"N": 4501500}]


@pytest.mark.parametrize(
    "query",
    [
        "span(A, I), span(B, J), comp_beforeI(I, J)",
        "span(A, I), span(B, J), overlaps(I, J)",
        "span(A, I), during([1, 2], I)",
        "span(A, I), span(B, J), A \\== B, comp_equalI(I, J)",
        "bad(I), span(b, J), before(I, J)",  # the built-in's type error
        "long(I), span(b, J), before(J, I)",
    ],
)
def test_an_allen_relation_of_intervals_given_as_lists_is_the_built_ins(query: str) -> None:
    # a value bound to [Start, End] was looked up as an event (no interval): no answers
    program = Program.from_text(
        "span(a, [0, 1]). span(b, [2, 3.0]). span(e, [0.5, 4]). span(f, [0, 1]).\n"
        "bad([1, x]). long([1, 2, 3]).\n"
    )
    assert outcome(lambda: program.ask(query)) == outcome(lambda: top_down(program, query))
    assert "set-at-a-time" in program.explain(query).splitlines()[0]


def test_three_negations_are_one() -> None:
    program = Program.from_text(RULES)
    query = "label(X, _), forall(edge(X, Y), \\+ \\+ label(Y, _))"
    assert program.ask(query) == top_down(program, query)
    said = program.explain(query)
    assert "\\+ \\+ \\+label(Y,_)  [negation of a look-up, in place" in said  # one, not three
    assert program.ask("label(X, _), \\+ \\+ \\+ edge(X, b)") == top_down(
        program, "label(X, _), \\+ edge(X, b)"
    )


def test_a_negation_of_one_look_up_is_a_test_in_place() -> None:
    program = Program.from_text(RULES)
    for query in ("no_out(X)", "edge(X, Y), \\+ edge(Y, X)", "label(X, _), \\+ edge(X, b)"):
        assert "negation of a look-up, in place" in program.explain(query)
        assert program.ask(query) == top_down(program, query)


EVENTS = """@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix x: <http://x.org/#> .
x:ep knowrob:subAction x:a, x:b, x:c, x:d .
x:a knowrob:startTime 0.0 ; knowrob:endTime 4.0 .
x:b knowrob:startTime 1.0 ; knowrob:endTime 2.0 .
x:c knowrob:startTime 3.0 ; knowrob:endTime 6.0 .
x:d knowrob:startTime 4.0 .
"""

ALLEN_RULES = """:- prefix(x, 'http://x.org/#').
pair(R, A, B) :- rdf_has(x:ep, knowrob:subAction, A), rdf_has(x:ep, knowrob:subAction, B),
    allen(R, A, B).
allen(during, A, B) :- comp_duringI(A, B).
allen(overlaps, A, B) :- comp_overlapsI(A, B).
allen(before, A, B) :- comp_beforeI(A, B).
allen(meets, A, B) :- comp_meetsI(A, B).
allen(atom, A, B) :- A == x:a, comp_containsI(x:a, B).
"""


def test_allen_relations_over_a_store_probe_its_table_of_intervals(tmp_path: Any) -> None:
    from vrdemo.kb import KnowledgeBase

    path = tmp_path / "events.ttl"
    path.write_text(EVENTS)
    kb = KnowledgeBase()
    kb.load_experiments(path)
    kb.program.consult_text(ALLEN_RULES, "allen.dl")
    program = kb.program
    assert program.interval_table() is not None
    expected = top_down(program, "pair(R, A, B)")
    assert len(expected) == 4 and program.ask("pair(R, A, B)") == expected
    assert "query pair(R,A,B): set-at-a-time" in program.explain("pair(R, A, B)")
    program.interval_resolver = lambda event: None  # another resolver: not the table's
    program.changed()
    assert program.interval_table() is None
    assert program.ask("pair(R, A, B)") == top_down(program, "pair(R, A, B)") == []


COUNTS = """:- prefix(x, 'http://x.org/#').
by_object(O, N) :- rdf_has(_, x:p, O), aggregate_all(count, rdf_has(_, x:p, O), N).
by_subject(S, N) :- rdf_has(S, x:p, _), aggregate_all(count, rdf_has(S, x:p, _), N).
loops(N) :- aggregate_all(count, rdf_has(V, x:p, V), N).
"""


def text(value: Any) -> str:
    """A value's text: an IRI's in full (str() is its CURIE when a prefix is known)."""
    from vrdemo.logic.terms import IRI

    return value.full if isinstance(value, IRI) else str(value)


def test_a_count_of_one_look_up_is_the_relation_s(tmp_path: Any) -> None:
    from vrdemo.kb import KnowledgeBase
    from vrdemo.logic.terms import IRI

    path = tmp_path / "graph.ttl"
    # a triple stated twice is one triple (the store's), as rdf_db has it
    path.write_text(
        "@prefix x: <http://x.org/#> .\n"
        "x:a x:p x:b, x:c, 1, 1.0 . x:b x:p x:b . x:c x:p x:b . x:a x:p x:b .\n"
    )
    kb = KnowledgeBase()
    kb.load_experiments(path)
    kb.program.consult_text(COUNTS, "counts.dl")
    program = kb.program
    for query in ("by_object(O, N)", "by_subject(S, N)"):
        assert "count of a look-up, in place" in program.explain(query)
        assert program.ask(query) == top_down(program, query)
    counts = [(text(a["O"]), type(a["O"]), a["N"]) for a in program.ask("by_object(O, N)")]
    assert sorted(set(counts), key=str) == sorted(
        {("http://x.org/#b", IRI, 3), ("http://x.org/#c", IRI, 1), ("1", int, 1)}
        | {("1.0", float, 1)},
        key=str,
    )
    # a variable repeated: the look-up's answers are checked, not counted in place
    assert "count of a look-up" not in program.explain("loops(N)")
    assert program.ask("loops(N)") == top_down(program, "loops(N)") == [{"N": 1}]
    facts = Program.from_text(
        "e(a, b). e(a, b). e(a, c).\nn(X, N) :- aggregate_all(count, e(X, _), N)."
    )
    assert "count of a look-up, in place" in facts.explain("n(a, N)")
    assert facts.ask("n(a, N)") == top_down(facts, "n(a, N)") == [{"N": 3}]


def test_a_recursion_counted_keeps_no_answers_and_counts_each_path() -> None:
    program = Program.from_text(
        "e(a, b). e(a, c). e(b, d). e(c, d). e(d, f). e(d, f).\n"
        "below(X, Y) :- e(X, Y).\nbelow(X, Y) :- e(X, Z), below(Z, Y).\n"
        "n(X, N) :- e(X, _), aggregate_all(count, below(X, _), N).\n"
        "m(X, N) :- e(X, _), aggregate_all(count, (below(X, Y), Y \\== f), N).\n"
    )
    assert "counted by the callee, none kept" in program.explain("n(X, N)")
    # each path's answer as often as the engine finds it: b, c; d, f, f under each (a has
    # two edges: two answers)
    assert program.ask("n(a, N)") == top_down(program, "n(a, N)") == [{"N": 8}] * 2
    assert program.ask("n(X, N)") == top_down(program, "n(X, N)")
    # the callee's answers read after it: counted as they come, not by the callee
    assert "counted by the callee" not in program.explain("m(X, N)")
    assert program.ask("m(X, N)") == top_down(program, "m(X, N)")


TYPE_NAMES = ["atom", "atomic", "callable", "compound", "number", "integer", "float"]
TYPE_NAMES += ["string", "nonvar", "var", "ground", "is_list"]


@pytest.mark.parametrize("name", TYPE_NAMES)
def test_type_tests_written_in_place_are_the_built_ins(name: str) -> None:
    """Each type test on values of every type (an atom, [], an IRI, numbers, a string, a
    compound, a list) answers set-at-a-time as the built-in does top-down."""
    program = Program()
    program.consult_text(
        """
        :- prefix(x, 'http://x.org/#').
        value(a). value('[]'). value(x:thing). value(1). value(2.5). value("s").
        value(f(a)). value([1, 2]). value(-0.0).
        typed(V) :- value(V), TEST(V).
        untyped(V) :- value(V), \\+ TEST(V).
        """.replace("TEST", name)
    )
    for query in ("typed(V)", "untyped(V)"):
        assert setwise(program, query) == top_down(program, query), query
