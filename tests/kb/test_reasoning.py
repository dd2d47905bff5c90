"""rdfs_subclass_of, rdfs_individual_of and rdf_equal support; KnowRob generations' aliases."""

from __future__ import annotations

from pathlib import Path

import pytest

from vrdemo.kb.rdf import RdfStore
from vrdemo.kb.vocabulary import KNOWROB, KNOWROB_SIM, RDF_TYPE
from vrdemo.logic.terms import IRI

KNOWROB_FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "knowrob"
K = lambda name: IRI(KNOWROB + name)  # noqa: E731
S = lambda name: IRI(KNOWROB_SIM + name)  # noqa: E731
X = lambda name: IRI("http://x.org/#" + name)  # noqa: E731

ONTOLOGY = """\
@prefix : <http://x.org/#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
:Mondamin rdfs:subClassOf :Bottle . :Bottle rdfs:subClassOf :Container .
:Cup rdfs:subClassOf :Container . :Container rdfs:subClassOf :Thing .
:Jug owl:equivalentClass :Pitcher . :Pitcher rdfs:subClassOf :Container .
:Loop1 rdfs:subClassOf :Loop2 . :Loop2 rdfs:subClassOf :Loop1 .
:m1 a :Mondamin . :c1 a :Cup . :j1 a :Jug . :t1 a :Thing . :c1 a :Gift .
:a owl:sameAs :b . :c owl:sameAs :b .
"""


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> RdfStore:
    path = tmp_path_factory.mktemp("onto") / "onto.ttl"
    path.write_text(ONTOLOGY)
    return RdfStore.open(path)


def test_superclasses_are_reflexive_and_transitive(store: RdfStore) -> None:
    assert store.superclasses(X("Mondamin")) == (
        X("Mondamin"),
        X("Bottle"),
        X("Container"),
        X("Thing"),
    )
    assert store.superclasses(X("Unknown")) == (X("Unknown"),)
    assert set(store.superclasses(X("Jug"))) == {X("Jug"), X("Pitcher"), X("Container"), X("Thing")}
    assert set(store.superclasses(X("Loop1"))) == {X("Loop1"), X("Loop2")}  # a cycle ends
    assert store.superclasses("atom") == ("atom",)  # a name is an IRI: reflexive
    assert store.superclasses(1) == ()


def test_subclasses_go_down_through_equivalence(store: RdfStore) -> None:
    assert set(store.subclasses(X("Container"))) == {
        X("Container"),
        X("Bottle"),
        X("Mondamin"),
        X("Cup"),
        X("Pitcher"),
        X("Jug"),
    }
    assert store.subclasses(X("Container"))[0] == X("Container")
    assert store.is_subclass_of(X("Mondamin"), X("Thing"))
    assert not store.is_subclass_of(X("Thing"), X("Mondamin"))


def test_subclass_pairs_are_every_bound_answer(store: RdfStore) -> None:
    pairs = set(store.subclass_pairs())
    for c in store.classes():
        assert {(c, d) for d in store.superclasses(c)} <= pairs
    assert (X("Cup"), X("Thing")) in pairs and (X("Gift"), X("Gift")) in pairs


def test_individuals_by_class_include_subclasses(store: RdfStore) -> None:
    assert set(store.individuals_of(X("Container"))) == {X("m1"), X("c1"), X("j1")}
    assert set(store.individuals_of(X("Thing"))) == {X("m1"), X("c1"), X("j1"), X("t1")}
    assert store.individuals_of(X("Bottle")) == (X("m1"),)
    assert set(store.classes_of(X("c1"))) == {X("Cup"), X("Container"), X("Thing"), X("Gift")}
    assert store.is_individual_of(X("m1"), X("Container"))
    assert not store.is_individual_of(X("t1"), X("Container"))
    pairs = set(store.individual_pairs())
    assert (X("j1"), X("Pitcher")) in pairs and (X("t1"), X("Cup")) not in pairs
    assert pairs == {
        (i, c) for i in {X("m1"), X("c1"), X("j1"), X("t1")} for c in store.classes_of(i)
    }


def test_same_as_is_an_equivalence(store: RdfStore) -> None:
    assert set(store.same_as(X("a"))) == {X("a"), X("b"), X("c")}
    assert store.same_as(X("a"))[0] == X("a")
    assert store.same_as(X("m1")) == (X("m1"),)
    assert store.same_as(3) == (3,)


def test_without_same_as_rdf_equal_is_identity() -> None:
    store = RdfStore.open(KNOWROB_FIXTURES / "exp1.owl")
    assert store.same_as(S("cup1")) == (S("cup1"),)


def test_the_simulation_ontology_closes_over_knowrob_classes() -> None:
    store = RdfStore.open(KNOWROB_FIXTURES / "knowrob_sim.owl")
    assert store.is_subclass_of(S("SupportingSituation"), K("Event"))
    assert store.is_subclass_of(S("Mondamin"), K("Container"))
    assert S("ParticleTranslation") in store.subclasses(S("SimulationEvent"))
    # an alias is equivalent to its canonical class: knowrob:Mondamin bottles are containers
    assert store.is_subclass_of(K("Mondamin"), K("Container"))
    assert K("Mondamin") in store.subclasses(S("Mondamin"))
    plain = RdfStore.open(KNOWROB_FIXTURES / "knowrob_sim.owl", aliases=False)
    assert not plain.is_subclass_of(K("Mondamin"), K("Container"))


# -- generations of the vocabulary ----------------------------------------------------------

EVENT_FILES = [
    "pancakemaking_full/pf_1.owl",
    "pancakemaking_full/pf_2.owl",
    "log.owl",
    "u_0_EventData.owl",
    "1d08d2a80-b711-11eb-aa6a-eba4eb72d71d_ED.owl",
]


@pytest.mark.parametrize("name", EVENT_FILES)
def test_the_papers_contact_rules_find_touching_in_every_generation(name: str) -> None:
    store = RdfStore.open(KNOWROB_FIXTURES / name)
    touching = store.subjects(RDF_TYPE, S("TouchingSituation"))
    assert touching, name
    for event in touching:
        partners = store.objects(event, S("inContact"))
        assert len(partners) == 2, (name, event)
        assert store.interval_of(event) is not None


def test_aliases_add_the_canonical_triple_and_keep_the_original() -> None:
    path = KNOWROB_FIXTURES / "1d08d2a80-b711-11eb-aa6a-eba4eb72d71d_ED.owl"
    store = RdfStore.open(path)
    plain = RdfStore.open(path, aliases=False)
    original = plain.subjects(RDF_TYPE, K("TouchingSituation"))
    assert plain.subjects(RDF_TYPE, S("TouchingSituation")) == ()
    assert store.subjects(RDF_TYPE, K("TouchingSituation")) == original
    assert store.subjects(RDF_TYPE, S("TouchingSituation")) == original
    for event in original:
        assert store.objects(event, K("inContact")) == store.objects(event, S("inContact"))
    # the Ameva file's knowrob:Timepoint individuals are also knowrob:TimePoint
    assert plain.subjects(RDF_TYPE, K("Timepoint"))
    assert set(plain.subjects(RDF_TYPE, K("Timepoint"))) <= set(
        store.subjects(RDF_TYPE, K("TimePoint"))
    )
    added = len(original) * 3 + len(plain.subjects(RDF_TYPE, K("Timepoint")))
    assert len(store) == len(plain) + added


def test_the_old_pouring_event_is_a_particle_translation() -> None:
    store = RdfStore.open(KNOWROB_FIXTURES / "pancakemaking_full" / "pf_1.owl")
    pouring = store.subjects(RDF_TYPE, K("FluidFlow-Translation"))
    assert len(pouring) == 1
    assert store.subjects(RDF_TYPE, S("ParticleTranslation")) == pouring
