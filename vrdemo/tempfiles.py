"""Temporary files and folders that are renamed into place when complete.

Recording and export both write into a hidden temporary beside their target, named
``.<name>.<pid>.vrdemo-tmp``, and rename it into place at the end. A temporary whose process is
gone was left by a killed run and may be removed.
"""

from __future__ import annotations

import os
from pathlib import Path

TEMP_SUFFIX = ".vrdemo-tmp"


def temp_name(name: str) -> str:
    """The hidden temporary's name for ``name``, owned by this process."""
    return f".{name}.{os.getpid()}{TEMP_SUFFIX}"


def abandoned(temp: Path) -> bool:
    """Whether ``temp`` (named by :func:`temp_name`) belongs to a process that is gone."""
    pid = temp.name.removesuffix(TEMP_SUFFIX).rsplit(".", 1)[-1]
    return pid.isdigit() and not process_alive(int(pid))


def process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, owned by someone else
        return True
    return True
