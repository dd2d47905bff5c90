"""What one dict look-up costs as the store grows: the evaluator's loops probe dicts keyed by
IRI terms (vrdemo.kb.triples' indexes), and at 50,000 episodes those dicts hold millions of
keys, far more than the CPU's caches. This measures a look-up in a dict of N IRI keys (each
mapped to a one-value tuple, as an index is), probed in random order and in the order the
keys were made (an episode's events are made together: the evaluator's order, nearly), for N
about the distinct subjects of 1,000, 5,000 and 50,000 bench episodes.

    python bench/lookups.py [--sizes 88000 440000 4400000] [--probes 300000]

The query's work grows linearly with the episodes (its loops run 10 times as often at 10
times the episodes); the time of each look-up does not (docs/performance.md, "The query's
growth").
"""

from __future__ import annotations

import argparse
import gc
import random
import time

from vrdemo.logic.terms import IRI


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[88_000, 440_000, 4_400_000])
    parser.add_argument("--probes", type=int, default=300_000)
    args = parser.parse_args()
    gc.disable()  # as the evaluation runs (logic/memory.collector_paused)
    print("| keys | random order | creation order |\n|---:|---:|---:|")
    for n in args.sizes:
        keys = [IRI(f"http://knowrob.org/kb/log#ep{i // 88}_Event_{i}") for i in range(n)]
        index = {key: (keys[(i * 7) % n],) for i, key in enumerate(keys)}
        rng = random.Random(1)
        shuffled = [keys[rng.randrange(n)] for _ in range(args.probes)]
        in_order = [keys[i % n] for i in range(args.probes)]
        print(
            f"| {n:,} | {per_lookup(index, shuffled) * 1e9:.0f} ns "
            f"| {per_lookup(index, in_order) * 1e9:.0f} ns |",
            flush=True,
        )
        del keys, index, shuffled, in_order


if __name__ == "__main__":
    main()
