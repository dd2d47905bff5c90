"""Where a command that reads a dataset may write: never into it, over it or above it.

An export, a plot or a render replaces its OUT when asked to (``--force``), and a folder
output is first renamed aside and deleted: an OUT that is the dataset, holds it, or lies inside
it would destroy what the command reads (or add files to a recorded episode, which is never
rewritten). Every command that reads a dataset and writes output calls :func:`refuse_overlap`
before it writes anything, whatever ``--force`` says.
"""

from __future__ import annotations

from pathlib import Path

from vrdemo.dataset.atomic import temp_name
from vrdemo.dataset.errors import DatasetError


def refuse_overlap(out: Path, dataset: Path) -> None:
    """Raise a DatasetError naming ``out`` when it is ``dataset``, lies inside it or holds it.

    Both paths are compared once resolved (symbolic links followed, ``..`` removed), so a link
    or a relative path to the dataset is caught too; ``out`` need not exist.
    """
    target, source = out.resolve(), dataset.resolve()
    if target == source:
        why = "is the dataset this command reads"
    elif target.is_relative_to(source):
        why = "lies inside the dataset this command reads"
    elif source.is_relative_to(target):
        why = "holds the dataset this command reads (replacing it would delete the dataset)"
    else:
        return
    raise DatasetError(
        out, f"{why} ({dataset}); write the output outside it (--force does not change this)"
    )


def write_denied(out: Path) -> str | None:
    """Why nothing can be written at ``out``, or None: a file is tried in the nearest existing
    folder that would hold it (``out`` itself when it is a folder), made and removed at once,
    before the command reads anything (permission bits alone do not say what root, an ACL or
    a read-only mount allow)."""
    folder = out.absolute()
    while not folder.is_dir() and folder != folder.parent:
        folder = folder.parent
    probe = folder / temp_name("write-probe")
    try:
        probe.touch(exist_ok=False)
        probe.unlink()
    except OSError as error:
        return error.strerror or str(error)
    return None
