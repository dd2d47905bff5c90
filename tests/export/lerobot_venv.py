"""LeRobot from PyPI in a virtual environment of its own, for the slow consumer tests.

LeRobot is never a dependency of vrdemo: it is the real consumer of the exports. The venv is
kept outside the repository (``$VRDEMO_LEROBOT_VENV``, else ``~/.cache/vrdemo/lerobot-<v>``)
so that reruns reuse it; a marker file says it was installed completely. The pins:

- lerobot 0.4.4, the newest release for Python 3.11 (0.5 and later need 3.12);
- torch 2.14.1 and torchvision 0.29.1, which pip takes from this machine's disk for Python
  3.11 (docs/export.md, "Checked with LeRobot"), installed first; lerobot's own pins (torch
  < 2.11, torchcodec < 0.11) are then bypassed by installing lerobot without dependencies
  and its requirements (less torch, torchvision and torchcodec) on their own;
- torchcodec 0.14.0, the release built for torch 2.14, without dependencies. LeRobot 0.4.4
  decodes videos with torchcodec, or else with torchvision's VideoReader, which torchvision
  0.28 and later no longer have: torchcodec is the only decoder that works beside this torch.
  It loads the system's FFmpeg libraries (Debian's libavcodec59 and its siblings:
  FFMPEG_PACKAGES), which the camera tests need installed.
"""

from __future__ import annotations

import ctypes.util
import os
import re
import subprocess
import sys
from pathlib import Path

LEROBOT = "0.4.4"
TORCH = ("torch==2.14.1", "torchvision==0.29.1")
TORCHCODEC = "torchcodec==0.14.0"
FFMPEG_PACKAGES = (
    "libavcodec59 libavformat59 libavutil57 libswscale6 libswresample4 libavdevice59 libavfilter8"
)
SKIPPED = ("torch", "torchvision", "torchcodec")
MARKER = "vrdemo-ready"


def venv_root() -> Path:
    default = Path.home() / ".cache" / "vrdemo" / f"lerobot-{LEROBOT}"
    return Path(os.environ.get("VRDEMO_LEROBOT_VENV", default))


def lerobot_python() -> Path:
    """The venv's python, installing the venv first when it is not complete."""
    root = venv_root()
    python = root / "bin" / "python"
    spec = f"lerobot=={LEROBOT} {' '.join(TORCH)} {TORCHCODEC}"
    marker = root / MARKER
    if python.is_file() and marker.is_file() and marker.read_text() == spec:
        return python
    root.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run([sys.executable, "-m", "venv", "--clear", str(root)], check=True)
    pip = [str(python), "-m", "pip", "install", "-q", "--disable-pip-version-check"]
    subprocess.run([*pip, *TORCH], check=True)
    subprocess.run([*pip, "--no-deps", f"lerobot=={LEROBOT}", TORCHCODEC], check=True)
    subprocess.run([*pip, *requirements(python)], check=True)
    marker.write_text(spec)
    return python


def requirements(python: Path) -> list[str]:
    """lerobot's install requirements (no extras), less the ones pinned above."""
    code = (
        "import importlib.metadata as m\n"
        "for r in m.requires('lerobot') or []:\n"
        "    if 'extra ==' not in r: print(r.split(';')[0].strip())\n"
    )
    listed = subprocess.run(
        [str(python), "-c", code], check=True, capture_output=True, text=True
    ).stdout.split("\n")
    return [r for r in listed if r and re.split(r"[\[<>=!~ ]", r)[0] not in SKIPPED]


def has_ffmpeg_libraries() -> bool:
    """Whether the system has the FFmpeg shared libraries torchcodec loads."""
    return ctypes.util.find_library("avcodec") is not None
