"""Querying the knowledge base: vrdemo against SWI-Prolog, and batched computed predicates.

    python bench/query.py [--episodes 100 1000 5000] [--work DIR] [--seed 7]
                          [--data DIR | --synthetic] [--raw-episodes 50] [--particles 300]
                          [--steps 300]
                          [--only symbolic|computed]

Table 1, the symbolic pancake recognition (bench/rules/recognised.dl: rules/pancake.dl's
pancake_made_and_flipped/1 without its two goals on raw data) over synthetic event graphs
(bench/synthetic.py) of each size, run by both engines on the same rule text and the same
Turtle files (every events.ttl, the dataset's ontology.ttl and vrdemo's shipped ontology):

- vrdemo: ``KnowledgeBase()``, ``load_experiments(dataset)``, ``consult``, then ``ask`` of
  ``findall(Ep, recognised(Ep), Eps)``; its first open (parse with rdflib, write the columnar
  cache) once, its cached open three times, each in a fresh process;
- SWI-Prolog: library(semweb/rdf_db) with its RDF cache off, rdf_load/2 of each file, then
  findall/3 of the same goal, with bench/rules/swi_prelude.pl (prefixes, rdf_meta, Allen
  relations); twice, each in a fresh swipl.

Times are taken inside each process around the load and around the query (process start,
imports and rule compilation excluded); the best run by load plus query is shown. The two
engines' sets of recognised episodes must be equal (the script fails otherwise); they are also
compared with the outcome each synthetic episode was drawn to show. The CPU-time ratio is that
of the two runs shown.

Table 2, ``check_model_flip/5`` and ``pancake_roundness/4`` for every pancake episode of a
dataset with raw data (``--data``; by default data/sample if it holds pancake episodes with
Parquet files, else, or with ``--synthetic``, a synthetic one from bench/synthetic_raw.py):
one ``kb.ask`` (Program.ask batches the calls: few DuckDB round trips) against ``kb.solve``
(lazy, one call at a time), answers compared.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH))
from processes import machine_line, measure_in_child, write_listing  # noqa: E402
from synthetic import write_dataset  # bench scripts are not a package  # noqa: E402
from synthetic_raw import write_raw_dataset  # noqa: E402

if TYPE_CHECKING:
    from vrdemo.kb import KnowledgeBase

RULES = BENCH / "rules" / "recognised.dl"
SWI_PRELUDE = BENCH / "rules" / "swi_prelude.pl"
GOAL = "findall(Ep, recognised(Ep), Eps)"
MODEL = "knowrob:'LiquidTangibleThing'"
COMPUTED_GOAL = (  # bench_pancake/1: the pancake episodes with raw data, added as facts
    f"bench_pancake(Ep), episode_end(Ep, End), check_model_flip(Ep, {MODEL}, 0.0, End, Flip), "
    f"pancake_roundness(Ep, {MODEL}, End, Roundness)"
)

SWI_RUNNER = r"""
:- initialization(main, main).

main :-
    current_prolog_flag(argv, [Prelude, Rules, ListFile, AnswerFile]),
    consult(Prelude),
    style_check(-singleton),  % the rule files name variables for the reader
    consult(Rules),
    read_file_to_string(ListFile, Text, []),
    split_string(Text, "\n", "", Lines0),
    exclude(==(""), Lines0, Lines),
    rdf_set_cache_options([enabled(false)]),
    get_time(T0), statistics(cputime, C0),
    forall(member(F, Lines), rdf_load(F, [silent(true)])),
    get_time(T1),
    findall(Ep, recognised(Ep), Eps),
    get_time(T2), statistics(cputime, C2),
    rdf_statistics(triples(N)),
    setup_call_cleanup(open(AnswerFile, write, Out),
                       forall(member(E, Eps), format(Out, "~w~n", [E])),
                       close(Out)),
    Load is T1 - T0, Query is T2 - T1, Cpu is C2 - C0,
    format("{\"load\": ~w, \"query\": ~w, \"cpu\": ~w, \"triples\": ~w}~n",
           [Load, Query, Cpu, N]).
"""


# -- table 1: vrdemo and SWI-Prolog over synthetic event graphs ---------------------------
def measure_vrdemo(dataset: Path) -> dict[str, object]:
    """In this process: open, consult, ask; the times and the answers."""
    from vrdemo.kb import KnowledgeBase

    kb = KnowledgeBase()
    started, started_cpu = time.perf_counter(), time.process_time()
    kb.load_experiments(dataset)
    loaded, loaded_cpu = time.perf_counter(), time.process_time()
    kb.consult(RULES)
    consulted, consulted_cpu = time.perf_counter(), time.process_time()
    [answer] = kb.ask(GOAL)
    asked, asked_cpu = time.perf_counter(), time.process_time()
    report = kb.store.report
    assert report is not None
    return {
        "load": loaded - started,
        "query": asked - consulted,
        "cpu": loaded_cpu - started_cpu + asked_cpu - consulted_cpu,
        "cache": report.cache,
        "triples": report.source_triples,
        "answers": [iri.full for iri in answer["Eps"]],
    }


def run_swipl(files: list[Path], work: Path) -> dict:
    runner = work / "swi_query.pl"
    runner.write_text(SWI_RUNNER)
    listing = write_listing(files, work)
    answers = work / "swi_answers.txt"
    out = subprocess.run(
        ["swipl", str(runner), "--", str(SWI_PRELUDE), str(RULES), str(listing), str(answers)],
        capture_output=True,
        text=True,
    )
    if out.returncode != 0 or out.stderr.strip():  # a warning may mean a rule did not load
        sys.exit(f"SWI-Prolog failed (exit {out.returncode}):\n{out.stderr}{out.stdout}")
    result = json.loads(out.stdout.strip().splitlines()[-1])
    result["answers"] = answers.read_text().split()
    return result


def expected_successes(dataset: Path) -> set[str]:
    """The episodes drawn to succeed (meta.json), by IRI."""
    found = set()
    for meta in dataset.glob("scenario=*/episode=*/meta.json"):
        data = json.loads(meta.read_text())
        if data["outcome"]["success"]:
            found.add(data["iri"])
    return found


def compare(n: int, vrdemo: list[dict], swi: list[dict]) -> None:
    """Every run of both engines must recognise the same set of episodes."""
    reference = set(vrdemo[0]["answers"])
    for run in [*vrdemo, *swi]:
        if set(run["answers"]) != reference:
            extra = sorted(set(run["answers"]) - reference)[:5]
            missing = sorted(reference - set(run["answers"]))[:5]
            sys.exit(
                f"{n} episodes: the answers differ: vrdemo's first run recognises "
                f"{len(reference)}, another run {len(run['answers'])} "
                f"(only there: {extra}; missing there: {missing})"
            )


def symbolic(sizes: list[int], work: Path, seed: int) -> None:
    from vrdemo.kb.cache import CACHE_DIR
    from vrdemo.kb.sources import discover
    from vrdemo.ontology import ONTOLOGY_PATH

    print(SYMBOLIC_HEADER)
    for n in sizes:
        dataset = work / f"pancake-{n}"
        write_dataset(dataset, n, seed)
        files = [*discover(dataset), ONTOLOGY_PATH]  # what load_experiments reads, in order
        shutil.rmtree(dataset / CACHE_DIR, ignore_errors=True)
        first = measure_in_child(__file__, dataset)
        cached, swi = [], []
        for _ in range(2):  # interleaved, so that a busy spell of the machine hits both
            cached.append(measure_in_child(__file__, dataset))
            swi.append(run_swipl(files, work))
        cached.append(measure_in_child(__file__, dataset))
        assert first["cache"] == "written", first["cache"]
        assert all(run["cache"] == "reused" for run in cached), [r["cache"] for r in cached]
        compare(n, [first, *cached], swi)
        expected = expected_successes(dataset)
        best = min(cached, key=lambda r: r["load"] + r["query"])
        best_swi = min(swi, key=lambda r: r["load"] + r["query"])
        print_symbolic_row(n, first, best, best_swi, expected)


SYMBOLIC_HEADER = (
    "| episodes | triples | recognised (= drawn to succeed) "
    "| vrdemo first open | vrdemo cached open | vrdemo query | vrdemo load + query "
    "| SWI rdf_load | SWI query | SWI load + query | vrdemo / SWI | vrdemo / SWI, CPU time |\n"
    "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
)


def print_symbolic_row(n: int, first: dict, cached: dict, swi: dict, expected: set[str]) -> None:
    answers = set(cached["answers"])
    agree = "=" if answers == expected else f"≠ {len(expected)}"
    ours = cached["load"] + cached["query"]
    theirs = swi["load"] + swi["query"]
    triples = f"{first['triples']:,}" + ("" if first["triples"] == swi["triples"] else " ≠ SWI")
    print(
        f"| {n:,} | {triples} | {len(answers):,} {agree} "
        f"| {first['load']:.3f} s | {cached['load']:.3f} s | {cached['query']:.3f} s "
        f"| **{ours:.3f} s** | {swi['load']:.3f} s | {swi['query']:.3f} s | **{theirs:.3f} s** "
        f"| {ours / theirs:.2f} | {cached['cpu'] / swi['cpu']:.2f} |",
        flush=True,
    )


# -- table 2: computed predicates, batched against one call at a time ---------------------
def has_raw_pancakes(data: Path) -> bool:
    return any(
        (folder / "particles.parquet").is_file() and (folder / "frames.parquet").is_file()
        for folder in data.glob("scenario=pancake/episode=*")
    )


def computed(data: Path, repeats: int = 3) -> None:
    from vrdemo.kb import KnowledgeBase
    from vrdemo.logic import IRI

    kb = KnowledgeBase.open(data)
    kb.consult(BENCH.parent / "rules" / "pancake.dl")
    raw = kb.raw()
    pancakes = [IRI(e.iri) for e in raw.episodes.values() if e.scenario == "pancake"]
    kb.program.add_facts("bench_pancake", [(iri,) for iri in pancakes])
    episodes = len(pancakes)

    def timed(run: Callable[[], list[dict]]) -> tuple[float, int, list[dict]]:
        trips = raw.round_trips
        started = time.perf_counter()
        answers = run()
        return time.perf_counter() - started, raw.round_trips - trips, answers

    batched = [timed(lambda: kb.ask(COMPUTED_GOAL)) for _ in range(repeats)]
    single = [timed(lambda: list(kb.solve(COMPUTED_GOAL))) for _ in range(repeats)]
    reference = batched[0][2]
    if any(run[2] != reference for run in [*batched, *single]):
        sys.exit("computed predicates: batched and one-at-a-time answers differ")
    best_batched = min(batched, key=lambda run: run[0])
    best_single = min(single, key=lambda run: run[0])
    print(COMPUTED_HEADER)
    print(
        f"| {episodes:,} | {len(reference):,} ({expected_flips(kb, reference)}) "
        f"| {batched[0][0]:.3f} s | {batched[0][1]} "
        f"| {best_batched[0]:.3f} s | {best_batched[1]} "
        f"| {best_single[0]:.3f} s | {best_single[1]} "
        f"| {best_single[0] / best_batched[0]:.1f}× "
        f"| {best_single[1] / best_batched[1]:.0f}× |",
        flush=True,
    )


def expected_flips(kb: KnowledgeBase, answers: list[dict]) -> str:
    """How many answers say flipped, and, for synthetic raw data, whether that is what the
    episodes were drawn to show."""
    flipped = sum(1 for row in answers if row["Flip"] is True)
    drawn = [
        (kb.episodes[row["Ep"].full].meta.model_extra or {}).get("expected") for row in answers
    ]
    if any(d is None for d in drawn):
        return f"{flipped} flipped"
    agree = sum(1 for row, d in zip(answers, drawn, strict=True) if row["Flip"] == d["flipped"])
    return f"{flipped} flipped; {agree} as drawn"


COMPUTED_HEADER = (
    "| episodes | answers | first batched `kb.ask` (reads the timelines) | DuckDB round trips "
    "| batched `kb.ask` | DuckDB round trips "
    "| one at a time `kb.solve` | DuckDB round trips | time: one at a time / batched "
    "| round trips: one at a time / batched |\n"
    "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
)


def describe(data: Path) -> str:
    """`` (synthetic)`` when dataset.json says the dataset was not recorded."""
    try:
        synthetic = json.loads((data / "dataset.json").read_text()).get("synthetic", False)
    except (OSError, ValueError):
        return ""
    return " (synthetic, not recorded)" if synthetic else ""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, nargs="+", default=[100, 1000, 5000])
    parser.add_argument("--work", type=Path, default=None, help="where datasets are written")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--data", type=Path, default=None, help="a dataset with raw data")
    parser.add_argument(
        "--synthetic", action="store_true", help="table 2 over synthetic raw data, not data/sample"
    )
    parser.add_argument("--raw-episodes", type=int, default=50)
    parser.add_argument("--particles", type=int, default=300)
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--only", choices=("symbolic", "computed"), default=None)
    parser.add_argument("--measure", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure is not None:
        print(json.dumps(measure_vrdemo(args.measure)))
        return
    print(machine_line())
    print("load average at the start: {:.1f} {:.1f} {:.1f}".format(*os.getloadavg()))
    work = args.work or Path(tempfile.mkdtemp(prefix="vrdemo-bench-query-"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        if args.only != "computed":
            print("\nThe symbolic pancake recognition over synthetic event graphs\n")
            symbolic(args.episodes, work, args.seed)
        if args.only != "symbolic":
            data = args.data
            sample = BENCH.parent / "data" / "sample"
            if data is None and not args.synthetic and has_raw_pancakes(sample):
                data = sample
            if data is None:
                data = work / f"raw-{args.raw_episodes}"
                write_raw_dataset(data, args.raw_episodes, args.particles, args.steps, args.seed)
                source = (
                    f"a synthetic raw dataset (bench/synthetic_raw.py): {args.raw_episodes} "
                    f"episodes, {args.particles} batter particles, {args.steps} logged steps"
                )
            else:
                source = f"the dataset {data}" + describe(data)
            print(f"\nFlip and roundness of every episode of {source}\n")
            computed(data)
        print("\nload average at the end: {:.1f} {:.1f} {:.1f}".format(*os.getloadavg()))
    finally:
        if args.work is None:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
