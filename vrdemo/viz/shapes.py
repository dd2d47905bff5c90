"""Pancake shapes seen from above, one row per roundness class (the paper's Fig. 5), with the
path of the bottle's opening while pouring and the bottle's axis as arrows.

The particles drawn are those ``pancake_roundness`` measured: the pancake of rules/pancake.dl
(``pancake_model/1``: the batter on the maker) at the instant ``T`` of the selection (by
default when the spatula is taken up).
"""

from __future__ import annotations

import numpy as np

from vrdemo.kb import KnowledgeBase
from vrdemo.viz.figures import ROUNDNESS_CLASSES, Plot, class_label, new_figure
from vrdemo.viz.pouring import PARTICLES, PourCase
from vrdemo.viz.selection import Selection, complete

ARROWS = 8  # per pour path


def pancake_particles(kb: KnowledgeBase, cases: list[PourCase]) -> dict[str, np.ndarray]:
    """The particles ``pancake_roundness`` measured for each case (id, x, y, z), by episode."""
    if not cases:
        return {}
    measured = complete(
        kb, Selection([c.selected for c in cases]), ("Points",), PARTICLES, "no pancake"
    )
    return {s.episode.iri: np.array(s.values["Points"], dtype=np.float64) for s in measured.chosen}


def plot_shapes(kb: KnowledgeBase, cases: list[PourCase], group: str, per_class: int = 4) -> Plot:
    rows: list[list[PourCase]] = [[] for _ in ROUNDNESS_CLASSES]
    for case in cases:
        if len(rows[case.roundness_class]) < per_class:
            rows[case.roundness_class].append(case)
    columns = max(1, max(len(r) for r in rows))
    drawn = [c for row in rows for c in row]
    clouds = pancake_particles(kb, drawn)
    figure = new_figure(2.6 * columns + 1.0, 2.6 * len(rows) + 0.6)
    grid = figure.subplots(len(rows), columns, squeeze=False)
    for r, row in enumerate(rows):
        colour = ROUNDNESS_CLASSES[r][2]
        grid[r][0].set_ylabel(f"{class_label(r)}\ny (m)")
        for c in range(columns):
            axes = grid[r][c]
            axes.set_aspect("equal", adjustable="datalim")
            axes.set_xlabel("x (m)", fontsize=8)
            axes.tick_params(labelsize=7)
            if c >= len(row):
                axes.text(
                    0.5,
                    0.5,
                    "no episode",
                    ha="center",
                    va="center",
                    transform=axes.transAxes,
                    color="0.5",
                )
                axes.set_xticks([])
                axes.set_yticks([])
                continue
            case = row[c]
            cloud = clouds.get(case.selected.episode.iri, np.empty((0, 4)))
            axes.scatter(cloud[:, 1], cloud[:, 2], s=5, color=colour, label=f"{group} particles")
            path = case.opening
            if len(path):
                axes.plot(
                    path.points[:, 0],
                    path.points[:, 1],
                    color="k",
                    linewidth=1,
                    label="bottle opening while pouring",
                )
                every = max(1, len(path) // ARROWS)
                tips, arrows = path.points[::every], path.axes[::every]
                axes.quiver(
                    tips[:, 0],
                    tips[:, 1],
                    arrows[:, 0],
                    arrows[:, 1],
                    color="tab:cyan",
                    scale=12,
                    width=0.006,
                    label="bottle axis (out of the opening)",
                )
            axes.set_title(
                f"{case.selected.episode.id}: roundness {case.roundness:.2f}", fontsize=8
            )
    handles, labels = next(
        (a.get_legend_handles_labels() for row in grid for a in row if a.collections), ([], [])
    )
    if handles:
        figure.legend(handles, labels, loc="outside lower center", ncols=3, fontsize=8)
    figure.suptitle(f"Pancakes from above by roundness ({len(drawn)} of {len(cases)} episodes)")
    counts = ", ".join(
        f"{class_label(i)}: {sum(1 for c in cases if c.roundness_class == i)}"
        for i in range(len(ROUNDNESS_CLASSES))
    )
    return Plot(figure, vector=False, notes=[f"episodes per class: {counts}"])
