"""`vrdemo query` and `vrdemo info`: ask a dataset, and say what it holds."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from vrdemo.cli.app import app, fail
from vrdemo.cli.options import (
    DEFAULT_STEPS,
    DEFAULT_TIMEOUT,
    FORMAT,
    DataOption,
    DigitsOption,
    RulesFile,
    StepsOption,
    TimeoutOption,
    budget_of,
    dataset_folder,
    open_rules,
    user_errors,
)
from vrdemo.cli.output import OutputFormat, render
from vrdemo.logic.engine import DEFAULT_DIGITS


@app.command()
def query(
    file: RulesFile,
    data: DataOption = None,
    goal: Annotated[
        str | None,
        typer.Option("--goal", "-g", help="Run this goal instead of the file's ?- queries."),
    ] = None,
    output: Annotated[OutputFormat, FORMAT] = OutputFormat.table,
    timeout: TimeoutOption = DEFAULT_TIMEOUT,
    steps: StepsOption = DEFAULT_STEPS,
    max_digits: DigitsOption = DEFAULT_DIGITS,
    verify: Annotated[
        bool,
        typer.Option("--verify", help="First check every file against its recorded hash."),
    ] = False,
    explain_plan: Annotated[
        bool,
        typer.Option(
            "--explain-plan",
            help="Say which evaluator runs each query and predicate, and why; run nothing.",
        ),
    ] = False,
) -> None:
    """Run a rule file's ?- queries (or --goal) over a dataset and print the answers."""
    from vrdemo.dataset import Dataset
    from vrdemo.dataset.check import verify_episodes

    budget = budget_of(steps, timeout, max_digits)
    with user_errors():
        dataset = dataset_folder(data)
        if verify and dataset is not None:
            verify_episodes(Dataset.open(dataset).episodes.values())
        kb = open_rules(file, dataset)
        if explain_plan:
            program = kb.program
            plans = (
                [program.explain(goal)]
                if goal is not None
                else [program.explain_query(q) for q in program.queries]
            )
            typer.echo("\n\n".join(plans))
            return
        if goal is not None:
            results = [(goal, kb.ask(goal, budget=budget))]
        else:
            program = kb.program
            results = [
                (q.text, program.run_goal(q.goal, q.location, budget=budget))
                for q in program.queries
            ]
        text = render(results, output, kb.program.namespaces)
    typer.echo(text, nl=False)


@app.command()
def info(data: Annotated[Path, typer.Argument(help="A dataset folder.")]) -> None:
    """What a dataset holds: episodes per scenario, their outcomes, its size."""
    from vrdemo.dataset.tables import check_episode_tables
    from vrdemo.kb import DatasetError
    from vrdemo.kb.raw import RawStore

    try:
        episodes = RawStore.open(data).episodes.values()
    except DatasetError as error:
        fail(f"error: {error}")
        return
    by_scenario: dict[str, list[bool]] = {}
    try:  # every meta.json and every table is checked here: a bad one is named
        for episode in episodes:
            by_scenario.setdefault(episode.scenario, []).append(episode.meta.success)
            check_episode_tables(episode)
    except DatasetError as error:
        fail(f"error: {error}")
        return
    size = sum(
        f.stat().st_size for f in data.rglob("*") if f.is_file() and ".vrdemo-cache" not in f.parts
    )
    typer.echo(f"{data}: {sum(map(len, by_scenario.values()))} episodes, {size / 1e6:.1f} MB")
    for scenario, outcomes in sorted(by_scenario.items()):
        good = sum(1 for o in outcomes if o is True)
        bad = sum(1 for o in outcomes if o is False)
        typer.echo(f"  {scenario}: {len(outcomes)} episodes, {good} succeeded, {bad} failed")
