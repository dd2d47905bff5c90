"""`vrdemo why` as a user meets it: the example of the issue, JSON, and bad input."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.kb import KnowledgeBase
from vrdemo.logic.terms import IRI

REPO = Path(__file__).resolve().parents[1]
PANCAKE = str(REPO / "rules" / "pancake.dl")
SAMPLE = str(REPO / "data" / "sample")
VRLOG = "http://vrdemo.org/kb/log#"


def run(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(app, list(args))
    return result.exit_code, result.stdout, result.stderr


def test_why_a_failed_pancake_failed() -> None:
    code, out, _ = run("why", PANCAKE, "pancake_success(vrlog:pancake_000004)", "--data", SAMPLE)
    assert code == 0
    lines = out.splitlines()
    assert lines[:2] == ["?- pancake_success(vrlog:pancake_000004)", "does not hold."]
    assert lines[3].startswith("It fails at \\+batter_spilled(vrlog:pancake_000004)")
    assert "pancake.dl:" in lines[3]
    # the numbers behind it and the grasp it names, as the knowledge base has them
    kb = KnowledgeBase.open(SAMPLE)
    kb.consult(PANCAKE)
    (spill,) = kb.ask(
        "batter_elsewhere(vrlog:pancake_000004, N), batter_size(vrlog:pancake_000004, S)"
    )
    assert f"{spill['N']}>0.05*{spill['S']}   ({spill['N']} > {0.05 * spill['S']})" in out
    grasp = "vrlog:pancake_000004_GraspingSomething_1"
    start, end = kb.store.interval_of(IRI(VRLOG + "pancake_000004_GraspingSomething_1"))
    assert f"{grasp}: knowrob:GraspingSomething, {start:.2f}–{end:.2f} s" in out


def test_why_a_goal_holds_as_json() -> None:
    code, out, _ = run(
        "why", PANCAKE, "pancake_success(Ep)", "--data", SAMPLE, "--format", "json", "--proofs", "2"
    )
    assert code == 0
    data = json.loads(out)
    assert data["holds"] and data["more"] and len(data["proofs"]) == 2
    assert data["answers"][0] == {"Ep": "http://vrdemo.org/kb/log#pancake_000003"}
    root = data["proofs"][0]
    assert root["goal"] == "pancake_success(vrlog:pancake_000003)"
    assert root["clause"]["file"].endswith("pancake.dl")


def test_bad_input_is_an_error_that_says_where(tmp_path: Path) -> None:
    code, _, err = run("why", PANCAKE, "pancake_success(Ep", "--data", SAMPLE)
    assert code == 2 and "syntax error" in err and "^" in err
    code, _, err = run("why", PANCAKE, "pancake_sucess(Ep)", "--data", SAMPLE)
    assert code == 2 and "unknown predicate pancake_sucess/1" in err
    code, _, err = run("why", PANCAKE, "pancake_success(Ep)", "--data", str(tmp_path / "none"))
    assert code == 2 and "error:" in err
    code, _, err = run("why", PANCAKE, "pancake_success(Ep)", "--data", SAMPLE, "--depth", "-1")
    assert code == 2


def test_why_takes_the_options_of_query_with_their_defaults() -> None:
    """One definition of the shared options (vrdemo/cli/options.py): the same names, help
    and defaults in both commands."""
    import typer.main

    command = typer.main.get_command(app)
    ctx = command.make_context("vrdemo", ["why", "--help"], resilient_parsing=True)
    shared = {"data", "timeout", "steps", "max_digits", "output", "file"}

    def params(name: str) -> dict[str, tuple]:
        sub = command.get_command(ctx, name)  # type: ignore[attr-defined]
        return {
            p.name: (tuple(p.opts), p.help if hasattr(p, "help") else None, p.default)
            for p in sub.params
            if p.name in shared
        }

    query, why = params("query"), params("why")
    assert set(query) == set(why) == shared
    for name in shared - {"output"}:
        assert query[name] == why[name], name
    assert query["output"][:2] == why["output"][:2]  # each its own formats
    code, out, _ = run("why", "--help")
    assert code == 0 and "20000000" in out and "600" in out and "100000" in out


def test_why_keeps_its_budgets_and_says_how_to_raise_them(tmp_path: Path) -> None:
    path = tmp_path / "loop.dl"
    path.write_text("p :- p.\nq(X) :- X is 2 ** (2 ** 40).\nr :- s, s, s.\ns :- p.\n")
    code, _, err = run("why", str(path), "p", "--steps", "50000")
    assert code == 2 and "budget of 50000 steps (raise it with --steps)" in err
    code, _, err = run("why", str(path), "r", "--steps", "50000", "--depth", "2")
    assert code == 2 and "budget of 50000 steps (raise it with --steps)" in err
    code, _, err = run("why", str(path), "q(X)", "--max-digits", "1000")
    assert code == 2 and "more than the limit of 1000 (raise it with --max-digits)" in err
    code, _, err = run("why", str(path), "p", "--timeout", "0.2", "--steps", "1000000000")
    assert code == 2 and "time budget of 0.2 s (raise it with --timeout)" in err
    for option in (["--steps", "0"], ["--timeout", "nan"], ["--max-digits", "0"]):
        code, out, err = run("why", str(path), "p", *option)
        assert code == 2 and out == "" and "Invalid value" in err
