"""`vrdemo record`: scripted demonstrations into a dataset (vrdemo.record)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape

from vrdemo.cli.app import app, positive


@app.command()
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
        bool,
        typer.Option(
            "--ray",
            help="episodes as Ray tasks: a Ray started here, or RAY_ADDRESS's cluster "
            "(pip install -e '.\\[ray]')",
        ),
    ] = False,
    ray_address: Annotated[
        str | None,
        typer.Option(
            "--ray-address", help="the Ray cluster to run the episodes on (implies --ray)"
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
    if ray or ray_address is not None:
        executor = RayCluster(ray_address, jobs)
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
    print_summary(summary, task, console)
    if summary.errors:
        raise typer.Exit(1)
