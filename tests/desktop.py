"""A real X display for the tests: Xvfb, and xdotool to press keys in its windows."""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from collections.abc import Iterator
from contextlib import contextmanager

import pytest


@contextmanager
def xvfb() -> Iterator[str]:
    """An Xvfb server on a free display; yields its DISPLAY (skips where Xvfb is missing)."""
    if shutil.which("Xvfb") is None or shutil.which("xdotool") is None:
        pytest.skip("Xvfb and xdotool are not installed (Debian xvfb, xdotool; .ci/run has them)")
    read, write = os.pipe()
    server = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write), "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
        pass_fds=(write,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(write)
    try:
        with os.fdopen(read) as displays:
            number = displays.readline().strip()
        if not number:
            pytest.fail("Xvfb did not start")
        yield f":{number}"
    finally:
        server.terminate()
        server.wait(timeout=10)


def find_window(display: str, name: str, timeout: float = 60.0) -> str:
    """The id of the first window whose name contains `name`, waiting for it to appear."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = subprocess.run(
            ["xdotool", "search", "--name", name],
            env={**os.environ, "DISPLAY": display},
            capture_output=True,
            text=True,
        ).stdout.split()
        if found:
            return found[-1]
        time.sleep(0.2)
    raise AssertionError(f"no window named {name!r} on {display} after {timeout} s")


def hold(display: str, window: str, key: str, seconds: float) -> None:
    """Press `key` in the window for `seconds` (keydown, wait, keyup: PyBullet reads keys
    by polling, so a press must last a few of its frames)."""
    env = {**os.environ, "DISPLAY": display}
    subprocess.run(["xdotool", "windowfocus", window], env=env, check=False)
    subprocess.run(["xdotool", "keydown", key], env=env, check=True)
    time.sleep(seconds)
    subprocess.run(["xdotool", "keyup", key], env=env, check=True)
