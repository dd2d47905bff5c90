"""The `vrdemo` command line: thin wrappers that parse options and call the packages."""

from __future__ import annotations

import typer

app = typer.Typer(no_args_is_help=True, add_completion=False, help=__doc__)


@app.callback()
def main() -> None:
    """Record manipulation demonstrations and query them with rules."""
