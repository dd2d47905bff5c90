"""Writing rendered frames: an animated GIF (Pillow), an MP4 (imageio-ffmpeg, the `video`
extra) or a folder of PNG frames.

A file is written under a temporary name and renamed into place, so an interrupted render
leaves no half-written GIF or MP4 that looks complete.
"""

from __future__ import annotations

import os
from pathlib import Path
from types import ModuleType

import numpy as np
from PIL import Image

from vrdemo.outputs import write_denied
from vrdemo.viz.errors import OutputError

MOVIE_SUFFIXES = (".gif", ".mp4")


def write_movie(frames: list[np.ndarray], out: Path, fps: float) -> list[Path]:
    """Write ``frames`` to ``out``: .gif, .mp4, or a folder (PNG frames frame_00000.png, ...).
    Returns the files written."""
    suffix = check_movie_path(out)
    if not frames:
        raise OutputError(f"{out}: no frames to write")
    if not suffix:
        return write_pngs(frames, out)
    ffmpeg = require_ffmpeg(out) if suffix == ".mp4" else None
    temporary = out.with_name(f".{out.name}.{os.getpid()}.tmp{suffix}")
    try:
        if ffmpeg is None:
            write_gif(frames, temporary, fps)
        else:
            write_mp4(ffmpeg, frames, temporary, fps)
        temporary.replace(out)
    finally:
        temporary.unlink(missing_ok=True)
    return [out]


def check_movie_path(out: Path) -> str:
    """The output's suffix ("" for a folder of frames), once it is known to be writable."""
    suffix = out.suffix.lower()
    if suffix and suffix not in MOVIE_SUFFIXES:
        raise OutputError(f"{out}: a render is written as .gif, .mp4 or a folder, not {suffix!r}")
    if suffix and not out.parent.is_dir():
        raise OutputError(f"{out}: the folder {out.parent} does not exist")
    if suffix == ".mp4":
        require_ffmpeg(out)
    if not suffix and out.exists() and not out.is_dir():
        raise OutputError(f"{out}: exists and is not a folder")
    if (denied := write_denied(out)) is not None:
        raise OutputError(f"{out}: cannot be written: {denied}")
    return suffix


def write_gif(frames: list[np.ndarray], path: Path, fps: float) -> None:
    images = [Image.fromarray(f) for f in frames]
    images[0].save(
        path,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=round(1000 / fps),
        loop=0,
    )


def require_ffmpeg(out: Path) -> ModuleType:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise OutputError(
            f"{out}: writing MP4 needs imageio-ffmpeg (pip install 'vrdemo[video]'); "
            "or write a .gif or a folder of PNG frames"
        ) from None
    return imageio_ffmpeg


def write_mp4(ffmpeg: ModuleType, frames: list[np.ndarray], path: Path, fps: float) -> None:
    height, width = frames[0].shape[:2]
    # H.264 wants even sizes; the yuv420p pixel format plays everywhere.
    writer = ffmpeg.write_frames(
        str(path),
        (width, height),
        fps=fps,
        macro_block_size=2,
        pix_fmt_out="yuv420p",
        output_params=["-f", "mp4"],
    )
    writer.send(None)
    for frame in frames:
        writer.send(np.ascontiguousarray(frame))
    writer.close()


def write_pngs(frames: list[np.ndarray], folder: Path) -> list[Path]:
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{folder}: exists and is not a folder")
    if folder.is_dir() and any(folder.glob("frame_*.png")):
        raise OutputError(f"{folder}: already holds frames; give an empty or new folder")
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for n, frame in enumerate(frames):
        path = folder / f"frame_{n:05d}.png"
        Image.fromarray(frame).save(path)
        written.append(path)
    return written
