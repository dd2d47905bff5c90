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
