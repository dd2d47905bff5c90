"""The one error of a dataset that is not as vrdemo wrote it: it names the file and the field.

Every reader and writer of datasets raises :class:`DatasetError` (the recorder over a folder it
cannot continue, the knowledge base over a file it cannot read, the exports and figures over an
episode they cannot use), so that a command prints one line, ``<file>: <field>: <what>``, and
no traceback.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import ValidationError


class DatasetError(Exception):
    """A dataset file or folder is missing, unreadable, or not what the layout says.

    ``path`` is the file or folder at fault, ``field`` the field in it (dotted, e.g.
    ``surfaces.pancake_maker.radius``; empty when the whole file is at fault), ``message`` what
    is wrong; ``str(error)`` is ``"<path>: <field>: <message>"``, ready to print to a user.
    """

    def __init__(self, path: str | Path, message: str, field: str = "") -> None:
        super().__init__(str(path), message, field)
        self.path = Path(path)
        self.message = message
        self.field = field

    def __str__(self) -> str:
        where = f"{self.field}: " if self.field else ""
        return f"{self.path}: {where}{self.message}"

    def __reduce__(self) -> tuple[type[DatasetError], tuple[str, str, str]]:
        # Picklable with its subclass, so that an error in a worker process reaches the parent.
        return (type(self), (str(self.path), self.message, self.field))


class EpisodeNameError(DatasetError):
    """A name that denotes no episode of the dataset (the message lists close matches), or
    more than one (an id that several scenarios have)."""


def validation_error(
    path: Path, error: ValidationError, tags: frozenset[str] = frozenset()
) -> DatasetError:
    """The first problem pydantic found in a file, as a DatasetError naming its field.
    ``tags`` are the discriminators of tagged unions, which pydantic puts into the location
    although the file has no such field."""
    first = error.errors()[0]
    field = ".".join(str(part) for part in first["loc"] if part not in tags)
    return DatasetError(path, _message(first), field)


def _message(error: Any) -> str:
    kind, ctx = error["type"], error.get("ctx", {})
    if kind == "missing":
        return "missing"
    if kind == "extra_forbidden":
        return "unknown field"
    if kind == "literal_error":
        return f"is {error.get('input')!r}, expected {ctx.get('expected')}"
    if kind == "union_tag_invalid":
        return f"unknown kind {ctx.get('tag')!r} (expected {ctx.get('expected_tags')})"
    if kind == "value_error":
        return str(ctx.get("error", error["msg"]))
    found = repr(error.get("input"))
    found = found if len(found) <= 60 else found[:57] + "..."
    return f"{error['msg'][0].lower()}{error['msg'][1:]} (found {found})"
