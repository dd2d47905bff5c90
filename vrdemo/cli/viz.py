"""`vrdemo plot` and `vrdemo render`: the paper's figures and episode renders (vrdemo.viz)."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from vrdemo.cli.app import EPISODE_HELP, SCENARIO_HELP, app, fail, positive
from vrdemo.logic import RuleError

WORLD_HELP = "Draw in this world file (default: the world the episode was recorded in)."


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
    episode: Annotated[str | None, typer.Option("--episode", "-e", help=EPISODE_HELP)] = None,
    goal: Annotated[
        str | None,
        typer.Option("--goal", "-g", help="Draw what this goal selects (binds Ep; T, Start, End)."),
    ] = None,
    rules: Annotated[
        list[Path] | None, typer.Option("--rules", help="More rule files for --goal.")
    ] = None,
    world: Annotated[Path | None, typer.Option(help=WORLD_HELP)] = None,
    model: Annotated[
        str | None, typer.Option(help="trajectory: this model instead of the scenario's tool.")
    ] = None,
    link: Annotated[str, typer.Option(help="trajectory: the model's link.")] = "base",
    scenario: Annotated[str | None, typer.Option(help=SCENARIO_HELP)] = None,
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
    episode: Annotated[str, typer.Option("--episode", "-e", help=EPISODE_HELP)],
    out: Annotated[Path, typer.Option("--out", "-o", help="FILE.gif, FILE.mp4 or a folder.")],
    fps: Annotated[float, typer.Option(callback=positive, help="Frames per second.")] = 10.0,
    width: Annotated[int, typer.Option(min=16, help="Frame width (pixels).")] = 320,
    height: Annotated[int, typer.Option(min=16, help="Frame height (pixels).")] = 240,
    start: Annotated[float, typer.Option(min=0, help="Start at this simulated second.")] = 0.0,
    end: Annotated[
        float | None, typer.Option(help="Stop at this simulated second (default: the end).")
    ] = None,
    world: Annotated[Path | None, typer.Option(help=WORLD_HELP)] = None,
    scenario: Annotated[str | None, typer.Option(help=SCENARIO_HELP)] = None,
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
