"""Which episodes, and which instants of them, a figure draws.

A figure draws either the episode given by any of its names (``--episode 000003``,
``pancake_000003``, ``vrlog:pancake_000003`` or its IRI), all episodes of a scenario, or what
a rule query selects (``--goal``): each answer must bind ``Ep`` to an episode, and may bind
the figure's times (``T``, ``Start``, ``End``) or values (``Roundness``).
What the user's goal leaves unbound, the figure completes with goals of its own
(:func:`complete`), asked for all selected episodes in one query, so that the computed
predicates read the raw data of every episode in one batch.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from vrdemo.dataset import Episode
from vrdemo.kb import KnowledgeBase
from vrdemo.logic import IRI
from vrdemo.viz.errors import SelectionError

INDEX = "VizSelectionIndex"  # the variable that numbers the rows of a completion query


@dataclass(frozen=True)
class Selected:
    """One episode to draw, with the values the goals bound for it (by variable name)."""

    episode: Episode
    values: dict[str, Any] = field(default_factory=dict)

    def number(self, name: str) -> float:
        return float(self.values[name])


@dataclass
class Selection:
    """The episodes to draw and those left out, each with the reason."""

    chosen: list[Selected]
    skipped: list[tuple[Episode, str]] = field(default_factory=list)

    def notes(self) -> list[str]:
        return [f"episode {e.name} not drawn: {why}" for e, why in self.skipped]


def constant(value: Any) -> str:
    """The text of a Python value as a constant of the rule language."""
    if isinstance(value, bool):
        return "@true" if value else "@false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        text = repr(value)
        return text if "." in text or "e" not in text else text.replace("e", ".0e", 1)
    text = value.full if isinstance(value, IRI) else str(value)
    return "'" + text.replace("\\", "\\\\").replace("'", "\\'") + "'"


def scenario_episodes(kb: KnowledgeBase, scenario: str | None) -> list[Episode]:
    return [e for e in kb.episodes.values() if scenario is None or e.scenario == scenario]


def select(
    kb: KnowledgeBase,
    scenario: str | None,
    episode_id: str | None = None,
    goal: str | None = None,
) -> Selection:
    """The episodes a figure draws: the one given, those the goal selects (the first answer for
    each, in answer order), else all of the scenario's."""
    episode = kb.episode(episode_id, scenario) if episode_id is not None else None
    if goal is None:
        episodes = [episode] if episode is not None else scenario_episodes(kb, scenario)
        if not episodes:
            raise SelectionError(f"the dataset has no {scenario or ''} episodes".replace("  ", " "))
        return Selection([Selected(e, {"Ep": IRI(e.iri)}) for e in episodes])
    query = goal if episode is None else f"Ep = {constant(IRI(episode.iri))}, ({goal})"
    answers = kb.ask(query)
    if not answers:
        raise SelectionError(f"the goal has no answers: {goal}")
    if answers[0].get("Ep") is None:
        raise SelectionError(f"the goal does not bind Ep to an episode: {goal}")
    chosen: dict[str, Selected] = {}
    for answer in answers:
        iri = str.__str__(answer["Ep"]) if isinstance(answer.get("Ep"), str) else None
        found = kb.raw().episode(iri) if iri is not None else None
        if found is None:
            raise SelectionError(f"the goal binds Ep to {answer.get('Ep')!r}, not an episode")
        if scenario is None or found.scenario == scenario:
            chosen.setdefault(found.iri, Selected(found, dict(answer)))
    if not chosen:
        raise SelectionError(f"the goal selects no {scenario} episode: {goal}")
    return Selection(list(chosen.values()))


def complete(
    kb: KnowledgeBase, selection: Selection, variables: tuple[str, ...], goal: str, why: str
) -> Selection:
    """Bind ``variables`` where the selection left them unbound, by asking ``goal`` with the
    values already bound (``Ep`` at least) for all such episodes in one query per set of
    bound names; episodes for which it has no answer are skipped with ``why``."""
    chosen = selection.chosen
    mentioned = set(re.findall(r"\b[A-Z]\w*", goal))
    by_names: dict[tuple[str, ...], list[int]] = {}
    for i, s in enumerate(chosen):
        if any(s.values.get(v) is None for v in variables):
            names = tuple(sorted(n for n, v in s.values.items() if n in mentioned and plain(v)))
            by_names.setdefault(names, []).append(i)
    found: dict[int, dict[str, Any]] = {}
    for names, indices in by_names.items():
        rows = ", ".join(
            "[" + ", ".join([str(i), *(constant(chosen[i].values[n]) for n in names)]) + "]"
            for i in indices
        )
        pattern = "[" + ", ".join([INDEX, *names]) + "]"
        for answer in kb.ask(f"member({pattern}, [{rows}]), ({goal})"):
            bound = {v: answer.get(v) for v in variables}
            if all(value is not None for value in bound.values()):
                found.setdefault(int(answer[INDEX]), bound)
    waiting = {i for indices in by_names.values() for i in indices}
    kept = [
        Selected(s.episode, s.values | found.get(i, {}))
        for i, s in enumerate(chosen)
        if i not in waiting or i in found
    ]
    skipped = [(chosen[i].episode, why) for i in sorted(waiting) if i not in found]
    if not kept:
        raise SelectionError(
            f"nothing to draw: {why} in every selected episode "
            f"({', '.join(e.name for e, _ in [*selection.skipped, *skipped])})"
        )
    return Selection(kept, [*selection.skipped, *skipped])


def plain(value: Any) -> bool:
    return isinstance(value, str | int | float) and not isinstance(value, bool)
