"""Benchmark of the rule engine against SWI-Prolog, measured side by side in the same run.

    python bench/engine.py            # the full table (about a minute)
    python bench/engine.py --quick    # fewer repetitions, no 2M-answer closure

Each row runs the same program text and goal in both systems. Times are CPU seconds of the
goal alone (``statistics(cputime)`` inside swipl, ``time.process_time`` around the engine's
``solve`` in vrdemo), after loading; loading is measured separately and has its own rows.
The ratio is vrdemo's time over SWI-Prolog's (for LIPS, SWI's LIPS over vrdemo's), so it
reads "vrdemo is N times slower". Both systems must give the same answer on every row.
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from vrdemo.logic import Program
from vrdemo.logic.writer import format_term

NREV_INFERENCES = 496  # logical inferences of one nrev of a 30-element list

NREV = """
app([], L, L).
app([H|T], L, [H|R]) :- app(T, L, R).
nrev([], []).
nrev([H|T], R) :- nrev(T, RT), app(RT, [H], R).
data([1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,
      21,22,23,24,25,26,27,28,29,30]).
bench(N) :- between(1, N, _), data(L), nrev(L, _), fail.
bench(_).
empty(N) :- between(1, N, _), data(_), fail.
empty(_).
"""

CLOSURE_RULES = """
:- table path/2.
path(X, Y) :- edge(X, Y).
path(X, Y) :- path(X, Z), edge(Z, Y).
"""


def chain(nodes: int) -> str:
    return "".join(f"edge({i}, {i + 1}).\n" for i in range(nodes - 1))


def join_facts(n: int) -> str:
    return "".join(f"f({i}, {i * 7919 % 1000}).\n" for i in range(n))


JOIN3_SIZE = 33_334  # facts in each of a/2, b/2, c/2: 100,002 in all


def join3_facts(n: int = JOIN3_SIZE) -> str:
    """a(I, Y), b(Y, Z), c(Z, W): each a's Y is one b's first argument, each b's Z one c's
    (permutations of 0..n-1), so the 3-way join has n rows."""
    lines = [f"a({i}, {i * 7919 % n}).\n" for i in range(n)]
    lines += [f"b({j}, {j * 104729 % n}).\n" for j in range(n)]
    lines += [f"c({k}, {k % 100}).\n" for k in range(n)]
    return "".join(lines)


JOIN3_GOAL = "aggregate_all(sum(W), (a(_, Y), b(Y, Z), c(Z, W)), N)"
JOIN3_SQL = "SELECT sum(c.w) FROM a JOIN b ON a.y = b.y JOIN c ON b.z = c.z"


def mixed_facts(n: int) -> str:
    """Facts of every kind of constant the fast path of the parser reads."""
    return "".join(
        f"m(e{i}, 'Quoted {i}', \"text {i}\", {i * 0.37:.2f}, knowrob:'Thing_{i % 50}').\n"
        for i in range(n)
    )


def nested_facts(n: int) -> str:
    """Facts with compound and list arguments: these take the general parser."""
    return "".join(f'g({i}, [a, {i}], p({i % 7}, "s")).\n' for i in range(n))


@dataclass
class Case:
    """One row: a program, a goal binding ``N`` to the answer, and how often to run it."""

    name: str
    program: str
    goal: str  # may contain {n}: the number of iterations inside the goal
    swi_n: int = 1
    vrdemo_n: int = 1
    repeats: int = 1  # separate runs (tables cleared before each); the time is per run
    tabled: bool = False
    asked: bool = False  # vrdemo runs it with Program.ask (set-at-a-time where it can)


@dataclass
class Measure:
    load: float
    run: float  # seconds per run
    answer: str


def cases(quick: bool) -> list[Case]:
    scale = 10 if quick else 1
    found = [
        Case("nrev30", NREV, "bench({n}), N = done", 200_000 // scale, 20_000 // scale),
        Case(
            "nrev30 loop overhead", NREV, "empty({n}), N = done", 200_000 // scale, 20_000 // scale
        ),
        Case(
            "tabled path(0, Y), 2,000-node chain: count",
            CLOSURE_RULES + chain(2000),
            "aggregate_all(count, path(0, _), N)",
            repeats=50 // scale,
            tabled=True,
        ),
        Case(
            "join: 10k bound lookups in f/2 (100k facts): sum",
            join_facts(100_000),
            "aggregate_all(sum(V), (between(1, 10000, K), I is K * 7 mod 100000, f(I, V)), N)",
            repeats=20 // scale,
        ),
        Case(
            "3-way join a(_, Y), b(Y, Z), c(Z, W) over 100k facts, set-at-a-time: sum(W)",
            join3_facts(),
            JOIN3_GOAL,
            repeats=5 // scale or 1,
            asked=True,
        ),
        Case(
            "scan: count m/5 (100k mixed facts)",
            mixed_facts(100_000),
            "aggregate_all(count, m(_, _, _, _, _), N)",
            repeats=5 // scale or 1,
        ),
        Case(
            "scan: count g/3 (100k facts with compound arguments)",
            nested_facts(100_000),
            "aggregate_all(count, g(_, _, _), N)",
            repeats=5 // scale or 1,
        ),
    ]
    if not quick:
        found.insert(
            3,
            Case(
                "tabled path(X, Y), 2,000-node chain: count (2M answers)",
                CLOSURE_RULES + chain(2000),
                "aggregate_all(count, path(_, _), N)",
                tabled=True,
            ),
        )
    return found


# -- SWI-Prolog ------------------------------------------------------------------------------
def swi_measure(cases_: list[Case], swipl: str, workdir: Path) -> list[Measure]:
    """Run every case in one swipl process; the goal's N is its answer."""
    lines = [":- use_module(library(aggregate)).", ""]
    for i, case in enumerate(cases_):
        path = workdir / f"case{i}.pl"
        path.write_text(case.program)
        goal = case.goal.format(n=case.swi_n)
        tabled = "true" if case.tabled else "false"
        lines.append(
            f"case{i} :- load_and_time(m{i}, '{path}', ({goal}), N, {case.repeats}, {tabled}),"
            " print_measure(N)."
        )
    lines.append(
        r"""
load_and_time(Module, File, Goal, N, Repeats, Tabled) :-
    statistics(cputime, L0),
    load_files(Module:File, [silent(true)]),
    statistics(cputime, L1),
    Load is L1 - L0,
    statistics(cputime, T0),
    forall(between(1, Repeats, _),
           ( ( Tabled == true -> abolish_all_tables ; true ), \+ \+ Module:Goal )),
    statistics(cputime, T1),
    Run is (T1 - T0) / Repeats,
    ( Tabled == true -> abolish_all_tables ; true ),
    once(Module:Goal),
    nb_setval(measure, Load-Run).
print_measure(N) :- nb_getval(measure, Load-Run), format("~w ~w ~q~n", [Load, Run, N]).
"""
    )
    script = workdir / "bench.pl"
    script.write_text("\n".join(lines))
    goals = ", ".join(f"case{i}" for i in range(len(cases_)))
    out = subprocess.run(
        [swipl, "-q", "-g", f"({goals})", "-t", "halt", str(script)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.splitlines()
    measures = []
    for line in out:
        load, run, answer = line.split(" ", 2)
        measures.append(Measure(float(load), float(run), answer))
    return measures


# -- vrdemo ------------------------------------------------------------------------------------
def vrdemo_measure(case: Case) -> Measure:
    # The previous case's program (engine and program refer to each other) is freed by the
    # cyclic collector: collect it now, or freeing its tables is timed as this case's load.
    gc.collect()
    t0 = time.process_time()
    program = Program.from_text(case.program, case.name)
    load = time.process_time() - t0
    goal, variables, loc = program.prepare(case.goal.format(n=case.vrdemo_n))
    query = case.goal.format(n=case.vrdemo_n)
    t0 = time.process_time()
    for _ in range(case.repeats):
        program.engine.clear_tables()
        if case.asked:  # the first run plans and generates the code: counted
            program.ask(query)
            continue
        for _ in program.engine.solve(goal, loc):
            break
    run = (time.process_time() - t0) / case.repeats
    program.engine.clear_tables()
    answer = ""
    for _ in program.engine.solve(goal, loc):
        answer = format_term(variables["N"])
        break
    return Measure(load, run, answer)


# -- the table ---------------------------------------------------------------------------------
def seconds(x: float) -> str:
    return f"{x * 1000:.1f} ms" if x < 1 else f"{x:.2f} s"


def table(cases_: list[Case], swi: list[Measure], ours: list[Measure]) -> list[str]:
    rows = ["| benchmark | vrdemo | SWI-Prolog | ratio (vrdemo / SWI) |", "|---|---|---|---|"]
    by_name = dict(zip([c.name for c in cases_], zip(swi, ours, strict=True), strict=True))
    s_loop, o_loop = by_name["nrev30 loop overhead"]
    for case, s, o in zip(cases_, swi, ours, strict=True):
        if s.answer != o.answer:
            raise SystemExit(f"{case.name}: SWI-Prolog says {s.answer}, vrdemo says {o.answer}")
        if case.name == "nrev30":
            s_lips = NREV_INFERENCES * case.swi_n / max(s.run - s_loop.run, 1e-9)
            o_lips = NREV_INFERENCES * case.vrdemo_n / max(o.run - o_loop.run, 1e-9)
            rows.append(
                f"| naive reverse, 30 elements (LIPS; {case.vrdemo_n:,} vs {case.swi_n:,} runs,"
                f" loop subtracted) | {o_lips / 1e6:.2f} M | {s_lips / 1e6:.2f} M |"
                f" {s_lips / o_lips:.1f} |"
            )
        elif case.name != "nrev30 loop overhead":
            rows.append(
                f"| {case.name} = {o.answer} | {seconds(o.run)} | {seconds(s.run)} |"
                f" {o.run / s.run:.1f} |"
            )
    loads = {}
    for case, s, o in zip(cases_, swi, ours, strict=True):
        label = load_label(case)
        if label and label not in loads:
            loads[label] = (s.load, o.load)
    for label, (s_load, o_load) in loads.items():
        rows.append(
            f"| load {label} | {seconds(o_load)} | {seconds(s_load)} | {o_load / s_load:.1f} |"
        )
    return rows


def load_label(case: Case) -> str | None:
    if case.name.startswith("join"):
        return "100k facts f/2 (text)"
    if case.name.startswith("3-way join"):
        return "100k facts a/2, b/2, c/2 (text)"
    if case.name.startswith("scan: count m/5"):
        return "100k mixed facts m/5: atoms, quoted atoms, strings, floats, IRIs (text)"
    if case.name.startswith("scan: count g/3"):
        return "100k facts g/3 with lists and compounds (text)"
    if case.name.startswith("tabled path(0"):
        return "2,000-edge chain and tabled rules (text)"
    if case.name == "nrev30":
        return "nrev program (text)"
    return None


def duckdb_join3(repeats: int) -> tuple[float, str]:
    """CPU seconds of DuckDB's SQL of the 3-way join (tables loaded before), and its sum."""
    import duckdb

    n = JOIN3_SIZE
    con = duckdb.connect()
    con.execute("SET threads = 1")  # one core, as the two engines
    con.execute(
        "CREATE TABLE a AS SELECT range AS i, range * 7919 % $n AS y FROM range($n)", {"n": n}
    )
    con.execute(
        "CREATE TABLE b AS SELECT range AS y, range * 104729 % $n AS z FROM range($n)", {"n": n}
    )
    con.execute("CREATE TABLE c AS SELECT range AS z, range % 100 AS w FROM range($n)", {"n": n})
    t0 = time.process_time()
    for _ in range(repeats):
        (total,) = con.execute(JOIN3_SQL).fetchone()  # type: ignore[misc]
    return (time.process_time() - t0) / repeats, str(total)


def machine(swipl: str) -> str:
    version = subprocess.run([swipl, "--version"], capture_output=True, text=True).stdout.strip()
    return (
        f"{os.cpu_count()} CPUs (nproc), {platform.processor() or platform.machine()},"
        f" Python {platform.python_version()}, {version}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer runs, no 2M-answer row")
    args = parser.parse_args()
    swipl = shutil.which("swipl")
    if swipl is None:
        sys.exit("bench/engine.py needs SWI-Prolog (swipl) on PATH")
    chosen = cases(args.quick)
    with tempfile.TemporaryDirectory() as workdir:
        swi = swi_measure(chosen, swipl, Path(workdir))
    ours = [vrdemo_measure(case) for case in chosen]
    print(f"Machine: {machine(swipl)}")
    print("Command: python bench/engine.py" + (" --quick" if args.quick else ""))
    print()
    print("\n".join(table(chosen, swi, ours)))
    join3 = next(case for case in chosen if case.asked)
    sql, total = duckdb_join3(join3.repeats)
    ours_join3 = ours[chosen.index(join3)]
    if total != ours_join3.answer:
        raise SystemExit(f"3-way join: DuckDB says {total}, vrdemo says {ours_join3.answer}")
    print(
        f"| the same 3-way join in DuckDB SQL (one thread) = {total} | {seconds(ours_join3.run)}"
        f" | DuckDB {seconds(sql)} | {ours_join3.run / sql:.1f} (vrdemo / DuckDB) |"
    )


if __name__ == "__main__":
    main()
