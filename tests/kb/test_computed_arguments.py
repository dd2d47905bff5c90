"""Computed predicates given bad arguments: ISO-style type, domain and resource errors that
name the predicate and the argument, never a Python exception, and NaN never taken as a time."""

from __future__ import annotations

import pytest
from test_computed import disc, write_episode

from vrdemo.kb import KnowledgeBase
from vrdemo.kb.computed import MAX_GRID_SIDE
from vrdemo.logic import RuleError


@pytest.fixture(scope="module")
def kb(tmp_path_factory: pytest.TempPathFactory) -> tuple[KnowledgeBase, str]:
    root = tmp_path_factory.mktemp("arguments") / "data"
    root.mkdir()
    iri = write_episode(root, 0, [disc(), disc()], [0, 180])
    return KnowledgeBase.open(root), iri


def error(kb: tuple[KnowledgeBase, str], goal: str) -> RuleError:
    base, iri = kb
    with pytest.raises(RuleError) as raised:
        base.ask(goal.replace("EP", f"'{iri}'"), steps=100_000)
    return raised.value


@pytest.mark.parametrize("model", ["5", "1.5", "f(x)", "[spatula, batter]"])
def test_a_model_that_is_no_name_is_a_type_error(kb, model: str) -> None:
    raised = error(kb, f"pose_at(EP, {model}, 1.0, P)")
    assert raised.kind == "type error"
    assert "pose_at/4: the model must be an atom or on(Group, Support)" in raised.message


@pytest.mark.parametrize(
    "model", ["on(on(batter, pancake_maker), pancake_maker)", "on(batter, 5)", "on(f(x), spatula)"]
)
def test_on_takes_two_names(kb, model: str) -> None:
    raised = error(kb, f"particle_count(EP, {model}, 1.0, N)")
    assert raised.kind == "type error"
    assert "particle_count/4: on(Group, Support) takes two names" in raised.message


@pytest.mark.parametrize("episode", ["5", "f(x)", "[]", "1.0e10"])
def test_an_episode_that_is_no_atom_is_a_type_error(kb, episode: str) -> None:
    raised = error(kb, f"particle_count({episode}, batter, 1.0, N)")
    assert raised.kind == "type error"
    assert "particle_count/4: Ep must be an atom, found" in raised.message


def test_a_link_that_is_no_atom_is_a_type_error(kb) -> None:
    raised = error(kb, "link_trajectory(EP, spatula, 5, 0, 1, P)")
    assert (raised.kind, raised.message) == (
        "type error",
        "link_trajectory/6: Link must be an atom, found 5",
    )


@pytest.mark.parametrize(
    "goal, argument",
    [
        ("X is nan, pose_at(EP, spatula, X, P)", "T"),
        ("X is nan, trajectory(EP, spatula, X, 1, P)", "Start"),
        ("X is nan, trajectory(EP, spatula, 0, X, P)", "End"),
        ("X is nan, check_model_flip(EP, batter, 0, X, F)", "End"),
        ("X is nan, pancake_roundness(EP, batter, X, R)", "T"),
        ("X is nan, particles_at(EP, batter, X, P)", "T"),
    ],
)
def test_nan_is_never_a_time(kb, goal: str, argument: str) -> None:
    raised = error(kb, goal)
    assert raised.kind == "domain error"
    assert f"{argument} must be a number of seconds, found nan" in raised.message


def test_a_time_that_is_no_number_is_a_type_error(kb) -> None:
    raised = error(kb, "pose_at(EP, spatula, f(1), P)")
    assert (raised.kind, raised.message) == (
        "type error",
        "pose_at/4: T must be a number of seconds, found f(1)",
    )


def test_an_integer_beyond_the_float_range_is_a_time_after_everything(kb) -> None:
    base, iri = kb
    late = base.ask(f"X is 10 ** 400, pose_at('{iri}', spatula, X, P)")
    last = base.ask(f"pose_at('{iri}', spatula, 1.0, P)")
    assert [a["P"] for a in late] == [a["P"] for a in last]
    assert base.ask(f"X is -(10 ** 400), pose_at('{iri}', spatula, X, P)") == []
    [whole] = base.ask(f"X is 10 ** 400, Y is -X, trajectory('{iri}', spatula, Y, X, P)")
    assert len(whole["P"]) == 2


@pytest.mark.parametrize("cell", ["1.0e-7", "2.0e-5"])
def test_a_cell_too_fine_for_memory_is_a_resource_error(kb, cell: str) -> None:
    raised = error(kb, f"coverage(EP, on(batter, pancake_maker), 0, {cell}, C)")
    assert raised.kind == "resource error"
    assert f"more than {MAX_GRID_SIDE} x {MAX_GRID_SIDE}" in raised.message
    assert "take a Cell of at least 0.000146 m" in raised.message  # the maker is 0.3 m wide


@pytest.mark.parametrize("cell", ["0", "-0.01", "nan"])
def test_a_cell_that_is_no_positive_length_is_a_domain_error(kb, cell: str) -> None:
    raised = error(kb, f"X is {cell}, coverage(EP, on(batter, pancake_maker), 0, X, C)")
    assert raised.kind == "domain error"
    assert "coverage/5: Cell must be a" in raised.message


def test_the_finest_cell_allowed_and_an_infinite_one_answer(kb) -> None:
    base, iri = kb
    finest = 0.3 / MAX_GRID_SIDE
    [fine] = base.ask(f"coverage('{iri}', on(batter, pancake_maker), 0, {finest}, C)")
    assert 0 < fine["C"] < 0.01  # 200 points over about 3.3 million cells
    [none] = base.ask(f"X is inf, coverage('{iri}', on(batter, pancake_maker), 0, X, C)")
    assert none["C"] == 0.0


@pytest.mark.parametrize(
    ("goal", "formal"),
    [
        ("pose_at(EP, 5, 1.0, P)", "type_error(atom, 5)"),
        ("pose_at(EP, spatula, f(x), P)", "type_error(number, f(x))"),
        ("particle_count(5, batter, 1.0, N)", "type_error(atom, 5)"),
        ("pose_at(nowhere, spatula, 1.0, P)", "existence_error(episode, nowhere)"),
        # each error term names its culprit, as the rule wrote it (they were unbound)
        ("pose_at(EP, nothing, 1.0, P)", "existence_error(model, nothing)"),
        ("pose_at(EP, batter, 1.0, P)", "domain_error(model, batter)"),
        ("particle_count(EP, spatula, 1.0, N)", "domain_error(particle_group, spatula)"),
        (
            "particle_count(EP, on(spatula, pancake_maker), 1, N)",
            "domain_error(particle_group, spatula)",
        ),
        ("particle_count(EP, on(batter, batter), 1.0, N)", "domain_error(model, batter)"),
        ("coverage(EP, batter, 0, 0.01, C)", "domain_error(group_on_support, batter)"),
        (
            "coverage(EP, on(batter, pancake_maker), 0, -0.01, C)",
            "domain_error(positive_length, -0.01)",
        ),
        ("coverage(EP, on(batter, pancake_maker), 0, 0, C)", "domain_error(positive_length, 0)"),
        ("(X is nan, pose_at(EP, spatula, X, P))", "domain_error(time, N), N =\\= N"),
        (
            "(X is nan, coverage(EP, on(batter, pancake_maker), 0, X, C))",
            "domain_error(positive_length, N), N =\\= N",
        ),
        ("coverage(EP, on(batter, pancake_maker), 0, 1.0e-7, C)", "resource_error(memory)"),
    ],
)
def test_a_rule_guards_a_computed_predicate_with_catch(kb, goal: str, formal: str) -> None:
    # Through kb.ask, which answers computed predicates in batches outside the engine: a bad
    # call's error used to escape catch/3 from there (and its type and culprit were unbound).
    base, iri = kb
    guarded = f"catch({goal.replace('EP', repr(iri))}, error(F, _), true), ground(F), F = {formal}"
    assert len(base.ask(guarded, steps=100_000)) == 1
    assert len(list(base.program.solve(guarded, steps=100_000))) == 1
