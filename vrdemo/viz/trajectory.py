"""The path of a model's point over an interval, with the body's orientation as arrows, and a
particle group at a few instants of it (the paper's Fig. 4: the spatula's blade while sliding
under the pancake and flipping it, its normal as arrows, the pancake's particles).

The interval is the selection's ``Start`` and ``End``; by default, for the pancake, from the
spatula's sliding under the pancake (else its grasp) to the spatula's release.
"""

from __future__ import annotations

import numpy as np

from vrdemo.kb import KnowledgeBase
from vrdemo.sim.spec import WorldSpec
from vrdemo.viz.bodies import BodyPoint, paths, tool_part
from vrdemo.viz.errors import WorldMismatch
from vrdemo.viz.figures import Plot, new_figure
from vrdemo.viz.selection import Selected

ARROW_LENGTH_M = 0.03

#: The interval each scenario's tool is drawn over, given Ep (rules/<scenario>.dl).
TOOL_INTERVALS = {
    "pancake": "( grasp_spatula(Ep, G, GraspStart, End) ->"
    " ( slide_under(Ep, G, _, S) -> Start = S ; Start = GraspStart ) )",
    "pizza": "( grasp_spoon(Ep, _, Start, End) -> true )",
}
WHOLE_EPISODE = "episode_end(Ep, End), Start = 0.0"


def tool_and_group(spec: WorldSpec, model: BodyPoint | None = None) -> tuple[BodyPoint, str | None]:
    """The world's tool head (from its assists), or ``model`` when given, and the particle
    group the tool works on (None in a world without a tool assist)."""
    if spec.assists.pancake is not None:
        a = spec.assists.pancake
        return model or tool_part(spec, a.tool, a.tool_part), a.group
    if spec.assists.spoon is not None:
        s = spec.assists.spoon
        sauce = [n for n, g in spec.particles.items() if g.cls == "knowrob:Sauce"]
        return model or tool_part(spec, s.tool, s.tool_part), sauce[0] if len(sauce) == 1 else None
    if model is not None:
        return model, None
    raise WorldMismatch(
        f"world {spec.name}: no tool assist names a tool to draw: name the model to draw"
        f" (vrdemo plot trajectory --model NAME, and --link; here {', '.join(model_names(spec))})"
    )


def model_names(spec: WorldSpec) -> list[str]:
    """The models of a world whose paths can be drawn: its objects and the hand."""
    return [*sorted(spec.objects), "hand"]


def instants(start: float, end: float, count: int) -> list[float]:
    return [float(t) for t in np.linspace(start, end, count)] if count > 1 else [start]


def plot_trajectory(
    kb: KnowledgeBase,
    selected: Selected,
    point: BodyPoint,
    group: str | None,
    particle_instants: int = 6,
    arrows: int = 24,
) -> Plot:
    episode = selected.episode
    start, end = selected.number("Start"), selected.number("End")
    path = paths(kb, [(episode, point, start, end)])[0]
    figure = new_figure(7.5, 6.5)
    axes = figure.add_subplot(projection="3d")
    drawn = [path.points] if len(path) else []
    if len(path):
        axes.plot(*path.points.T, color="tab:blue", label=f"{point.name} path")
        every = max(1, len(path) // arrows)
        tips = path.points[::every]
        direction = path.axes[::every] * ARROW_LENGTH_M
        axes.quiver(
            *tips.T,
            *direction.T,
            color="tab:cyan",
            linewidth=0.8,
            label=f"{point.model} up axis ({ARROW_LENGTH_M * 100:g} cm)",
        )
    if group is not None and particle_instants > 0:
        times = instants(start, end, particle_instants)
        clouds = kb.raw().particles_at([(episode, group, t) for t in times])
        shades = np.linspace(0.35, 1.0, len(times))
        for t, cloud, shade in zip(times, clouds, shades, strict=True):
            if not len(cloud):
                continue
            axes.scatter(
                *cloud[:, 1:4].T, s=4, color=(shade, 0.1, 0.1), label=f"{group} at {t:.2f} s"
            )
            drawn.append(cloud[:, 1:4])
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_zlabel("z (m)")
    if drawn:
        equal_aspect(axes, np.vstack(drawn))
    axes.set_title(
        f"{episode.scenario} episode {episode.id}: {point.name}, {start:.2f}–{end:.2f} s",
        fontsize=10,
    )
    axes.legend(loc="upper left", fontsize=7)
    notes = [f"{len(path)} poses of {point.name} between {start:.2f} s and {end:.2f} s"]
    return Plot(figure, notes=notes)


def equal_aspect(axes: object, points: np.ndarray) -> None:
    """Same scale on the three axes, so that arrows and shapes are not distorted."""
    low, high = points.min(axis=0), points.max(axis=0)
    centre, half = (low + high) / 2, max(float((high - low).max()) / 2, 0.02)
    axes.set_xlim(centre[0] - half, centre[0] + half)  # type: ignore[attr-defined]
    axes.set_ylim(centre[1] - half, centre[1] + half)  # type: ignore[attr-defined]
    axes.set_zlim(centre[2] - half, centre[2] + half)  # type: ignore[attr-defined]
