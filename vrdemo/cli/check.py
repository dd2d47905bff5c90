"""`vrdemo check`: verify every episode of a dataset against what its recorder wrote."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from vrdemo.cli.app import app


@app.command()
def check(
    data: Annotated[Path, typer.Argument(help="A dataset folder.")],
    hashes: Annotated[
        bool,
        typer.Option("--hashes/--no-hashes", help="Compare every file's SHA-256 (reads it all)."),
    ] = True,
) -> None:
    """Verify a dataset: files, stamps and hashes, tables, event graphs, step grids. Each bad
    file is printed as FILE: WHAT; the exit code is 1 when there is one."""
    from vrdemo.dataset.check import check_dataset
    from vrdemo.recorded_world import snapshot_spec

    report = check_dataset(data, hashes=hashes, world=snapshot_spec)
    for problem in report.problems:
        typer.echo(str(problem))
    size = report.bytes_hashed / 1e6
    hashed = f", {size:.1f} MB hashed" if hashes else ", hashes not compared"
    verdict = f"{len(report.problems)} bad" if report.problems else "all good"
    typer.echo(
        f"{data}: {report.episodes} episodes checked, {verdict}{hashed} ({report.seconds:.1f} s)",
        err=True,
    )
    if report.unstamped:
        typer.echo(
            f"  {report.unstamped} episodes have no file stamps (recorded before vrdemo wrote "
            "them): their sizes and hashes were not compared",
            err=True,
        )
    if report.problems:
        raise typer.Exit(1)
