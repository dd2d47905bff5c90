"""`vrdemo demonstrate` (a person drives the hand, takes become episodes) and `vrdemo replay`
(re-simulate a recorded episode from its seed and commands): vrdemo.record.takes."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from vrdemo.cli.app import app, fail, positive

if TYPE_CHECKING:
    from vrdemo.devices import Take
    from vrdemo.record.takes import TakeReport


def _report(report: TakeReport) -> None:
    what = f"saved as episode {report.episode}" if report.episode else report.end
    success = "" if report.success is None else f", success: {str(report.success).lower()}"
    typer.echo(
        f"take {report.number} (seed {report.seed}): {what} — {report.sim_seconds:.1f} s "
        f"simulated at {report.realtime_factor:.2f}x real time{success}",
        err=True,
    )


@app.command()
def demonstrate(
    world: Annotated[str, typer.Argument(help="A world name (pancake) or a world file.")],
    out: Annotated[Path, typer.Option("--out", help="Dataset folder (created if missing).")],
    device: Annotated[
        str,
        typer.Option(help="keyboard, browser, gamepad, spacemouse or replay (see --targets)."),
    ] = "keyboard",
    seed: Annotated[int, typer.Option(min=0, help="Base seed: take i draws world i.")] = 0,
    takes: Annotated[int, typer.Option(min=0, help="Takes to save (0: until Escape).")] = 1,
    max_seconds: Annotated[
        float, typer.Option(min=0, help="Simulated seconds per take (0: no limit).")
    ] = 120.0,
    targets: Annotated[
        Path | None,
        typer.Option(help="replay: an episode folder, its actions.parquet or a CSV script."),
    ] = None,
    host: Annotated[str, typer.Option(help="browser: the address to serve on.")] = "127.0.0.1",
    port: Annotated[int, typer.Option(min=0, max=65535, help="browser: the port.")] = 8080,
    rate: Annotated[
        float | None,
        typer.Option("--rate", callback=positive, help="Frames per simulated second [30]."),
    ] = None,
    particle_rate: Annotated[
        float | None,
        typer.Option(callback=positive, help="Particle poses per simulated second [10]."),
    ] = None,
) -> None:
    """Demonstrate live in a world: each take is recorded as an episode when you save it."""
    from vrdemo.dataset import DatasetError
    from vrdemo.devices import DeviceError, make_device
    from vrdemo.outputs import refuse_overlap
    from vrdemo.record import RecordSettings
    from vrdemo.record.takes import Session, UnknownWorld, resolve_world
    from vrdemo.sim import WorldFileError
    from vrdemo.web.server import PortInUse

    try:
        spec = resolve_world(world)
    except (UnknownWorld, WorldFileError) as error:
        fail(f"error: {error}")
    if out.exists() and not out.is_dir():
        raise typer.BadParameter(f"{out} exists and is not a folder", param_hint="--out")
    if targets is not None and targets.suffix != ".csv":  # a recorded episode's targets
        try:
            refuse_overlap(out, targets if targets.is_dir() else targets.parent)
        except DatasetError as error:
            fail(f"error: {error}")
    settings = RecordSettings().with_rates(rate, particle_rate)
    try:
        chosen = make_device(device, targets=targets, dt=spec.physics.dt, host=host, port=port)
    except (DeviceError, PortInUse) as error:
        fail(f"error: {error}")
    url = getattr(chosen, "url", None)
    if url:
        typer.echo(f"open {url} in a browser to demonstrate (the take waits for it)", err=True)
    session = Session(spec, out, chosen, seed, takes, max_seconds, settings)
    saved: list[str] = []

    def on_take(report: TakeReport) -> None:
        _report(report)
        if report.episode:
            saved.append(report.episode)

    def on_start(take: Take) -> None:
        typer.echo(
            f"take {take.number} (seed {take.seed}): {take.instruction} — Enter saves, "
            "Backspace discards, r restarts, Escape quits",
            err=True,
        )

    from vrdemo.record.takes import demonstrate as run_takes

    try:
        run_takes(session, on_take, on_start)
    except KeyboardInterrupt:
        typer.echo(
            f"interrupted: the take in progress was discarded; {len(saved)} saved in {out}",
            err=True,
        )
        raise typer.Exit(130) from None
    except (DatasetError, DeviceError, OSError) as error:
        fail(f"error: {error}")
    finally:
        chosen.close()
    typer.echo(f"{len(saved)} take(s) saved in {out}: {', '.join(saved) or 'none'}", err=True)


@app.command()
def replay(
    data: Annotated[Path, typer.Option("--data", "-d", help="The dataset of the episode.")],
    episode: Annotated[
        str, typer.Option(help="The episode: 000003, pancake_000003, its CURIE or IRI.")
    ],
    out: Annotated[Path, typer.Option("--out", help="Dataset folder to record it into.")],
    scenario: Annotated[
        str | None, typer.Option(help="The scenario, where episode ids repeat.")
    ] = None,
    frame_rate: Annotated[
        float | None,
        typer.Option(callback=positive, help="Frames per simulated second [the episode's]."),
    ] = None,
    particle_rate: Annotated[
        float | None,
        typer.Option(callback=positive, help="Particle poses per second [the episode's]."),
    ] = None,
) -> None:
    """Re-simulate an episode from its seed and its commands and record it again."""
    from vrdemo.dataset import DatasetError
    from vrdemo.devices import DeviceError
    from vrdemo.outputs import refuse_overlap
    from vrdemo.record.takes import find_episode, replay_episode, source_settings
    from vrdemo.recorded_world import episode_world
    from vrdemo.sim import WorldFileError

    try:
        refuse_overlap(out, data)
        source = find_episode(data, episode, scenario)
        spec = episode_world(source)  # the recorded world, never the checkout's (schema 2 aside)
        settings = source_settings(source, frame_rate, particle_rate)
        meta = replay_episode(source, spec, out, settings)
    except (DatasetError, DeviceError, WorldFileError, OSError) as error:
        fail(f"error: {error}")
    typer.echo(
        f"replayed {source.name} into {out}: {meta.steps} steps, events {meta.events}, "
        f"success: {str(meta.success).lower()}",
        err=True,
    )
