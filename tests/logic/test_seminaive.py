"""Set-at-a-time tabling (vrdemo/logic/seminaive.py): which programs take it, and that it
answers as the engine's top-down tabling and SWI-Prolog do (as sets)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from peer import SwiPeer, vrdemo_run

from vrdemo.logic import BudgetExceeded, Program, RuleError
from vrdemo.logic.database import TABLED
from vrdemo.logic.relation import Relation


def takes(program: Program, name: str, arity: int, bound: tuple[bool, ...]) -> bool:
    """Whether a call to name/arity with these arguments bound is evaluated set-at-a-time."""
    predicate = program.db.find(name, arity)
    assert predicate is not None
    return program.engine.sets.plan(predicate, bound) is not None


def top_down(text: str) -> str:
    """The same program with ``true`` ending every rule: no longer Datalog, so its tabled
    predicates are evaluated by the engine's top-down tabling."""
    return re.sub(r"^(?!:-)(.* :- .*)\.\s*$", r"\1, true.", text, flags=re.M)


def answer_set(program: Program, query: str) -> set[tuple[tuple[str, object], ...]]:
    return {tuple(sorted((k, repr(v)) for k, v in a.items())) for a in program.ask(query)}


LEFT = """
:- table path/2.
path(X, Y) :- edge(X, Y).
path(X, Y) :- path(X, Z), edge(Z, Y).
edge(a, b). edge(b, c). edge(c, a). edge(c, d). edge(d, e). edge(f, f).
"""
RIGHT = """
:- table path/2.
path(X, Y) :- edge(X, Y).
path(X, Y) :- edge(X, Z), path(Z, Y).
edge(1, 2). edge(2, 3). edge(3, 1). edge(3, 4). edge(5, 5).
"""
DOUBLE = """
:- table path/2.
path(X, Y) :- edge(X, Y).
path(X, Y) :- path(X, Z), path(Z, Y).
edge(1, 2). edge(2, 3). edge(3, 1). edge(3, 4).
"""
MUTUAL = """
:- table even/1, odd/1.
even(0).
even(N) :- odd(M), M < 12, N is M + 1.
odd(N) :- even(M), M < 12, N is M + 1.
"""
MUTUAL_LEFT = """
:- table a/2, b/2.
a(X, Y) :- b(X, Y).
a(X, Y) :- b(X, Z), e(Z, Y).
b(X, Y) :- e(X, Y).
b(X, Y) :- a(X, Z), e(Z, Y).
e(1, 2). e(2, 3). e(3, 1). e(4, 4).
"""
SAME_GENERATION = """
:- table sg/2.
sg(X, X) :- person(X).
sg(X, Y) :- sg(Y, X).
sg(X, Y) :- parent(X, P), sg(P, Q), parent(Y, Q), X \\== Y.
person(ann). person(bob). person(cat). person(dan). person(eve).
parent(bob, ann). parent(cat, ann). parent(dan, bob). parent(eve, cat).
"""
CONSTANTS = """
:- table reach/2, from_a/1, loop/0.
reach(X, Y) :- link(X, Y).
reach(X, Y) :- reach(X, Z), link(Z, Y).
reach(start, a).
from_a(Y) :- reach(a, Y), Y \\= a.
loop :- reach(X, X).
link(a, b). link(b, c). link(c, b). link(b, f(1)). link(f(1), g("s", 2.5)).
"""
EQUALITY = """
:- table twice/2, next/2.
next(X, Y) :- num(X), Y is X + 1, num(Y).
twice(X, Y) :- next(X, Z), next(Z, W), Y = W.
twice(X, Y) :- twice(X, Z), Z = W, next(W, Y), Y =< 6.
num(1). num(2). num(3). num(4). num(5). num(6). num(7).
"""
DATALOG = {
    "left": (LEFT, ["path(a, Y)", "path(X, a)", "path(X, Y)", "path(X, X)", "path(e, Y)"]),
    "right": (RIGHT, ["path(1, Y)", "path(X, 4)", "path(X, Y)", "path(X, X)", "path(4, 1)"]),
    "double": (DOUBLE, ["path(1, Y)", "path(X, Y)", "path(X, X)", "path(2, 4)"]),
    "mutual": (MUTUAL, ["even(X)", "odd(X)", "even(4)", "odd(4)", "even(13)"]),
    "mutual-left": (MUTUAL_LEFT, ["a(X, Y)", "b(1, Y)", "a(X, 4)", "b(X, X)"]),
    "same-generation": (SAME_GENERATION, ["sg(X, Y)", "sg(dan, Y)", "sg(X, cat)"]),
    "constants": (
        CONSTANTS,
        ["reach(X, Y)", "reach(start, Y)", "from_a(Y)", "loop", "reach(b, f(1))"],
    ),
    "equality": (EQUALITY, ["twice(X, Y)", "twice(1, Y)", "next(X, 3)"]),
}


@pytest.mark.parametrize("name", DATALOG)
def test_datalog_programs_take_it_and_answer_as_top_down(name: str) -> None:
    text, queries = DATALOG[name]
    program, reference = Program.from_text(text), Program.from_text(top_down(text))
    for query in queries:
        assert answer_set(program, query) == answer_set(reference, query), query
    tabled = [p for p in program.db if p.kind == TABLED]
    for predicate in tabled:
        for bound in [(False,) * predicate.arity, (True,) * predicate.arity]:
            assert takes(program, predicate.name, predicate.arity, bound)
            assert not takes(reference, predicate.name, predicate.arity, bound)


@pytest.mark.parametrize(
    "rules",
    [
        pytest.param("p(X) :- q(X), \\+ r(X).", id="negation"),
        pytest.param("p(X) :- ( q(X) ; r(X) ).", id="disjunction"),
        pytest.param("p(X) :- q(X), ( X == 1 -> true ; r(X) ).", id="if-then-else"),
        pytest.param("p(X) :- member(X, [1, 2]).", id="library predicate"),
        pytest.param("p(X) :- s(X).\ns(X) :- q(X), \\+ r(X).", id="calls an untabled non-Datalog"),
        pytest.param("p(X) :- q(X), atom(X).", id="other built-in"),
        pytest.param("p(X) :- q(X), findall(Y, r(Y), X).", id="findall"),
        pytest.param("p(X) :- X > 1, q(X).", id="test before its variable is bound"),
        pytest.param("p(f(X)) :- q(X).", id="compound with a variable"),
        pytest.param("p(X) :- q(Y), Y > 0.", id="head variable not bound"),
        pytest.param("p(X).", id="non-ground fact"),
        pytest.param(
            "p(X) :- t(X).\n:- table t/1.\nt(X) :- q(X), \\+ r(X).", id="calls non-Datalog"
        ),
        pytest.param("p(X) :- q(Y), X = f(Y).", id="builds a compound"),
    ],
)
def test_other_programs_fall_back(rules: str) -> None:
    program = Program.from_text(":- table p/1.\nq(1). q(2). r(2).\n" + rules + "\n")
    assert not takes(program, "p", 1, (False,))


def test_a_rule_too_long_for_the_generated_code_falls_back() -> None:
    long = ", ".join(f"q(X{i})" for i in range(13))
    program = Program.from_text(f":- table p/0, r/0.\nq(1).\np :- {long}.\nr :- q(_), q(_).\n")
    assert not takes(program, "p", 0, ()) and takes(program, "r", 0, ())
    assert program.ask("p") == [{}]


def test_a_table_reader_undoes_what_its_continuation_bound() -> None:
    program, reference = Program.from_text(LEFT), Program.from_text(top_down(LEFT))
    for query in [
        "path(a, Y), edge(Y, Z)",
        "path(X, Y), edge(Y, Z), X \\== Z",
        "path(X, b), Y = X",
    ]:
        assert answer_set(program, query) == answer_set(reference, query), query


def test_a_foreign_predicate_falls_back() -> None:
    program = Program()
    program.register("double", lambda x, _: [(x, 2 * x)], "+-")
    program.consult_text(":- table p/1.\np(Y) :- q(X), double(X, Y).\nq(1). q(2).\n")
    assert not takes(program, "p", 1, (False,))
    assert sorted(a["Y"] for a in program.ask("p(Y)")) == [2, 4]


def test_a_partly_bound_call_falls_back() -> None:
    text = ":- table path/2.\npath(X, Y) :- e(X, Y).\npath(X, Y) :- path(X, Z), e(Z, Y).\n"
    text += "e(f(1), f(2)). e(f(2), g(3)).\n"
    program = Program.from_text(text)
    goal, _, _ = program.prepare("path(f(X), Y)")
    assert program.engine.sets.answers(goal_predicate(program, goal), goal, no_budget) is None
    answers = answer_set(program, "path(f(X), Y)")
    assert len(answers) == 3
    assert answers == answer_set(Program.from_text(top_down(text)), "path(f(X), Y)")


def goal_predicate(program: Program, goal: tuple[object, ...]) -> object:
    return program.db.find(str(goal[0]), len(goal) - 1)


def no_budget(work: int) -> None:
    pass


def test_calls_with_other_bound_values_answer_only_their_own() -> None:
    program = Program.from_text(LEFT)
    everything = answer_set(program, "path(X, Y)")
    program.engine.clear_tables()
    for x in "abcdef":  # one plan, seeded with a, then b, … : each answers only its own
        assert answer_set(program, f"path({x}, Y)") == {
            (("Y", y),) for ((_, x2), (_, y)) in everything if x2 == repr(x)
        }
    # in one query, calls with other keys resume the same state
    assert answer_set(program, "member(X, [a, b, c, d, e, f]), path(X, Y)") == {
        tuple(sorted(row)) for row in everything
    }


def counting_fixpoints(program: Program, name: str, arity: int, bound: tuple[bool, ...]) -> list:
    """The calls of a plan's fixpoint from now on (one item each)."""
    predicate = program.db.find(name, arity)
    assert predicate is not None
    plan = program.engine.sets.plan(predicate, bound)
    assert plan is not None
    calls: list = []
    run = plan.fixpoint

    def counted(*args):  # type: ignore[no-untyped-def]
        calls.append(args)
        return run(*args)

    plan.fixpoint = counted
    return calls


def test_a_later_query_reads_the_kept_answers_without_a_fixpoint() -> None:
    program = Program.from_text(RIGHT)
    reference = Program.from_text(top_down(RIGHT))
    calls = counting_fixpoints(program, "path", 2, (True, False))
    assert answer_set(program, "path(1, Y)") == answer_set(reference, "path(1, Y)")
    assert len(calls) == 1 and not program.engine.sets.states  # settled when the query ended
    # 2 and 3 were derived for 1 (path(Z, Y) under path(1, Y)): kept too
    for query in ("path(1, Y)", "path(2, Y)", "path(3, Y)", "path(4, 1)"):
        assert answer_set(program, query) == answer_set(reference, query), query
    assert len(calls) == 1
    # 5 is new; one batch of kept keys and a new one: one fixpoint, for 5 only
    query = "member(X, [3, 5, 1]), path(X, Y)"
    assert answer_set(program, query) == answer_set(reference, query)
    assert len(calls) == 2
    assert answer_set(program, "path(5, Y)") == {(("Y", "5"),)} and len(calls) == 2
    program.add_fact("edge", 4, 6)  # the program changed: nothing kept holds
    assert answer_set(program, "path(1, Y)") == {(("Y", repr(y)),) for y in (1, 2, 3, 4, 6)}


def test_kept_answers_are_not_walked_by_the_collector() -> None:
    """A big table's answers are kept as one numpy array: its rows of IRIs (objects the
    collector tracks, as are tuples holding them) are no tuples the collector walks."""
    import gc

    import numpy  # noqa: F401  (imported by the first table kept: not this test's objects)

    chain = "".join(f"edge(x:n{i}, x:n{i + 1}).\n" for i in range(3000))
    program = Program.from_text(
        ":- prefix(x, 'http://x.org/#').\n" + LEFT.split("edge(a")[0] + chain
    )
    program.ask("path(x:n0, x:n1)")  # plans made, facts indexed
    gc.collect()
    before = len(gc.get_objects())
    assert len(program.ask("path(x:n0, Y)")) == 3000
    gc.collect()
    assert len(gc.get_objects()) - before < 300
    path = program.db.find("path", 2)
    kept = program.engine.sets.answered[path, (True, False)]
    assert not gc.is_tracked(kept.rows) and len(kept.keys) == 1
    assert [a["Y"] for a in program.ask("path(x:n0, Y)")][-1] == program.ask("Y = x:n3000")[0]["Y"]


def test_tables_are_renewed_when_facts_are_added() -> None:
    program = Program.from_text(LEFT)
    assert answer_set(program, "path(e, Y)") == set()
    program.add_fact("edge", "e", "a")
    assert answer_set(program, "path(e, Y)") == {(("Y", repr(y)),) for y in "abcde"}
    program.engine.clear_tables()
    assert len(program.ask("path(X, Y)")) == 26  # a..e reach a..e, and f reaches f


def test_answers_come_in_the_order_they_are_derived() -> None:
    chain = "".join(f"edge({i}, {i + 1}).\n" for i in range(50))
    program = Program.from_text(LEFT.split("edge(a")[0] + chain)
    assert [a["Y"] for a in program.ask("path(0, Y)")] == list(range(1, 51))


def test_values_that_python_would_confuse_stay_apart() -> None:
    text = """
    :- table t/1, u/1, v/2.
    t(1). t(1.0). t("s"). t(s). t(f(1)). t(f(1.0)). t(f(1)).
    u(X) :- t(X), k(X).
    v(X, Y) :- t(X), Y is X * 2.
    k(1.0). k(s). k(f(1)).
    """
    program = Program.from_text(text)
    assert takes(program, "u", 1, (False,)) and takes(program, "v", 2, (False, False))
    assert len(program.ask("t(X)")) == 6
    assert sorted(map(str, (a["X"] for a in program.ask("u(X)")))) == ["1.0", "f(1)", "s"]
    assert program.ask("u(1.0)") == [{}] and program.ask("u(1)") == []
    assert program.ask('u("s")') == [] and program.ask("u(s)") == [{}]
    assert program.ask("v(1.0, Y)") == [{"Y": 2.0}]
    assert sorted(program.ask("v(1, Y)"), key=str) == [{"Y": 2}]
    with pytest.raises(RuleError):  # "s" * 2, s * 2: a type error, as top-down
        program.ask("v(X, Y)")


def test_a_call_s_own_values_come_back_as_they_were() -> None:
    program = Program.from_text(":- table p/2.\np(X, Y) :- Y = X.\n")
    assert takes(program, "p", 2, (True, False))
    assert program.ask("p(1.0, Y)") == [{"Y": 1.0}]
    assert program.ask('p("s", Y), string(Y)') == [{"Y": "s"}]
    assert [str(a["Y"]) for a in program.ask("p(f(1.5), Y)")] == ["f(1.5)"]
    assert program.ask("p(a, Y)") == [{"Y": "a"}]


def test_an_error_in_a_rule_names_the_goal() -> None:
    text = ":- table p/1.\np(X) :- q(X),\n    X > 1.\nq(2). q(a).\n"
    errors = []
    for source in (text, text.replace("X > 1.", "X > 1, true.")):  # the same places
        with pytest.raises(RuleError) as info:
            Program.from_text(source, "rules.dl").ask("p(X)")
        errors.append(info.value)
    semi, reference = errors
    assert (
        (semi.kind, semi.message)
        == (reference.kind, reference.message)
        == (
            "type error",
            semi.message,
        )
    )
    assert (semi.file, semi.line, semi.column) == (reference.file, reference.line, reference.column)
    assert semi.line == 3


NAT = ":- table nat/1.\nnat(0).\nnat(N) :- nat(M), N is M + 1.\n"


def test_a_step_budget_stops_a_runaway_fixpoint() -> None:
    program = Program.from_text(NAT, "nat.dl")
    assert takes(program, "nat", 1, (False,))
    for _ in range(2):  # the half-made tables were not kept
        with pytest.raises(BudgetExceeded) as info:
            program.ask("nat(X), X < 0", steps=50_000)
        assert info.value.message == (
            "the query ran past its budget of 50000 steps (raise it with steps=…)"
        )
    assert program.ask("X = 1") == [{"X": 1}]


def test_a_time_budget_stops_a_runaway_fixpoint() -> None:
    program = Program.from_text(NAT, "nat.dl")
    with pytest.raises(BudgetExceeded) as info:
        program.ask("nat(X), X < 0", seconds=0.3)
    assert info.value.message == (
        "the query ran past its time budget of 0.3 s (raise it with seconds=…)"
    )


def test_a_budget_stops_a_big_join_of_facts() -> None:
    facts = "".join(f"f({i}).\n" for i in range(300))
    program = Program.from_text(":- table big/3.\nbig(X, Y, Z) :- f(X), f(Y), f(Z).\n" + facts)
    assert takes(program, "big", 3, (False, False, False))
    with pytest.raises(BudgetExceeded):  # 27M answers: stopped on the way, not after
        program.ask("big(X, Y, Z), X < 0", steps=10_000)
    with pytest.raises(BudgetExceeded):
        program.ask("big(X, Y, Z), X < 0", seconds=0.2)


def test_the_work_of_a_fixpoint_counts_as_steps() -> None:
    chain = "".join(f"edge({i}, {i + 1}).\n" for i in range(300))
    program = Program.from_text(LEFT.split("edge(a")[0] + chain)
    with pytest.raises(BudgetExceeded):  # 45,150 answers: more than 20,000 steps of work
        program.ask("aggregate_all(count, path(_, _), N)", steps=20_000)
    assert program.ask("aggregate_all(count, path(_, _), N)") == [{"N": 45150}]


# -- against SWI-Prolog ---------------------------------------------------------------------
def assert_same_sets(swi: SwiPeer, text: str, queries: list[str]) -> None:
    expected = swi.run(text, queries)
    actual = vrdemo_run(text, queries)
    for query in queries:
        assert sorted(actual[query]) == sorted(expected[query]), f"{query!r} of\n{text}"


@pytest.mark.swipl
@pytest.mark.parametrize("name", DATALOG)
def test_same_answers_as_swi(swi: SwiPeer, name: str) -> None:
    text, queries = DATALOG[name]
    assert_same_sets(swi, text, queries)


NODES = ["0", "1", "2", "3", "4"]


@st.composite
def datalog_programs(draw: st.DrawFn) -> tuple[str, list[str]]:
    """Tabled predicates t0..t2 over edges between five nodes: each rule is a chain from its
    head's first argument to its second through edges and tabled calls (any of them, so
    left, right, double and mutual recursion all occur), sometimes with a comparison."""
    edges = draw(st.lists(st.tuples(*[st.sampled_from(NODES)] * 2), min_size=2, max_size=8))
    lines = [":- table t0/2, t1/2, t2/2."] + [f"e({a}, {b})." for a, b in edges]
    for i in range(3):
        lines.append(f"t{i}(X, Y) :- e(X, Y).")  # a base case, so that most have answers
        for _ in range(draw(st.integers(1, 3))):
            steps = draw(st.lists(st.sampled_from(["e", "t0", "t1", "t2"]), min_size=1, max_size=3))
            names = ["X", *[f"Z{k}" for k in range(len(steps) - 1)], "Y"]
            goals = [f"{s}({names[k]}, {names[k + 1]})" for k, s in enumerate(steps)]
            if draw(st.booleans()):
                goals.append(draw(st.sampled_from(["X < Y", "X \\== Y", "Y =< 2", "X =:= Y"])))
            lines.append(f"t{i}(X, Y) :- {', '.join(goals)}.")
    queries = [
        f"t{i}({a}, {b})"
        for i in range(3)
        for a, b in [("X", "Y"), (draw(st.sampled_from(NODES)), "Y"), ("X", "X")]
    ]
    return "\n".join(lines) + "\n", queries


SETTINGS = settings(
    max_examples=80,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


@SETTINGS
@given(datalog_programs())
def test_generated_programs_answer_as_top_down(case: tuple[str, list[str]]) -> None:
    text, queries = case
    program, reference = Program.from_text(text), Program.from_text(top_down(text))
    assert takes(program, "t0", 2, (False, False))
    for query in queries:
        assert answer_set(program, query) == answer_set(reference, query), f"{query} of\n{text}"


@SETTINGS
@given(datalog_programs())
def test_generated_programs_over_a_registered_relation_answer_as_top_down(
    case: tuple[str, list[str]],
) -> None:
    """The same programs with e/2 a registered relation (read by Lookups, not as facts)."""
    from vrdemo.logic.relation import FactRelation

    text, queries = case
    lines = text.splitlines()
    edges = [tuple(int(v) for v in line[2:-2].split(", ")) for line in lines if line[:2] == "e("]
    rules = "\n".join(line for line in lines if line[:2] != "e(") + "\n"
    program, reference = Program(), Program()
    program.register("e", FactRelation("e", edges, 2))
    reference.register("e", FactRelation("e", edges, 2))
    program.consult_text(rules)
    reference.consult_text(top_down(rules))
    assert takes(program, "t0", 2, (False, False))
    for query in queries:
        assert answer_set(program, query) == answer_set(reference, query), f"{query} of\n{text}"


@pytest.mark.swipl
@SETTINGS
@given(datalog_programs())
def test_generated_programs_answer_as_swi(swi: SwiPeer, case: tuple[str, list[str]]) -> None:
    assert_same_sets(swi, *case)


# -- relations of the engine's boundary (rdf_has/3, a registered Relation) ------------------
GRAPH = """@prefix x: <http://x.org/#> .
x:ep1 x:part x:a, x:b . x:a x:part x:c . x:c x:part x:d . x:b x:size 1.0 .
x:ep2 x:part x:e . x:e x:part x:f . x:f x:size 1 . x:d x:part x:a .
"""
OVER_RDF = """:- prefix(x, 'http://x.org/#').
:- table within/2.
within(A, B) :- rdf_has(A, x:part, B).
within(A, C) :- rdf_has(A, x:part, B), within(B, C).
:- table sized/2.
sized(A, S) :- within(A, B), rdf_has(B, x:size, S).
:- table linked/2.
linked(A, B) :- rdf_has(A, P, B), P \\== x:size.
"""


@pytest.fixture
def over_rdf(tmp_path: Path) -> tuple[Program, Program]:
    """A knowledge base's program with OVER_RDF, and one of the same rules run top-down."""
    from vrdemo.kb import KnowledgeBase

    path = tmp_path / "graph.ttl"
    path.write_text(GRAPH)
    kbs = []
    for rules in (OVER_RDF, top_down(OVER_RDF)):
        kb = KnowledgeBase()
        kb.load_experiments(path)
        kb.program.consult_text(rules, "over_rdf.dl")
        kbs.append(kb.program)
    return kbs[0], kbs[1]


@pytest.mark.parametrize(
    "query",
    [
        "within(x:ep1, B)",  # a cycle in the data: a -> c -> d -> a
        "within(A, B)",
        "within(A, x:a)",
        "sized(A, S)",  # 1.0 and 1 stay apart
        "sized(x:ep2, S), S == 1",
        "linked(A, B)",  # the predicate unbound: every triple read
        "rdf_has(E, x:part, _), aggregate_all(count, within(E, _), N)",  # many keys at once
    ],
)
def test_a_tabled_predicate_over_rdf_has_is_set_at_a_time(
    over_rdf: tuple[Program, Program], query: str
) -> None:
    program, reference = over_rdf
    assert answer_set(program, query) == answer_set(reference, query)
    assert takes(program, "within", 2, (True, False))
    assert takes(program, "linked", 2, (False, False))
    assert not takes(reference, "within", 2, (True, False))


def test_a_registered_relation_is_read_by_the_fixpoint_and_one_that_may_raise_is_not() -> None:
    from vrdemo.logic.relation import Relation

    class Parts(Relation):
        arity = 2

        def lookup(self, pattern: tuple[bool, ...], key: tuple[object, ...]) -> list[tuple]:
            out = []
            for pair in [(1, 2), (2, 3), (3, 1), (3, 4)]:
                given = tuple(v for v, g in zip(pair, pattern, strict=True) if g)
                if given == key:
                    out.append(tuple(v for v, g in zip(pair, pattern, strict=True) if not g))
            return out

    rules = (
        ":- table reach/2.\nreach(X, Y) :- part(X, Y).\nreach(X, Y) :- part(X, Z), reach(Z, Y).\n"
    )
    program, reference = Program(), Program()
    program.register("part", Parts())
    program.consult_text(rules)
    reference.register("part", Parts())
    reference.consult_text(top_down(rules))
    assert takes(program, "reach", 2, (True, False))
    for query in ("reach(1, Y)", "reach(X, Y)", "reach(X, 4)"):
        assert answer_set(program, query) == answer_set(reference, query), query
    raising = Parts()
    raising.may_raise = True
    program = Program()
    program.register("part", raising)
    program.consult_text(rules)
    assert not takes(program, "reach", 2, (True, False))
    assert len(program.ask("reach(1, Y)")) == 4


WEIGHTS = ((1, 2.5), (2, "kg"), (3, 2.5), (2.5, 1), ("kg", 3), (4, 1.0), (1.0, 4))


def weight_relation(whole: bool) -> Relation:
    """A registered relation of floats, strings and integers (values that are not their own
    keys in the fixpoint's rows), answering every pattern or, ``whole``, none bound."""
    from vrdemo.logic.terms import String

    rows = [tuple(String(v) if type(v) is str else v for v in row) for row in WEIGHTS]

    class Weight(Relation):
        name = "weight"
        arity = 2

        def supports(self, pattern: tuple[bool, ...]) -> bool:
            return not whole or not any(pattern)

        def lookup(self, pattern: tuple[bool, ...], key: tuple[object, ...]) -> list[tuple]:
            out = []
            for row in rows:
                given = tuple(v for v, g in zip(row, pattern, strict=True) if g)
                if all(type(a) is type(b) and a == b for a, b in zip(given, key, strict=True)):
                    out.append(tuple(v for v, g in zip(row, pattern, strict=True) if not g))
            return out

    return Weight()


@pytest.mark.parametrize("whole", [False, True], ids=["probed", "scanned"])
@pytest.mark.parametrize(
    "query",
    ["heavier(1, Y)", "heavier(2.5, Y)", "heavier(X, Y)", "heavier(X, 1)", "heavier(1.0, Y)"],
)
def test_a_relation_s_floats_and_strings_stay_apart(whole: bool, query: str) -> None:
    """A probe keyed by a float or a string asks the relation for the term, and the answers
    that are not their own keys are keyed (1 and 1.0 apart, "kg" a string)."""
    rules = (
        ":- table heavier/2.\n"
        "heavier(X, Y) :- weight(X, Y).\n"
        "heavier(X, Z) :- weight(X, Y), heavier(Y, Z).\n"
    )
    program, reference = Program(), Program()
    program.register("weight", weight_relation(whole))
    program.consult_text(rules)
    reference.register("weight", weight_relation(whole))
    reference.consult_text(top_down(rules))
    assert takes(program, "heavier", 2, (True, False))
    assert answer_set(program, query) == answer_set(reference, query)
    assert answer_set(program, "heavier(X, Y)")


def test_tables_over_rdf_are_renewed_when_more_triples_are_loaded(tmp_path: Path) -> None:
    from vrdemo.kb import KnowledgeBase

    (tmp_path / "one.ttl").write_text(GRAPH)
    (tmp_path / "two.ttl").write_text("@prefix x: <http://x.org/#> .\nx:f x:part x:g .\n")
    kb = KnowledgeBase()
    kb.load_experiments(tmp_path / "one.ttl")
    kb.program.consult_text(OVER_RDF, "over_rdf.dl")
    assert len(kb.ask("within(x:ep2, B)")) == 2
    kb.load_experiments(tmp_path / "two.ttl")
    assert len(kb.ask("within(x:ep2, B)")) == 3


HELPED = """
:- table later/2.
later(A, B) :- next(A, B).
later(A, C) :- next(A, B), later(B, C).
next(A, B) :- span(A, _, E), span(B, S, _), E < S.
next(A, B) :- span(A, S, _), span(B, S2, _), S =:= S2, A @< B.
span(a, 0, 1). span(b, 2, 3.0). span(c, 3.0, 4). span(d, 2.0, 5). span(e, 6, 7).
"""


ALLEN_HELPED = """
:- table later/2.
later(A, B) :- next(A, B).
later(A, C) :- next(A, B), later(B, C).
next(A, B) :- span(A, I), span(B, J), comp_beforeI(I, J).
next(A, B) :- span(A, I), span(B, J), A @< B, overlaps(I, J).
span(a, [0, 1]). span(b, [2, 3.0]). span(c, [2.5, 4]). span(d, [2.0, 5]). span(e, [6, 7]).
"""


@pytest.mark.parametrize("query", ["later(a, X)", "later(X, Y)", "later(X, e)", "later(a, e)"])
@pytest.mark.parametrize("text", [HELPED, ALLEN_HELPED], ids=["comparisons", "allen"])
def test_an_untabled_helper_of_rules_is_derived_with_its_caller(text: str, query: str) -> None:
    program = Program.from_text(text)
    assert takes(program, "later", 2, (True, False))
    reference = Program.from_text(top_down(text))
    assert answer_set(program, query) == answer_set(reference, query)
    assert answer_set(program, query)  # something to compare


def test_a_comparison_of_non_numbers_raises_the_built_ins_error() -> None:
    text = HELPED.replace("span(e, 6, 7).", "span(e, six, 7).")
    assert takes(Program.from_text(text), "later", 2, (True, False))
    errors = []
    for program in (Program.from_text(text), Program.from_text(top_down(text))):
        with pytest.raises(RuleError) as info:
            program.ask("later(a, X)")
        errors.append((info.value.kind, info.value.message))
    assert errors[0] == errors[1]
    assert errors[0][0] == "type error"
