"""Errors of the knowledge base that name the file at fault."""

from __future__ import annotations

from pathlib import Path


class DatasetError(Exception):
    """A dataset file is missing, unreadable or not valid RDF.

    ``path`` is the file at fault, ``message`` says what is wrong with it; ``str(error)`` is
    ``"<path>: <message>"``, ready to print to a user without a traceback.
    """

    def __init__(self, path: str | Path, message: str) -> None:
        super().__init__(str(path), message)
        self.path = Path(path)
        self.message = message

    def __str__(self) -> str:
        return f"{self.path}: {self.message}"
