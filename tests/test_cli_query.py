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
