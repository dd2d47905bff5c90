"""Figures and renders draw the world an episode was recorded in (its meta.json keeps it), not
the checkout's worlds/, which only recording reads; an episode without a snapshot (schema 2)
falls back to the checkout's world file and says so on stderr."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import yaml
from PIL import Image

import vrdemo.recorded_world as recorded_world
from vrdemo.viz.render import Camera, render_episode

REPO = Path(__file__).resolve().parents[2]
SMALL = Camera(width=64, height=48)


def pixels(files: list[Path]) -> np.ndarray:
    return np.stack([np.asarray(Image.open(f)) for f in files])


def test_a_render_after_the_world_file_changed_draws_the_recorded_world(
    synthetic, tmp_path, monkeypatch, capsys
):
    data, _ = synthetic
    before = pixels(render_episode(data, "pancake_000001", tmp_path / "a", camera=SMALL, end=0.0))
    folder = tmp_path / "worlds"
    folder.mkdir()
    world = yaml.safe_load((REPO / "worlds" / "pancake.yaml").read_text())
    world["table"]["color"] = [1.0, 0.0, 0.0, 1.0]
    world["table"]["size"][0] *= 3
    (folder / "pancake.yaml").write_text(yaml.safe_dump(world))
    monkeypatch.setattr(recorded_world, "WORLDS", folder)
    after = pixels(render_episode(data, "pancake_000001", tmp_path / "b", camera=SMALL, end=0.0))
    assert np.array_equal(before, after)
    assert "note:" not in capsys.readouterr().err

    # Without its snapshot (as recorded before schema 3) the episode is drawn in the
    # checkout's world, and the command says so.
    copy = Path(shutil.copytree(data, tmp_path / "copy", ignore=shutil.ignore_patterns(".*")))
    meta_path = copy / "scenario=pancake" / "episode=000001" / "meta.json"
    meta = json.loads(meta_path.read_text())
    del meta["world"], meta["world_sha256"]
    meta_path.write_text(json.dumps(meta))
    fallback = pixels(render_episode(copy, "pancake_000001", tmp_path / "c", camera=SMALL, end=0.0))
    assert not np.array_equal(before, fallback)
    note = " ".join(capsys.readouterr().err.split())
    assert f"note: {meta_path} keeps no world snapshot" in note
    assert str(folder / "pancake.yaml") in note


def test_world_overrides_the_recorded_world(synthetic, tmp_path):
    data, pizza_world = synthetic
    episode = "pizza_000000"
    recorded = pixels(render_episode(data, episode, tmp_path / "a", camera=SMALL, end=0.0))
    world = yaml.safe_load(pizza_world.read_text())
    world["table"]["color"] = [0.0, 0.0, 1.0, 1.0]
    blue = tmp_path / "blue.yaml"
    blue.write_text(yaml.safe_dump(world))
    given = pixels(render_episode(data, episode, tmp_path / "b", camera=SMALL, end=0.0, world=blue))
    assert not np.array_equal(recorded, given)
