"""Damaged Parquet files meet the readers: a DatasetError naming the file (and the column),
never a DuckDB traceback, and never answers as if the episode had logged nothing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from test_computed import disc, write_episode
from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.kb import DatasetError, KnowledgeBase

FOLDER = "scenario=pancake/episode=000000"


@pytest.fixture
def episode(tmp_path: Path) -> tuple[Path, str]:
    root = tmp_path / "data"
    root.mkdir()
    return root, write_episode(root, 0, [disc(), disc()], [0, 180])


def rewrite(path: Path, change) -> None:  # type: ignore[no-untyped-def]
    pq.write_table(change(pq.read_table(path)), path)


def pose_goal(iri: str) -> str:
    return f"pose_at('{iri}', spatula, 1, P)"


def count_goal(iri: str) -> str:
    return f"particle_count('{iri}', batter, 1, N)"


@pytest.mark.parametrize(
    "file, change, message",
    [
        ("frames.parquet", lambda t: t.drop(["qw"]), 'column "qw": missing'),
        ("frames.parquet", lambda t: t.drop(["step"]), 'column "step": missing'),
        (
            "frames.parquet",
            lambda t: t.set_column(0, "step", t["step"].cast(pa.string())),
            'column "step": of type string, expected int32',
        ),
        (
            "frames.parquet",
            lambda t: t.set_column(4, "x", pa.array(["a"] * len(t))),
            'column "x": of type string, expected float',
        ),
        ("frames.parquet", lambda t: t.slice(0, 0), "no rows"),
        ("particles.parquet", lambda t: t.drop(["particle"]), 'column "particle": missing'),
        ("particles.parquet", lambda t: t.slice(0, 0), "no rows"),
    ],
)
def test_a_table_not_as_written_names_the_file_and_column(
    episode: tuple[Path, str], file: str, change, message: str
) -> None:  # type: ignore[no-untyped-def]
    root, iri = episode
    path = root / FOLDER / file
    rewrite(path, change)
    goal = pose_goal(iri) if file == "frames.parquet" else count_goal(iri)
    with pytest.raises(DatasetError) as raised:
        KnowledgeBase.open(root).ask(goal)
    assert str(raised.value).startswith(f"{path}: {message}")


def test_a_truncated_table_names_the_file(episode: tuple[Path, str]) -> None:
    root, iri = episode
    path = root / FOLDER / "frames.parquet"
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(DatasetError, match=f"{path}: not a readable Parquet file"):
        KnowledgeBase.open(root).ask(pose_goal(iri))


def test_the_command_prints_the_error_without_a_traceback(
    episode: tuple[Path, str], tmp_path: Path
) -> None:
    root, iri = episode
    path = root / FOLDER / "frames.parquet"
    rewrite(path, lambda t: t.drop(["qx"]))
    rules = tmp_path / "q.dl"
    rules.write_text(f"?- {pose_goal(iri)}.\n")
    result = CliRunner().invoke(app, ["query", str(rules), "--data", str(root)])
    assert result.exit_code == 2
    assert result.stderr == f'error: {path}: column "qx": missing\n'


def test_a_table_written_with_other_but_fitting_types_is_read(episode: tuple[Path, str]) -> None:
    root, iri = episode
    path = root / FOLDER / "frames.parquet"
    before = KnowledgeBase.open(root).ask(pose_goal(iri))
    rewrite(path, lambda t: t.set_column(0, "step", t["step"].cast(pa.int64())))
    rewrite(path, lambda t: t.set_column(4, "x", t["x"].cast(pa.float64())))
    assert np.allclose(KnowledgeBase.open(root).ask(pose_goal(iri))[0]["P"], before[0]["P"])
