"""The `vrdemo` command line: thin wrappers that parse options and call the packages."""

from __future__ import annotations

import csv
import io
import json
import shutil
from dataclasses import replace
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console

from vrdemo.logic import IRI, Compound, RuleError

app = typer.Typer(no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)


@app.callback()
def main() -> None:
    """Record manipulation demonstrations in physics and query them with rules."""


class OutputFormat(StrEnum):
    table = "table"
    json = "json"
    csv = "csv"


def fail(message: str, code: int = 2) -> None:
    typer.echo(message, err=True)
    raise typer.Exit(code)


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
        float | None, typer.Option(help="Stop a query after this many seconds.")
    ] = None,
    steps: Annotated[int | None, typer.Option(help="Stop a query after this many steps.")] = None,
) -> None:
    """Run a rule file's ?- queries (or --goal) over a dataset and print the answers."""
    from vrdemo.kb import DatasetError, KnowledgeBase

    try:
        dataset = data if data is not None else default_dataset()
        kb = KnowledgeBase.open(dataset) if dataset is not None else KnowledgeBase()
        kb.consult(file)
        for warning in kb.program.warnings:
            typer.echo(warning.render(), err=True)
        if goal is not None:
            results = [(goal, kb.ask(goal, steps=steps, seconds=timeout))]
        else:
            program = kb.program
            results = [
                (q.text, program.run_goal(q.goal, q.location, steps=steps, seconds=timeout))
                for q in program.queries
            ]
    except RuleError as error:
        fail(error.render())
        return
    except DatasetError as error:
        fail(f"error: {error}")
        return
    typer.echo(render(results, output), nl=False)


def default_dataset() -> Path | None:
    """data/sample under the current folder, else the one shipped beside the package."""
    for candidate in (Path("data/sample"), Path(__file__).resolve().parent.parent / "data/sample"):
        if (candidate / "dataset.json").is_file():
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
    by_scenario: dict[str, list[bool | None]] = {}
    for episode in episodes:
        outcome = episode.meta.get("outcome", {})
        success = outcome.get("success") if isinstance(outcome, dict) else None
        by_scenario.setdefault(episode.scenario, []).append(success)
    size = sum(
        f.stat().st_size for f in data.rglob("*") if f.is_file() and ".vrdemo-cache" not in f.parts
    )
    typer.echo(f"{data}: {sum(map(len, by_scenario.values()))} episodes, {size / 1e6:.1f} MB")
    for scenario, outcomes in sorted(by_scenario.items()):
        good = sum(1 for o in outcomes if o is True)
        bad = sum(1 for o in outcomes if o is False)
        typer.echo(f"  {scenario}: {len(outcomes)} episodes, {good} succeeded, {bad} failed")


def render(results: list[tuple[str, list[dict[str, Any]]]], output: OutputFormat) -> str:
    if output is OutputFormat.json:
        if len(results) == 1:
            return json.dumps([plain_row(r) for r in results[0][1]], indent=2) + "\n"
        return (
            json.dumps(
                [{"query": q, "answers": [plain_row(r) for r in rows]} for q, rows in results],
                indent=2,
            )
            + "\n"
        )
    if output is OutputFormat.csv:
        buffer = io.StringIO()
        for _, rows in results:
            columns = list(rows[0]) if rows else []
            writer = csv.writer(buffer, lineterminator="\n")
            writer.writerow(columns)
            for row in rows:
                writer.writerow([csv_cell(row[c]) for c in columns])
        return buffer.getvalue()
    return "".join(text_table(q, rows) for q, rows in results)


def plain(value: Any) -> Any:
    """A JSON value: IRIs as their full text, lists element by element."""
    if isinstance(value, IRI):
        return value.full
    if isinstance(value, Compound):
        return str(value)
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value


def plain_row(row: dict[str, Any]) -> dict[str, Any]:
    return {name: plain(value) for name, value in row.items()}


def csv_cell(value: Any) -> str:
    value = plain(value)
    return json.dumps(value) if isinstance(value, list | bool) or value is None else str(value)


def shown(value: Any) -> str:
    """A cell of a text table: IRIs as CURIEs, floats rounded for reading."""
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list):
        return "[" + ", ".join(shown(v) for v in value) + "]"
    if value is None:
        return "_"
    return str(value)


def text_table(title: str, rows: list[dict[str, Any]]) -> str:
    from rich.table import Table

    heading = f"?- {title}  ({len(rows)} answer{'s' if len(rows) != 1 else ''})"
    columns = list(rows[0]) if rows else []
    buffer = io.StringIO()
    console = Console(
        file=buffer,
        width=max(100, min(200, shutil.get_terminal_size((120, 24)).columns)),
        no_color=True,
    )
    if not columns:
        console.print(heading + ("\ntrue" if rows else "\nfalse"), highlight=False)
        return buffer.getvalue() + "\n"
    console.print(heading, highlight=False)
    table = Table(show_edge=False, highlight=False)
    for column in columns:
        table.add_column(column, overflow="fold")
    for row in rows:
        table.add_row(*[shown(row[c]) for c in columns])
    console.print(table)
    return buffer.getvalue() + "\n"


def _positive(value: float | None) -> float | None:
    if value is not None and value <= 0:
        raise typer.BadParameter(f"must be positive, not {value}")
    return value


# -- plots and renders (vrdemo.viz) ---------------------------------------------------------
class PlotKind(StrEnum):
    timeline = "timeline"
    trajectory = "trajectory"
    shapes = "shapes"
    pour = "pour"
    sauce = "sauce"


@app.command()
def plot(
    kind: Annotated[PlotKind, typer.Argument(help="The figure to draw.")],
    data: Annotated[Path, typer.Option("--data", "-d", help="Dataset folder.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="FILE.png (an SVG is written beside)")],
    episode: Annotated[
        str | None, typer.Option("--episode", "-e", help="Episode folder id, e.g. 000003.")
    ] = None,
    goal: Annotated[
        str | None,
        typer.Option("--goal", "-g", help="Draw what this goal selects (binds Ep; T, Start, End)."),
    ] = None,
    rules: Annotated[
        list[Path] | None, typer.Option("--rules", help="More rule files for --goal.")
    ] = None,
    world: Annotated[
        Path | None, typer.Option(help="World file (default: worlds/<scenario>.yaml).")
    ] = None,
    model: Annotated[
        str | None, typer.Option(help="trajectory: this model instead of the scenario's tool.")
    ] = None,
    link: Annotated[str, typer.Option(help="trajectory: the model's link.")] = "base",
    scenario: Annotated[
        str | None, typer.Option(help="The scenario of --episode, when ids repeat across them.")
    ] = None,
) -> None:
    """Draw a figure of a dataset: timeline, trajectory, shapes, pour or sauce."""
    from vrdemo.kb import DatasetError
    from vrdemo.sim.spec import WorldFileError
    from vrdemo.viz import PlotRequest, VizError, make_plot

    request = PlotRequest(
        kind.value, data, out, episode, goal, list(rules or []), world, model, link, scenario
    )
    try:
        figure, files = make_plot(request)
    except RuleError as error:
        fail(error.render())
        return
    except (DatasetError, VizError, WorldFileError) as error:
        fail(f"error: {error}")
        return
    for note in figure.notes:
        typer.echo(note)
    typer.echo("wrote " + ", ".join(map(str, files)))


@app.command(name="render")
def render_command(
    data: Annotated[Path, typer.Option("--data", "-d", help="Dataset folder.")],
    episode: Annotated[str, typer.Option("--episode", "-e", help="Episode folder id.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="FILE.gif, FILE.mp4 or a folder.")],
    fps: Annotated[float, typer.Option(callback=_positive, help="Frames per second.")] = 10.0,
    width: Annotated[int, typer.Option(min=16, help="Frame width (pixels).")] = 320,
    height: Annotated[int, typer.Option(min=16, help="Frame height (pixels).")] = 240,
    start: Annotated[float, typer.Option(min=0, help="Start at this simulated second.")] = 0.0,
    end: Annotated[
        float | None, typer.Option(help="Stop at this simulated second (default: the end).")
    ] = None,
    world: Annotated[
        Path | None, typer.Option(help="World file (default: worlds/<scenario>.yaml).")
    ] = None,
    scenario: Annotated[
        str | None, typer.Option(help="The scenario of --episode, when ids repeat across them.")
    ] = None,
) -> None:
    """Render an episode from its logged poses (PyBullet TinyRenderer, no display)."""
    from vrdemo.kb import DatasetError
    from vrdemo.sim.spec import WorldFileError
    from vrdemo.viz import VizError
    from vrdemo.viz.render import Camera, render_episode

    try:
        files = render_episode(
            data, episode, out, fps, Camera(width, height), world, start, end, scenario
        )
    except (DatasetError, VizError, WorldFileError) as error:
        fail(f"error: {error}")
        return
    typer.echo(
        f"wrote {len(files)} frame{'s' if len(files) != 1 else ''}"
        if out.suffix == ""
        else f"wrote {files[0]}"
    )


@app.command()
def record(
    task: Annotated[str, typer.Argument(help="the task to demonstrate: pancake or pizza")],
    count: Annotated[int, typer.Option("-n", "--count", min=1, help="episodes 0..N-1")],
    out: Annotated[Path, typer.Option("--out", help="dataset folder (created if missing)")],
    seed: Annotated[int, typer.Option("--seed", min=0, help="base seed of the episodes")] = 0,
    jobs: Annotated[int, typer.Option("--jobs", min=1, help="parallel processes")] = 1,
    rate: Annotated[
        float | None,
        typer.Option("--rate", callback=_positive, help="frames per simulated second [30]"),
    ] = None,
    particle_rate: Annotated[
        float | None,
        typer.Option(
            "--particle-rate", callback=_positive, help="particle poses per simulated second [10]"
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
    from vrdemo.record.report import follow, print_summary

    console = Console(stderr=True)
    try:
        scenario = task_scenario(task)
    except UnknownScenario as error:
        raise typer.BadParameter(str(error), param_hint="TASK") from None
    if out.exists() and not out.is_dir():
        raise typer.BadParameter(f"{out} exists and is not a folder", param_hint="--out")
    settings = RecordSettings()
    if rate is not None:
        settings = replace(settings, log_rate_hz=rate)
    if particle_rate is not None:
        settings = replace(settings, particle_rate_hz=particle_rate)
    results = record_dataset(scenario, out, count, seed, settings, jobs)
    try:
        summary = follow(results, count, console)
    except (DatasetError, OSError) as error:  # a dataset folder we cannot continue or write
        console.print(f"[red]error:[/red] {error}")
        raise typer.Exit(2) from None
    except KeyboardInterrupt:
        console.print("interrupted: complete episodes are kept; run the same command to go on")
        raise typer.Exit(130) from None
    print_summary(summary, task, console)
    if summary.errors:
        raise typer.Exit(1)


# -- export (vrdemo.export) ---------------------------------------------------------------


class ExportKind(StrEnum):
    lerobot = "lerobot"
    triples = "triples"
    events = "events"


@app.command()
def export(
    kind: Annotated[
        ExportKind,
        typer.Argument(help="lerobot (a folder), triples (.nt or .ttl), events (.parquet)"),
    ],
    data: Annotated[Path, typer.Option("--data", "-d", help="The recorded dataset folder.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Where to write the export.")],
    scenario: Annotated[
        str | None, typer.Option("--scenario", help="Only this scenario's episodes.")
    ] = None,
    episode: Annotated[
        list[str] | None, typer.Option("--episode", help="Only these episode ids (repeatable).")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing OUT.")] = False,
) -> None:
    """Export a dataset for tools that do not know vrdemo (written atomically)."""
    from vrdemo.export import ExportError, export_events, export_lerobot, export_triples
    from vrdemo.kb import DatasetError

    exporters = {
        ExportKind.lerobot: export_lerobot,
        ExportKind.triples: export_triples,
        ExportKind.events: export_events,
    }
    try:
        summary = exporters[kind](data, out, scenario=scenario, episodes=episode, force=force)
    except (DatasetError, ExportError) as error:
        fail(f"error: {error}")
        return
    except KeyboardInterrupt:
        fail(f"interrupted: nothing was written to {out}", 130)
        return
    what = {
        ExportKind.lerobot: f" ({summary.succeeded} succeeded, {summary.failed} failed), "
        f"{summary.frames} frames",
        ExportKind.triples: f", {summary.rows} triples",
        ExportKind.events: f", {summary.rows} events",
    }[kind]
    size = summary.bytes_written / 1e6
    typer.echo(f"{out}: {summary.episodes} episodes{what}, {size:.1f} MB")
