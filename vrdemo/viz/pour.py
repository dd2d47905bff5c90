"""Pour trajectories of the bottle's opening for up to 30 episodes, coloured by the pancake's
roundness class (the paper's Fig. 6), and how far the opening drifted in the table plane
while pouring, summarised per class.

Left: the opening's displacement in the table plane from where the pour began; right: its
height over the time since the pour began. The drift of an episode is the largest distance in
the table plane from the opening's starting point (:meth:`PourCase.drift_m`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vrdemo.viz.figures import ROUNDNESS_CLASSES, Plot, class_label, new_figure
from vrdemo.viz.pouring import PourCase

PER_CLASS = 10  # the paper's Fig. 6: 10 episodes of each class, 30 in all


@dataclass(frozen=True)
class Drift:
    """The drift of the episodes drawn in one roundness class, in centimetres."""

    index: int
    count: int
    mean_cm: float
    median_cm: float
    max_cm: float

    def line(self) -> str:
        if not self.count:
            return f"{class_label(self.index)}: no episode"
        return (
            f"{class_label(self.index)}: {self.count} episodes, drift mean {self.mean_cm:.1f} cm,"
            f" median {self.median_cm:.1f} cm, max {self.max_cm:.1f} cm"
        )


def drift_by_class(cases: list[PourCase]) -> list[Drift]:
    result = []
    for index in range(len(ROUNDNESS_CLASSES)):
        cm = np.array([c.drift_m() * 100 for c in cases if c.roundness_class == index])
        if len(cm):
            result.append(
                Drift(index, len(cm), float(cm.mean()), float(np.median(cm)), float(cm.max()))
            )
        else:
            result.append(Drift(index, 0, float("nan"), float("nan"), float("nan")))
    return result


def pick(cases: list[PourCase], per_class: int = PER_CLASS) -> list[PourCase]:
    """Up to ``per_class`` episodes of each class, in selection order."""
    taken = [0] * len(ROUNDNESS_CLASSES)
    chosen = []
    for case in cases:
        if taken[case.roundness_class] < per_class and len(case.opening):
            taken[case.roundness_class] += 1
            chosen.append(case)
    return chosen


def plot_pour(cases: list[PourCase], per_class: int = PER_CLASS) -> Plot:
    drawn = sorted(pick(cases, per_class), key=lambda c: c.roundness_class)  # legend order
    drifts = drift_by_class(drawn)
    figure = new_figure(12, 5.2)
    plane, height = figure.subplots(1, 2, width_ratios=(1, 1.3))
    labelled: set[int] = set()
    for case in drawn:
        index = case.roundness_class
        colour = ROUNDNESS_CLASSES[index][2]
        label = None if index in labelled else drifts[index].line().split(":", 1)[0]
        labelled.add(index)
        points = case.opening.points
        moved = (points[:, :2] - points[0, :2]) * 100
        plane.plot(moved[:, 0], moved[:, 1], color=colour, linewidth=1, alpha=0.8, label=label)
        height.plot(
            case.opening.t - case.start,
            points[:, 2],
            color=colour,
            linewidth=1,
            alpha=0.8,
            label=label,
        )
    plane.plot([0], [0], marker="o", color="k", linestyle="none", label="start of the pour")
    plane.set_aspect("equal", adjustable="datalim")
    plane.set_xlabel("Δx from the start of the pour (cm)")
    plane.set_ylabel("Δy from the start of the pour (cm)")
    plane.set_title("bottle opening in the table plane")
    plane.grid(alpha=0.3)
    plane.legend(fontsize=8, loc="best")
    height.set_xlabel("time since the pour began (s)")
    height.set_ylabel("height of the bottle opening z (m)")
    height.set_title("bottle opening height")
    height.grid(alpha=0.3)
    summary = "drift of the bottle opening in the table plane (largest distance from the start):"
    figure.supxlabel("\n".join([summary, *(d.line() for d in drifts)]), fontsize=9)
    figure.suptitle(f"Pour trajectories of {len(drawn)} episodes by pancake roundness")
    notes = [d.line() for d in drifts]
    if len(drawn) < len(cases):
        notes.append(
            f"{len(cases) - len(drawn)} more episodes not drawn (at most {per_class} per class)"
        )
    return Plot(figure, notes=notes)
