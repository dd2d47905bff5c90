"""`vrdemo query` and `vrdemo info` as a user meets them: output formats, exit codes, messages."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from vrdemo.cli import app

RULES = """\
% a family
parent(tom, bob).
parent(bob, ann).
ancestor(X, Y) :- parent(X, Y).
ancestor(X, Y) :- parent(X, Z), ancestor(Z, Y).
iri(knowrob:'Spatula').
?- ancestor(tom, Who).
?- aggregate_all(count, ancestor(_, _), N).
"""


@pytest.fixture
def rules(tmp_path: Path) -> Path:
    path = tmp_path / "family.dl"
    path.write_text(RULES)
    return path


def run(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(app, list(args))
    return result.exit_code, result.stdout, result.stderr


def test_runs_the_files_queries_as_tables(rules: Path, tmp_path: Path) -> None:
    code, out, _ = run("query", str(rules), "--data", str(tmp_path / "none"))
    assert code == 2  # a dataset that does not exist is an error
    code, out, err = run("query", str(rules))
    assert code == 0, err
    assert "?- ancestor(tom, Who)  (2 answers)" in out
    assert "bob" in out and "ann" in out
    assert "?- aggregate_all(count, ancestor(_, _), N)  (1 answer)" in out


def test_goal_json_and_csv(rules: Path) -> None:
    code, out, _ = run("query", str(rules), "--goal", "ancestor(X, ann)", "--format", "json")
    assert code == 0
    assert json.loads(out) == [{"X": "bob"}, {"X": "tom"}]
    code, out, _ = run("query", str(rules), "-g", "iri(I)", "-f", "csv")
    assert out.splitlines() == ["I", "http://knowrob.org/kb/knowrob.owl#Spatula"]
    code, out, _ = run("query", str(rules), "-g", "iri(I)")
    assert "knowrob:Spatula" in out


def test_no_answers_is_success(rules: Path) -> None:
    code, out, _ = run("query", str(rules), "-g", "ancestor(ann, X)", "-f", "json")
    assert (code, json.loads(out)) == (0, [])


def test_rule_errors_exit_2_with_location_and_caret(rules: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.dl"
    bad.write_text("p(X) :- q(X.\n")
    code, out, err = run("query", str(bad))
    assert code == 2 and out == ""
    headline = f"{bad}:1:12: syntax error: expected ')', found end of clause"
    assert err == headline + "\np(X) :- q(X.\n           ^\n"
    code, _, err = run("query", str(rules), "-g", "ancestr(X, Y)")
    assert code == 2
    assert err.startswith("<query>:1:1: existence error: unknown predicate ancestr/2")
    code, _, err = run("query", str(tmp_path / "missing.dl"))
    assert code == 2 and "cannot read" in err


def test_budget_stops_a_runaway_query(tmp_path: Path) -> None:
    path = tmp_path / "loop.dl"
    path.write_text("loop :- loop.\n")
    code, _, err = run("query", str(path), "-g", "loop", "--steps", "10000")
    assert code == 2
    assert "ran past its budget of 10000 steps" in err


def test_info_on_a_missing_dataset(tmp_path: Path) -> None:
    code, _, err = run("info", str(tmp_path / "nothing"))
    assert code == 2 and "nothing: no such dataset folder" in err


def test_singleton_variables_are_warned_about(tmp_path: Path) -> None:
    path = tmp_path / "typo.dl"
    path.write_text("p(Ep) :- q(EP).\nq(1).\n")
    code, _, err = run("query", str(path), "-g", "p(X)")
    assert code == 0
    assert f"{path}:1:3: warning: singleton variable Ep in p/1" in err
    assert f"{path}:1:12: warning: singleton variable EP in p/1" in err


# -- answers are data, not markup; budgets have defaults a user can raise (issue 13) ----------
@pytest.mark.parametrize(
    ("goal", "shown"),
    [
        ("X = [spatula, hand]", "[spatula, hand]"),
        ("X = '[/x]'", "[/x]"),
        ("X = '[bold]b[/bold]'", "[bold]b[/bold]"),
        ("X = f('[/x]'), Y = '[/x]'", "f('[/x]')"),
    ],
)
def test_answers_are_shown_as_they_are(rules: Path, goal: str, shown: str) -> None:
    code, out, err = run("query", str(rules), "-g", goal)
    assert code == 0, err
    assert shown in out
    assert f"?- {goal}" in out  # the heading is not read as markup either


@pytest.mark.parametrize(
    ("goal", "shown"),
    [
        ("C = f(X, Y, X)", "f(X,Y,X)"),  # was f(_G43552,_G43600,_G43648): three variables
        ("copy_term(f(X, Y, X), C)", "f(_G1,_G2,_G1)"),
        ("C = g(A, [A, B]), D = h(B)", "h(B)"),
    ],
)
def test_an_answers_shared_variables_are_printed_shared(rules: Path, goal: str, shown: str) -> None:
    code, out, err = run("query", str(rules), "-g", goal, "-f", "json")
    assert code == 0, err
    assert f'"{shown}"' in out


@pytest.mark.parametrize(
    ("goal", "shown"),
    [
        ("X = [A, A, B], Y = f(B)", "[A, A, B]"),  # was [_, _, _]: one variable or three?
        ("X = [_, _]", "[_G1, _G2]"),
        ("X = [[A], f(A)]", "[[A], f(A)]"),
    ],
)
def test_a_lists_variables_are_shown_by_name_in_the_table(
    rules: Path, goal: str, shown: str
) -> None:
    code, out, err = run("query", str(rules), "-g", goal)
    assert code == 0, err
    table = out.split("\n", 1)[1]  # the heading repeats the goal
    assert shown in table


def test_a_huge_atom_is_printed_whole(rules: Path) -> None:
    code, out, err = run("query", str(rules), "-g", "atom_length(X, 1000000) ; true")
    assert code == 2  # atom_length/2 of an unbound atom: an instantiation error
    big = "x" * 1_000_000
    path = rules.parent / "big.dl"
    path.write_text(f"big('{big}').\n")
    code, out, err = run("query", str(path), "-g", "big(X)")
    assert code == 0, err
    assert f"X = {big}\n" in out


def test_a_lone_surrogate_is_printed_escaped() -> None:
    # The reader refuses one (\\xD800\\ is no character), but data can hold one.
    from vrdemo.cli.output import OutputFormat, render

    results = [("t(X)", [{"X": "a\ud800b"}])]
    assert "a\\xD800\\b" in render(results, OutputFormat.table)
    assert render(results, OutputFormat.csv) == "X\na\\xD800\\b\n"
    render(results, OutputFormat.table).encode("utf-8")  # printable


def test_a_cyclic_answer_is_printed_as_swi_prolog_prints_it(rules: Path) -> None:
    code, out, err = run("query", str(rules), "-g", "X = [a|X]")
    assert code == 0, err
    assert "@(S_1,[S_1=[a|S_1]])" in out


def test_a_programs_prefixes_are_its_own(tmp_path: Path) -> None:
    one, two = tmp_path / "one.dl", tmp_path / "two.dl"
    one.write_text(":- prefix(ex, 'http://one.org/#').\nt(ex:a).\n")
    two.write_text(":- prefix(ex, 'http://two.org/#').\nt(ex:a).\n")
    _, out_one, _ = run("query", str(one), "-g", "t(X)")
    _, out_two, _ = run("query", str(two), "-g", "t(X)")
    assert "ex:a" in out_one and "ex:a" in out_two  # before, the first program's prefix won
    from vrdemo.logic import IRI

    assert str(IRI("http://two.org/#a")) == "http://two.org/#a"  # not registered globally


@pytest.mark.parametrize(
    "option",
    [
        ["--steps", "0"],
        ["--steps", "-5"],
        ["--timeout", "-1"],
        ["--timeout", "nan"],
        ["--timeout", "inf"],
        ["--max-digits", "0"],
    ],
)
def test_bad_budgets_are_refused(rules: Path, option: list[str]) -> None:
    code, out, err = run("query", str(rules), "-g", "true", *option)
    assert code == 2 and out == ""
    assert "Invalid value" in err and option[0] in err


def test_a_default_budget_stops_a_runaway_query_and_says_how_to_raise_it(tmp_path: Path) -> None:
    path = tmp_path / "loop.dl"
    path.write_text("p :- p.\n")
    from vrdemo.cli import query as query_module

    original = query_module.DEFAULT_STEPS
    code, _, err = run("query", str(path), "-g", "p", "--steps", "50000")
    assert code == 2
    assert "ran past its budget of 50000 steps (raise it with --steps)" in err
    assert original == 20_000_000


def test_big_integers_stop_at_the_digit_limit(rules: Path) -> None:
    code, _, err = run("query", str(rules), "-g", "X is 2 ** (2 ** 40)", "--steps", "1000")
    assert code == 2
    assert "more than the limit of 100000 (raise it with --max-digits)" in err
    code, out, err = run("query", str(rules), "-g", "X is 10 ** 5000, Y is X + 1", "-f", "json")
    assert code == 0, err
    assert f'"Y": 1{"0" * 4999}1' in out


@pytest.mark.slow
@pytest.mark.parametrize(
    "goal",
    [
        "q",  # q :- q, true. grows its continuation until memory runs out
        "findall(X, between(1, 100000000, X), L), length(L, N)",
        "X = [a|X], length(X, N)",
    ],
)
def test_out_of_memory_is_a_clean_resource_error(tmp_path: Path, goal: str) -> None:
    """Under ``ulimit -v 3000000`` (3 GB of address space), as in issue 13."""
    import resource
    import subprocess
    import sys

    path = tmp_path / "q.dl"
    path.write_text("q :- q, true.\n")

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (3_000_000 * 1024, 3_000_000 * 1024))

    command = [sys.executable, "-m", "vrdemo", "query", str(path), "-g", goal]
    command += ["--steps", "1000000000", "--timeout", "120"]
    done = subprocess.run(command, capture_output=True, text=True, preexec_fn=limit, timeout=300)
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    assert "resource error" in done.stderr or "type error" in done.stderr


def test_the_default_budgets_are_shown_in_the_help() -> None:
    code, out, _ = run("query", "--help")
    assert code == 0
    assert "20000000" in out and "600" in out and "100000" in out


def test_explain_plan_names_the_evaluator_of_each_predicate(rules: Path) -> None:
    code, out, _ = run("query", str(rules), "--explain-plan")
    assert code == 0, out
    # ancestor/2 calls itself: set-at-a-time, its plan calls itself for the keys it reaches
    assert "query ancestor(tom,Who): set-at-a-time" in out
    assert "ancestor/2 (bf): set-at-a-time" in out
    assert "parent/2: facts" in out
    code, out, _ = run(
        "query", str(rules), "--explain-plan", "--goal", "parent(X, Y), \\+ parent(Y, _)"
    )
    assert code == 0, out
    assert out.startswith("query parent(X,Y), \\+parent(Y,_): set-at-a-time")
    assert "[negation" in out


def test_a_library_predicate_of_many_answers_stops_at_the_time_budget(rules: Path) -> None:
    """Set-at-a-time, a library predicate's answers come from the top-down engine row by row:
    within the query's time budget (it ran unbounded, whatever --timeout said)."""
    goal = "findall(X, between(1, 100000000, X), L), length(L, N)"
    code, _, err = run("query", str(rules), "-g", goal, "--timeout", "1")
    assert code == 2
    assert "ran past its time budget of 1 s (raise it with --timeout)" in err
