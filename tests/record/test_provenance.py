"""Each episode keeps what it was recorded with: its schema version, the vrdemo version, the
demonstrator, and the resolved world and its hash (docs/dataset.md "meta.json")."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fake_scenes import DT, FakeDemo, FakeScenario, FakeWorld

from vrdemo import __version__
from vrdemo.dataset import Dataset, Demonstrator, world_digest
from vrdemo.record import RecordSettings, record_dataset
from vrdemo.record.episode import EpisodeInfo, episode_meta
from vrdemo.recorded_world import episode_world
from vrdemo.sim import World, load_world_spec
from vrdemo.sim.spec import WorldSpec

WORLDS = Path(__file__).resolve().parents[2] / "worlds"
_WORLD = load_world_spec(WORLDS / "pancake.yaml")
# the fake scene steps at its own dt, which a world it was built from would say
PANCAKE = _WORLD.model_copy(update={"physics": _WORLD.physics.model_copy(update={"dt": DT})})


@dataclass(frozen=True)
class WorldScenario(FakeScenario):
    """A fake scene that says it was built from worlds/pancake.yaml."""

    def build(self, seed: int) -> tuple[FakeWorld, FakeDemo]:
        world, demo = super().build(seed)
        snapshot = PANCAKE.model_dump(mode="json", by_alias=True)
        world.snapshot = lambda: snapshot  # type: ignore[method-assign]
        return world, demo


def meta_of(dataset: Path, episode: str) -> dict[str, Any]:
    return json.loads((dataset / "scenario=pour" / f"episode={episode}" / "meta.json").read_text())


def test_an_episode_keeps_its_world_its_version_and_its_demonstrator(tmp_path: Path) -> None:
    settings = RecordSettings(log_rate_hz=60)
    list(record_dataset(WorldScenario(max_steps=120), tmp_path, 1, 9, settings))
    meta = meta_of(tmp_path, "000000")
    assert meta["schema_version"] == 3 and meta["vrdemo_version"] == __version__
    assert meta["demonstrator"] == {"kind": "scripted", "task": "pour"}
    assert WorldSpec.model_validate(meta["world"]) == PANCAKE
    assert meta["world_sha256"] == world_digest(meta["world"])
    episode = Dataset.open(tmp_path).episode("pour_000000")
    assert episode_world(episode) == PANCAKE  # what figures and renders draw


def test_a_scene_not_built_from_a_world_file_keeps_no_world(tmp_path: Path) -> None:
    list(record_dataset(FakeScenario(max_steps=120), tmp_path, 1, 9, RecordSettings()))
    meta = meta_of(tmp_path, "000000")
    assert "world" not in meta and "world_sha256" not in meta
    assert meta["demonstrator"] == {"kind": "scripted", "task": "pour"}


def test_a_person_is_named_with_the_device(record_scene: Any) -> None:
    world, recording = record_scene("grasp")
    person = Demonstrator(kind="human", device="keyboard")
    info = EpisodeInfo("grasp", "000000", 0, 1, 1, demonstrator=person)
    demo = FakeDemo(world, "grasp")
    meta = episode_meta(
        info, world, demo, recording, {"success": True}, RecordSettings().thresholds
    )
    assert meta.demonstrator == person


def test_a_world_snapshot_is_the_world_file_after_defaults() -> None:
    world = World.build(PANCAKE.with_particle_counts(batter=3), seed=0)
    try:
        snapshot = world.snapshot()
    finally:
        world.close()
    assert WorldSpec.model_validate(snapshot) == PANCAKE.with_particle_counts(batter=3)
    assert snapshot["physics"]["gravity"] == -9.81  # a default the file leaves out
    assert snapshot["hand"]["palm_size"] == list(PANCAKE.hand.palm_size)
    assert json.loads(json.dumps(snapshot)) == snapshot  # plain JSON
