"""Explanations on the shipped rules over data/sample: the condition an explanation names for
a failed episode is one that the physics measured as failed (meta.json's outcome), and the
proofs of true answers check against the rules and give the same answers."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

from vrdemo.kb import KnowledgeBase
from vrdemo.logic.explain import Explanation, freeze, verify
from vrdemo.logic.explain_json import explanation_json
from vrdemo.logic.terms import Var
from vrdemo.logic.unify import undo, unify
from vrdemo.logic.values import to_python
from vrdemo.sim.outcome import COVERAGE_MIN, SAUCE_OFF_LIMIT, SPILL_LIMIT

REPO = Path(__file__).resolve().parents[2]
SAMPLE = REPO / "data" / "sample"
RULES = {"pancake": REPO / "rules" / "pancake.dl", "pizza": REPO / "rules" / "pizza.dl"}
SUCCESS = {"pancake": "pancake_success", "pizza": "pizza_success"}

# What each condition of the shipped rules checks, by the predicates (or the test) that the
# near miss stops at.
CONDITIONS = {
    "pancake": [
        ("spill", r"batter_spilled"),
        ("flip", r"check_model_flip|@false== @true"),
        ("off the maker", r"pancake_back_on_maker"),
    ],
    "pizza": [
        ("spill", r"sauce_spilled"),
        ("coverage", r"sauce_coverage|well_spread|>="),
        ("toppings", r"first_topping|topping_off_spoon|toppings_added|topping_on_pizza"),
    ],
}


def episodes(scenario: str) -> list[dict[str, Any]]:
    paths = sorted((SAMPLE / f"scenario={scenario}").glob("episode=*/meta.json"))
    return [json.loads(p.read_text()) for p in paths]


def measured_failures(scenario: str, outcome: dict[str, Any]) -> set[str]:
    """The conditions that the physics measured as failed (vrdemo.sim.outcome's limits)."""
    if scenario == "pancake":
        failed = {
            "spill": outcome["particles_spilled"] > SPILL_LIMIT * outcome["particles_total"],
            "flip": not outcome["turned_over"],
            "off the maker": not outcome["on_maker"],
        }
    else:
        poured = outcome["sauce_total"] - outcome["sauce_in_cup"]
        failed = {
            "spill": outcome["sauce_off_dough"] > SAUCE_OFF_LIMIT * poured,
            "coverage": outcome["coverage"] < COVERAGE_MIN,
            "toppings": any(n == 0 for n in outcome["toppings"].values()),
        }
    return {name for name, yes in failed.items() if yes}


def named_condition(scenario: str, explanation: Explanation) -> str | None:
    """The condition the near miss names: the first one its stops match, from its end up."""
    for stop in reversed(explanation.path):
        for name, pattern in CONDITIONS[scenario]:
            if re.search(pattern, f"{stop.owner} {stop.goal_text}"):
                return name
    return None


@pytest.fixture(scope="module")
def kbs() -> dict[str, KnowledgeBase]:
    out = {}
    for scenario, rules in RULES.items():
        kb = KnowledgeBase.open(SAMPLE)
        kb.consult(rules)
        out[scenario] = kb
    return out


@pytest.mark.parametrize("scenario", ["pancake", "pizza"])
def test_a_failed_episode_is_explained_by_a_condition_that_failed(
    kbs: dict[str, KnowledgeBase], scenario: str
) -> None:
    kb = kbs[scenario]
    failed = [m for m in episodes(scenario) if not m["outcome"]["success"]]
    assert failed, "the sample has failed episodes"
    for meta in failed:
        explanation = kb.explain(f"{SUCCESS[scenario]}('{meta['iri']}')")
        assert not explanation.holds
        named = named_condition(scenario, explanation)
        measured = measured_failures(scenario, meta["outcome"])
        assert named in measured, (meta["iri"], named, measured, str(explanation)[:2000])


def test_the_spill_of_pancake_4_is_named_with_its_numbers(kbs: dict[str, KnowledgeBase]) -> None:
    explanation = kbs["pancake"].explain("pancake_success(vrlog:pancake_000004)")
    culprit = explanation.culprit
    assert culprit is not None and culprit.goal_text == "\\+batter_spilled(vrlog:pancake_000004)"
    assert culprit.owner == "pancake_made_and_flipped/1"
    text = str(explanation)
    assert "It fails at \\+batter_spilled(vrlog:pancake_000004)" in text
    # the numbers behind it, as the rules compute them over this sample
    (numbers,) = kbs["pancake"].ask(
        "batter_elsewhere(vrlog:pancake_000004, N), batter_size(vrlog:pancake_000004, S),"
        " spill_tolerance(Tol), Limit is Tol * S"
    )
    elsewhere, size = numbers["N"], numbers["S"]
    assert f"batter_elsewhere(vrlog:pancake_000004,{elsewhere})" in text
    assert f"batter_size(vrlog:pancake_000004,{size})" in text
    assert f"({elsewhere} > {numbers['Limit']})" in text
    # the events it names, with their classes and intervals (what the knowledge base adds)
    grasp = kbs["pancake"].store.interval_of(culprit.bindings["BottleGrasp"])
    info = explanation.entities[culprit.bindings["BottleGrasp"]]
    assert (info["start"], info["end"]) == grasp
    assert str(info["classes"][0]) == "knowrob:GraspingSomething"
    assert str(info["episode"]) == "vrlog:pancake_000004"
    data = json.loads(json.dumps(explanation_json(explanation)))  # plain JSON all through
    grasp_json = data["entities"][culprit.bindings["BottleGrasp"].full]
    assert grasp_json["name"] == "vrlog:pancake_000004_GraspingSomething_1"
    assert grasp_json["classes"] == ["http://knowrob.org/kb/knowrob.owl#GraspingSomething"]
    assert grasp_json["episode"] == "http://vrdemo.org/kb/log#pancake_000004"


def test_without_the_spill_check_the_flip_is_named_where_it_failed(tmp_path: Path) -> None:
    """Another shape of the rules: with the spill check taken out, the near miss moves on to
    the flip and to the pancake's place, and names them with the values computed."""
    for name in ("common.dl", "pancake.dl"):
        text = (REPO / "rules" / name).read_text()
        (tmp_path / name).write_text(text.replace("    \\+ batter_spilled(Ep),\n", ""))
    kb = KnowledgeBase.open(SAMPLE)
    kb.consult(tmp_path / "pancake.dl")
    named = {}
    for meta in episodes("pancake"):
        explanation = kb.explain(f"pancake_success('{meta['iri']}')")
        assert explanation.holds == meta["outcome"]["success"]
        if explanation.holds:
            continue
        condition = named_condition("pancake", explanation)
        named[meta["iri"]] = condition
        outcome = meta["outcome"]
        if condition == "flip":
            assert not outcome["turned_over"]
            flip = [p for p in explanation.path[-1].before if p.how == "foreign"]
            assert flip and flip[0].detail["returned"] == {"Flip": False}
            assert "check_model_flip" in str(explanation)
        if condition == "off the maker":  # the rule counts batter that is not on the maker
            assert not outcome["on_maker"] or "spill" in measured_failures("pancake", outcome)
    assert "flip" in named.values() and "off the maker" in named.values()


@pytest.mark.parametrize("scenario", ["pancake", "pizza"])
def test_proofs_of_true_answers_replay_to_the_same_answers(
    kbs: dict[str, KnowledgeBase], scenario: str
) -> None:
    kb = kbs[scenario]
    (query,) = kb.program.queries
    explanation = kb.explain(query.text)
    assert explanation.answers == kb.ask(query.text)
    assert explanation.answers and len(explanation.proofs) == len(explanation.answers)
    goal, names, _ = kb.program.prepare(query.text)
    for answer, proof in zip(explanation.answers, explanation.proofs, strict=True):
        assert verify(kb.program, proof) is None
        # the proved instance of the query gives the answer back
        mapping: dict[Var, Var] = {}
        pattern = freeze(goal, mapping)
        trail: list[Var] = []
        assert unify(pattern, proof.goal, trail)
        shown = {n: to_python(mapping[v]) for n, v in names.items() if not n.startswith("_")}
        assert shown == answer
        undo(trail, 0)
