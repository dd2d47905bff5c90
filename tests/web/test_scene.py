"""The scene description and the pose frames: what the page draws, in frames.parquet's order."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

from vrdemo.sim import World, load_world_spec
from vrdemo.web.poses import HEADER_BYTES, live_frame, pack_frame, unpack_frame
from vrdemo.web.scene import body_layout, quaternion_from_rpy, scene_description

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


@pytest.mark.parametrize("rpy", [(0.0, 0.0, 0.0), (0.3, -0.7, 2.0), (3.0, 0.1, -1.2)])
def test_quaternions_follow_bullet(rpy: tuple[float, float, float]) -> None:
    assert quaternion_from_rpy(rpy) == pytest.approx(pb.getQuaternionFromEuler(rpy), abs=1e-12)


@pytest.mark.parametrize("name", ["pancake", "pizza"])
def test_description_lists_every_part(name: str) -> None:
    spec = load_world_spec(WORLDS / f"{name}.yaml")
    scene = scene_description(spec, "make it")
    json.dumps(scene)  # JSON-able as it is
    bodies = {(b["model"], b["link"]): b for b in scene["bodies"]}
    for obj_name, obj in spec.objects.items():
        parts = bodies[(obj_name, "base")]["parts"]
        assert len(parts) == (len(obj.shape.parts) if obj.shape.type == "compound" else 1)
        assert all(part["color"] == list(obj.color) for part in parts)
    assert {("hand", "base"), ("hand", "finger_left"), ("hand", "finger_right")} <= set(bodies)
    assert [g["group"] for g in scene["particles"]] == sorted(spec.particles)
    assert scene["instruction"] == "make it"


def test_layout_is_the_order_of_recorded_frames(tmp_path: Path) -> None:
    """A recorded step's frame rows, in file order, are a pose frame's links."""
    import pyarrow.parquet as pq

    sample = Path(__file__).resolve().parents[2] / "data" / "sample"
    frames = next(sample.glob("scenario=pancake/episode=*/frames.parquet"))
    table = pq.read_table(frames, columns=["step", "model", "link"]).to_pylist()
    first = [(r["model"], r["link"]) for r in table if r["step"] == table[0]["step"]]
    spec = load_world_spec(WORLDS / "pancake.yaml")
    assert [(ref.model, ref.link) for ref in body_layout(spec)] == first


def test_frames_round_trip() -> None:
    links = np.arange(21, dtype=np.float64).reshape(3, 7) / 7
    particles = np.arange(12, dtype=np.float64).reshape(4, 3) / 3
    message = pack_frame(17, 0.125, links, particles)
    assert len(message) == HEADER_BYTES + 4 * (21 + 12)
    frame = unpack_frame(message)
    assert (frame.step, frame.t) == (17, 0.125)
    assert np.array_equal(frame.links, links.astype(np.float32))
    assert np.array_equal(frame.particles, particles.astype(np.float32))
    with pytest.raises(ValueError, match="not a pose frame"):
        unpack_frame(b"XXXX" + message[4:])
    with pytest.raises(ValueError, match="bytes"):
        unpack_frame(message[:-4])


def test_live_frame_reads_the_world() -> None:
    spec = load_world_spec(WORLDS / "pancake.yaml").with_particle_counts(batter=9)
    layout = body_layout(spec)
    with World.build(spec, seed=5) as world:
        for _ in range(3):
            world.step()
        frame = unpack_frame(live_frame(world, layout))
        assert frame.step == 3
        assert frame.particles.shape == (9, 3)
        hand = layout.index(next(ref for ref in layout if ref.model == "hand"))
        assert frame.links[hand, :3] == pytest.approx(world.hand.pose()[0], abs=1e-6)
        assert frame.particles == pytest.approx(world.particle_positions("batter"), abs=1e-6)
