"""`vrdemo demonstrate` and `vrdemo replay` from the command line, and their bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from live_helpers import WORLDS
from typer.testing import CliRunner

from vrdemo.cli import app


def run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(app, list(args))
    assert result.exception is None or isinstance(result.exception, SystemExit)
    return result.exit_code, result.output


def test_an_unknown_world_lists_the_known_ones(tmp_path: Path) -> None:
    code, output = run("demonstrate", "omelette", "--out", str(tmp_path / "d"))
    assert code == 2
    assert "unknown world 'omelette'" in output and "cup, pancake, pizza" in output
    assert not (tmp_path / "d").exists()


def test_a_broken_world_file_names_the_field(tmp_path: Path) -> None:
    world = tmp_path / "w.yaml"
    text = (WORLDS / "cup.yaml").read_text().replace("on_top_of: saucer", "on_top_of: plate")
    world.write_text(text)
    code, output = run("demonstrate", str(world), "--out", str(tmp_path / "d"))
    assert code == 2
    assert "w.yaml: outcome.cup_on_saucer.on_top_of: no object 'plate'" in output


def test_no_display_suggests_the_browser(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    code, output = run("demonstrate", "pancake", "--out", str(tmp_path / "d"))
    assert code == 2
    assert "use --device browser" in output and "Traceback" not in output


def test_demonstrate_through_replay_then_replay_it(tmp_path: Path) -> None:
    code, output = run(
        "demonstrate",
        "cup",
        "--out",
        str(tmp_path / "takes"),
        "--device",
        "replay",
        "--targets",
        str(WORLDS / "cup.targets.csv"),
    )
    assert code == 0, output
    assert "saved as episode 000000" in output and "success: true" in output
    code, output = run(
        "replay",
        "--data",
        str(tmp_path / "takes"),
        "--episode",
        "vrlog:cup_000000",
        "--out",
        str(tmp_path / "again"),
    )
    assert code == 0, output
    assert "replayed cup_000000" in output
    meta = json.loads((tmp_path / "again/scenario=cup/episode=000000/meta.json").read_text())
    assert meta["demonstrator"]["replay_of"] == "http://vrdemo.org/kb/log#cup_000000"
    code, output = run(
        "replay",
        "--data",
        str(tmp_path / "takes"),
        "--episode",
        "cup_000009",
        "--out",
        str(tmp_path / "third"),
    )
    assert code == 2 and "no episode cup_000009" in output
    code, output = run(
        "replay",
        "--data",
        str(tmp_path / "takes"),
        "--episode",
        "000000",
        "--out",
        str(tmp_path / "takes"),
    )
    assert code == 2 and "is the dataset this command reads" in output
