"""Every export of a world without particles (the cup world): LeRobot has no features of no
values, so the particle features are left out rather than written with size 0."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import pyarrow.parquet as pq
import pytest
from cup_take import cup_take

from vrdemo.export import export_lerobot, export_neem, export_robomimic


@pytest.fixture(scope="module")
def cup_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One take of the cup world, demonstrated from its targets script."""
    out = tmp_path_factory.mktemp("cup") / "takes"
    cup_take(out)
    return out


def test_lerobot_leaves_out_the_particle_features(cup_dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "lerobot"
    summary = export_lerobot(cup_dataset, out)
    assert summary.episodes == 1
    features = json.loads((out / "meta/info.json").read_text())["features"]
    assert "observation.particles" not in features
    assert "observation.particles_mask" not in features
    assert all(f["shape"][0] > 0 for f in features.values())
    table = pq.read_table(out / "data/chunk-000/file-000.parquet")
    assert "observation.particles" not in table.column_names
    assert table.num_rows == summary.frames
    assert "no particles" in (out / "README.md").read_text()


def test_robomimic_and_neem_export_it(cup_dataset: Path, tmp_path: Path) -> None:
    export_robomimic(cup_dataset, tmp_path / "cup.hdf5")
    with h5py.File(tmp_path / "cup.hdf5") as f:
        assert len(f["data"]) == 1
    summary = export_neem(cup_dataset, tmp_path / "neem")
    assert summary.episodes == 1
