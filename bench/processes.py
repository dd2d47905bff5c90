"""Running one side of a benchmark in a fresh process (shared by load.py and query.py).

Each measurement runs in its own interpreter so that imports, caches and the heap of one run
never flatter the next; the child prints one JSON object as its last line of output.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from pathlib import Path


def measure_in_child(script: str, dataset: Path, extra: list[str] | None = None) -> dict:
    """Run `python SCRIPT --measure DATASET [EXTRA...]` and return the JSON it prints."""
    out = subprocess.run(
        [sys.executable, script, "--measure", str(dataset), *(extra or [])],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)


def write_listing(files: list[Path], work: Path) -> Path:
    """The files for SWI-Prolog to load, one path per line (argv would overflow)."""
    listing = work / "files.txt"
    listing.write_text("".join(f"{f}\n" for f in files))
    return listing


def machine_line() -> str:
    """What the figures were measured on: CPUs, Python and SWI-Prolog."""
    swipl = subprocess.run(["swipl", "--version"], capture_output=True, text=True).stdout.strip()
    return f"machine: {os.cpu_count()} CPUs (nproc), Python {platform.python_version()}, {swipl}"
