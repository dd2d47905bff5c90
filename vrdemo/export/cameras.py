"""Camera views of exported frames, drawn from the recorded poses and encoded as LeRobot videos.

``--cameras NAME[:WxH]`` (repeatable) names the views: ``scene``, the fixed camera of
``vrdemo render`` (vrdemo.viz.render.Camera: the table top from 0.9 m, yaw 50°, pitch -35°),
and ``hand``, a camera that follows the hand (looking at the palm from 0.45 m, yaw 50°,
pitch -45°, so the hand and what it handles stay in view). Each frame is drawn by the
renderer ``vrdemo render`` uses (vrdemo.viz.render.Scene: the recorded world's bodies in a
PyBullet DIRECT client, posed, drawn by the software TinyRenderer) from the frame's own
exported poses: the hand's palm and fingers, every object's base, every particle slot, so
that the picture and the state columns show the same instant. Nothing is simulated.

Videos are what LeRobot 0.4's writer makes and its decoders (torchcodec, or PyAV when
torchcodec is missing) read: AV1 (libsvtav1, through the ffmpeg that imageio-ffmpeg ships:
the ``video`` extra), yuv420p, a keyframe every 2 frames (``-g 2``: LeRobot seeks to each
sampled frame, and short groups keep that cheap), CRF 30, in MP4. Episodes follow each other
in one file per camera (``videos/<key>/chunk-000/file-000.mp4``) until it would pass
``video_files_size_in_mb``; each episode row says where its frames start and end
(``videos/<key>/from_timestamp``, ``to_timestamp``). Frames go to ffmpeg as they are drawn:
memory holds one frame per camera, beyond the episode's pose arrays.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from vrdemo.export.files import CHUNK_FILE
from vrdemo.export.frames import HAND, EpisodeFrames, Layout
from vrdemo.export.source import ExportError
from vrdemo.export.stats import QUANTILES
from vrdemo.sim.bullet import pb
from vrdemo.sim.spec import WorldSpec
from vrdemo.viz.render import Camera, Scene

IMAGE_KEY = "observation.images.{name}"
VIDEO_FILE = "videos/{video_key}/" + CHUNK_FILE.replace(".parquet", ".mp4")
CODEC = "libsvtav1"  # LeRobot's default encoder; its stream's codec name is "av1"
CODEC_NAME = "av1"
PIX_FMT = "yuv420p"
ENCODER_OPTIONS = ["-g", "2", "-crf", "30"]  # LeRobot 0.4's encode_video_frames defaults
VIEWS = {
    "scene": Camera(),
    "hand": Camera(distance=0.45, yaw=50.0, pitch=-45.0),
}
SPEC = re.compile(r"^(?P<name>[a-z_]+)(?::(?P<width>\d+)x(?P<height>\d+))?$")
MIN_SIDE = 64  # SVT-AV1 encodes no smaller picture
UNDRAWN = {"floor"}  # the ground plane, which vrdemo render does not draw either


@dataclass(frozen=True)
class CameraSpec:
    name: str
    camera: Camera
    follows_hand: bool

    @property
    def key(self) -> str:
        return IMAGE_KEY.format(name=self.name)


def parse_cameras(texts: list[str]) -> list[CameraSpec]:
    """``NAME[:WxH]`` options as cameras; a bad one is an ExportError naming it."""
    cameras: dict[str, CameraSpec] = {}
    for text in texts:
        match = SPEC.match(text.strip())
        if match is None or match["name"] not in VIEWS:
            raise ExportError(
                f"--cameras {text!r}: expected NAME or NAME:WIDTHxHEIGHT, NAME one of "
                f"{', '.join(VIEWS)} (e.g. scene:320x240)"
            )
        view = VIEWS[match["name"]]
        width = int(match["width"] or view.width)
        height = int(match["height"] or view.height)
        if min(width, height) < MIN_SIDE or width % 2 or height % 2:
            raise ExportError(
                f"--cameras {text!r}: width and height must be even and at least {MIN_SIDE} "
                "(the AV1 encoder's limits)"
            )
        if match["name"] in cameras:
            raise ExportError(f"--cameras {text!r}: camera {match['name']!r} given twice")
        camera = Camera(width, height, view.distance, view.yaw, view.pitch, view.fov)
        cameras[match["name"]] = CameraSpec(match["name"], camera, match["name"] == "hand")
    return list(cameras.values())


def video_feature(camera: CameraSpec, fps: int | float) -> dict[str, Any]:
    """The info.json feature of a camera, as LeRobot writes it once its first video exists
    (``update_video_info``: the stream's codec, pixel format, rate and channels)."""
    c = camera.camera
    return {
        "dtype": "video",
        "shape": [c.height, c.width, 3],
        "names": ["height", "width", "channels"],
        "info": {
            "video.height": c.height,
            "video.width": c.width,
            "video.codec": CODEC_NAME,
            "video.pix_fmt": PIX_FMT,
            "video.is_depth_map": False,
            "video.fps": int(fps),
            "video.channels": 3,
            "has_audio": False,
        },
    }


class EpisodeScene:
    """One episode's world, posed frame by frame from its exported poses, seen by cameras."""

    def __init__(self, spec: WorldSpec, layout: Layout, cameras: list[CameraSpec]) -> None:
        self.layout = layout
        self.cameras = cameras
        # One client for all cameras: the scene is posed once per frame and drawn per view.
        self.scene = Scene(spec, cameras[0].camera)
        missing = [
            o for o in layout.objects if (o, "base") not in self.scene.bodies and o not in UNDRAWN
        ]
        if missing:
            self.scene.close()
            raise ExportError(
                f"world {spec.name}: no object {', '.join(missing)} that the frames have"
            )
        self.fixed = {c.name: self.view_matrix(c.camera, self.look_at(spec)) for c in cameras}
        self.projections = {
            c.name: pb.computeProjectionMatrixFOV(
                c.camera.fov,
                c.camera.width / c.camera.height,
                0.02,
                6.0,
                physicsClientId=self.scene.client,
            )
            for c in cameras
        }

    @staticmethod
    def look_at(spec: WorldSpec) -> tuple[float, float, float]:
        return (0.0, 0.0, spec.table.size[2] + 0.05)  # as vrdemo render's camera

    def view_matrix(self, camera: Camera, target: tuple[float, float, float]) -> Any:
        return pb.computeViewMatrixFromYawPitchRoll(
            target,
            camera.distance,
            camera.yaw,
            camera.pitch,
            0.0,
            2,
            physicsClientId=self.scene.client,
        )

    def pose(self, frames: EpisodeFrames, k: int) -> None:
        """Pose every body as frame ``k`` of the export has it."""
        scene = self.scene
        scene.pose((HAND, "base"), frames.state[k, :7])
        for finger, row in zip(("finger_left", "finger_right"), frames.fingers[k], strict=True):
            scene.pose((HAND, finger), row)
        environment = frames.environment[k].reshape(-1, 7)
        for name, row in zip(self.layout.objects, environment, strict=True):
            if name not in UNDRAWN:
                scene.pose((name, "base"), row)
        positions = frames.particles[k].reshape(-1, 3)
        present = frames.mask[k] > 0.5
        for group, start in self.layout.group_offsets().items():
            if group not in scene.particles:
                continue
            count = dict(self.layout.groups)[group]
            ids = np.flatnonzero(present[start : start + count])
            cloud = np.column_stack([ids, positions[start + ids]])
            scene.place_particles(group, cloud)

    def draw(self, frames: EpisodeFrames, k: int) -> dict[str, np.ndarray]:
        """Frame ``k`` seen by each camera: (height, width, 3) uint8 pictures by name."""
        self.pose(frames, k)
        x, y, z = (float(v) for v in frames.state[k, :3])
        hand = (x, y, z)
        images = {}
        for c in self.cameras:
            view = self.view_matrix(c.camera, hand) if c.follows_hand else self.fixed[c.name]
            _, _, rgba, _, _ = pb.getCameraImage(
                c.camera.width,
                c.camera.height,
                view,
                self.projections[c.name],
                renderer=pb.ER_TINY_RENDERER,
                physicsClientId=self.scene.client,
            )
            picture = np.asarray(rgba, dtype=np.uint8).reshape(c.camera.height, c.camera.width, 4)
            images[c.name] = np.ascontiguousarray(picture[:, :, :3])
        return images

    def close(self) -> None:
        self.scene.close()


def require_ffmpeg() -> ModuleType:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise ExportError(
            "--cameras needs imageio-ffmpeg to encode the videos (pip install 'vrdemo[video]')"
        ) from None
    return imageio_ffmpeg


class VideoFile:
    """One camera's MP4 being written: frames are piped to ffmpeg as they come."""

    def __init__(self, ffmpeg: ModuleType, path: Path, camera: Camera, fps: float) -> None:
        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        # SVT-AV1 prints its configuration to stderr unless told to log errors only.
        os.environ.setdefault("SVT_LOG", "1")
        self.writer = ffmpeg.write_frames(
            str(path),
            (camera.width, camera.height),
            fps=fps,
            codec=CODEC,
            pix_fmt_out=PIX_FMT,
            macro_block_size=2,
            output_params=[*ENCODER_OPTIONS, "-f", "mp4"],
            ffmpeg_log_level="error",
        )
        self.writer.send(None)
        self.frames = 0

    def add(self, picture: np.ndarray) -> None:
        self.writer.send(picture)
        self.frames += 1

    def size(self) -> int:
        return self.path.stat().st_size if self.path.exists() else 0

    def close(self) -> None:
        self.writer.close()


class CameraVideos:
    """The videos of every camera, episode after episode, rolled over by size as LeRobot does."""

    def __init__(
        self, root: Path, cameras: list[CameraSpec], fps: float, limit_mb: float, chunks: int
    ) -> None:
        self.ffmpeg = require_ffmpeg()
        self.root = root
        self.cameras = cameras
        self.fps = fps
        self.limit_bytes = limit_mb * 1024 * 1024
        self.chunks = chunks
        self.files: dict[str, VideoFile] = {}
        self.places: dict[str, tuple[int, int]] = {c.name: (0, 0) for c in cameras}
        self.sizes: dict[str, int] = {}  # bytes of each camera's last whole episode

    def start_episode(self) -> dict[str, Any]:
        """Open (or roll over to) each camera's file for the next episode; its row fields."""
        row: dict[str, Any] = {}
        for camera in self.cameras:
            current = self.files.get(camera.name)
            if current is not None and current.size() + self.sizes[camera.name] >= self.limit_bytes:
                current.close()
                del self.files[camera.name]
                chunk, file = self.places[camera.name]
                self.places[camera.name] = (
                    (chunk + 1, 0) if file == self.chunks - 1 else (chunk, file + 1)
                )
            if camera.name not in self.files:
                chunk, file = self.places[camera.name]
                path = self.root / VIDEO_FILE.format(
                    video_key=camera.key, chunk_index=chunk, file_index=file
                )
                self.files[camera.name] = VideoFile(self.ffmpeg, path, camera.camera, self.fps)
            chunk, file = self.places[camera.name]
            row[f"videos/{camera.key}/chunk_index"] = chunk
            row[f"videos/{camera.key}/file_index"] = file
            row[f"videos/{camera.key}/from_timestamp"] = self.files[camera.name].frames / self.fps
        return row

    def add(self, images: dict[str, np.ndarray]) -> None:
        for name, picture in images.items():
            self.files[name].add(picture)

    def end_episode(self, row: dict[str, Any], before: dict[str, int]) -> None:
        for camera in self.cameras:
            video = self.files[camera.name]
            row[f"videos/{camera.key}/to_timestamp"] = video.frames / self.fps
            self.sizes[camera.name] = max(0, video.size() - before.get(camera.name, 0))

    def file_sizes(self) -> dict[str, int]:
        return {name: video.size() for name, video in self.files.items()}

    def close(self) -> None:
        for video in self.files.values():
            video.close()
        self.files.clear()


class ImageStats:
    """Per-channel stats of one camera over one episode, as LeRobot keeps image stats: values
    scaled to [0, 1], each stat of shape (3, 1, 1). Exact, from a 256-bin histogram per
    channel (LeRobot samples and downsizes frames; the histogram sees every pixel)."""

    def __init__(self) -> None:
        self.histogram = np.zeros((3, 256), dtype=np.int64)
        self.frames = 0

    def add(self, picture: np.ndarray) -> None:
        for channel in range(3):
            self.histogram[channel] += np.bincount(picture[:, :, channel].ravel(), minlength=256)
        self.frames += 1

    def result(self) -> dict[str, np.ndarray]:
        levels = np.arange(256, dtype=np.float64) / 255.0
        h = self.histogram.astype(np.float64)
        total = h.sum(axis=1)
        mean = (h * levels).sum(axis=1) / total
        variance = (h * levels**2).sum(axis=1) / total - mean**2
        cumulative = np.cumsum(h, axis=1) / total[:, None]
        present = h > 0

        def per_channel(values: np.ndarray) -> np.ndarray:
            return values.reshape(3, 1, 1)

        stats = {
            "min": per_channel(levels[present.argmax(axis=1)]),
            "max": per_channel(levels[255 - present[:, ::-1].argmax(axis=1)]),
            "mean": per_channel(mean),
            "std": per_channel(np.sqrt(np.maximum(variance, 0.0))),
            "count": np.array([self.frames], dtype=np.int64),
        }
        for key, q in QUANTILES.items():
            stats[key] = per_channel(levels[(cumulative < q).sum(axis=1).clip(0, 255)])
        return stats
