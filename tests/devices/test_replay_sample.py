"""`vrdemo replay` of data/sample's episodes, one of each task: on a machine whose platform
facts are those the sample was recorded with, the replay is the episode, byte for byte
(docs/reproducibility.md says why elsewhere it need not be)."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.dataset import Dataset
from vrdemo.record.machine import REQUIRED, machine_facts

SAMPLE = Path(__file__).resolve().parents[2] / "data" / "sample"
DATA_FILES = ("actions.parquet", "events.ttl", "frames.parquet", "particles.parquet")


@pytest.mark.parametrize("name", ["pancake_000000", "pizza_000000"])  # each task's shortest
def test_a_sample_episode_replays_byte_for_byte(name: str, tmp_path: Path) -> None:
    if not (SAMPLE / "dataset.json").is_file():
        pytest.skip("data/sample is not in this checkout")
    episode = Dataset.open(SAMPLE).episode(name)
    recorded = episode.meta.platform.model_dump() if episode.meta.platform else {}
    here = machine_facts()
    differing = [fact for fact in REQUIRED if recorded.get(fact) != here[fact]]
    if differing:
        pytest.skip(f"data/sample was recorded where {', '.join(differing)} differ from here")
    out = tmp_path / "again"
    result = CliRunner().invoke(
        app, ["replay", "--data", str(SAMPLE), "--episode", name, "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    again = out / episode.folder.relative_to(SAMPLE)
    for file in DATA_FILES:
        assert (again / file).read_bytes() == (episode.folder / file).read_bytes(), file
