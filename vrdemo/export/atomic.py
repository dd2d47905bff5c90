"""Atomic output: everything is written beside OUT under a hidden temporary name and renamed
into place when complete, so an interrupted export leaves nothing that looks like an export.

OUT is never the dataset the export reads, inside it or above it, whatever ``force`` says
(vrdemo.outputs). The rule for an existing OUT: it is refused, unless ``force``; then the new
export replaces it (a file in one ``os.replace``; a folder is first renamed aside, then the
new one renamed in, then the old one deleted). Temporary names end in ``.vrdemo-tmp`` and
carry the writing process's id; one left by a process that is gone (killed mid-export) is
removed by the next export to the same OUT.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from vrdemo.dataset.atomic import TEMP_SUFFIX, remove, remove_abandoned, temp_name
from vrdemo.export.source import ExportError
from vrdemo.outputs import refuse_overlap


def temp_path(out: Path, role: str = "new") -> Path:
    return out.parent / temp_name(f"{out.name}.{role}")


def remove_stale_temps(out: Path) -> None:
    """Delete temporaries of exports to ``out`` whose process is gone."""
    remove_abandoned(out.parent, f".{out.name}.*{TEMP_SUFFIX}")


@contextmanager
def atomic_output(out: Path, *, reads: Path, folder: bool, force: bool) -> Iterator[Path]:
    """Yield a temporary path to write the export of the dataset ``reads`` into; on success
    it becomes ``out``."""
    refuse_overlap(out, reads)
    if out.exists() and not force:
        raise ExportError(f"{out}: exists; choose another --out or pass --force to replace it")
    if out.exists() and out.is_dir() != folder:
        kind = "a folder" if out.is_dir() else "a file"
        raise ExportError(f"{out}: exists and is {kind}; this export writes the other kind")
    if not out.parent.is_dir():
        raise ExportError(f"{out.parent}: no such folder to write {out.name} into")
    remove_stale_temps(out)
    temp = temp_path(out)
    remove(temp)
    try:  # made first, so that a folder the user cannot write is found before any reading
        if folder:
            temp.mkdir()
        else:
            temp.touch()
    except OSError as error:
        raise ExportError(
            f"{out.parent}: cannot write {out.name} here: {error.strerror or error}"
        ) from None
    try:
        yield temp
        _commit(temp, out, folder)
    except BaseException:
        remove(temp)
        raise


def _commit(temp: Path, out: Path, folder: bool) -> None:
    if not folder or not out.exists():
        os.replace(temp, out)
        return
    old = temp_path(out, "old")
    os.rename(out, old)
    os.rename(temp, out)
    remove(old)
