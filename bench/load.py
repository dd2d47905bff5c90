"""Loading event graphs: vrdemo (first open, cached open) against SWI-Prolog's rdf_db.

    python bench/load.py [--episodes 100 1000 5000] [--work DIR] [--seed 7]

For each size, writes a synthetic pancake dataset (bench/synthetic.py), then measures, each in
a fresh process: vrdemo's first open (parse every file with rdflib, write the columnar cache),
vrdemo's cached open, and SWI-Prolog loading the same files in the same order
(library(semweb/rdf_db) and library(semweb/turtle), rdf_load/2 of every file, its RDF cache
off). Times are of the load only (process start-up and imports excluded); the first open is
measured once (it writes the cache), the cached open as the best of three, SWI-Prolog as the
best of two (the machine is shared and noisy). The triple counts must match: vrdemo's count of
triples as the files state them against rdf_statistics/1.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from processes import (  # bench scripts are not a package
    machine_line,
    measure_in_child,
    write_listing,
)
from synthetic import write_dataset  # bench scripts are not a package

SWI_LOADER = r"""
:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/turtle)).
:- use_module(library(semweb/rdf_cache)).
:- initialization(main, main).

main :-
    current_prolog_flag(argv, [ListFile]),
    read_file_to_string(ListFile, Text, []),
    split_string(Text, "\n", "", Lines0),
    exclude(==(""), Lines0, Lines),
    rdf_set_cache_options([enabled(false)]),
    get_time(T0),
    forall(member(F, Lines), rdf_load(F, [silent(true)])),
    get_time(T1),
    rdf_statistics(triples(N)),
    Seconds is T1 - T0,
    format("{\"seconds\": ~w, \"triples\": ~w}~n", [Seconds, N]).
"""


def measure_vrdemo(dataset: Path) -> dict[str, object]:
    """Open the dataset in this process; the figures of the open."""
    from vrdemo.kb.rdf import RdfStore

    started = time.perf_counter()
    store = RdfStore.open(dataset)
    seconds = time.perf_counter() - started
    report = store.report
    assert report is not None
    return {
        "seconds": seconds,
        "source_triples": report.source_triples,
        "triples": report.triples,
        "cache": report.cache,
        "parsed": report.parsed,
    }


def run_swipl(files: list[Path], work: Path) -> dict:
    script = work / "swi_load.pl"
    script.write_text(SWI_LOADER)
    listing = write_listing(files, work)
    out = subprocess.run(
        ["swipl", str(script), str(listing)], check=True, capture_output=True, text=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench(sizes: list[int], work: Path, seed: int) -> list[dict]:
    from vrdemo.kb.cache import CACHE_DIR
    from vrdemo.kb.sources import discover

    rows = []
    for n in sizes:
        dataset = work / f"pancake-{n}"
        write_dataset(dataset, n, seed)
        files = discover(dataset)
        shutil.rmtree(dataset / CACHE_DIR, ignore_errors=True)
        cold = measure_in_child(__file__, dataset)
        cached = min(
            (measure_in_child(__file__, dataset) for _ in range(3)), key=lambda r: r["seconds"]
        )
        swi = min((run_swipl(files, work) for _ in range(2)), key=lambda r: r["seconds"])
        assert cold["cache"] == "written" and cached["cache"] == "reused", (cold, cached)
        rows.append(
            {"episodes": n, "files": len(files), "cold": cold, "cached": cached, "swi": swi}
        )
        print_row(rows[-1])
    return rows


HEADER = (
    "| episodes | triples (vrdemo / SWI) | vrdemo first open | vrdemo cached open "
    "| SWI-Prolog rdf_load | SWI / cached | SWI / first |\n"
    "|---:|---:|---:|---:|---:|---:|---:|"
)


def print_row(row: dict) -> None:
    cold, cached, swi = row["cold"], row["cached"], row["swi"]
    n = cold["source_triples"]
    same = "=" if n == swi["triples"] == cached["source_triples"] else "≠"

    def cell(seconds: float) -> str:
        return f"{seconds:.3f} s ({n / seconds / 1000:,.0f}k/s)"

    print(
        f"| {row['episodes']:,} | {n:,} {same} {swi['triples']:,} | {cell(cold['seconds'])} "
        f"| {cell(cached['seconds'])} | {cell(swi['seconds'])} "
        f"| {swi['seconds'] / cached['seconds']:.1f}× | {swi['seconds'] / cold['seconds']:.2f}× |",
        flush=True,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, nargs="+", default=[100, 1000, 5000])
    parser.add_argument("--work", type=Path, default=None, help="where datasets are written")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--measure", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure is not None:
        print(json.dumps(measure_vrdemo(args.measure)))
        return
    print(machine_line())
    print(HEADER)
    work = args.work or Path(tempfile.mkdtemp(prefix="vrdemo-bench-load-"))
    try:
        bench(args.episodes, work, args.seed)
    finally:
        if args.work is None:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
