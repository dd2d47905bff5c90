"""`vrdemo export`: a dataset for tools that do not know vrdemo (vrdemo.export)."""

from __future__ import annotations

from collections.abc import Callable
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from vrdemo.cli.app import EPISODE_NAMES, app, fail


class ExportKind(StrEnum):
    lerobot = "lerobot"
    robomimic = "robomimic"
    neem = "neem"
    triples = "triples"
    events = "events"


@app.command()
def export(
    kind: Annotated[
        ExportKind,
        typer.Argument(
            help="lerobot (a folder), robomimic (.hdf5), triples (.nt or .ttl), events (.parquet)"
        ),
    ],
    data: Annotated[Path, typer.Option("--data", "-d", help="The recorded dataset folder.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Where to write the export.")],
    scenario: Annotated[
        str | None, typer.Option("--scenario", help="Only this scenario's episodes.")
    ] = None,
    episode: Annotated[
        list[str] | None,
        typer.Option("--episode", help=f"Only this episode (repeatable): {EPISODE_NAMES}."),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing OUT.")] = False,
    cameras: Annotated[
        list[str] | None,
        typer.Option(
            "--cameras",
            help="lerobot, robomimic: render camera NAME[:WxH] (scene, hand; repeatable).",
        ),
    ] = None,
    language: Annotated[
        bool,
        typer.Option(
            "--language",
            help="lerobot: add the subtasks as LeRobot 0.6+ language columns "
            "(language_persistent, language_events), which LeRobot 0.4 and 0.5 cannot read.",
        ),
    ] = False,
    verify: Annotated[
        bool,
        typer.Option(
            "--verify", help="First check the episodes' files against their recorded hashes."
        ),
    ] = False,
) -> None:
    """Export a dataset for tools that do not know vrdemo (written atomically)."""
    from vrdemo.dataset import Dataset
    from vrdemo.dataset.check import verify_episodes
    from vrdemo.export import (
        ExportError,
        ExportSummary,
        export_events,
        export_lerobot,
        export_neem,
        export_robomimic,
        export_triples,
    )
    from vrdemo.kb import DatasetError

    exporters: dict[ExportKind, Callable[..., ExportSummary]] = {
        ExportKind.lerobot: export_lerobot,
        ExportKind.robomimic: export_robomimic,
        ExportKind.neem: export_neem,
        ExportKind.triples: export_triples,
        ExportKind.events: export_events,
    }
    options: dict[str, object] = {}
    if cameras:
        options["cameras"] = cameras
    if language:
        options["language"] = True
    if options and kind != ExportKind.lerobot:
        given = " and ".join(f"--{name}" for name in options)
        fail(
            f"error: {given}: only the lerobot export takes {'them' if len(options) > 1 else 'it'}"
        )
        return
    try:
        if verify:
            verify_episodes(Dataset.open(data).select(scenario, episode or ()))
        summary = exporters[kind](
            data, out, scenario=scenario, episodes=episode, force=force, **options
        )
    except (DatasetError, ExportError) as error:
        fail(f"error: {error}")
        return
    except KeyboardInterrupt:
        fail(f"interrupted: nothing was written to {out}", 130)
        return
    except OSError as error:  # the output's disk: full, gone, read-only
        fail(f"error: nothing was written to {out}: {error}")
        return
    what = {
        ExportKind.lerobot: f" ({summary.succeeded} succeeded, {summary.failed} failed), "
        f"{summary.frames} frames",
        ExportKind.robomimic: f" ({summary.succeeded} succeeded, {summary.failed} failed), "
        f"{summary.frames} frames",
        ExportKind.neem: f" ({summary.succeeded} succeeded, {summary.failed} failed), "
        f"{summary.rows} triples",
        ExportKind.triples: f", {summary.rows} triples",
        ExportKind.events: f", {summary.rows} events",
    }[kind]
    size = summary.bytes_written / 1e6
    typer.echo(f"{out}: {summary.episodes} episodes{what}, {size:.1f} MB")
