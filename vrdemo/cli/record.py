"""`vrdemo record`: scripted demonstrations into a dataset (vrdemo.record)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, NoReturn

import typer
from rich.console import Console
from rich.markup import escape
from typer.core import TyperCommand

from vrdemo.cli.app import app, positive

RAY_HERE = ""
"""``--ray`` without an address: a Ray started here, or the cluster RAY_ADDRESS names."""


def bare_ray(args: list[str]) -> list[str]:
    """``args`` with a ``--ray`` that has no address (the last argument, or one before another
    option) written ``--ray=``, so that the option's value may be left out, as Click reads an
    option declared ``is_flag=False, flag_value=...``: ``--ray`` then takes the next argument
    as its address unless that begins with ``-`` (``--ray=ADDRESS`` is always an address)."""
    out = list(args)
    for i, arg in enumerate(out):
        if arg == "--":
            break
        if arg == "--ray" and (i + 1 == len(out) or out[i + 1].startswith("-")):
            out[i] = f"--ray={RAY_HERE}"
    return out


class RecordCommand(TyperCommand):
    """`vrdemo record`, whose ``--ray`` takes an optional address: this typer passes no
    ``flag_value`` on to its parser, so a bare ``--ray`` is given its empty value first."""

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        # ctx is Click's Context, which newer typers vendor in a private module: not named here
        try:
            return super().parse_args(ctx, bare_ray(args))
        except typer.BadParameter as error:  # Click's MissingParameter is one
            taken = [args[i + 1] for i, arg in enumerate(args[:-1]) if arg == "--ray"]
            missing_task = error.param is not None and error.param.name == "task"
            if not missing_task or not taken:
                raise
            fail: Callable[[str], NoReturn] = ctx.fail  # raises Click's UsageError
            fail(
                f"--ray took {taken[0]!r} as its address, and TASK is missing: put --ray "
                "after TASK, or write --ray=ADDRESS"
            )


@app.command(cls=RecordCommand)
def record(
    task: Annotated[str, typer.Argument(help="the task to demonstrate: pancake or pizza")],
    count: Annotated[int, typer.Option("-n", "--count", min=1, help="episodes 0..N-1")],
    out: Annotated[Path, typer.Option("--out", help="dataset folder (created if missing)")],
    seed: Annotated[int, typer.Option("--seed", min=0, help="base seed of the episodes")] = 0,
    jobs: Annotated[
        int | None,
        typer.Option(
            "--jobs", min=1, help="parallel processes [1]; with --ray, episodes in flight"
        ),
    ] = None,
    ray: Annotated[
        str | None,
        typer.Option(
            "--ray",
            metavar="[ADDRESS]",
            help="episodes as Ray tasks (pip install -e '.\\[ray]'): on the cluster at "
            "ADDRESS (HOST:PORT, ray://HOST[:PORT]), else RAY_ADDRESS's, else a Ray started "
            "here; put a bare --ray after TASK, or write --ray=ADDRESS",
        ),
    ] = None,
    rate: Annotated[
        float | None,
        typer.Option("--rate", callback=positive, help="frames per simulated second [30]"),
    ] = None,
    particle_rate: Annotated[
        float | None,
        typer.Option(
            "--particle-rate", callback=positive, help="particle poses per simulated second [10]"
        ),
    ] = None,
) -> None:
    """Record demonstrations into a dataset; complete episodes are kept, the rest recorded."""
    from vrdemo.record import (
        DatasetError,
        RecordSettings,
        UnknownScenario,
        record_dataset,
        task_scenario,
    )
    from vrdemo.record.dataset import platform_notes
    from vrdemo.record.executors import Executor, LocalProcesses, RayCluster, RayUnavailable
    from vrdemo.record.report import follow, print_summary

    console = Console(stderr=True)
    try:
        scenario = task_scenario(task)
    except UnknownScenario as error:
        raise typer.BadParameter(str(error), param_hint="TASK") from None
    if out.exists() and not out.is_dir():
        raise typer.BadParameter(f"{out} exists and is not a folder", param_hint="--out")
    settings = RecordSettings().with_rates(rate, particle_rate)
    executor: Executor = LocalProcesses(jobs or 1)
    if ray is not None:
        executor = RayCluster(ray or None, jobs)
        try:
            executor.connect()  # before the dataset is touched
        except RayUnavailable as error:
            console.print(f"[red]error:[/red] {escape(str(error))}")
            raise typer.Exit(2) from None
    results = record_dataset(scenario, out, count, seed, settings, executor=executor)
    try:
        summary = follow(results, count, console)
    except (DatasetError, OSError) as error:  # a dataset folder we cannot continue or write
        console.print(f"[red]error:[/red] {escape(str(error))}")
        raise typer.Exit(2) from None
    except KeyboardInterrupt:
        console.print("interrupted: complete episodes are kept; run the same command to go on")
        raise typer.Exit(130) from None
    try:  # episodes of other nodes' platforms (a cluster of mixed machines)
        notes = platform_notes(out, summary.recorded_results)
    except (DatasetError, OSError) as error:
        notes = [f"the platforms of the episodes were not compared: {error}"]
    print_summary(summary, task, console, notes)
    if summary.errors:
        raise typer.Exit(1)
