"""Atomic writes: a hidden temporary beside the target, renamed into place when complete.

Recording and export both write this way, so that an interrupted run leaves nothing that looks
like an episode or an export. A temporary is named ``.<name>.<host>-<pid>.vrdemo-tmp``: hidden
(no ``scenario=*/episode=*`` pattern and no Hive reader sees it), and owned by the writing
process, so that one whose process is gone (a killed run) can be recognised and removed, also
on storage that several machines share (a Ray cluster's dataset folder): ``<host>`` is the
machine's id (:func:`host_id`), and a process id is looked up only on the machine that owns
it. Another machine's temporary is abandoned once nothing in it has changed for
:data:`STALE_AFTER_S` (an episode's is written in about a second, an export's files grow as
it runs, and a recording driver touches its probe as its episodes end).
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import socket
import time
from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path
from typing import Final

TEMP_SUFFIX = ".vrdemo-tmp"
STALE_AFTER_S: Final = 3600.0
"""How long another machine's temporary stays untouched before it is taken for abandoned."""
_OWNER: Final = re.compile(r"(?:([0-9a-f]{12})-)?(\d+)")  # host-pid; a pid alone: before hosts


@lru_cache(maxsize=1)
def host_id() -> str:
    """This machine's id in temporaries' names (12 hex digits): a digest of the kernel's boot
    id and of this process's pid namespace, within which alone a process id names one process
    (another machine, a container of this one, or this one after a reboot numbers its processes
    anew); the host name where there is no /proc."""
    parts = []
    for read in (
        lambda: Path("/proc/sys/kernel/random/boot_id").read_text().strip(),
        lambda: os.readlink("/proc/self/ns/pid"),
    ):
        try:
            parts.append(read())
        except OSError:
            parts.append(socket.gethostname())
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:12]


def temp_name(name: str) -> str:
    """The hidden temporary's name for ``name``, owned by this process on this machine."""
    return f".{name}.{host_id()}-{os.getpid()}{TEMP_SUFFIX}"


def is_temp(name: str) -> bool:
    """Whether ``name`` is a temporary of :func:`temp_name` (of any process)."""
    return name.startswith(".") and name.endswith(TEMP_SUFFIX)


def abandoned(temp: Path, now: float | None = None) -> bool:
    """Whether ``temp`` (named by :func:`temp_name`) belongs to a process that is gone: on this
    machine, one that no longer runs; on another, one whose temporary has not changed for
    :data:`STALE_AFTER_S` (its process cannot be looked up from here). A name of a vrdemo that
    wrote no host id is judged by its pid here, as that vrdemo did."""
    owner = _OWNER.fullmatch(temp.name.removesuffix(TEMP_SUFFIX).rsplit(".", 1)[-1])
    if owner is None:
        return False
    host, pid = owner[1], int(owner[2])
    if host is None or host == host_id():
        return not process_alive(pid)
    return (time.time() if now is None else now) - last_change(temp) > STALE_AFTER_S


def last_change(path: Path) -> float:
    """The latest modification time of ``path`` and of everything under it (0 when gone)."""
    try:
        latest = path.lstat().st_mtime
    except OSError:
        return 0.0
    if path.is_dir() and not path.is_symlink():
        for folder, _, files in os.walk(path):
            for name in files:
                try:
                    latest = max(latest, os.lstat(os.path.join(folder, name)).st_mtime)
                except OSError:
                    continue
            try:
                latest = max(latest, os.lstat(folder).st_mtime)
            except OSError:
                continue
    return latest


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
    """Delete the temporaries in ``folder`` matching ``pattern`` whose process is gone
    (:func:`abandoned`); return what was removed."""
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
