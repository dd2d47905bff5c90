"""`vrdemo why` as a user meets it: the example of the issue, JSON, and bad input."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from vrdemo.cli import app

REPO = Path(__file__).resolve().parents[1]
PANCAKE = str(REPO / "rules" / "pancake.dl")
SAMPLE = str(REPO / "data" / "sample")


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
    assert "20>0.05*250   (20 > 12.5)" in out
    assert "vrlog:pancake_000004_GraspingSomething_1: knowrob:GraspingSomething, 1.60–7.90 s" in out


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
