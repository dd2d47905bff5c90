from pathlib import Path

import pytest

from vrdemo.kb.rdf import RdfStore
from vrdemo.kb.timepoints import literal_seconds, timepoint_seconds
from vrdemo.kb.vocabulary import KNOWROB, KNOWROB_SIM, RDF_TYPE
from vrdemo.logic.terms import IRI, String

KNOWROB_FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "knowrob"
CRAM = "http://knowrob.org/kb/cram_log.owl#"


@pytest.mark.parametrize(
    ("iri", "seconds"),
    [
        (CRAM + "timepoint_8.280", 8.28),
        (CRAM + "timepoint_1377766200", 1377766200.0),
        ("http://knowrob.org/kb/unreal_log.owl#timepoint_0.333334", 0.333334),
        (CRAM + "timepoint_0.0", 0.0),
        ("http://x.org/log/timepoint_12", 12.0),
        (CRAM + "timepoint_1.5e2", 150.0),
    ],
)
def test_timepoint_iris_give_their_seconds(iri: str, seconds: float) -> None:
    assert timepoint_seconds(iri) == seconds


@pytest.mark.parametrize(
    "iri", [CRAM + "timepoint_", CRAM + "timepoint_abc", CRAM + "cup1", CRAM + "timepoint_1.2.3"]
)
def test_other_iris_are_not_timepoints(iri: str) -> None:
    assert timepoint_seconds(iri) is None


def test_literals_give_seconds_when_numeric() -> None:
    assert literal_seconds(3) == 3.0
    assert literal_seconds(2.5) == 2.5
    assert literal_seconds(String("11.603")) == 11.603
    assert literal_seconds(String("soon")) is None
    assert literal_seconds("atom") is None
    assert literal_seconds(float("nan")) is None


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


TIMES_TTL = """\
@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
@prefix log: <http://x.org/log#> .
log:a knowrob:startTime log:timepoint_8.280 ; knowrob:endTime log:timepoint_10 .
log:timepoint_8.280 a knowrob:TimePoint .
log:timepoint_10 a knowrob:Timepoint .
log:b knowrob:startTime "1.5"^^xsd:double ; knowrob:endTime "2"^^xsd:integer .
log:c knowrob:startTime log:tp_start ; knowrob:endTime log:timepoint_3 .
log:tp_start a knowrob:TimePoint ; knowrob:timeValue "2.25"^^xsd:double .
log:timepoint_3 knowrob:timeValue "7"^^xsd:integer .
log:d knowrob:startTime log:timepoint_1 .
log:e knowrob:startTime log:somewhen ; knowrob:endTime log:timepoint_4 .
"""


def test_intervals_from_literals_and_both_timepoint_spellings(tmp_path: Path) -> None:
    store = RdfStore.open(write(tmp_path / "times.ttl", TIMES_TTL))
    log = "http://x.org/log#"
    assert store.interval_of(IRI(log + "a")) == (8.28, 10.0)
    assert store.interval_of(IRI(log + "b")) == (1.5, 2.0)
    # knowrob:timeValue wins over the local name
    assert store.interval_of(IRI(log + "c")) == (2.25, 7.0)
    assert store.interval_of(IRI(log + "d")) is None  # no end
    assert store.interval_of(IRI(log + "e")) is None  # start is no time
    assert store.time_value(IRI(log + "timepoint_10")) == 10.0
    assert store.time_value(1.5) == 1.5
    # both spellings of the class are found as knowrob:TimePoint
    points = store.subjects(RDF_TYPE, IRI(KNOWROB + "TimePoint"))
    assert set(points) == {
        IRI(log + "timepoint_8.280"),
        IRI(log + "timepoint_10"),
        IRI(log + "tp_start"),
    }


def test_exp1_events_compare_in_time() -> None:
    store = RdfStore.open(KNOWROB_FIXTURES / "exp1.owl")
    holding = store.interval_of(IRI(KNOWROB_SIM + "HoldingAnObject_Rsdjj4sj"))
    flow = store.interval_of(IRI(KNOWROB_SIM + "FluidFlow_Rsdjj4sj"))
    assert holding == (1377766200.0, 1377766305.0)
    assert flow == (1377766205.0, 1377766300.0)
    assert holding[0] < flow[0] and flow[1] < holding[1]  # the pouring is during the holding


@pytest.mark.parametrize("name", ["pf_1.owl", "pf_2.owl"])
def test_pancake_episode_events_lie_within_their_experiment(name: str) -> None:
    store = RdfStore.open(KNOWROB_FIXTURES / "pancakemaking_full" / name)
    experiments = store.subjects(RDF_TYPE, IRI(KNOWROB + "RobotExperiment"))
    assert len(experiments) == 1
    # the experiment's own interval is given as strings under timeStart/timeEnd
    start, end = store.interval_of(experiments[0]) or (None, None)
    assert start is not None and end is not None and start < end
    events = store.objects(experiments[0], IRI(KNOWROB + "subAction"))
    assert len(events) > 5
    for event in events:
        interval = store.interval_of(event)
        assert interval is not None, event
        assert start - 0.01 <= interval[0] <= interval[1] <= end + 0.01, (event, interval)


EDGE_TIMES_TTL = """\
@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
@prefix log: <http://x.org/log#> .
log:f knowrob:startTime "soon" , "3.0"^^xsd:double ; knowrob:endTime "4"^^xsd:integer .
log:g knowrob:startTime "INF"^^xsd:double ; knowrob:timeStart "4.5" ; knowrob:endTime 9.0 .
log:h knowrob:startTime "5.0"^^xsd:double , "1.0"^^xsd:double ; knowrob:endTime 6.0 .
log:i knowrob:timeStart "1" ; knowrob:timeEnd "2" ; knowrob:startTime log:nowhen .
log:j knowrob:startTime 1 ; knowrob:endTime log:timepoint_2.5 ; knowrob:timeEnd "7" .
log:k knowrob:timeEnd "3" .
"""


def first_time(store: RdfStore, event: IRI, *predicates: str) -> float | None:
    """One event's first time, in load order, under the first predicate giving one."""
    for predicate in predicates:
        for node in store.objects(event, IRI(KNOWROB + predicate)):
            seconds = store.time_value(node)
            if seconds is not None:
                return seconds
    return None


def test_intervals_built_at_once_are_each_events_own(tmp_path: Path) -> None:
    """The intervals of all events, built in one pass over the id columns, are what each
    event's own times give: the first time in load order, the CRAM predicates only when the
    KnowRob ones give none, non-finite and non-numeric times skipped."""
    store = RdfStore.open(write(tmp_path / "edge.ttl", EDGE_TIMES_TTL))
    log = "http://x.org/log#"
    expected = {}
    for name in "fghijk":
        event = IRI(log + name)
        start = first_time(store, event, "startTime", "timeStart")
        end = first_time(store, event, "endTime", "timeEnd")
        if start is not None and end is not None:
            expected[event] = (start, end)
        assert store.interval_of(event) == expected.get(event), name
    assert expected == {
        IRI(log + "f"): (3.0, 4.0),
        IRI(log + "g"): (4.5, 9.0),
        IRI(log + "h"): (5.0, 6.0),
        IRI(log + "i"): (1.0, 2.0),
        IRI(log + "j"): (1.0, 2.5),
    }
    assert store.intervals() == expected
    assert store.interval_of(str.__str__(IRI(log + "f"))) == (3.0, 4.0)  # the atom of an IRI
    assert store.interval_of(String(log + "f")) is None  # a string is no event
    assert store.interval_of(3.0) is None


def test_non_finite_numbers_are_no_time(tmp_path: Path) -> None:
    text = EDGE_TIMES_TTL.split("log:f")[0] + (
        'log:x knowrob:startTime "INF"^^xsd:double ; knowrob:endTime 2.0 .\n'
        'log:y knowrob:startTime "NaN"^^xsd:double , 1.0 ; knowrob:endTime 2.0 .\n'
    )
    store = RdfStore.open(write(tmp_path / "numbers.ttl", text))
    assert store.intervals() == {IRI("http://x.org/log#y"): (1.0, 2.0)}
