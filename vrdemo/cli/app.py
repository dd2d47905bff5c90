"""The typer app that every command module registers on, and what the commands share."""

from __future__ import annotations

import inspect

import typer

app = typer.Typer(no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)

EPISODE_NAMES = "000003 (with --scenario where ids repeat), pancake_000003, its CURIE or IRI"
EPISODE_HELP = f"The episode: {EPISODE_NAMES}."
SCENARIO_HELP = "The scenario of --episode, where episode ids repeat across scenarios."


@app.callback()
def main() -> None:
    """Record manipulation demonstrations in physics and query them with rules."""


def one_line_summaries() -> None:
    """Each command's line in ``vrdemo --help`` is its docstring's first paragraph, on one line
    (typer's Rich help keeps the docstring's line breaks there, so a summary wrapped in the
    source broke off mid-sentence in the list). Called once all commands are registered."""
    for info in app.registered_commands:
        if info.short_help is None and info.callback is not None and info.callback.__doc__:
            first = inspect.cleandoc(info.callback.__doc__).split("\n\n")[0]
            info.short_help = " ".join(first.split())


def fail(message: str, code: int = 2) -> None:
    """Print a user-facing error on stderr and exit with ``code`` (no traceback)."""
    typer.echo(message, err=True)
    raise typer.Exit(code)


def positive(value: float | None) -> float | None:
    """A typer callback: the option, if given, must be above zero."""
    if value is not None and value <= 0:
        raise typer.BadParameter(f"must be positive, not {value}")
    return value
