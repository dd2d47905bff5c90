"""The store's share of the recognition's first ask, and the collector's, by dataset size.

    python bench/store.py DATASET [DATASET ...] [--runs 3] [--every-index]
                          [--rules bench/rules/recognised.dl] [--goal GOAL]

For each dataset (one bench/query.py writes: ``WORK/pancake-<n>``, its cache already written),
fresh processes, one after the other: a cached open (``KnowledgeBase().load_experiments``),
``consult`` of bench/rules/recognised.dl, then three asks of ``findall(Ep, recognised(Ep),
Eps)``, each followed by ``gc.collect(0)`` (as bench/query.py times a query); ``--rules`` and
``--goal`` ask another goal instead (e.g. bench/rules/shapes.dl and ``findall(Ev-P-O,
pour_links(Ev, P, O), L)``: rdf_has/3 with only the subject bound). Printed, for the
run with the least first-ask CPU time: the cached open, the first ask's wall and CPU time, what
of it the store spent (wall time inside ``TripleStore._index``, ``_pair_list``, ``positions``
and the tables by position: the index builds, and the rows grouped by subject or object
for the look-ups without a predicate; the estimates of rdf_has/3 and
rdfs_individual_of/2; ``RdfStore.intervals``), the cyclic collector's collections
(``gc.callbacks``) in the open and in each ask, and the second ask. ``--every-index`` adds
what building every index of every predicate (both directions, values and answer rows) and
the intervals at open would cost, against the cached open. Nothing is compared with
SWI-Prolog here: bench/query.py does that.
"""

from __future__ import annotations

import argparse
import functools
import gc
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH))
from processes import machine_line, measure_in_child  # noqa: E402

RULES = BENCH / "rules" / "recognised.dl"
GOAL = "findall(Ep, recognised(Ep), Eps)"
STORE_PARTS = {
    "index building": [
        ("vrdemo.kb.triples", "TripleStore", "_index"),
        ("vrdemo.kb.triples", "TripleStore", "_pair_list"),
        ("vrdemo.kb.triples", "TripleStore", "positions"),
        ("vrdemo.kb.triples", "TripleStore", "subject_table"),
        ("vrdemo.kb.triples", "TripleStore", "members_table"),
        ("vrdemo.kb.triples", "TripleStore", "subject_pairs"),
        ("vrdemo.kb.triples", "TripleStore", "object_pairs"),
    ],
    "estimates": [
        ("vrdemo.kb.relations", "RdfHas", "estimate"),
        ("vrdemo.kb.relations", "IndividualOf", "estimate"),
    ],
    "intervals": [("vrdemo.kb.rdf", "RdfStore", "intervals")],
}


def timed(parts: dict[str, float], part: str, function: Any, depth: dict[str, int]) -> Any:
    """``function`` adding its wall time to ``parts[part]`` (calls nested in an outer call of
    the same part, of any of its functions, are counted once: ``depth`` by part)."""

    @functools.wraps(function)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        started = time.perf_counter()
        depth[part] = depth.get(part, 0) + 1
        try:
            return function(*args, **kwargs)
        finally:
            depth[part] -= 1
            if depth[part] == 0:
                parts[part] = parts.get(part, 0.0) + time.perf_counter() - started

    return wrapper


def measure(dataset: Path, every_index: bool, rules: Path, goal: str) -> dict:
    """In this process: the open, three asks, the store's parts and the collections."""
    import importlib

    from vrdemo.kb import KnowledgeBase
    from vrdemo.kb.rdf import RdfStore
    from vrdemo.logic.memory import collector_paused
    from vrdemo.ontology import ONTOLOGY_PATH

    parts: dict[str, float] = {}
    depth: dict[str, int] = {}
    for part, functions in STORE_PARTS.items():
        for module, cls, name in functions:
            owner = getattr(importlib.import_module(module), cls)
            setattr(owner, name, timed(parts, part, getattr(owner, name), depth))
    collections: list[tuple[int, float]] = []
    begun: list[float] = []

    def on_collection(phase: str, info: dict) -> None:
        if phase == "start":
            begun.append(time.perf_counter())
        else:
            collections.append((info["generation"], time.perf_counter() - begun.pop()))

    def taken() -> list[list[float]]:
        by_generation = [[0.0, 0.0] for _ in range(3)]
        for generation, seconds in collections:
            by_generation[generation][0] += 1
            by_generation[generation][1] += seconds
        collections.clear()
        return by_generation

    gc.callbacks.append(on_collection)
    kb = KnowledgeBase()
    started = time.perf_counter()
    kb.load_experiments(dataset)
    result: dict[str, Any] = {"open": time.perf_counter() - started, "open_gc": taken()}
    assert kb.store.report is not None and kb.store.report.cache == "reused", "cache first"
    kb.consult(rules)
    asks = []
    for _ in range(3):
        started, started_cpu = time.perf_counter(), time.process_time()
        kb.ask(goal)
        gc.collect(0)
        asks.append([time.perf_counter() - started, time.process_time() - started_cpu, taken()])
        if not result.get("parts"):
            result["parts"] = dict(parts)
    result["asks"] = asks
    result["tracked"] = len(gc.get_objects())
    if every_index:  # on a store of its own, opened as load_experiments opens it
        store = RdfStore.open(dataset, extra=[ONTOLOGY_PATH])
        started = time.perf_counter()
        with collector_paused():
            for p in store.predicates():
                store.subject_table(p)
                store.object_rows(p)
                store.subject_index(p)
                store.object_index(p)
            store.intervals()
        gc.collect(0)
        result["every_index"] = time.perf_counter() - started
    return result


def collected(by_generation: list[list[float]]) -> str:
    return ", ".join(f"{int(n)}× {s:.3f} s" for n, s in by_generation)


HEADER = (
    "| dataset | cached open (collections: young, middle, full) | first ask | first ask CPU "
    "| index building | estimates | intervals | first ask's collections | second ask "
    "| second ask's collections |\n"
    "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("datasets", type=Path, nargs="+")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--every-index", action="store_true")
    parser.add_argument("--rules", type=Path, default=RULES)
    parser.add_argument("--goal", default=GOAL)
    parser.add_argument("--measure", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        print(json.dumps(measure(args.datasets[0], args.every_index, args.rules, args.goal)))
        return
    print(f"rules {args.rules}, goal {args.goal}")
    print(machine_line())
    print("load average at the start: {:.1f} {:.1f} {:.1f}".format(*os.getloadavg()))
    print(HEADER)
    for dataset in args.datasets:
        flags = ["--every-index"] if args.every_index else []
        flags += ["--rules", str(args.rules), "--goal", args.goal]
        runs = [measure_in_child(__file__, dataset, flags) for _ in range(args.runs)]
        best = min(runs, key=lambda run: run["asks"][0][1])
        (first, first_cpu, first_gc), (second, _, second_gc) = best["asks"][:2]
        parts = best["parts"]
        print(
            f"| {dataset.name} | {best['open']:.3f} s ({collected(best['open_gc'])}) "
            f"| {first:.3f} s | {first_cpu:.3f} s "
            + "".join(f"| {parts.get(part, 0.0) * 1000:.0f} ms " for part in STORE_PARTS)
            + f"| {collected(first_gc)} | {second:.3f} s | {collected(second_gc)} |",
            flush=True,
        )
        if args.every_index:
            print(
                f"  every index at open: {best['every_index']:.3f} s "
                f"(the cached open: {best['open']:.3f} s)"
            )
    print("load average at the end: {:.1f} {:.1f} {:.1f}".format(*os.getloadavg()))


if __name__ == "__main__":
    main()
