"""The sauce before and after spreading, with the path of the spoon's head (the paper's Fig. 7),
seen from above over the dough.

The interval is the selection's ``Start`` and ``End``; by default the spreading of
rules/pizza.dl (``smear_sauce_before``: the spoon's contacts with the dough before the first
topping), else the whole grasp of the spoon.
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Circle

from vrdemo.kb import KnowledgeBase
from vrdemo.sim.spec import Cylinder, WorldSpec
from vrdemo.viz.bodies import BodyPoint, group_of_class, model_of_class, paths, tool_part
from vrdemo.viz.errors import WorldMismatch
from vrdemo.viz.figures import Plot, new_figure
from vrdemo.viz.selection import Selected

SPREAD_INTERVAL = (
    "( grasp_spoon(Ep, G, _, _), first_topping(Ep, G, F), smear_sauce_before(Ep, G, F, Start, End)"
    " -> true ; grasp_spoon(Ep, _, Start, End) -> true )"
)
ARROWS = 20


def sauce_parts(spec: WorldSpec) -> tuple[str, BodyPoint, str]:
    """The sauce group, the spoon's head and the dough of a pizza world."""
    if spec.assists.spoon is None:
        raise WorldMismatch(f"world {spec.name}: no spoon assist names the spoon")
    spoon = spec.assists.spoon
    return (
        group_of_class(spec, "knowrob:Sauce"),
        tool_part(spec, spoon.tool, spoon.tool_part),
        model_of_class(spec, "knowrob:Pizza"),
    )


def plot_sauce(kb: KnowledgeBase, selected: Selected, spec: WorldSpec) -> Plot:
    group, head, dough = sauce_parts(spec)
    episode = selected.episode
    start, end = selected.number("Start"), selected.number("End")
    raw = kb.raw()
    before, after = raw.particles_at([(episode, group, start), (episode, group, end)])
    path = paths(kb, [(episode, head, start, end)])[0]
    dough_pose = raw.poses_at([(episode, dough, "base", start)])[0]
    figure = new_figure(7, 6.5)
    axes = figure.add_subplot()
    shape = spec.objects[dough].shape
    if dough_pose is not None and isinstance(shape, Cylinder):
        axes.add_patch(
            Circle(
                (float(dough_pose[0]), float(dough_pose[1])),
                shape.radius,
                facecolor=spec.objects[dough].color[:3],
                alpha=0.5,
                edgecolor="0.4",
                label=f"{dough} (r = {shape.radius * 100:g} cm)",
            )
        )
    axes.scatter(
        before[:, 1],
        before[:, 2],
        s=14,
        color="tab:blue",
        alpha=0.7,
        label=f"{group} at {start:.2f} s (before spreading)",
    )
    axes.scatter(
        after[:, 1],
        after[:, 2],
        s=14,
        color="tab:red",
        alpha=0.7,
        label=f"{group} at {end:.2f} s (after spreading)",
    )
    if len(path) > 1:
        xy = path.points[:, :2]
        axes.plot(xy[:, 0], xy[:, 1], color="k", linewidth=1, label=f"{head.name} path")
        every = max(1, len(path) // ARROWS)
        step = np.diff(xy, axis=0)[::every]
        length = np.linalg.norm(step, axis=1, keepdims=True)
        direction = np.divide(step, length, out=np.zeros_like(step), where=length > 0)
        axes.quiver(
            xy[:-1:every, 0],
            xy[:-1:every, 1],
            direction[:, 0],
            direction[:, 1],
            color="0.2",
            scale=25,
            width=0.004,
            label="direction of the spoon head",
        )
    axes.set_aspect("equal", adjustable="datalim")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.grid(alpha=0.3)
    axes.legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.0, -0.1), ncols=2)
    axes.set_title(f"Sauce spreading, pizza episode {episode.id}: {start:.2f}–{end:.2f} s")
    notes = [
        f"{len(before)} {group} particles before, {len(after)} after; "
        f"{len(path)} poses of {head.name}"
    ]
    return Plot(figure, notes=notes)
