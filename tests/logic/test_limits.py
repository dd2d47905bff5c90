"""Budgets (a clear BudgetExceeded, never a hang) and depth: recursion and lists a million deep
answer without Python's stack, and no RecursionError reaches the user."""

from __future__ import annotations

import time

import pytest

from vrdemo.logic import BudgetExceeded, Program, RuleError

LOOPS = """
loop :- loop.
grow(X) :- grow(f(X)).
nat(0).
nat(N) :- nat(M), N is M + 1.
left(X) :- left(X), fail.
"""


@pytest.mark.parametrize("query", ["loop", "grow(a)", "nat(X), X < 0", "left(a)"])
def test_step_budget_stops_a_runaway_query(query: str) -> None:
    program = Program.from_text(LOOPS, "loops.dl")
    with pytest.raises(BudgetExceeded) as info:
        program.ask(query, steps=50_000)
    assert info.value.kind == "resource error"
    assert info.value.message == (
        "the query ran past its budget of 50000 steps (raise it with steps=…)"
    )
    assert info.value.file == "loops.dl"  # where the query was when it ran out


def test_time_budget_stops_a_runaway_query() -> None:
    program = Program.from_text(LOOPS, "loops.dl")
    started = time.monotonic()
    with pytest.raises(BudgetExceeded) as info:
        program.ask("nat(X), X < 0", seconds=0.3)
    assert info.value.message == (
        "the query ran past its time budget of 0.3 s (raise it with seconds=…)"
    )
    assert time.monotonic() - started < 30  # it stopped (not a timing assertion: no hang)


def test_budget_exceeded_is_a_rule_error() -> None:
    program = Program.from_text(LOOPS)
    with pytest.raises(RuleError):
        program.ask("loop", steps=1000)


def test_budget_on_a_lazy_solve() -> None:
    program = Program.from_text(LOOPS)
    answers = program.solve("nat(X), X < 0", steps=10_000)
    with pytest.raises(BudgetExceeded):
        next(answers)


def test_a_query_within_its_budget_answers() -> None:
    program = Program.from_text(LOOPS)
    assert program.ask("nat(X), X >= 3, X =< 4 -> true ; true", steps=10_000) == [{"X": 3}]


def test_the_program_is_usable_after_a_budget_error() -> None:
    program = Program.from_text(LOOPS + ":- table t/1.\nt(X) :- nat(X), X < 0.\nt(1).\n")
    with pytest.raises(BudgetExceeded):
        program.ask("t(X)", steps=5_000)
    assert program.ask("nat(X), X > 2 -> true ; true") == [{"X": 3}]
    with pytest.raises(BudgetExceeded):  # the half-filled table was not kept as complete
        program.ask("t(X)", steps=5_000)


# -- depth --------------------------------------------------------------------------------
DEEP = """
down(0).
down(N) :- N > 0, M is N - 1, down(M).
len([], 0).
len([_|T], N) :- len(T, M), N is M + 1.
deep(0, z).
deep(N, f(X)) :- N > 0, M is N - 1, deep(M, X).
"""


def test_down_a_million() -> None:
    assert Program.from_text(DEEP).ask("down(1000000)") == [{}]


def test_non_tail_recursion_deeper_than_any_python_stack() -> None:
    query = "findall(X, between(1, 300000, X), _L), len(_L, N)"
    assert Program.from_text(DEEP).ask(query) == [{"X": None, "N": 300000}]


def test_million_element_lists_through_length_and_append() -> None:
    query = "length(_Open, 1000000), append(_Open, [x], _M), length(_M, N), last(_M, Last)"
    assert Program.from_text(DEEP).ask(query) == [{"N": 1000001, "Last": "x"}]


def test_million_element_list_through_msort() -> None:
    query = "findall(I, between(1, 1000000, I), _L), msort([0|_L], _S), last(_S, Last), _S = [F|_]"
    assert Program.from_text(DEEP).ask(query) == [{"I": None, "Last": 1000000, "F": 0}]


def test_a_long_list_as_an_answer() -> None:
    (answer,) = Program.from_text(DEEP).ask("findall(X, between(1, 200000, X), L)")
    assert answer["L"] == list(range(1, 200001))


def test_deeply_nested_terms_unify_and_compare() -> None:
    query = "deep(100000, _X), deep(100000, _Y), _X = _Y, _X == _Y, \\+ _X = f(f(a))"
    assert Program.from_text(DEEP).ask(query) == [{}]


def test_copying_a_deeply_nested_term() -> None:
    # findall copies its template: without recursion, however deep it is.
    query = "deep(100000, _X), findall(_X, true, [_Y]), _X == _Y, copy_term(_X, _Z), _Z = _X"
    assert Program.from_text(DEEP).ask(query) == [{}]


def test_a_deeply_nested_answer() -> None:
    (answer,) = Program.from_text(DEEP).ask("deep(100000, X)")
    text = str(answer["X"])  # converted and written without recursion
    assert text.startswith("f(f(") and text.endswith("(z)" + ")" * 99_999)


def test_cyclic_terms_unify_compare_and_print_as_swi_prolog_writes_them() -> None:
    program = Program.from_text("")
    query = "X = f(X), Y = f(Y), X = Y, X == Y, copy_term(X, Z), Z == X, Z = f(f(Z))"
    (answer,) = program.ask(query)
    assert str(answer["X"]) == str(answer["Y"]) == "@(S_1,[S_1=f(S_1)])"
    (answer,) = program.ask("X = [a|X]")
    assert str(answer["X"]) == "@(S_1,[S_1=[a|S_1]])"
    with pytest.raises(RuleError) as info:
        program.ask("X = [a|X], length(X, N)")
    assert info.value.kind == "type error"


# -- deep text: the parser, the clause compiler and the walkers never recurse in Python --------
# (20,000 deep in the default run, 100,000 in the slow one: both far past Python's stack)
@pytest.fixture(params=[20_000, pytest.param(100_000, marks=pytest.mark.slow)])
def depth(request: pytest.FixtureRequest) -> int:
    return int(request.param)


def test_deeply_nested_compound_in_a_rule(depth: int) -> None:
    deep = "f(" * depth + "a" + ")" * depth
    program = Program.from_text(f"p(X) :- X = {deep}.\nq :- p(X), p(Y), X == Y, X = Y.\n")
    assert program.ask("q") == [{}]


def test_deeply_nested_parentheses(depth: int) -> None:
    program = Program.from_text("p :- " + "(" * depth + "true" + ")" * depth + ".\n")
    assert program.ask("p") == [{}]


def test_a_long_chain_of_prefix_operators(depth: int) -> None:
    program = Program.from_text("p(X) :- X = " + "- " * depth + "a.\n")
    assert len(program.ask("p(X), X = -(Y)")) == 1


def test_a_body_of_many_goals(depth: int) -> None:
    program = Program.from_text("p :- " + ", ".join(["true"] * depth) + ".\n")
    assert program.ask("p") == [{}]


def test_a_long_arithmetic_expression(depth: int) -> None:
    program = Program.from_text("p(X) :- X is " + " + ".join(["1"] * depth) + ".\n")
    assert program.ask("p(X)") == [{"X": depth}]


def test_a_long_list_literal_with_a_variable(depth: int) -> None:
    items = ", ".join(["X"] * (depth + 1))
    program = Program.from_text(f"p(X, L) :- L = [{items}].\n")
    assert program.ask("p(a, L), length(L, N), last(L, E)", steps=10 * depth) == [
        {"L": ["a"] * (depth + 1), "N": depth + 1, "E": "a"}
    ]


def test_terms_the_engine_built_compare_and_sort_however_deep() -> None:
    program = Program.from_text(DEEP)
    query = "deep(100000, A), deep(100000, B), A == B, msort([A, A], [C|_]), C == A"
    assert len(program.ask(query)) == 1


@pytest.mark.parametrize("expression", ["2 ** (2 ** 40)", "1 << (1 << 40)", "7 ^ 10 ** 9"])
def test_huge_integers_are_refused_before_they_are_computed(expression: str) -> None:
    with pytest.raises(RuleError) as info:
        Program.from_text("").ask(f"X is {expression}", steps=1000)
    assert info.value.kind == "resource error"
    assert "more than the limit of 100000" in info.value.message
    catch = f"catch(X is {expression}, error(resource_error(R), _), true)"
    assert Program.from_text("").ask(catch) == [{"X": None, "R": "integer_size"}]


def test_the_integer_limit_can_be_raised() -> None:
    from vrdemo.logic.engine import Budget

    program = Program.from_text("")
    with pytest.raises(RuleError):
        program.ask("X is 10 ** 200000, Y is X mod 7")
    assert program.ask("X is 10 ** 200000 mod 7", budget=Budget(digits=300_000)) == [{"X": 2}]


def test_length_enumerates_in_constant_time_per_answer() -> None:
    # Each longer list used to be built anew: 200,000 steps were hours of work.
    with pytest.raises(BudgetExceeded):
        Program.from_text("").ask("length(L, N), fail", steps=200_000)


def test_answers_are_charged_to_the_step_budget() -> None:
    # Each answer of length(L, N) is made in a step but is one cell longer than the last:
    # 200,000 steps were 200,000 answers and 2e10 cells to convert (a hang, then no memory).
    answers = Program.from_text("").solve("length(L, N)", steps=5_000)
    got = []
    with pytest.raises(BudgetExceeded):
        got.extend(answers)
    assert 50 < len(got) < 200  # about the square root of twice the budget
    assert got[-1]["N"] == len(got) - 1


def test_a_time_budget_holds_when_steps_are_slow() -> None:
    # Each step writes a 50,000-digit integer: checking the clock every 4,096 steps would
    # overrun a 1 s budget by minutes; the checks come as often as the steps are slow.
    program = Program.from_text("")
    started = time.monotonic()
    with pytest.raises(BudgetExceeded):
        program.ask("between(1, inf, _), X is 10 ** 50000, atom_length(X, _), fail", seconds=1)
    assert time.monotonic() - started < 60  # it stopped (not a timing assertion: no hang)


def test_memory_use_past_its_share_of_a_limit_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    import resource

    from vrdemo.logic import memory

    fields = memory._statm()
    if fields is None:
        pytest.skip("no /proc/self/statm here: the memory check does not run")
    used = fields[0] * memory.PAGE
    limits = {resource.RLIMIT_AS: int(used / 0.95), resource.RLIMIT_DATA: resource.RLIM_INFINITY}
    monkeypatch.setattr(resource, "getrlimit", lambda kind: (limits[kind], limits[kind]))
    assert memory.over_limit() == (
        f"it used {used / 1e9:.1f} GB of the {limits[resource.RLIMIT_AS] / 1e9:.1f} GB"
        " its address space (ulimit -v) allows"
    )
    limits[resource.RLIMIT_AS] = resource.RLIM_INFINITY
    assert memory.over_limit() is None


# A query that would fill memory, set-at-a-time (a findall of a library predicate's answers, the
# rows held outside the engine) and top-down (a continuation that grows), in a process whose
# address space is limited so that the check stops it after about 100 MB more: a
# BudgetExceeded naming memory, in seconds (issue 13: under `ulimit -v` such a query thrashed
# for minutes, or spun in a MemoryError it had no memory left to report).
OUT_OF_MEMORY = """
import resource, sys
from vrdemo.logic import BudgetExceeded, Program, memory
program = Program.from_text("q :- q, true.", "q.dl")
program.ask("true")
fields = memory._statm()
if fields is None:
    sys.exit(3)
limit = int((fields[0] * memory.PAGE + 100_000_000) / memory.SHARE)
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
try:
    program.ask(sys.argv[1], steps=10**12, seconds=600)
except BudgetExceeded as error:
    print(error.message)
"""


@pytest.mark.parametrize("query", ["findall(X, between(1, 100000000, X), L)", "q"])
def test_a_query_that_fills_memory_stops_with_a_resource_error(query: str) -> None:
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-c", OUT_OF_MEMORY, query], capture_output=True, text=True, timeout=300
    )
    if done.returncode == 3:
        pytest.skip("no /proc/self/statm here: the memory check does not run")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("the query ran out of memory: it used "), done.stdout
    assert "its address space (ulimit -v) allows" in done.stdout


# A key deeper than KEY_DEPTH (a long list) crashed the process when a dict or set hashed it:
# Python hashes nested tuples by C recursion that no recursion limit guards (a list of
# 150,000 elements was enough on an 8 MB stack).
DEEP_KEYS = """
short([1, 2, 3]).
long(L) :- findall(X, between(1, 200000, X), L).
:- table long_t/1.
long_t(L) :- long(L).
:- table either/1.
either(L) :- short(L).
either(L) :- long(L).
"""


@pytest.mark.parametrize(
    ("query", "count"),
    [
        ("long(L), \\+ short(L)", 1),  # a fact's index probed with the deep list
        ("long_t(L), L = [1|_]", 1),  # a tabled answer keyed by it (top-down tabling)
        ("either(L), L = [1|_]", 2),  # and by the set-at-a-time tables (semi-naive)
    ],
)
def test_a_key_deeper_than_python_can_hash_answers(query: str, count: int) -> None:
    assert len(Program.from_text(DEEP_KEYS).ask(query)) == count


def test_facts_holding_a_deep_list_are_found_by_it() -> None:
    program = Program.from_text(DEEP_KEYS + "match(N) :- long(L), deep(L, N).\n")
    long_list = list(range(1, 200001))
    program.add_facts("deep", [(long_list, "long"), ([1, 2], "short"), (long_list, "again")])
    assert program.ask("match(N)") == [{"N": "long"}, {"N": "again"}]


def test_deep_keys_equal_exactly_when_the_terms_do() -> None:
    from vrdemo.logic.variants import KEY_DEPTH, DeepKey, variant_key

    def nested(n: int, leaf: object) -> object:
        term: object = leaf
        for _ in range(n):
            term = ("f", term)
        return term

    deep = variant_key(nested(KEY_DEPTH + 5, "a"))
    assert type(deep) is DeepKey
    assert deep == variant_key(nested(KEY_DEPTH + 5, "a"))
    assert hash(deep) == hash(variant_key(nested(KEY_DEPTH + 5, "a")))
    assert deep != variant_key(nested(KEY_DEPTH + 5, "b"))
    assert deep != variant_key(nested(KEY_DEPTH + 4, "a"))
    assert variant_key(nested(KEY_DEPTH + 5, 1)) != variant_key(nested(KEY_DEPTH + 5, 1.0))
    assert type(variant_key(nested(KEY_DEPTH - 5, "a"))) is tuple  # shallow: as it was
    hash(variant_key(nested(300_000, "a")))  # no crash
