"""Atomic writes: a hidden temporary beside the target, renamed into place when complete.

Recording and export both write this way, so that an interrupted run leaves nothing that looks
like an episode or an export. A temporary is named ``.<name>.<pid>.vrdemo-tmp``: hidden (no
``scenario=*/episode=*`` pattern and no Hive reader sees it), and owned by the writing process,
so that one whose process is gone (a killed run) can be recognised and removed.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

TEMP_SUFFIX = ".vrdemo-tmp"


def temp_name(name: str) -> str:
    """The hidden temporary's name for ``name``, owned by this process."""
    return f".{name}.{os.getpid()}{TEMP_SUFFIX}"


def is_temp(name: str) -> bool:
    """Whether ``name`` is a temporary of :func:`temp_name` (of any process)."""
    return name.startswith(".") and name.endswith(TEMP_SUFFIX)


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


def remove(path: Path) -> None:
    """Delete a file or a folder (not what a symbolic link points to); gone is fine."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


def remove_abandoned(folder: Path, pattern: str = f".*{TEMP_SUFFIX}") -> list[Path]:
    """Delete the temporaries in ``folder`` matching ``pattern`` whose process is gone; return
    what was removed."""
    removed = []
    for temp in sorted(folder.glob(pattern)):
        if is_temp(temp.name) and abandoned(temp):
            remove(temp)
            removed.append(temp)
    return removed


@contextmanager
def atomic_folder(final: Path) -> Iterator[Path]:
    """Yield a new temporary folder beside ``final``; when the block ends without an error it
    is renamed to ``final`` in one step, else deleted. ``final`` must not exist: recorded data
    is never replaced."""
    temp = final.with_name(temp_name(final.name))
    temp.mkdir(parents=True)
    try:
        yield temp
        os.rename(temp, final)
    except BaseException:
        remove(temp)
        raise


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``path`` whole or not at all (a reader never sees half a file)."""
    temp = path.with_name(temp_name(path.name))
    try:
        temp.write_text(text, encoding="utf-8")
        os.replace(temp, path)
    except BaseException:
        temp.unlink(missing_ok=True)
        raise
