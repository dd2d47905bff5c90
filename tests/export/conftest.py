"""The dataset the export tests read: data/sample when the checkout has it, else a few short
pancake episodes recorded once per test session (real physics, cut short)."""

from __future__ import annotations

from pathlib import Path

import pytest
from short_task import record_short

from vrdemo.export import export_lerobot

SAMPLE = Path(__file__).resolve().parents[2] / "data" / "sample"
SHORT_STEPS = 150  # 1.25 simulated seconds at dt = 1/120 s


@pytest.fixture(scope="session")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    if (SAMPLE / "dataset.json").is_file():
        return SAMPLE
    return record_short(
        tmp_path_factory.mktemp("export-source") / "short", "pancake", SHORT_STEPS, 3, 11
    )


@pytest.fixture(scope="session")
def short_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two short pancake episodes (SHORT_STEPS each), for exports that cost per frame."""
    return record_short(
        tmp_path_factory.mktemp("export-short") / "short", "pancake", SHORT_STEPS, 2, 11
    )


CAMERA_SIZE = (64, 64)


@pytest.fixture(scope="session")
def filmed(short_dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The short episodes exported to LeRobot with both cameras, small."""
    pytest.importorskip("imageio_ffmpeg", reason="the video extra is not installed")
    out = tmp_path_factory.mktemp("cameras") / "export"
    size = f"{CAMERA_SIZE[0]}x{CAMERA_SIZE[1]}"
    export_lerobot(short_dataset, out, cameras=[f"scene:{size}", f"hand:{size}"])
    return out
