"""The reference answers of the tests that compare the set-at-a-time evaluator with the
top-down engine (tests/logic/test_setwise.py, tests/kb/test_tables.py)."""

from __future__ import annotations

from typing import Any

from vrdemo.logic import Program
from vrdemo.logic.values import to_python


def top_down(program: Program, query: str) -> list[dict[str, Any]]:
    """The answers of the top-down engine alone (no call handed to the set-at-a-time
    evaluator: its marks are cleared, and made again by the next ``ask``)."""
    program.setwise.reset()
    goal, names, loc = program.prepare(query)
    shown = {name: var for name, var in names.items() if not name.startswith("_")}
    return [
        {name: to_python(var) for name, var in shown.items()}
        for _ in program.engine.solve(goal, loc)
    ]
