"""Indexing: a call with a bound argument looks only at the clauses that can match it."""

from __future__ import annotations

from vrdemo.logic import Program
from vrdemo.logic.terms import Var


def facts(n: int) -> Program:
    program = Program()
    program.add_facts("f", [(i, f"k{i % 10}") for i in range(n)])
    return program


def test_first_argument_selects_one_clause() -> None:
    program = facts(1000)
    f = program.db.get("f", 2)
    assert len(f.select(("f", 500, Var()))) == 1
    assert len(f.select(("f", Var(), Var()))) == 1000
    assert program.ask("f(500, K)") == [{"K": "k0"}]


def test_another_bound_argument_is_indexed_just_in_time() -> None:
    program = facts(1000)
    f = program.db.get("f", 2)
    assert len(f.select(("f", Var(), "k3"))) == 100
    assert [a["I"] for a in program.ask("f(I, k3)")][:3] == [3, 13, 23]


def test_variable_heads_stay_in_order_in_every_bucket() -> None:
    program = Program.from_text(
        "g(a, 1). g(X, 2). g(b, 3). g(a, 4).\n"
        + "".join(f"g(c{i}, {i + 10}).\n" for i in range(10))
    )
    assert [a["N"] for a in program.ask("g(a, N)")] == [1, 2, 4]
    assert [a["N"] for a in program.ask("g(zzz, N)")] == [2]
    assert [a["X"] for a in program.ask("g(X, 3)")] == ["b"]
    assert program.ask("g(X, 2)") == [{"X": None}]
