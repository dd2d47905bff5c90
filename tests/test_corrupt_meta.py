"""A meta.json that does not say what the recorder wrote: every command that reads it names the
file and the field, where a malformed field was an AttributeError traceback (query and plot)
and a foreign IRI an error that named another file. (The events and triples exports read
no meta.json: the layout gives them the episode's IRI.)"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from vrdemo.cli import app

SAMPLE = Path(__file__).resolve().parents[1] / "data" / "sample"
EPISODE = "scenario=pancake/episode=000001"
runner = CliRunner()


@pytest.fixture
def dataset(tmp_path: Path) -> Path:
    if not (SAMPLE / "dataset.json").is_file():
        pytest.skip("data/sample is not in this checkout")
    root = tmp_path / "D"
    for episode in ("scenario=pancake/episode=000000", EPISODE):
        shutil.copytree(SAMPLE / episode, root / episode)
    info = json.loads((SAMPLE / "dataset.json").read_text()) | {"scenarios": ["pancake"]}
    (root / "dataset.json").write_text(json.dumps(info))
    return root


def edit(root: Path, change: Callable[[dict[str, Any]], None]) -> Path:
    path = root / EPISODE / "meta.json"
    meta = json.loads(path.read_text())
    change(meta)
    path.write_text(json.dumps(meta))
    return path


def outputs(root: Path, tmp_path: Path) -> dict[str, tuple[int, str]]:
    rules = tmp_path / "q.dl"
    iri = "'http://vrdemo.org/kb/log#pancake_000001'"
    rules.write_text(f"?- particle_count({iri}, on(batter, pancake_maker), 5.0, N).\n")
    runs = {
        "info": ["info", str(root)],
        "query": ["query", str(rules), "--data", str(root)],
        "plot": ["plot", "shapes", "--data", str(root), "--out", str(tmp_path / "s.png")],
        "export": ["export", "lerobot", "--data", str(root), "--out", str(tmp_path / "le")],
        "check": ["check", str(root)],
    }
    found = {}
    for name, args in runs.items():
        result = runner.invoke(app, args)
        assert not isinstance(result.exception, (AttributeError, TypeError, KeyError)), name
        found[name] = (result.exit_code, result.output)
    return found


@pytest.mark.parametrize(
    "change, field",
    [
        (lambda m: m.update(surfaces=["pancake_maker"]), "surfaces"),
        (lambda m: m["surfaces"].update(pancake_maker=[0.0, 0.0, 0.04]), "surfaces.pancake_maker"),
        (lambda m: m.update(iri="http://example.org/elsewhere#x"), "iri"),
        (lambda m: m.update(outcome=7), "outcome"),
    ],
)
def test_every_command_names_the_file_and_the_field(
    dataset: Path, tmp_path: Path, change: Callable[[dict[str, Any]], None], field: str
) -> None:
    path = edit(dataset, change)
    for command, (code, output) in outputs(dataset, tmp_path).items():
        assert code in (1, 2), (command, output)
        assert f"{path}: {field}" in output, (command, output)
