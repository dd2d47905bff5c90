"""PyBullet's import banner never reaches a command's output."""

from __future__ import annotations

import subprocess
import sys


def test_importing_the_simulation_prints_nothing() -> None:
    done = subprocess.run(
        [sys.executable, "-c", "import vrdemo.sim, vrdemo.record, vrdemo.viz.render"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert (done.stdout, done.stderr) == ("", "")
