"""Camera videos in the LeRobot export: what LeRobot's reader needs (features, episode rows,
one MP4 per camera with the episodes one after another, image stats), and pictures that show
the exported poses."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
import pytest

from vrdemo.export import ExportError
from vrdemo.export.cameras import parse_cameras

from .conftest import CAMERA_SIZE as SIZE

imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg", reason="the video extra is not installed")


KEYS = ("observation.images.scene", "observation.images.hand")


def decoded(path: Path) -> list[np.ndarray]:
    reader = imageio_ffmpeg.read_frames(str(path))
    meta: dict[str, Any] = reader.__next__()
    width, height = meta["size"]
    return [np.frombuffer(f, np.uint8).reshape(height, width, 3) for f in reader]


def test_features_rows_and_videos_are_what_lerobot_reads(filmed: Path) -> None:
    info = json.loads((filmed / "meta/info.json").read_text())
    episodes = pq.read_table(filmed / "meta/episodes/chunk-000/file-000.parquet").to_pylist()
    data = pq.read_table(filmed / "data/chunk-000/file-000.parquet")
    fps = info["fps"]
    for key in KEYS:
        feature = info["features"][key]
        assert feature["dtype"] == "video"
        assert feature["shape"] == [SIZE[1], SIZE[0], 3]
        assert feature["info"]["video.codec"] == "av1"
        assert feature["info"]["video.fps"] == fps
        assert key not in data.column_names  # videos are not in the data files
        path = filmed / info["video_path"].format(video_key=key, chunk_index=0, file_index=0)
        frames = decoded(path)
        assert len(frames) == info["total_frames"]
        assert frames[0].shape == (SIZE[1], SIZE[0], 3)
        start = 0.0
        for row in episodes:
            assert row[f"videos/{key}/chunk_index"] == row[f"videos/{key}/file_index"] == 0
            assert row[f"videos/{key}/from_timestamp"] == pytest.approx(start)
            start = row[f"videos/{key}/to_timestamp"]
            assert start == pytest.approx(row["dataset_to_index"] / fps)
            stats = {s: row[f"stats/{key}/{s}"] for s in ("min", "max", "mean", "std")}
            for values in stats.values():
                assert np.array(values).shape == (3, 1, 1)
                assert np.min(values) >= 0.0 and np.max(values) <= 1.0
            assert row[f"stats/{key}/count"] == [row["length"]]
        whole = json.loads((filmed / "meta/stats.json").read_text())[key]
        assert np.array(whole["mean"]).shape == (3, 1, 1)


def test_the_hand_camera_follows_the_hand(filmed: Path) -> None:
    """The scene camera's picture changes only where things move; the hand camera's changes
    as the hand moves (its whole view turns with it)."""
    info = json.loads((filmed / "meta/info.json").read_text())

    def video(key: str) -> list[np.ndarray]:
        path = filmed / info["video_path"].format(video_key=key, chunk_index=0, file_index=0)
        return decoded(path)

    scene, hand = video(KEYS[0]), video(KEYS[1])
    assert scene[0].std() > 10  # something is drawn, not a blank picture
    data = pq.read_table(filmed / "data/chunk-000/file-000.parquet").to_pydict()
    state = np.array(data["observation.state"])
    moved = int(np.argmax(np.linalg.norm(state[:, :3] - state[0, :3], axis=1) > 0.05))
    assert moved > 0
    changed = {
        name: np.abs(frames[moved].astype(int) - frames[0].astype(int)).mean()
        for name, frames in (("scene", scene), ("hand", hand))
    }
    assert changed["hand"] > changed["scene"]


@pytest.mark.parametrize(
    "text", ["front", "scene:64", "scene:63x64", "scene:32x32", "scene:x", "hand:64x64:1"]
)
def test_a_bad_camera_is_refused_with_its_text(text: str) -> None:
    with pytest.raises(ExportError, match="--cameras"):
        parse_cameras([text])


def test_cameras_parse_with_their_default_sizes() -> None:
    scene, hand = parse_cameras(["scene", "hand:96x64"])
    assert (scene.camera.width, scene.camera.height) == (320, 240)
    assert (hand.camera.width, hand.camera.height) == (96, 64) and hand.follows_hand
    with pytest.raises(ExportError, match="twice"):
        parse_cameras(["scene", "scene:64x64"])


def test_the_cameras_draw_the_recorded_world(short_dataset: Path, tmp_path: Path) -> None:
    """The world comes from each episode's meta.json snapshot; a broken one is named."""
    import shutil

    from vrdemo.dataset import Dataset, DatasetError, world_digest
    from vrdemo.export import export_lerobot
    from vrdemo.recorded_world import episode_world

    episode = min(Dataset.open(short_dataset).episodes.values(), key=lambda e: e.id)
    assert isinstance(episode.world, dict)
    assert set(episode_world(episode).objects) == set(episode.world["objects"])
    copy = Path(shutil.copytree(short_dataset, tmp_path / "copy"))
    meta_path = copy / episode.folder.relative_to(short_dataset) / "meta.json"
    meta = json.loads(meta_path.read_text())
    meta["world"]["objects"] = "nothing"
    meta["world_sha256"] = world_digest(meta["world"])  # a snapshot that hashes but does not parse
    meta_path.write_text(json.dumps(meta))
    with pytest.raises(DatasetError, match=r"meta\.json: world\.objects: "):
        export_lerobot(copy, tmp_path / "out", cameras=["scene:64x64"])
    assert not (tmp_path / "out").exists()


def test_the_card_says_who_demonstrated(filmed: Path) -> None:
    card = (filmed / "README.md").read_text()
    assert "by a scripted demonstrator driving" in card
