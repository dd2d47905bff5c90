"""Every KnowRob reference log loads: the fixtures always, the project's full set when present."""

from __future__ import annotations

from pathlib import Path

import pytest

from vrdemo.kb.rdf import RdfStore
from vrdemo.kb.vocabulary import KNOWROB, RDF_TYPE, START_TIME
from vrdemo.logic.terms import IRI

KNOWROB_FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "knowrob"
# The full reference set lives beside the repository in the project's shared folder.
KNOWROB_REFERENCE = Path(__file__).resolve().parents[3] / "shared" / "reference" / "knowrob"
FIXTURE_FILES = sorted(KNOWROB_FIXTURES.rglob("*.owl"))


@pytest.mark.parametrize("path", FIXTURE_FILES, ids=lambda p: p.name)
def test_each_fixture_loads_with_times_for_every_timed_event(path: Path) -> None:
    store = RdfStore.open(path)
    assert store.report is not None and store.report.source_triples > 0
    for event, _ in store.pairs(START_TIME):
        assert store.interval_of(event) is not None, event


def test_all_fixtures_load_together() -> None:
    store = RdfStore.open(KNOWROB_FIXTURES)
    assert store.report is not None and store.report.files == len(FIXTURE_FILES)
    experiments = [
        *store.individuals_of(IRI(KNOWROB + "RobotExperiment")),
        *store.subjects(RDF_TYPE, IRI(KNOWROB + "UnrealExperiment")),
        *store.subjects(RDF_TYPE, IRI(KNOWROB + "AmevaExperiment")),
    ]
    assert len(experiments) == 5  # pf_1, pf_2, log, u_0, Ameva
    assert all(store.interval_of(e) is not None for e in experiments)


@pytest.mark.skipif(not KNOWROB_REFERENCE.is_dir(), reason="the shared reference set is absent")
def test_the_whole_reference_set_loads_without_writing_there() -> None:
    before = sorted(p.name for p in KNOWROB_REFERENCE.iterdir())
    store = RdfStore.open(KNOWROB_REFERENCE)
    assert store.report is not None and store.report.files == 25
    assert sorted(p.name for p in KNOWROB_REFERENCE.iterdir()) == before
    for event, _ in store.pairs(START_TIME):
        assert store.interval_of(event) is not None, event
