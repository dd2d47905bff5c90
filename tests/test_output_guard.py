"""No command writes into, over or above the dataset it reads, whatever --force says
(vrdemo.outputs): exports, plots and renders, through the command line."""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.export import export_events
from vrdemo.kb import DatasetError
from vrdemo.outputs import refuse_overlap

SAMPLE = Path(__file__).resolve().parents[1] / "data" / "sample"
EPISODE = "scenario=pancake/episode=000003"
runner = CliRunner()


@pytest.fixture
def dataset(tmp_path: Path) -> Path:
    """Two pancake episodes of data/sample, copied to be put at risk."""
    if not (SAMPLE / "dataset.json").is_file():
        pytest.skip("data/sample is not in this checkout")
    root = tmp_path / "D"
    root.mkdir()
    shutil.copy(SAMPLE / "dataset.json", root)
    for episode in ("scenario=pancake/episode=000002", EPISODE):
        shutil.copytree(SAMPLE / episode, root / episode)
    return root


def fingerprint(root: Path) -> dict[str, str]:
    """Every file under ``root`` (the triple cache aside) and a hash of its bytes."""
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file() and ".vrdemo-cache" not in p.parts
    }


def refused(*args: str) -> str:
    result = runner.invoke(app, list(args))
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    return result.stderr


@pytest.mark.parametrize(
    "where, why",
    [
        (".", "is the dataset this command reads"),
        (EPISODE, "lies inside the dataset"),
        ("scenario=pancake", "lies inside the dataset"),
        ("..", "holds the dataset"),
    ],
)
def test_a_forced_lerobot_export_never_replaces_its_own_dataset(
    dataset: Path, where: str, why: str
) -> None:
    before = fingerprint(dataset)
    out = dataset / where
    message = refused(
        "export", "lerobot", "--data", str(dataset), "--scenario", "pancake",
        "--out", str(out), "--force",
    )  # fmt: skip
    assert why in message and "--force does not change this" in message
    assert fingerprint(dataset) == before
    assert runner.invoke(app, ["info", str(dataset)]).stdout.startswith(f"{dataset}: 2 episodes")


@pytest.mark.parametrize(
    "kind, name",
    [
        ("triples", "all.ttl"),
        ("events", "events.parquet"),
        ("lerobot", "le"),
        ("robomimic", "demo.hdf5"),
        ("neem", "neems"),
    ],
)
def test_no_export_writes_a_file_into_the_dataset(dataset: Path, kind: str, name: str) -> None:
    before = fingerprint(dataset)
    for out in (dataset / name, dataset / EPISODE / name):
        refused("export", kind, "--data", str(dataset), "--out", str(out), "--scenario", "pancake")
    assert fingerprint(dataset) == before


def test_a_link_or_a_relative_path_to_the_dataset_is_caught(dataset: Path, tmp_path: Path) -> None:
    link = tmp_path / "link"
    link.symlink_to(dataset)
    with pytest.raises(DatasetError, match="lies inside the dataset"):
        refuse_overlap(link / "scenario=pancake", dataset)
    with pytest.raises(DatasetError, match="is the dataset"):
        refuse_overlap(dataset / "scenario=pancake" / "..", link)
    with pytest.raises(DatasetError, match="holds the dataset"):
        refuse_overlap(tmp_path, link)
    refuse_overlap(tmp_path / "D2", dataset)  # a sibling whose name starts alike is apart
    refuse_overlap(tmp_path / "elsewhere" / "out.parquet", dataset)


def test_an_export_beside_the_dataset_still_works(dataset: Path, tmp_path: Path) -> None:
    summary = export_events(dataset, tmp_path / "events.parquet")
    assert summary.episodes == 2


def test_plots_and_renders_do_not_write_into_the_dataset(dataset: Path) -> None:
    before = fingerprint(dataset)
    one = ("--data", str(dataset), "--episode", "000003", "--out")
    refused("plot", "timeline", *one, str(dataset / EPISODE / "timeline.png"))
    refused("render", *one, str(dataset / EPISODE))
    refused("render", *one, str(dataset / "a.gif"))
    assert fingerprint(dataset) == before


@pytest.mark.parametrize("where", [".", EPISODE, "scenario=pancake", ".."])
def test_replay_and_demonstrate_do_not_record_into_the_dataset_they_read(
    dataset: Path, where: str
) -> None:
    before = fingerprint(dataset)
    out = str(dataset / where)
    refused("replay", "--data", str(dataset), "--episode", "pancake_000003", "--out", out)
    targets = str(dataset / EPISODE)
    refused("demonstrate", "pancake", "--device", "replay", "--targets", targets, "--out", out)
    assert fingerprint(dataset) == before
