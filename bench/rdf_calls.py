"""The cost of one rdf_has lookup: vrdemo's store against rdflib's in-memory graph.

    python bench/rdf_calls.py [--episodes 1000]

Over a synthetic pancake dataset (bench/synthetic.py), times the three lookups the rules make
most, each for every episode's events in turn: (S, P) bound (an event's start time), (P, O)
bound (the events of a type) and P bound (all subAction pairs, once). rdflib is the peer: the
same triples in an ``rdflib.Graph``, asked the same questions (``graph.objects`` and friends,
materialised as tuples as the engine needs them).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from rdflib import Graph, URIRef

sys.path.insert(0, str(Path(__file__).resolve().parent))
from synthetic import write_dataset  # bench scripts are not a package

from vrdemo.kb.rdf import RdfStore
from vrdemo.kb.sources import discover
from vrdemo.kb.vocabulary import KNOWROB, KNOWROB_SIM, RDF_TYPE, START_TIME
from vrdemo.logic.terms import IRI


def per_call(run: Callable[[], int], repeat: int = 3) -> float:
    """Best time per call of ``run`` (which returns how many calls it made), in ns."""
    best = float("inf")
    for _ in range(repeat):
        started = time.perf_counter()
        calls = run()
        best = min(best, (time.perf_counter() - started) / calls * 1e9)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=1000)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        dataset = Path(work) / "pancake"
        write_dataset(dataset, args.episodes)
        store = RdfStore.open(dataset, aliases=False)
        graph = Graph()
        for path in discover(dataset):
            graph.parse(path, format="turtle")
    sub_action = IRI(KNOWROB + "subAction")
    events = [e for _, e in store.pairs(sub_action)]
    types = [IRI(KNOWROB + "GraspingSomething"), IRI(KNOWROB_SIM + "TouchingSituation")]
    # str() of an IRI is its CURIE: rdflib gets the full text
    r_events = [URIRef(e.full) for e in events]
    r_types = [URIRef(t.full) for t in types]
    r_type, r_start, r_sub_action = (
        URIRef(RDF_TYPE.full),
        URIRef(START_TIME.full),
        URIRef(sub_action.full),
    )

    def ours_sp() -> int:
        for e in events:
            store.objects(e, START_TIME)
        return len(events)

    def rdflib_sp() -> int:
        for e in r_events:
            tuple(graph.objects(e, r_start))
        return len(r_events)

    def ours_po() -> int:
        for _ in range(100):
            for t in types:
                store.subjects(RDF_TYPE, t)
        return 200

    def rdflib_po() -> int:
        for t in r_types:
            tuple(graph.subjects(r_type, t))
        return 2

    def ours_p() -> int:
        store.pairs(sub_action)
        return 1

    def rdflib_p() -> int:
        tuple(graph.subject_objects(r_sub_action))
        return 1

    assert len(tuple(graph.subject_objects(r_sub_action))) == len(events)
    print(f"{args.episodes} episodes, {len(store):,} triples, {len(events):,} events")
    print("| lookup | vrdemo | rdflib | rdflib / vrdemo |\n|---|---:|---:|---:|")
    for name, ours, theirs in [
        ("(S, P) bound: an event's startTime", ours_sp, rdflib_sp),
        ("(P, O) bound: the events of a type", ours_po, rdflib_po),
        ("P bound: every subAction pair", ours_p, rdflib_p),
    ]:
        a, b = per_call(ours), per_call(theirs)
        print(f"| {name} | {_fmt(a)} | {_fmt(b)} | {b / a:,.0f}× |")


def _fmt(ns: float) -> str:
    return f"{ns:,.0f} ns" if ns < 1e5 else f"{ns / 1e6:,.2f} ms"


if __name__ == "__main__":
    main()
