"""Do the rules recognise what the physics measured? A confusion matrix per task.

    python bench/agreement.py --data data/sample
    python bench/agreement.py --record 100 --seed 1000 --work /tmp/agreement --jobs 2

For every episode, `pancake_success(Ep)` (rules/pancake.dl) or `pizza_success(Ep)`
(rules/pizza.dl) is asked, and the answer is compared with the outcome that the recorder
measured from the final physics state (meta.json "outcome.success"). With --record, N fresh
episodes of each task are recorded first (seeds other than the sample's), so the rules are
tested on data they were not written against.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

from vrdemo.kb import KnowledgeBase

ROOT = Path(__file__).resolve().parent.parent
RULES = {
    "pancake": ("rules/pancake.dl", "pancake_success"),
    "pizza": ("rules/pizza.dl", "pizza_success"),
}


def agreement(dataset: Path, scenario: str) -> dict[str, object]:
    rules, success = RULES[scenario]
    kb = KnowledgeBase.open(dataset)
    kb.consult(ROOT / rules)
    episodes = {iri: e for iri, e in kb.episodes.items() if e.scenario == scenario}
    if not episodes:
        return {}
    started = time.perf_counter()
    recognised = {row["Ep"].full for row in kb.ask(f"{success}(Ep)")}
    seconds = time.perf_counter() - started
    matrix = {(True, True): 0, (True, False): 0, (False, True): 0, (False, False): 0}
    wrong = []
    for iri, episode in sorted(episodes.items()):
        physics = episode.meta.success
        rules_say = iri in recognised
        matrix[(physics, rules_say)] += 1
        if physics != rules_say:
            wrong.append(f"{episode.id} (physics {physics}, rules {rules_say})")
    agree = matrix[(True, True)] + matrix[(False, False)]
    return {"n": len(episodes), "matrix": matrix, "agree": agree, "wrong": wrong, "s": seconds}


def record(task: str, count: int, seed: int, out: Path, jobs: int) -> None:
    command = [sys.executable, "-m", "vrdemo", "record", task, "-n", str(count)]
    command += ["--seed", str(seed), "--out", str(out), "--jobs", str(jobs)]
    subprocess.run(command, check=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, help="an existing dataset")
    parser.add_argument("--record", type=int, default=0, help="record N episodes per task first")
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--work", type=Path, default=Path("/tmp/vrdemo-agreement"))
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    dataset = args.data
    if args.record:
        dataset = args.work
        for task in RULES:
            record(task, args.record, args.seed, dataset, args.jobs)
    if dataset is None:
        parser.error("give --data DIR or --record N")
    print(f"dataset: {dataset}")
    print(
        "| task | episodes | physics ok, rules ok | physics ok, rules no | physics no, rules ok "
        "| physics no, rules no | agreement | query s |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for scenario in RULES:
        result = agreement(dataset, scenario)
        if not result:
            continue
        m = result["matrix"]
        assert isinstance(m, dict)
        n = result["n"]
        share = 100 * result["agree"] / n  # type: ignore[operator]
        print(
            f"| {scenario} | {n} | {m[(True, True)]} | {m[(True, False)]} | {m[(False, True)]} "
            f"| {m[(False, False)]} | {share:.0f}% | {result['s']:.2f} |"
        )
        for line in result["wrong"]:  # type: ignore[attr-defined]
            print(f"    disagree: {line}")


if __name__ == "__main__":
    main()
