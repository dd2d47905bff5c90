"""Renders of a recorded episode: one frame per instant, in each output form."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from PIL import Image

from vrdemo.dataset import EpisodeNameError
from vrdemo.viz import OutputError
from vrdemo.viz.render import Camera, render_episode

SMALL = Camera(width=64, height=48)


def test_a_gif_has_one_frame_per_instant(synthetic, tmp_path):
    data, _ = synthetic
    out = tmp_path / "e.gif"
    # 7 s to 9 s: the spatula moves all the while (Pillow merges identical frames)
    assert render_episode(data, "000001", out, fps=2, camera=SMALL, start=7.0, end=9.0) == [out]
    with Image.open(out) as gif:
        assert gif.n_frames == 5  # 7, 7.5, 8, 8.5 and 9 s
        assert gif.size == (64, 48)


def test_png_frames_show_the_scene_change(synthetic, tmp_path):
    data, _ = synthetic
    files = render_episode(data, "1", tmp_path / "frames", fps=1, camera=SMALL, end=11.0)
    assert [f.name for f in files[:2]] == ["frame_00000.png", "frame_00001.png"]
    assert len(files) == 12
    first, last = (np.asarray(Image.open(files[k])) for k in (0, -1))
    assert first.shape == (48, 64, 3)
    assert np.abs(first.astype(int) - last).sum() > 0  # the spatula moved, the batter landed


def test_an_mp4_is_written_when_imageio_ffmpeg_is_installed(synthetic, tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    data, _ = synthetic
    out = tmp_path / "e.mp4"
    render_episode(
        data, "0", out, fps=2, camera=SMALL, world=synthetic[1], end=1.0, scenario="pizza"
    )
    assert out.stat().st_size > 0
    assert not list(tmp_path.glob(".*tmp*"))


def test_bad_renders_are_clear_errors(synthetic, tmp_path):
    data, _ = synthetic
    with pytest.raises(EpisodeNameError, match="no episode 000077"):
        render_episode(data, "000077", tmp_path / "e.gif", camera=SMALL)
    with pytest.raises(OutputError, match=r"not '\.avi'"):
        render_episode(data, "1", tmp_path / "e.avi", camera=SMALL)


def test_mp4_without_imageio_ffmpeg_says_how_to_get_it(synthetic, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import fails as if missing
    data, _ = synthetic
    with pytest.raises(
        OutputError, match=r"needs imageio-ffmpeg \(pip install 'vrdemo\[video\]'\)"
    ):
        render_episode(data, "1", tmp_path / "e.mp4", camera=SMALL, scenario="pancake")
    assert not list(tmp_path.iterdir())
