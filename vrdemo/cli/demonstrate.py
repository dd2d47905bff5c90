"""`vrdemo demonstrate` (a person drives the hand, takes become episodes) and `vrdemo replay`
(re-simulate a recorded episode from its seed and commands): vrdemo.record.takes."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from vrdemo.cli.app import EPISODE_HELP, SCENARIO_HELP, app, fail, positive

if TYPE_CHECKING:
    from vrdemo.devices import Take
    from vrdemo.record.takes import TakeReport
    from vrdemo.sim import WorldSpec


def _report(report: TakeReport) -> None:
    what = f"saved as episode {report.episode}" if report.episode else report.end
    success = "" if report.success is None else f", success: {str(report.success).lower()}"
    typer.echo(
        f"take {report.number} (seed {report.seed}): {what} — {report.sim_seconds:.1f} s "
        f"simulated at {report.realtime_factor:.2f}x real time{success}",
        err=True,
    )


def other_world(folder: Path, spec: WorldSpec) -> str | None:
    """A note when the episode whose commands a take replays was recorded in another world
    than the one demonstrated in (the take is a new episode of that world)."""
    from vrdemo.dataset import read_meta, world_digest
    from vrdemo.dataset.layout import META_FILE

    meta_path = folder / META_FILE
    if not meta_path.is_file():  # a bare actions.parquet
        return None
    meta = read_meta(meta_path, dataset_version=2)  # a meta.json without its version is of 2
    if meta.world_sha256 == world_digest(spec.model_dump(mode="json", by_alias=True)):
        return None
    return (
        f"note: {meta_path} was recorded in another world than {spec.name!r} as given here: "
        "the take drives its commands in the world given; `vrdemo replay` re-simulates an "
        "episode in its recorded world"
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
            note = other_world(targets if targets.is_dir() else targets.parent, spec)
        except DatasetError as error:
            fail(f"error: {error}")
        if note:
            typer.echo(note, err=True)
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
    episode: Annotated[str, typer.Option(help=EPISODE_HELP)],
    out: Annotated[Path, typer.Option("--out", help="Dataset folder to record it into.")],
    scenario: Annotated[str | None, typer.Option(help=SCENARIO_HELP)] = None,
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
