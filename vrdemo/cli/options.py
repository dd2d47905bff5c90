"""What the commands that ask a dataset with rules share (`vrdemo query`, `vrdemo why`):
the rule file and dataset they read, the budgets a goal runs within, the output format's
option, and how they open the rules and report a user's mistake.

    def command(file: RulesFile, data: DataOption = None, timeout: TimeoutOption = ..., ...):
        with user_errors():
            kb = open_rules(file, dataset_folder(data))
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from vrdemo.cli.app import fail
from vrdemo.logic import RuleError
from vrdemo.logic.engine import Budget

if TYPE_CHECKING:
    from vrdemo.kb import KnowledgeBase

DEFAULT_STEPS = 20_000_000
"""The CLI's default step budget: about half a minute of inferences, and a bound on the
memory a runaway query can take (a frame or two per step)."""
DEFAULT_TIMEOUT = 600.0
OPTIONS = {"steps": "--steps", "seconds": "--timeout", "digits": "--max-digits"}


def option_hint(limit: str) -> str:
    """How a user raises a budget: the option that sets it (the error that reports it)."""
    return f"raise it with {OPTIONS[limit]}"


def finite_positive(value: float) -> float:
    """A typer callback: a number of seconds, finite and above zero (not nan)."""
    if not (math.isfinite(value) and value > 0):
        raise typer.BadParameter(f"must be a number of seconds above 0, not {value}")
    return value


RulesFile = Annotated[Path, typer.Argument(help="A rule file (.dl).")]
DataOption = Annotated[
    Path | None, typer.Option("--data", "-d", help="Dataset folder \\[default: data/sample].")
]
TimeoutOption = Annotated[
    float, typer.Option(help="Stop a query after this many seconds.", callback=finite_positive)
]
StepsOption = Annotated[int, typer.Option(help="Stop a query after this many steps.", min=1)]
DigitsOption = Annotated[
    int, typer.Option(help="The largest integer a query may make, in digits.", min=1)
]
FORMAT = typer.Option("--format", "-f", help="Output format.")
"""The output format's option; each command has its own formats:
``Annotated[OutputFormat, FORMAT]``."""


def budget_of(steps: int, timeout: float, max_digits: int) -> Budget:
    """The budget of the options, its errors naming the options that raise it."""
    return Budget(steps, timeout, max_digits, hint=option_hint)


def default_dataset() -> Path | None:
    """data/sample under the current folder, else the one shipped beside the package."""
    from vrdemo.dataset import Layout

    for candidate in (Path("data/sample"), Path(__file__).resolve().parents[2] / "data/sample"):
        if Layout(candidate).info_path.is_file():
            return candidate
    return None


def dataset_folder(data: Path | None) -> Path | None:
    """The dataset of ``--data``, data/sample without it (None: no dataset)."""
    return data if data is not None else default_dataset()


def open_rules(file: Path, dataset: Path | None) -> KnowledgeBase:
    """The dataset's knowledge base (an empty one without a dataset) with the rule file
    consulted; the rules' warnings on stderr."""
    from vrdemo.kb import KnowledgeBase

    kb = KnowledgeBase.open(dataset) if dataset is not None else KnowledgeBase()
    kb.consult(file)
    for warning in kb.program.warnings:
        typer.echo(warning.render(), err=True)
    return kb


@contextmanager
def user_errors() -> Iterator[None]:
    """A mistake in the rules, the goal or the dataset (or a goal that ran out of memory)
    ends the command with its message on stderr and exit code 2, never a traceback."""
    from vrdemo.kb import DatasetError

    try:
        yield
    except RuleError as error:
        fail(error.render())
    except DatasetError as error:
        fail(f"error: {error}")
    except MemoryError:
        fail("resource error: the query ran out of memory (try a smaller --steps budget)")
