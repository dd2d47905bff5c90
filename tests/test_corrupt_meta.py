"""A meta.json that does not say what the recorder wrote: every command that reads it names the
file and the field, where a malformed field was an AttributeError traceback (query and plot)
and a foreign IRI an error that named another file. (A query of the event graphs alone and
the events and triples exports read no meta.json field: the layout gives them the episode's
IRI, and the event graph must type it.)"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from every_command import EPISODE, every_command, sample_dataset

GRAPHS_ONLY = ("query", "events", "triples")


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
    tmp_path: Path, change: Callable[[dict[str, Any]], None], field: str
) -> None:
    root = sample_dataset(tmp_path / "D")
    path = root / EPISODE / "meta.json"
    meta = json.loads(path.read_text())
    change(meta)
    path.write_text(json.dumps(meta))
    out = tmp_path / "out"
    out.mkdir()
    wrong = [
        (name, code, exception, output[-300:])
        for name, (code, output, exception) in every_command(
            root, tmp_path, out, skip=GRAPHS_ONLY
        ).items()
        if exception is not None or code not in (1, 2) or f"{path}: {field}" not in output
    ]
    assert wrong == []
