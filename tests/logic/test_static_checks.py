"""Mistakes found before anything runs: where they are reported."""

from __future__ import annotations

import pytest

from vrdemo.logic import Program, RuleError


def test_a_number_as_a_goal_is_reported_at_its_clause() -> None:
    with pytest.raises(RuleError) as error:
        Program.from_text("q.\np(a) :- q, 1.\n", "x.dl")
    assert str(error.value) == (
        "x.dl:2:1: type error: a goal must be callable, found 1\np(a) :- q, 1.\n^"
    )


def test_singletons_are_warnings_not_errors() -> None:
    program = Program.from_text("p(X, Y) :- q(X).\nq(1).\nr(_Unused).\n", "x.dl")
    assert [w.headline() for w in program.warnings] == [
        "x.dl:1:6: warning: singleton variable Y in p/2"
    ]
    assert program.ask("p(1, Z)") == [{"Z": None}]
