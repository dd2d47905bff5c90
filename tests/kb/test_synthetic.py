"""bench/synthetic.py: deterministic, in the recorder's vocabulary, failing in every way."""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType

from vrdemo.kb.rdf import RdfStore
from vrdemo.kb.vocabulary import KNOWROB, KNOWROB_SIM, RDF_TYPE
from vrdemo.logic.terms import IRI


def files_of(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*.*"))}


def test_same_seed_same_files_and_episodes_independent_of_count(
    tmp_path: Path, synthetic: ModuleType
) -> None:
    synthetic.write_dataset(tmp_path / "a", 6, seed=11)
    synthetic.write_dataset(tmp_path / "b", 6, seed=11)
    synthetic.write_dataset(tmp_path / "c", 9, seed=11)
    a, b, c = (files_of(tmp_path / x) for x in "abc")
    assert a == b
    assert {k: v for k, v in c.items() if k in a and k != "dataset.json"} == {
        k: v for k, v in a.items() if k != "dataset.json"
    }


def test_episodes_follow_the_recorder_vocabulary(tmp_path: Path, synthetic: ModuleType) -> None:
    synthetic.write_dataset(tmp_path / "d", 60, seed=7)
    store = RdfStore.open(tmp_path / "d")
    episodes = store.subjects(RDF_TYPE, IRI(KNOWROB + "RobotExperiment"))
    assert len(episodes) == 60
    failures = set()
    for folder in sorted((tmp_path / "d" / "scenario=pancake").iterdir()):
        meta = json.loads((folder / "meta.json").read_text())
        failures.add(meta["outcome"]["failure"])
        episode = IRI(meta["iri"])
        start, end = store.interval_of(episode) or (None, None)
        assert start == 0.0 and end is not None
        events = store.objects(episode, IRI(KNOWROB + "subAction"))
        assert events
        for event in events:
            interval = store.interval_of(event)
            assert interval is not None and start <= interval[0] <= interval[1] <= end
            if IRI(KNOWROB_SIM + "TouchingSituation") in store.objects(event, RDF_TYPE):
                assert len(store.objects(event, IRI(KNOWROB_SIM + "inContact"))) == 2
    assert failures == {None, *synthetic.FAILURES}
    bottles = store.individuals_of(IRI(KNOWROB + "Container"))
    assert len(bottles) == 60  # every knowrob:Mondamin, through the shipped subclass axiom


def test_each_failure_breaks_exactly_its_step(tmp_path: Path, synthetic: ModuleType) -> None:
    """The pancake steps checked by hand over the store: every success has them all, every
    failure misses the one it is named for."""
    synthetic.write_dataset(tmp_path / "d", 80, seed=2)
    store = RdfStore.open(tmp_path / "d")
    k, sim = KNOWROB, KNOWROB_SIM

    def events_of(episode: IRI, cls: str) -> list[IRI]:
        found = store.objects(episode, IRI(k + "subAction"))
        return [e for e in found if IRI(cls) in store.objects(e, RDF_TYPE)]

    def grasp_of(episode: IRI, model_class: str) -> tuple[float, float] | None:
        for e in events_of(episode, k + "GraspingSomething"):
            (thing,) = store.objects(e, IRI(k + "objectActedOn"))
            if IRI(k + model_class) in store.objects(thing, RDF_TYPE):
                return store.interval_of(e)
        return None

    def touching(episode: IRI, a: str, b: str) -> bool:
        for e in events_of(episode, sim + "TouchingSituation"):
            classes = {
                c
                for o in store.objects(e, IRI(sim + "inContact"))
                for c in store.objects(o, RDF_TYPE)
            }
            if {IRI(k + a), IRI(k + b)} <= classes:
                return True
        return False

    for folder in sorted((tmp_path / "d" / "scenario=pancake").iterdir()):
        meta = json.loads((folder / "meta.json").read_text())
        episode, failure = IRI(meta["iri"]), meta["outcome"]["failure"]
        bottle = grasp_of(episode, "Mondamin")
        spatula = grasp_of(episode, "Spatula")
        pours = [store.interval_of(e) for e in events_of(episode, sim + "ParticleTranslation")]
        steps = {
            "no_pour": any(bottle and bottle[0] < p[0] and p[1] < bottle[1] for p in pours if p),
            "spill": not touching(episode, "LiquidTangibleThing", "KitchenTable"),
            "no_spatula": spatula is not None,
            "spatula_first": bool(spatula and bottle and spatula[0] > bottle[1]),
            "missed_pancake": touching(episode, "Spatula", "LiquidTangibleThing"),
        }
        assert bottle is not None and touching(episode, "LiquidTangibleThing", "Mondamin")
        if failure is None:
            assert all(steps.values()), (episode, steps)
        else:
            assert not steps[failure], (episode, failure)
