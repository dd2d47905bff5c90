"""The typer app that every command module registers on, and what the commands share."""

from __future__ import annotations

import typer

app = typer.Typer(no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)

EPISODE_NAMES = "000003 (with --scenario where ids repeat), pancake_000003, its CURIE or IRI"
EPISODE_HELP = f"The episode: {EPISODE_NAMES}."
SCENARIO_HELP = "The scenario of --episode, where episode ids repeat across scenarios."


@app.callback()
def main() -> None:
    """Record manipulation demonstrations in physics and query them with rules."""


def fail(message: str, code: int = 2) -> None:
    """Print a user-facing error on stderr and exit with ``code`` (no traceback)."""
    typer.echo(message, err=True)
    raise typer.Exit(code)


def positive(value: float | None) -> float | None:
    """A typer callback: the option, if given, must be above zero."""
    if value is not None and value <= 0:
        raise typer.BadParameter(f"must be positive, not {value}")
    return value
