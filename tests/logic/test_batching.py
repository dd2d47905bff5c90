"""Program.ask's batching of foreign calls gives the answers of calling one at a time."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import pytest

from vrdemo.logic import Program

RULES = """
item(1). item(2). item(3).
pick(X) :- member(X, [4, 5]).
pick(6).
"""


def doubling_program() -> tuple[Program, list[list[tuple[Any, ...]]]]:
    batches: list[list[tuple[Any, ...]]] = []

    def double_batch(calls: list[tuple[Any, ...]]) -> list[Sequence[tuple[Any, ...]]]:
        batches.append(list(calls))
        return [[(x, 2 * x)] for x, _ in calls]

    program = Program.from_text(RULES)
    program.register("double", lambda x, y: double_batch([(x, y)])[0], "+-", batch=double_batch)
    return program, batches


@pytest.mark.parametrize(
    "query",
    [
        "item(X), double(X, Y)",  # facts: the last one binds X without a choice point
        "pick(X), double(X, Y)",  # a rule's clauses, then a fact
        "member(X, [7, 8, 9]), double(X, Y), double(Y, Z)",  # two rounds of batches
        "findall(Y, (item(X), double(X, Y)), Ys)",
    ],
)
def test_batched_answers_are_those_of_one_call_at_a_time(query: str) -> None:
    program, batches = doubling_program()
    one_at_a_time = list(program.solve(query))
    batches.clear()
    assert program.ask(query) == one_at_a_time
    assert len(batches) <= 2  # one batch per round of new calls, not one per call


def test_each_round_is_one_batch_of_every_new_call() -> None:
    program, batches = doubling_program()
    assert program.ask("item(X), double(X, Y)") == [
        {"X": 1, "Y": 2},
        {"X": 2, "Y": 4},
        {"X": 3, "Y": 6},
    ]
    assert batches == [[(1, None), (2, None), (3, None)]]
