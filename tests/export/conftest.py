"""The dataset the export tests read: data/sample when the checkout has it, else a few short
pancake episodes recorded once per test session (real physics, cut short)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from vrdemo.export import export_lerobot
from vrdemo.record import RecordSettings, record_dataset, task_scenario
from vrdemo.record.world_api import DemonstratorLike, WorldLike

SAMPLE = Path(__file__).resolve().parents[2] / "data" / "sample"
SHORT_STEPS = 150  # 1.25 simulated seconds at dt = 1/120 s


@dataclass(frozen=True)
class ShortScenario:
    """A task's scenario whose demonstrations stop after SHORT_STEPS physics steps."""

    name: str

    def build(self, seed: int) -> tuple[WorldLike, DemonstratorLike]:
        world, demo = task_scenario(self.name).build(seed)
        demo.max_steps = SHORT_STEPS  # type: ignore[misc]
        return world, demo

    def outcome(self, world: WorldLike) -> dict[str, Any]:
        return task_scenario(self.name).outcome(world)


def record_short(root: Path, episodes: int) -> Path:
    results = list(
        record_dataset(ShortScenario("pancake"), root, episodes, 11, RecordSettings(), jobs=1)
    )
    errors = [r.error for r in results if r.error]
    assert not errors, errors
    return root


@pytest.fixture(scope="session")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    if (SAMPLE / "dataset.json").is_file():
        return SAMPLE
    return record_short(tmp_path_factory.mktemp("export-source") / "short", 3)


@pytest.fixture(scope="session")
def short_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two short pancake episodes (SHORT_STEPS each), for exports that cost per frame."""
    return record_short(tmp_path_factory.mktemp("export-short") / "short", 2)


CAMERA_SIZE = (64, 64)


@pytest.fixture(scope="session")
def filmed(short_dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The short episodes exported to LeRobot with both cameras, small."""
    pytest.importorskip("imageio_ffmpeg", reason="the video extra is not installed")
    out = tmp_path_factory.mktemp("cameras") / "export"
    size = f"{CAMERA_SIZE[0]}x{CAMERA_SIZE[1]}"
    export_lerobot(short_dataset, out, cameras=[f"scene:{size}", f"hand:{size}"])
    return out
