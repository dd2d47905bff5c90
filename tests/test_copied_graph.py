"""An events.ttl copied from another episode: every reader refuses it, naming the file, where
the query dropped the episode from its answers and two exports accepted it."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from every_command import unstamp
from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.export import export_events, export_triples
from vrdemo.kb import DatasetError, KnowledgeBase

SAMPLE = Path(__file__).resolve().parents[1] / "data" / "sample"
EPISODES = ("scenario=pancake/episode=000002", "scenario=pancake/episode=000003")


@pytest.fixture
def copied(tmp_path: Path) -> tuple[Path, Path]:
    """Two pancake episodes of data/sample, the second with the first's event graph, without
    their stamps (with them, the copy's size is named first: tests/test_readers_agree.py)."""
    if not (SAMPLE / "dataset.json").is_file():
        pytest.skip("data/sample is not in this checkout")
    root = tmp_path / "D"
    for episode in EPISODES:
        shutil.copytree(SAMPLE / episode, root / episode)
        unstamp(root / episode)
    shutil.copy(SAMPLE / "dataset.json", root)
    events = root / EPISODES[1] / "events.ttl"
    shutil.copy(root / EPISODES[0] / "events.ttl", events)
    return root, events


def test_the_knowledge_base_refuses_it(copied: tuple[Path, Path]) -> None:
    root, events = copied
    with pytest.raises(DatasetError) as raised:
        KnowledgeBase.open(root)
    assert str(raised.value).startswith(
        f"{events}: no knowrob:RobotExperiment http://vrdemo.org/kb/log#pancake_000003"
    )


def test_a_query_exits_2_naming_it(copied: tuple[Path, Path], tmp_path: Path) -> None:
    root, events = copied
    rules = tmp_path / "q.dl"
    rules.write_text("?- rdf_has(Ep, rdf:type, knowrob:'RobotExperiment').\n")
    result = CliRunner().invoke(app, ["query", str(rules), "--data", str(root)])
    assert result.exit_code == 2
    assert result.stderr.startswith(f"error: {events}: no knowrob:RobotExperiment")


@pytest.mark.parametrize("export, name", [(export_triples, "all.nt"), (export_events, "e.parquet")])
def test_the_exports_refuse_it(copied: tuple[Path, Path], tmp_path: Path, export, name) -> None:  # type: ignore[no-untyped-def]
    root, events = copied
    with pytest.raises(DatasetError, match=f"{events}: no knowrob:RobotExperiment"):
        export(root, tmp_path / name)
    assert not (tmp_path / name).exists()
