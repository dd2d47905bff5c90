"""`vrdemo why`: explain a goal: its proof when it holds, where it stopped when it does not."""

from __future__ import annotations

import json
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from vrdemo.cli.app import app, fail, positive
from vrdemo.cli.query import default_dataset
from vrdemo.logic import RuleError
from vrdemo.logic.explain import DEFAULT_DEPTH, MAX_DEPTH


class WhyFormat(StrEnum):
    text = "text"
    json = "json"


@app.command()
def why(
    file: Annotated[Path, typer.Argument(help="A rule file (.dl).")],
    goal: Annotated[str, typer.Argument(help='The goal to explain, e.g. "pancake_success(Ep)".')],
    data: Annotated[
        Path | None,
        typer.Option("--data", "-d", help="Dataset folder [default: data/sample]."),
    ] = None,
    output: Annotated[WhyFormat, typer.Option("--format", "-f", help="Output format.")] = (
        WhyFormat.text
    ),
    depth: Annotated[
        int,
        typer.Option(min=0, max=MAX_DEPTH, help="Levels of rules to open below the goal."),
    ] = DEFAULT_DEPTH,
    proofs: Annotated[int, typer.Option(min=1, help="Answers to explain, at most.")] = 10,
    timeout: Annotated[
        float | None,
        typer.Option(callback=positive, help="Stop after this many seconds."),
    ] = None,
    steps: Annotated[int | None, typer.Option(min=1, help="Stop after this many steps.")] = None,
) -> None:
    """Explain GOAL over a dataset: the proof of each answer, or, when it has none, the
    condition that failed and where each clause's attempts stopped."""
    from vrdemo.kb import DatasetError, KnowledgeBase
    from vrdemo.logic.explain_json import explanation_json

    try:
        dataset = data if data is not None else default_dataset()
        kb = KnowledgeBase.open(dataset) if dataset is not None else KnowledgeBase()
        kb.consult(file)
        for warning in kb.program.warnings:
            typer.echo(warning.render(), err=True)
        explanation = kb.explain(goal, depth=depth, proofs=proofs, steps=steps, seconds=timeout)
    except RuleError as error:
        fail(error.render())
        return
    except DatasetError as error:
        fail(f"error: {error}")
        return
    if output is WhyFormat.json:
        typer.echo(json.dumps(explanation_json(explanation), indent=1))
    else:
        typer.echo(str(explanation), nl=False)
