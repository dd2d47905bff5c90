"""What every figure shares: the headless backend, the roundness classes, writing the files.

Figures are built with matplotlib's object interface (``Figure``, never pyplot's global state)
on the Agg backend, so plotting works without a display and figures can be inspected in tests.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from matplotlib.figure import Figure

from vrdemo.viz.errors import OutputError

#: The paper's roundness classes (Fig. 5 and 6): [low, high) and their colours.
ROUNDNESS_CLASSES: tuple[tuple[float, float, str], ...] = (
    (0.0, 0.25, "tab:red"),
    (0.25, 0.6, "tab:blue"),
    (0.6, 1.0, "tab:green"),
)
FORMATS = (".png", ".svg")


@dataclass
class Plot:
    """A finished figure, whether it also suits SVG (few drawn elements), and notes for the
    user (skipped episodes, measured numbers)."""

    figure: Figure
    vector: bool = True
    notes: list[str] = field(default_factory=list)


def roundness_class(value: float) -> int:
    """0, 1 or 2: the class of ROUNDNESS_CLASSES holding ``value`` (1.0 is in the last)."""
    for index, (_, high, _) in enumerate(ROUNDNESS_CLASSES):
        if value < high:
            return index
    return len(ROUNDNESS_CLASSES) - 1


def class_label(index: int) -> str:
    low, high, _ = ROUNDNESS_CLASSES[index]
    return f"roundness {low:g}–{high:g}"


def new_figure(width: float, height: float) -> Figure:
    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def save(plot: Plot, out: Path) -> list[Path]:
    """Write the figure to ``out`` (.png or .svg); a PNG of a vector-friendly figure gets an
    SVG beside it. Returns the files written."""
    if out.suffix.lower() not in FORMATS:
        raise OutputError(f"{out}: the figure is written as .png or .svg, not {out.suffix!r}")
    if not out.parent.is_dir():
        raise OutputError(f"{out}: the folder {out.parent} does not exist")
    written = [out]
    plot.figure.savefig(out)
    if out.suffix.lower() == ".png" and plot.vector:
        svg = out.with_suffix(".svg")
        plot.figure.savefig(svg)
        written.append(svg)
    return written
