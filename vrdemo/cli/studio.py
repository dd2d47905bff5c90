"""`vrdemo studio`: the dataset in the browser: replays, timelines, queries, explanations."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from vrdemo.cli.app import app, fail
from vrdemo.cli.options import default_dataset


@app.command()
def studio(
    data: Annotated[
        Path | None, typer.Argument(help="Dataset folder \\[default: data/sample].")
    ] = None,
    port: Annotated[int, typer.Option(min=0, max=65535, help="The port to serve on.")] = 8080,
    host: Annotated[str, typer.Option(help="The address to serve on.")] = "127.0.0.1",
    rules: Annotated[
        Path | None,
        typer.Option(help="The folder of rule files the console offers \\[default: rules/]."),
    ] = None,
) -> None:
    """Serve the studio for a dataset: its episodes, their 3D replays and event timelines, a
    query console whose answers explain themselves, and the paper's figures."""
    from vrdemo.kb import DatasetError
    from vrdemo.studio import create_studio_app
    from vrdemo.web.server import PortInUse, WebServer

    dataset = data if data is not None else default_dataset()
    if dataset is None:
        fail("error: no dataset given and no data/sample here; name a dataset folder")
        return
    if not dataset.is_dir():
        fail(f"error: {dataset}: no such dataset folder")
        return
    folder = rules if rules is not None else default_rules()
    if folder is not None and not folder.is_dir():
        fail(f"error: {folder}: no such rules folder")
        return
    try:
        application = create_studio_app(dataset, folder or Path("rules"))
        server = WebServer(application, host=host, port=port).start()
    except DatasetError as error:
        fail(f"error: {error}")
        return
    except PortInUse as error:
        fail(f"error: {error}")
        return
    typer.echo(f"vrdemo studio: {dataset} at {server.url} (Ctrl-C to stop)")
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()


def default_rules() -> Path | None:
    """rules/ under the current folder, else the one shipped beside the package."""
    for candidate in (Path("rules"), Path(__file__).resolve().parents[2] / "rules"):
        if candidate.is_dir():
            return candidate
    return None
