"""Datasets for the plot and render tests: a synthetic one whose figures are known in advance
(viz_data.py), and data/sample when the repository has it."""

from __future__ import annotations

from pathlib import Path

import pytest
from viz_data import write_dataset

REPO = Path(__file__).resolve().parents[2]
SAMPLE = REPO / "data" / "sample"


@pytest.fixture(scope="session")
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(dataset folder, pizza world file) of the synthetic dataset."""
    root = tmp_path_factory.mktemp("viz") / "data"
    return root, write_dataset(root)


@pytest.fixture(scope="session")
def sample() -> Path:
    if not (SAMPLE / "dataset.json").is_file():
        pytest.skip("data/sample is not in this checkout")
    return SAMPLE
