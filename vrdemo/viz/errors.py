"""Errors of plotting and rendering that are the user's to mend; ``str(error)`` says what."""

from __future__ import annotations


class VizError(Exception):
    """A figure or render that cannot be made as asked."""


class SelectionError(VizError):
    """A selection that draws nothing: an unknown episode, a goal without answers or without
    ``Ep``."""


class OutputError(VizError):
    """An output path that cannot be written as asked, or a missing optional writer."""


class WorldMismatch(VizError):
    """The world file does not name what a figure draws (a container's opening, a tool)."""
