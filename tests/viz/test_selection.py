"""Selections: what the user's goal binds is kept, the rest is completed in one query."""

from __future__ import annotations

import pytest

from vrdemo.viz import SelectionError
from vrdemo.viz.plots import open_knowledge_base
from vrdemo.viz.selection import complete, constant, select

VRLOG = "http://vrdemo.org/kb/log#"


def test_constants_read_back_as_the_same_values():
    assert constant(1.5) == "1.5" and constant(1e-05) == "1.0e-05" and constant(7) == "7"
    assert constant("it's") == "'it\\'s'" and constant(True) == "@true"


def test_completion_keeps_what_the_goal_bound_and_skips_what_it_cannot_bind(synthetic):
    data, _ = synthetic
    kb = open_knowledge_base(data, [])
    selection = select(
        kb, "pancake", goal="episode(Ep), (Ep == vrlog:pancake_000002 -> T = 1.0 ; true)"
    )
    done = complete(kb, selection, ("T",), f"Ep \\== '{VRLOG}pancake_000001', T = 5.0", "no T here")
    assert [(s.episode.id, s.values["T"]) for s in done.chosen] == [
        ("000000", 5.0),
        ("000002", 1.0),  # bound by the user's goal: not asked again
        ("000003", 5.0),
    ]
    assert done.notes() == ["episode pancake_000001 not drawn: no T here"]
    with pytest.raises(SelectionError, match="nothing to draw: no T in every selected episode"):
        complete(kb, select(kb, "pancake"), ("T",), "fail, T = 1", "no T")


def test_completion_sees_the_values_already_bound(synthetic):
    data, _ = synthetic
    kb = open_knowledge_base(data, [])
    selection = select(kb, "pancake", goal="episode(Ep), T = 2.5")
    done = complete(kb, selection, ("Twice",), "Twice is T * 2", "no T")
    assert {s.values["Twice"] for s in done.chosen} == {5.0}
