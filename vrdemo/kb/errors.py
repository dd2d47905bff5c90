"""The knowledge base's errors over a dataset: the dataset's one DatasetError (vrdemo.dataset),
so that a file the knowledge base cannot read and one the layout refuses are caught alike."""

from __future__ import annotations

from vrdemo.dataset.errors import DatasetError

__all__ = ["DatasetError"]
