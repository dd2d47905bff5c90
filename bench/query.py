"""Querying the knowledge base: vrdemo against SWI-Prolog, and batched computed predicates.

    python bench/query.py [--episodes 100 1000 5000] [--work DIR] [--seed 7]
                          [--data DIR | --synthetic] [--raw-episodes 50] [--particles 300]
                          [--steps 300] [--shape-episodes 1000 5000]
                          [--knowrob-episodes 1000 2000]
                          [--only symbolic|shapes|knowrob|computed]

    python bench/query.py --episodes 50000 --only symbolic --work /tmp/store-bench-50k

The last is the 50,000-episode row (4.4M triples; long: most of it SWI-Prolog's two loads
and queries, see docs/performance.md). Datasets are written to
``WORK/pancake-<n>``; one already there from the same generator, size and seed is kept
(bench/synthetic.py's ``ensure_dataset``), so a second run does not write 50,000 episodes
again (its cache is deleted before the first open all the same).

Table 1, the symbolic pancake recognition (bench/rules/recognised.dl: rules/pancake.dl's
pancake_made_and_flipped/1 without its two goals on raw data) over synthetic event graphs
(bench/synthetic.py) of each size, run by both engines on the same rule text and the same
Turtle files (every events.ttl, the dataset's ontology.ttl and vrdemo's shipped ontology):

- vrdemo: ``KnowledgeBase()``, ``load_experiments(dataset)``, ``consult``, then ``ask`` of
  ``findall(Ep, recognised(Ep), Eps)``; its first open (parse with pyoxigraph, write the columnar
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
import gc
import json
import os
import re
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
from synthetic import ensure_dataset  # bench scripts are not a package  # noqa: E402
from synthetic_raw import write_raw_dataset  # noqa: E402

if TYPE_CHECKING:
    from vrdemo.kb import KnowledgeBase

RULES = BENCH / "rules" / "recognised.dl"
SWI_PRELUDE = BENCH / "rules" / "swi_prelude.pl"
MODEL = "knowrob:'LiquidTangibleThing'"
COMPUTED_GOAL = (  # bench_pancake/1: the pancake episodes with raw data, added as facts
    f"bench_pancake(Ep), episode_end(Ep, End), check_model_flip(Ep, {MODEL}, 0.0, End, Flip), "
    f"pancake_roundness(Ep, {MODEL}, End, Roundness)"
)

SHAPES = BENCH / "rules" / "shapes.dl"
SHAPE_GOALS = {  # name -> (template, goal): each asked as findall(Template, Goal, L)
    "spatula_after_bottle": ("Ep", "spatula_after_bottle(Ep)"),
    "never_slid": ("Ep", "never_slid(Ep)"),
    "contacts": ("Ep-N-P", "contacts(Ep, N, P)"),
    "overlapping": ("Ep-N", "overlapping(Ep, N)"),
    "first_grasp": ("Ep-F-O", "first_grasp(Ep, F, O)"),
    "stray_batter": ("Ep-N", "stray_batter(Ep, N)"),
    "touched_by_utensil": ("Ep-T", "touched_by_utensil(Ep, T)"),
    "unheld_utensil": ("Ep-C", "unheld_utensil(Ep, C)"),
    "biggest_contact": ("Ep-N", "biggest_contact(Ep, N)"),
    "handled_container": ("Ep-Ev-W", "handled_container(Ep, Ev, W)"),
    "steps_in": ("Ep-N", "steps_in(Ep, N)"),
    "put_down": ("Ep-O-C", "put_down(Ep, O, C)"),
    "contact_kind": ("Ep-C-K", "contact_kind(Ep, C, K)"),
    "batter_total": ("Ep-N", "batter_total(Ep, N)"),
    "spatula_contacts": ("O-N", "spatula_contacts(O, N)"),
    "big_contact": ("Ep-Ev", "big_contact(Ep, Ev)"),
    "episode_class": ("Ep-K", "episode_class(Ep, K)"),
    "objects_touched": ("Ep-N", "objects_touched(Ep, N)"),
    "pour_links": ("Ev-P-O", "pour_links(Ev, P, O)"),
    "reachable_events": ("Ep-N", "reachable_events(Ep, N)"),
    "event_chains": ("Ep-N", "event_chains(Ep, N)"),
    "episode_name": ("Ep-N", "episode_name(Ep, N)"),
    "grasps_spatula": ("Ep", "grasps_spatula(Ep)"),
    "grasp_or_pour": ("Ep-Ev", "grasp_or_pour(Ep, Ev)"),
    "grasps_touch": ("Ep", "grasps_touch(Ep)"),
    "grasps_by_type": ("T-N", "grasps_by_type(T, N)"),
}
RECOGNISED = {"recognised": ("Ep", "recognised(Ep)")}

SWI_RUNNER = r"""
:- initialization(main, main).

main :-
    current_prolog_flag(argv, [Prelude, Rules, ListFile, GoalFile, AnswerDir]),
    consult(Prelude),
    style_check(-singleton),  % the rule files name variables for the reader
    consult(Rules),
    read_file_to_string(ListFile, Text, []),
    split_string(Text, "\n", "", Lines0),
    exclude(==(""), Lines0, Lines),
    read_file_to_terms(GoalFile, Goals, []),
    rdf_set_cache_options([enabled(false)]),
    get_time(T0), statistics(cputime, C0),
    forall(member(F, Lines), rdf_load(F, [silent(true)])),
    get_time(T1), statistics(cputime, C1),
    findall(Name-Time-Cpu, (member(goal(Name, Template, Goal), Goals),
                            ask(Name, Template, Goal, AnswerDir, Time, Cpu)), Times),
    rdf_statistics(triples(N)),
    Load is T1 - T0, LoadCpu is C1 - C0,
    format("{\"load\": ~w, \"load_cpu\": ~w, \"triples\": ~w, \"queries\": {", [Load, LoadCpu, N]),
    forall(nth1(I, Times, Name-Time-Cpu),
           ( I > 1 -> format(", \"~w\": [~w, ~w]", [Name, Time, Cpu])
           ; format("\"~w\": [~w, ~w]", [Name, Time, Cpu]) )),
    format("}}~n").

ask(Name, Template, Goal, AnswerDir, Time, Cpu) :-
    get_time(T0), statistics(cputime, C0),
    findall(Template, Goal, Answers),
    get_time(T1), statistics(cputime, C1),
    Time is T1 - T0, Cpu is C1 - C0,
    atomic_list_concat([AnswerDir, '/', Name, '.txt'], File),
    setup_call_cleanup(open(File, write, Out),
                       forall(member(A, Answers), format(Out, "~w~n", [A])),
                       close(Out)).
"""


# -- vrdemo and SWI-Prolog over synthetic event graphs ------------------------------------
def swi_text(value: object) -> str:
    """A Python answer written as SWI-Prolog's ``format("~w")`` writes the term."""
    from vrdemo.logic import IRI, Compound

    if isinstance(value, IRI):
        return value.full
    if isinstance(value, list):
        return "[" + ",".join(swi_text(v) for v in value) + "]"
    if isinstance(value, Compound) and value.name == "-" and len(value.args) == 2:
        right = value.args[1]
        gap = " " if isinstance(right, int | float) and right < 0 else ""  # a- -1, as SWI
        return f"{swi_text(value.args[0])}-{gap}{swi_text(right)}"
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def measure_vrdemo(dataset: Path, rules: Path, goals: dict[str, tuple[str, str]]) -> dict:
    """In this process: open, consult, ask each goal; the times and the answers."""
    from vrdemo.kb import KnowledgeBase

    kb = KnowledgeBase()
    started, started_cpu = time.perf_counter(), time.process_time()
    kb.load_experiments(dataset)
    loaded, loaded_cpu = time.perf_counter(), time.process_time()
    kb.consult(rules)
    queries, answers = {}, {}
    for name, (template, goal) in goals.items():
        asked, asked_cpu = time.perf_counter(), time.process_time()
        [answer] = kb.ask(f"findall({template}, ({goal}), L)")
        # The evaluation runs with the collector paused (logic/memory.collector_paused): the
        # collection of the young objects it deferred is due at the next allocation. It is
        # the query's cost, so it is paid here, inside its time, not in the next query's.
        gc.collect(0)
        queries[name] = [time.perf_counter() - asked, time.process_time() - asked_cpu]
        answers[name] = [swi_text(a) for a in answer["L"]]
        del answer  # not alive in the next query: its collections would walk it
    report = kb.store.report
    assert report is not None
    return {
        "load": loaded - started,
        "load_cpu": loaded_cpu - started_cpu,
        "queries": queries,
        "cache": report.cache,
        "triples": report.source_triples,
        "answers": answers,
    }


def measure_vrdemo_child(dataset: Path, rules: Path, goals: dict[str, tuple[str, str]]) -> dict:
    return measure_in_child(__file__, dataset, [str(rules), json.dumps(goals)])


def run_swipl(
    files: list[Path], work: Path, rules: Path, goals: dict[str, tuple[str, str]]
) -> dict:
    # its own folder of the run's files: two benchmarks sharing --work do not overwrite
    # each other's listing, goals and answers
    work = Path(tempfile.mkdtemp(prefix="swi-run-", dir=work))
    try:
        return run_swipl_in(files, work, rules, goals)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def run_swipl_in(
    files: list[Path], work: Path, rules: Path, goals: dict[str, tuple[str, str]]
) -> dict:
    runner = work / "swi_query.pl"
    runner.write_text(SWI_RUNNER)
    listing = write_listing(files, work)
    goal_file = work / "goals.pl"
    goal_file.write_text(
        "".join(
            f"goal({name}, {template}, ({goal})).\n" for name, (template, goal) in goals.items()
        )
    )
    answer_dir = work / "swi-answers"
    answer_dir.mkdir(exist_ok=True)
    out = subprocess.run(
        [
            "swipl",
            str(runner),
            "--",
            str(SWI_PRELUDE),
            str(rules),
            str(listing),
            str(goal_file),
            str(answer_dir),
        ],
        capture_output=True,
        text=True,
    )
    if out.returncode != 0 or out.stderr.strip():  # a warning may mean a rule did not load
        sys.exit(f"SWI-Prolog failed (exit {out.returncode}):\n{out.stderr}{out.stdout}")
    result = json.loads(out.stdout.strip().splitlines()[-1])
    result["answers"] = {
        name: (answer_dir / f"{name}.txt").read_text().splitlines() for name in goals
    }
    return result


def expected_successes(dataset: Path) -> set[str]:
    """The episodes drawn to succeed (meta.json), by IRI."""
    found = set()
    for meta in dataset.glob("scenario=*/episode=*/meta.json"):
        data = json.loads(meta.read_text())
        if data["outcome"]["success"]:
            found.add(data["iri"])
    return found


def compare(n: int, ours: list[dict], theirs: list[dict]) -> None:
    """Every run of both engines must give the same answers to every goal, as multisets
    (triples stated twice may be listed apart). vrdemo's runs must agree exactly, lists
    within answers in the same order; against SWI-Prolog's, a list within an answer is
    compared as a multiset of its elements: rdf_db answers a look-up's triples in an order
    that varies between runs (at 5,000 episodes `first_grasp`'s findall listed the two
    objects of 491 and of 497 episodes in the file's order in two runs of one script)."""
    reference = ours[0]["answers"]
    for run, exact in [*((r, True) for r in ours[1:]), *((r, False) for r in theirs)]:
        for name, answers in reference.items():
            mine, other = answers, run["answers"][name]
            if not exact:
                mine, other = [order_free(a) for a in mine], [order_free(a) for a in other]
            if sorted(other) != sorted(mine):
                extra = sorted(set(other) - set(mine))[:3]
                missing = sorted(set(mine) - set(other))[:3]
                sys.exit(
                    f"{n} episodes, {name}: the answers differ: {len(mine)} against "
                    f"{len(other)} (only in the second: {extra}; missing there: {missing})"
                )


INNER_LIST = re.compile(r"\[([^\[\]]*)\]")


def order_free(answer: str) -> str:
    """An answer's text with the elements of each innermost list sorted."""
    return INNER_LIST.sub(lambda m: "[" + ",".join(sorted(m[1].split(","))) + "]", answer)


def symbolic(sizes: list[int], work: Path, seed: int) -> None:
    from vrdemo.kb.cache import CACHE_DIR
    from vrdemo.kb.sources import discover
    from vrdemo.ontology import ONTOLOGY_PATH

    print(SYMBOLIC_HEADER)
    for n in sizes:
        dataset = work / f"pancake-{n}"
        ensure_dataset(dataset, n, seed)
        files = [*discover(dataset), ONTOLOGY_PATH]  # what load_experiments reads, in order
        shutil.rmtree(dataset / CACHE_DIR, ignore_errors=True)
        first = measure_vrdemo_child(dataset, RULES, RECOGNISED)
        cached, swi = [], []
        for _ in range(2):  # interleaved, so that a busy spell of the machine hits both
            cached.append(measure_vrdemo_child(dataset, RULES, RECOGNISED))
            swi.append(run_swipl(files, work, RULES, RECOGNISED))
        cached.append(measure_vrdemo_child(dataset, RULES, RECOGNISED))
        assert first["cache"] == "written", first["cache"]
        assert all(run["cache"] == "reused" for run in cached), [r["cache"] for r in cached]
        compare(n, [first, *cached], swi)
        expected = expected_successes(dataset)
        best = min(cached, key=lambda r: r["queries"]["recognised"][0])
        best_swi = min(swi, key=lambda r: r["queries"]["recognised"][0])
        print_symbolic_row(n, first, best, best_swi, expected, min(r["load"] for r in swi))


SYMBOLIC_HEADER = (
    "| episodes | triples | recognised (= drawn to succeed) "
    "| vrdemo first open | SWI rdf_load | first open / rdf_load "
    "| vrdemo cached open | vrdemo query | SWI query | query: vrdemo / SWI "
    "| query CPU: vrdemo / SWI | load + query: vrdemo cached / SWI |\n"
    "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
)


def print_symbolic_row(
    n: int, first: dict, cached: dict, swi: dict, expected: set[str], swi_load: float
) -> None:
    answers = set(cached["answers"]["recognised"])
    agree = "=" if answers == expected else f"≠ {len(expected)}"
    ours, ours_cpu = cached["queries"]["recognised"]
    theirs, theirs_cpu = swi["queries"]["recognised"]
    triples = f"{first['triples']:,}" + ("" if first["triples"] == swi["triples"] else " ≠ SWI")
    total = (cached["load"] + ours) / (swi["load"] + theirs)
    print(
        f"| {n:,} | {triples} | {len(answers):,} {agree} "
        f"| {first['load']:.3f} s | {swi_load:.3f} s | {first['load'] / swi_load:.2f} "
        f"| {cached['load']:.3f} s | **{ours:.3f} s** | **{theirs:.3f} s** "
        f"| **{ours / theirs:.2f}** | {ours_cpu / theirs_cpu:.2f} | {total:.2f} |",
        flush=True,
    )


def shapes(sizes: list[int], work: Path, seed: int) -> None:
    """Other recognition rule shapes over the same datasets (cached open)."""
    from vrdemo.kb.sources import discover
    from vrdemo.ontology import ONTOLOGY_PATH

    print(SHAPES_HEADER)
    for n in sizes:
        dataset = work / f"pancake-{n}"
        ensure_dataset(dataset, n, seed)
        files = [*discover(dataset), ONTOLOGY_PATH]
        ours = [measure_vrdemo_child(dataset, SHAPES, SHAPE_GOALS) for _ in range(2)]
        theirs = [run_swipl(files, work, SHAPES, SHAPE_GOALS) for _ in range(2)]
        compare(n, ours, theirs)
        for name in SHAPE_GOALS:
            a, a_cpu = (min(run["queries"][name][k] for run in ours) for k in (0, 1))
            b, b_cpu = (min(run["queries"][name][k] for run in theirs) for k in (0, 1))
            count = len(ours[0]["answers"][name])
            print(
                f"| {n:,} | {name} | {count:,} | {a:.3f} s | {b:.3f} s | **{a / b:.2f}** "
                f"| {a_cpu:.3f} s | {b_cpu:.3f} s | **{a_cpu / max(b_cpu, 1e-6):.2f}** |",
                flush=True,
            )


SHAPES_HEADER = (  # CPU time too: on a busy machine the wall times are mostly waiting
    "| episodes | rule (bench/rules/shapes.dl) | answers | vrdemo query | SWI query "
    "| vrdemo / SWI | vrdemo CPU | SWI CPU | CPU: vrdemo / SWI |\n"
    "|---:|---|---:|---:|---:|---:|---:|---:|---:|"
)


def knowrob_style(sizes: list[int], work: Path, seed: int) -> None:
    """The recognition over a folder of KnowRob-style logs: one Turtle file of all the
    episodes and the ontology, loaded with load_experiments (no cache: not a dataset)."""
    from vrdemo.kb.sources import discover
    from vrdemo.ontology import ONTOLOGY_PATH

    print(KNOWROB_HEADER)
    for n in sizes:
        dataset = work / f"pancake-{n}"
        ensure_dataset(dataset, n, seed)
        folder = work / f"knowrob-{n}"
        folder.mkdir(exist_ok=True)
        episodes = sorted(dataset.glob("scenario=*/episode=*/events.ttl"))
        with (folder / "episodes.ttl").open("w") as out:
            for events in episodes:
                out.write(events.read_text())
        shutil.copy(dataset / "ontology.ttl", folder / "ontology.ttl")
        files = [*discover(folder), ONTOLOGY_PATH]
        ours, theirs = [], []
        for _ in range(2):
            ours.append(measure_vrdemo_child(folder, RULES, RECOGNISED))
            theirs.append(run_swipl(files, work, RULES, RECOGNISED))
        assert all(run["cache"].startswith("off") for run in ours), ours[0]["cache"]
        compare(n, ours, theirs)
        best = min(ours, key=lambda r: r["load"] + r["queries"]["recognised"][0])
        best_swi = min(theirs, key=lambda r: r["load"] + r["queries"]["recognised"][0])
        a_load, a_query = best["load"], best["queries"]["recognised"][0]
        b_load, b_query = best_swi["load"], best_swi["queries"]["recognised"][0]
        print(
            f"| {n:,} | {best['triples']:,} | {len(best['answers']['recognised']):,} "
            f"| {a_load:.3f} s | {a_query:.3f} s | **{a_load + a_query:.3f} s** "
            f"| {b_load:.3f} s | {b_query:.3f} s | **{b_load + b_query:.3f} s** "
            f"| **{(a_load + a_query) / (b_load + b_query):.2f}** |",
            flush=True,
        )


KNOWROB_HEADER = (
    "| episodes | triples | recognised | vrdemo load (parse) | vrdemo query "
    "| vrdemo load + query | SWI rdf_load | SWI query | SWI load + query | vrdemo / SWI |\n"
    "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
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
    parser.add_argument("--shape-episodes", type=int, nargs="*", default=[1000, 5000])
    parser.add_argument("--knowrob-episodes", type=int, nargs="*", default=[1000, 2000])
    parser.add_argument(
        "--only", choices=("symbolic", "shapes", "knowrob", "computed"), default=None
    )
    parser.add_argument("--measure", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure is not None:
        folder, rules, goals = args.measure
        print(json.dumps(measure_vrdemo(Path(folder), Path(rules), json.loads(goals))))
        return
    print(machine_line())
    print("load average at the start: {:.1f} {:.1f} {:.1f}".format(*os.getloadavg()))
    work = args.work or Path(tempfile.mkdtemp(prefix="vrdemo-bench-query-"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        if args.only in (None, "symbolic"):
            print("\nThe symbolic pancake recognition over synthetic event graphs\n")
            symbolic(args.episodes, work, args.seed)
        if args.only in (None, "shapes") and args.shape_episodes:
            print("\nOther rule shapes over the same datasets\n")
            shapes(args.shape_episodes, work, args.seed)
        if args.only in (None, "knowrob") and args.knowrob_episodes:
            print("\nThe recognition over KnowRob-style folders (one Turtle file, no cache)\n")
            knowrob_style(args.knowrob_episodes, work, args.seed)
        if args.only in (None, "computed"):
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
