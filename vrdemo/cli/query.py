"""`vrdemo query` and `vrdemo info`: ask a dataset, and say what it holds."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from vrdemo.cli.app import app, fail
from vrdemo.cli.output import OutputFormat, render
from vrdemo.logic import RuleError
from vrdemo.logic.engine import DEFAULT_DIGITS, Budget

DEFAULT_STEPS = 20_000_000
"""The CLI's default step budget: about half a minute of inferences, and a bound on the
memory a runaway query can take (a frame or two per step)."""
DEFAULT_TIMEOUT = 600.0
OPTIONS = {"steps": "--steps", "seconds": "--timeout", "digits": "--max-digits"}


def option_hint(limit: str) -> str:
    return f"raise it with {OPTIONS[limit]}"


def finite_positive(value: float) -> float:
    """A typer callback: a number of seconds, finite and above zero (not nan)."""
    if not (math.isfinite(value) and value > 0):
        raise typer.BadParameter(f"must be a number of seconds above 0, not {value}")
    return value


@app.command()
def query(
    file: Annotated[Path, typer.Argument(help="A rule file (.dl).")],
    data: Annotated[
        Path | None,
        typer.Option("--data", "-d", help="Dataset folder [default: data/sample]."),
    ] = None,
    goal: Annotated[
        str | None,
        typer.Option("--goal", "-g", help="Run this goal instead of the file's ?- queries."),
    ] = None,
    output: Annotated[OutputFormat, typer.Option("--format", "-f", help="Output format.")] = (
        OutputFormat.table
    ),
    timeout: Annotated[
        float,
        typer.Option(help="Stop a query after this many seconds.", callback=finite_positive),
    ] = DEFAULT_TIMEOUT,
    steps: Annotated[
        int, typer.Option(help="Stop a query after this many steps.", min=1)
    ] = DEFAULT_STEPS,
    max_digits: Annotated[
        int, typer.Option(help="The largest integer a query may make, in digits.", min=1)
    ] = DEFAULT_DIGITS,
    verify: Annotated[
        bool,
        typer.Option("--verify", help="First check every file against its recorded hash."),
    ] = False,
) -> None:
    """Run a rule file's ?- queries (or --goal) over a dataset and print the answers."""
    from vrdemo.dataset import Dataset
    from vrdemo.dataset.check import verify_episodes
    from vrdemo.kb import DatasetError, KnowledgeBase

    budget = Budget(steps, timeout, max_digits, hint=option_hint)
    try:
        dataset = data if data is not None else default_dataset()
        if verify and dataset is not None:
            verify_episodes(Dataset.open(dataset).episodes.values())
        kb = KnowledgeBase.open(dataset) if dataset is not None else KnowledgeBase()
        kb.consult(file)
        for warning in kb.program.warnings:
            typer.echo(warning.render(), err=True)
        if goal is not None:
            results = [(goal, kb.ask(goal, budget=budget))]
        else:
            program = kb.program
            results = [
                (q.text, program.run_goal(q.goal, q.location, budget=budget))
                for q in program.queries
            ]
        text = render(results, output, kb.program.namespaces)
    except RuleError as error:
        fail(error.render())
        return
    except DatasetError as error:
        fail(f"error: {error}")
        return
    except MemoryError:
        fail("resource error: the query ran out of memory (try a smaller --steps budget)")
        return
    typer.echo(text, nl=False)


def default_dataset() -> Path | None:
    """data/sample under the current folder, else the one shipped beside the package."""
    from vrdemo.dataset import Layout

    for candidate in (Path("data/sample"), Path(__file__).resolve().parents[2] / "data/sample"):
        if Layout(candidate).info_path.is_file():
            return candidate
    return None


@app.command()
def info(data: Annotated[Path, typer.Argument(help="A dataset folder.")]) -> None:
    """What a dataset holds: episodes per scenario, their outcomes, its size."""
    from vrdemo.kb import DatasetError
    from vrdemo.kb.raw import RawStore

    try:
        episodes = RawStore.open(data).episodes.values()
    except DatasetError as error:
        fail(f"error: {error}")
        return
    by_scenario: dict[str, list[bool]] = {}
    try:  # every meta.json is read here: a bad one is named
        for episode in episodes:
            by_scenario.setdefault(episode.scenario, []).append(episode.meta.success)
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
