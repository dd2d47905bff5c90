"""The keyboard device for real: `vrdemo demonstrate pancake --device keyboard` in a PyBullet
window under Xvfb, keys sent with xdotool."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from desktop import find_window, hold, xvfb


@pytest.fixture(scope="module")
def display() -> Iterator[str]:
    with xvfb() as name:
        yield name


def wait_for_line(log: Path, process: subprocess.Popen[bytes], text: str, timeout: float) -> str:
    """The process's stderr (written to `log`) once a line of it contains `text`."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        written = log.read_text(encoding="utf-8", errors="replace")
        if text in written:
            return written
        if process.poll() is not None:
            break
        time.sleep(0.1)
    raise AssertionError(f"no {text!r} in what vrdemo said: {log.read_text()!r}")


def test_keys_move_the_hand_enter_saves_and_closing_the_window_discards(
    display: str, tmp_path: Path
) -> None:
    out, log = tmp_path / "takes", tmp_path / "stderr.txt"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "vrdemo",
            "demonstrate",
            "pancake",
            "--out",
            str(out),
            "--device",
            "keyboard",
            "--max-seconds",
            "60",
            "--takes",
            "2",
        ],
        env={**os.environ, "DISPLAY": display},
        stdout=subprocess.DEVNULL,
        stderr=log.open("w"),
    )
    try:
        wait_for_line(log, process, "take 1", timeout=90)
        window = find_window(display, "Bullet")
        # Held long enough for the window, which reads the keys between its frames, to see
        # them held on a loaded machine.
        hold(display, window, "Right", 3.0)  # the hand's target moves along +x
        hold(display, window, "a", 2.0)  # and up
        hold(display, window, "Return", 0.3)  # save
        wait_for_line(log, process, "take 2", timeout=90)
        hold(display, window, "Right", 1.0)
        # The person closes the window during the second take: it is discarded, the session
        # ends, the first take stays as it was.
        subprocess.run(
            ["xdotool", "windowkill", window], env={**os.environ, "DISPLAY": display}, check=False
        )
        said = wait_for_line(log, process, "saved in", timeout=90)
        assert process.wait(timeout=30) == 0, said
        assert "take 2 (seed" in said and ": quit" in said
    finally:
        if process.poll() is None:
            process.kill()
    assert sorted(p.name for p in (out / "scenario=pancake").iterdir()) == ["episode=000000"]
    episode = out / "scenario=pancake" / "episode=000000"
    meta = json.loads((episode / "meta.json").read_text())
    assert meta["demonstrator"]["device"] == "keyboard"
    actions = pq.read_table(episode / "actions.parquet").to_pydict()
    assert actions["x"][-1] - actions["x"][0] > 0.01
    assert actions["z"][-1] - actions["z"][0] > 0.01
    frames = pq.read_table(
        episode / "frames.parquet",
        columns=["x", "z"],
        filters=[("model", "=", "hand"), ("link", "=", "base")],
    ).to_pydict()
    assert frames["x"][-1] - frames["x"][0] > 0.01  # the hand followed its target
