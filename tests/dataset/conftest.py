"""Fixtures of hand-made datasets (hand_made.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hand_made import write_dataset

from vrdemo.dataset import Layout


@pytest.fixture
def two_scenarios(tmp_path: Path) -> Layout:
    episodes = [("pancake", f"{i:06d}") for i in range(4)] + [
        ("pizza", f"{i:06d}") for i in range(2)
    ]
    return write_dataset(tmp_path / "data", episodes)
