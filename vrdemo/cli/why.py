"""`vrdemo why`: explain a goal: its proof when it holds, where it stopped when it does not."""

from __future__ import annotations

import json
from enum import StrEnum
from typing import Annotated

import typer

from vrdemo.cli.app import app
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
from vrdemo.logic.engine import DEFAULT_DIGITS
from vrdemo.logic.explain import DEFAULT_DEPTH, MAX_DEPTH


class WhyFormat(StrEnum):
    text = "text"
    json = "json"


@app.command()
def why(
    file: RulesFile,
    goal: Annotated[str, typer.Argument(help='The goal to explain, e.g. "pancake_success(Ep)".')],
    data: DataOption = None,
    output: Annotated[WhyFormat, FORMAT] = WhyFormat.text,
    depth: Annotated[
        int,
        typer.Option(min=0, max=MAX_DEPTH, help="Levels of rules to open below the goal."),
    ] = DEFAULT_DEPTH,
    proofs: Annotated[int, typer.Option(min=1, help="Answers to explain, at most.")] = 10,
    timeout: TimeoutOption = DEFAULT_TIMEOUT,
    steps: StepsOption = DEFAULT_STEPS,
    max_digits: DigitsOption = DEFAULT_DIGITS,
) -> None:
    """Explain GOAL over a dataset: the proof of each answer, or, when it has none, the
    condition that failed and where each clause's attempts stopped."""
    from vrdemo.logic.explain_json import explanation_json

    budget = budget_of(steps, timeout, max_digits)
    with user_errors():
        kb = open_rules(file, dataset_folder(data))
        explanation = kb.explain(goal, depth=depth, proofs=proofs, budget=budget)
        if output is WhyFormat.json:
            text = json.dumps(explanation_json(explanation), indent=1) + "\n"
        else:
            text = str(explanation)
    typer.echo(text, nl=False)
