"""Random damage to a stamped episode: `vrdemo check` never fails with anything but its report,
and the report names the damaged file (its stamp catches what its content would not)."""

from __future__ import annotations

import json
import random
import shutil
from pathlib import Path

import pytest

from vrdemo.dataset.check import check_dataset
from vrdemo.dataset.episodes import Dataset
from vrdemo.dataset.models import dump
from vrdemo.dataset.stamps import sealed, stamp_files

SAMPLE = Path(__file__).resolve().parents[2] / "data" / "sample"
EPISODE = "scenario=pancake/episode=000004"
DAMAGE = ("flip", "truncate", "append", "empty", "delete")


@pytest.fixture(scope="module")
def stamped(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One episode of data/sample, its meta.json given the stamps the recorder writes now."""
    if not (SAMPLE / "dataset.json").is_file():
        pytest.skip("data/sample is not in this checkout")
    root = tmp_path_factory.mktemp("damage") / "stamped"
    shutil.copytree(SAMPLE / EPISODE, root / EPISODE)
    info = json.loads((SAMPLE / "dataset.json").read_text()) | {"scenarios": ["pancake"]}
    (root / "dataset.json").write_text(json.dumps(info))
    for episode in Dataset.open(root).episodes.values():
        meta = sealed(episode.meta.model_copy(update={"files": stamp_files(episode.folder)}))
        episode.meta_path.write_text(dump(meta), encoding="utf-8")
    assert check_dataset(root).problems == []
    return root


def damage(path: Path, how: str, rng: random.Random) -> None:
    data = bytearray(path.read_bytes())
    if how == "flip":
        for _ in range(rng.randint(1, 16)):
            data[rng.randrange(len(data))] ^= rng.randrange(1, 256)
    elif how == "truncate":
        data = data[: rng.randrange(len(data))]
    elif how == "append":
        data += bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))
    elif how == "empty":
        data = bytearray()
    if how == "delete":
        path.unlink()
    else:
        path.write_bytes(bytes(data))


@pytest.mark.parametrize("seed", range(30))
def test_random_damage_is_named(stamped: Path, tmp_path: Path, seed: int) -> None:
    rng = random.Random(seed)
    root = Path(shutil.copytree(stamped, tmp_path / "copy"))
    files = sorted((root / EPISODE).iterdir())
    path, how = rng.choice(files), DAMAGE[seed % len(DAMAGE)]
    damage(path, how, rng)
    report = check_dataset(root)  # raises nothing: every fault is in the report
    assert str(path) in [str(problem.path) for problem in report.problems], (how, report.problems)
