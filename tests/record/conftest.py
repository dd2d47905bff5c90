from __future__ import annotations

from collections.abc import Iterator

import pytest
from fake_scenes import FakeDemo, build_scene

from vrdemo.record.episode import Recording, RecordSettings, run_demonstration


@pytest.fixture
def record_scene() -> Iterator[object]:
    """Run a fake scene through the recorder's physics loop; returns (world, recording)."""
    worlds = []

    def run(
        kind: str, settings: RecordSettings | None = None, **demo_options: object
    ) -> tuple[object, Recording]:
        world = build_scene(kind)
        worlds.append(world)
        demo = FakeDemo(world, kind, **demo_options)  # type: ignore[arg-type]
        return world, run_demonstration(world, demo, settings or RecordSettings())

    yield run
    for world in worlds:
        world.close()
