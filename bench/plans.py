"""The set-at-a-time evaluator's fixed costs: planning, code generation, first and second ask.

    python bench/plans.py [--episodes 1000] [--work DIR] [--seed 7]

For the recognition (bench/rules/recognised.dl) and each rule shape of bench/rules/shapes.dl,
over a synthetic dataset of bench/synthetic.py (the one bench/query.py writes, reused when
it is there), in one process: the CPU time of the first ask (it plans, generates the code
and builds the store's indexes it reads), of a second (all kept), of one after the plans are
dropped (the indexes kept: planning and code again), and of planning and of code generation
measured apart. Times are ``time.process_time``: CPU seconds, steadier than wall time on a
busy machine. No peer: bench/query.py has the ratios against SWI-Prolog.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH))
from processes import machine_line  # noqa: E402  (bench scripts are not a package)
from query import RECOGNISED, RULES, SHAPE_GOALS, SHAPES  # noqa: E402
from synthetic import write_dataset  # noqa: E402


def measure(dataset: Path, rules: Path, goals: dict[str, tuple[str, str]]) -> None:
    from vrdemo.kb import KnowledgeBase
    from vrdemo.logic.setwise import NotSetwise, collect_plans
    from vrdemo.logic.setwise_code import compile_plan

    kb = KnowledgeBase()
    kb.load_experiments(dataset)
    kb.consult(rules)
    setwise = kb.program.setwise
    for name, (template, goal) in goals.items():
        query = f"findall({template}, ({goal}), L)"
        asks = []
        for again in (False, False, True):
            if again:
                setwise.reset()
            started = time.process_time()
            kb.ask(query)
            asks.append(time.process_time() - started)
        term, names, _ = kb.program.prepare(query)
        setwise.reset()
        setwise.prepare()
        started = time.process_time()
        try:
            plan, _ = setwise.query_plan(term, names)
        except NotSetwise:
            print(f"| {name} | top-down | {asks[0]:.3f} s | {asks[1]:.3f} s | | | |")
            continue
        planned = time.process_time()
        plans: dict = {}
        collect_plans(plan, plans)
        for part in plans.values():
            compile_plan(part, setwise.planner)
        coded = time.process_time()
        print(
            f"| {name} | {len(plans)} | {asks[0]:.3f} s | {asks[1]:.3f} s | {asks[2]:.3f} s "
            f"| {1000 * (planned - started):.1f} ms | {1000 * (coded - planned):.1f} ms |",
            flush=True,
        )


HEADER = (
    "| rule | plans | first ask | second ask | plans made again | planning | code |\n"
    "|---|---:|---:|---:|---:|---:|---:|"
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--work", type=Path, default=None, help="where the dataset is")
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    work = args.work or Path(tempfile.mkdtemp(prefix="vrdemo-bench-plans-"))
    dataset = work / f"pancake-{args.episodes}"
    if not dataset.exists():
        write_dataset(dataset, args.episodes, args.seed)
    print(machine_line())
    print("load average at the start: {:.1f} {:.1f} {:.1f}".format(*os.getloadavg()))
    print(f"\n{args.episodes} episodes, CPU seconds\n\n{HEADER}")
    measure(dataset, RULES, RECOGNISED)
    measure(dataset, SHAPES, SHAPE_GOALS)
    print("\nload average at the end: {:.1f} {:.1f} {:.1f}".format(*os.getloadavg()))


if __name__ == "__main__":
    main()
