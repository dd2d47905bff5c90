"""The studio's query console: rule files and a goal in; answers, or an explanation, out.

The page names rule files among those the studio offers (the files of its rules folder:
never a path of the page's choosing) and sends a goal. Answers are those of `vrdemo query`
(kb.ask's batched run); a mistake in the goal or the rules comes back as the error's text
with its caret, never as a server error. Each set of rule files has its own knowledge base
over the dataset, kept for the next query; one query runs at a time (the engine is not
shared between threads).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from pathlib import Path
from typing import Any

from vrdemo.kb import KnowledgeBase
from vrdemo.logic import RuleError
from vrdemo.logic.engine import Budget
from vrdemo.logic.explain import freeze, term_text
from vrdemo.logic.explain_json import explanation_json
from vrdemo.logic.terms import IRI
from vrdemo.logic.values import plain, shown  # the values and cells of `vrdemo query`

QUERY_SECONDS = 60.0
"""The time budget of one query or explanation from the page."""
KEPT = 6
"""Knowledge bases kept, one per set of rule files (the least recently used goes)."""


class UnknownRules(ValueError):
    """The page named a rule file the studio does not offer."""


class Console:
    def __init__(self, data: Path, rules: Path, episodes: dict[str, str]) -> None:
        self.data = data
        self.files = {p.name: p for p in sorted(rules.glob("*.dl"))} if rules.is_dir() else {}
        self.episodes = episodes  # episode IRI -> key
        self.kbs: OrderedDict[tuple[str, ...], KnowledgeBase] = OrderedDict()
        self.lock = threading.Lock()

    def rule_files(self) -> list[str]:
        return list(self.files)

    def knowledge_base(self, names: list[str]) -> KnowledgeBase:
        key = tuple(sorted(set(names)))
        for name in key:
            if name not in self.files:
                raise UnknownRules(f"no rule file {name!r} (the studio offers {self.rule_files()})")
        kb = self.kbs.get(key)
        if kb is None:
            kb = KnowledgeBase.open(self.data)
            for name in key:
                kb.consult(self.files[name])
            self.kbs[key] = kb
            while len(self.kbs) > KEPT:
                self.kbs.popitem(last=False)
        self.kbs.move_to_end(key)
        return kb

    def query(self, names: list[str], goal: str) -> dict[str, Any]:
        """The answers of a goal, each with its values (JSON, full IRIs), their text (as a
        table shows them), the goal's instance (to explain it) and its episode, if any."""
        with self.lock:
            try:
                kb = self.knowledge_base(names)
                program = kb.program
                term, variables, loc = program.prepare(goal)
                visible = [n for n in variables if not n.startswith("_")]

                def run() -> list[tuple[dict[str, Any], str]]:
                    found = []
                    for answer in program.answers(
                        term, variables, loc, Budget(seconds=QUERY_SECONDS)
                    ):
                        found.append((answer, term_text(freeze(term))))
                    return found

                rows = program.batched(term, loc, run)
            except RuleError as error:
                return {"error": error_json(error)}
        return {
            "goal": goal,
            "columns": visible,
            "answers": [
                {
                    "values": {k: plain(v) for k, v in answer.items()},
                    "text": {k: shown(v, program.namespaces) for k, v in answer.items()},
                    "instance": instance,
                    "episode": self.episode_of(answer),
                }
                for answer, instance in rows
            ],
        }

    def explain(self, names: list[str], goal: str) -> dict[str, Any]:
        with self.lock:
            try:
                kb = self.knowledge_base(names)
                explanation = kb.explain(goal, seconds=QUERY_SECONDS)
            except RuleError as error:
                return {"error": error_json(error)}
        out = explanation_json(explanation)
        out["episodes"] = {iri: key for iri, key in self.episodes.items() if iri in out["entities"]}
        return out

    def episode_of(self, answer: dict[str, Any]) -> str | None:
        """The episode an answer is about: the first of its values that is an episode."""
        for value in answer.values():
            if isinstance(value, IRI) and value.full in self.episodes:
                return self.episodes[value.full]
        return None


def error_json(error: RuleError) -> dict[str, Any]:
    loc = error.location
    return {
        "kind": error.kind,
        "message": error.message,
        "text": error.render(),
        "file": loc.file if loc else None,
        "line": loc.line if loc else None,
        "column": loc.column if loc else None,
    }


__all__ = ["Console", "UnknownRules"]
