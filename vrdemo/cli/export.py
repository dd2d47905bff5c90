"""`vrdemo export`: a dataset for tools that do not know vrdemo (vrdemo.export)."""

from __future__ import annotations

from collections.abc import Callable
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from vrdemo.cli.app import app, fail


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
    cameras: Annotated[
        list[str] | None,
        typer.Option(
            "--cameras",
            help="lerobot: render a video of camera NAME[:WxH] (scene, hand; repeatable).",
        ),
    ] = None,
) -> None:
    """Export a dataset for tools that do not know vrdemo (written atomically)."""
    from vrdemo.export import (
        ExportError,
        ExportSummary,
        export_events,
        export_lerobot,
        export_triples,
    )
    from vrdemo.kb import DatasetError

    exporters: dict[ExportKind, Callable[..., ExportSummary]] = {
        ExportKind.lerobot: export_lerobot,
        ExportKind.triples: export_triples,
        ExportKind.events: export_events,
    }
    if cameras and kind != ExportKind.lerobot:
        fail(f"error: --cameras: the {kind.value} export has no cameras (lerobot has)")
        return
    options = {"cameras": cameras} if cameras else {}
    try:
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
        ExportKind.triples: f", {summary.rows} triples",
        ExportKind.events: f", {summary.rows} events",
    }[kind]
    size = summary.bytes_written / 1e6
    typer.echo(f"{out}: {summary.episodes} episodes{what}, {size:.1f} MB")
