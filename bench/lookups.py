"""What one dict look-up costs as the store grows: the evaluator's loops probe the store's
indexes with IRI terms, and at 50,000 episodes those hold millions of keys, far more than the
CPU's caches. This measures a look-up in a dict of N IRI keys (each mapped to a one-value
tuple, as an index is), probed in random order and in the order the keys were made (an
episode's events are made together: the evaluator's order, nearly), for N about the distinct
subjects of 1,000, 5,000 and 50,000 bench episodes; then a join's probes of one key in
several predicates (``--tables``, an event's type, start, end, …): one dict per predicate
(the store's indexes before its tables by position), against one dict of positions probed
once and a list per predicate read at the position (vrdemo.kb.triples'
``positions``/``subject_table``), keys in creation order.

    python bench/lookups.py [--sizes 88000 440000 4400000] [--probes 300000] [--tables 6]

The query's work grows linearly with the episodes (its loops run 10 times as often at 10
times the episodes); the time of each look-up does not (docs/performance.md, "The query's
growth", "The store's tables by position").
"""

from __future__ import annotations

import argparse
import gc
import random
import time
from collections.abc import Callable

from vrdemo.logic.terms import IRI

NOTHING: tuple = ()


def per_lookup(index: dict[IRI, tuple[IRI]], probes: list[IRI], repeat: int = 3) -> float:
    """The best of ``repeat`` passes over ``probes``: seconds per look-up."""
    get = index.get
    best = float("inf")
    for _ in range(repeat):
        started = time.perf_counter()
        for key in probes:
            get(key)
        best = min(best, time.perf_counter() - started)
    return best / len(probes)


def best_of(run: Callable[[], None], repeat: int = 3) -> float:
    best = float("inf")
    for _ in range(repeat):
        started = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - started)
    return best


def per_key_of_a_join(keys: list[IRI], probes: list[IRI], tables: int) -> tuple[float, float]:
    """Seconds per key for ``tables`` probes of it: in a dict per predicate, and at its
    position (one dict probe) in a list per predicate."""
    groups = [((key,),) for key in keys]
    dicts = [dict(zip(keys, groups, strict=True)) for _ in range(tables)]
    positions = dict(zip(keys, range(len(keys)), strict=True))
    lists = [[*groups, NOTHING] for _ in range(tables)]

    def by_dicts() -> None:
        for key in probes:
            for index in dicts:
                index.get(key, NOTHING)

    def by_positions() -> None:
        for key in probes:
            at = positions.get(key, -1)
            for table in lists:
                table[at]

    return best_of(by_dicts) / len(probes), best_of(by_positions) / len(probes)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[88_000, 440_000, 4_400_000])
    parser.add_argument("--probes", type=int, default=300_000)
    parser.add_argument("--tables", type=int, default=6, help="predicates a join probes a key in")
    args = parser.parse_args()
    gc.disable()  # as the evaluation runs (logic/memory.collector_paused)
    print(
        f"| keys | random order | creation order | {args.tables} probes of a key: a dict each "
        "| at its position |\n|---:|---:|---:|---:|---:|"
    )
    for n in args.sizes:
        keys = [IRI(f"http://knowrob.org/kb/log#ep{i // 88}_Event_{i}") for i in range(n)]
        index = {key: (keys[(i * 7) % n],) for i, key in enumerate(keys)}
        rng = random.Random(1)
        shuffled = [keys[rng.randrange(n)] for _ in range(args.probes)]
        in_order = [keys[i % n] for i in range(args.probes)]
        random_ns, ordered_ns = per_lookup(index, shuffled), per_lookup(index, in_order)
        del index, shuffled
        dicts_ns, positions_ns = per_key_of_a_join(keys, in_order, args.tables)
        print(
            f"| {n:,} | {random_ns * 1e9:.0f} ns | {ordered_ns * 1e9:.0f} ns "
            f"| {dicts_ns * 1e9:.0f} ns | {positions_ns * 1e9:.0f} ns |",
            flush=True,
        )
        del keys, in_order


if __name__ == "__main__":
    main()
