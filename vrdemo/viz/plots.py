"""`vrdemo plot KIND`: open a dataset, select what to draw, draw it, write the files.

The knowledge base gets the rules of every scenario in the dataset (rules/<scenario>.dl) and
any extra rule files, so that a ``--goal`` can use their predicates.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from vrdemo.kb import KnowledgeBase
from vrdemo.outputs import refuse_overlap, write_denied
from vrdemo.recorded_world import episode_world, episode_worlds
from vrdemo.viz.bodies import BodyPoint
from vrdemo.viz.errors import OutputError, SelectionError
from vrdemo.viz.figures import Plot, save
from vrdemo.viz.pour import plot_pour
from vrdemo.viz.pouring import batter_group, pour_cases
from vrdemo.viz.sauce import SPREAD_INTERVAL, plot_sauce
from vrdemo.viz.selection import Selected, Selection, complete, select
from vrdemo.viz.shapes import plot_shapes
from vrdemo.viz.timeline import plot_timeline
from vrdemo.viz.trajectory import TOOL_INTERVALS, WHOLE_EPISODE, plot_trajectory, tool_and_group

RULES = Path(__file__).resolve().parents[2] / "rules"
KINDS = ("timeline", "trajectory", "shapes", "pour", "sauce")
#: The scenario a figure of many episodes, or of one scenario's task, is about.
SCENARIO_OF = {"shapes": "pancake", "pour": "pancake", "sauce": "pizza"}


@dataclass
class PlotRequest:
    kind: str
    data: Path
    out: Path
    episode: str | None = None
    goal: str | None = None
    rules: list[Path] = field(default_factory=list)
    world: Path | None = None  # a world file to draw in (default: the episode's recorded world)
    model: str | None = None  # trajectory: follow this model instead of the scenario's tool
    link: str = "base"
    scenario: str | None = None  # which scenario's episode --episode names, when ids repeat


def open_knowledge_base(data: Path, extra_rules: list[Path]) -> KnowledgeBase:
    kb = KnowledgeBase.open(data)
    for scenario in sorted({e.scenario for e in kb.episodes.values()}):
        if (RULES / f"{scenario}.dl").is_file():
            kb.consult(RULES / f"{scenario}.dl")
    for path in extra_rules:
        kb.consult(path)
    return kb


def make_plot(request: PlotRequest) -> tuple[Plot, list[Path]]:
    """Draw the figure a request asks for and write it; returns the figure and the files."""
    if request.kind not in KINDS:
        raise SelectionError(f"unknown plot {request.kind!r}; the plots are {', '.join(KINDS)}")
    refuse_overlap(request.out, request.data)
    if (denied := write_denied(request.out)) is not None:
        raise OutputError(f"{request.out}: cannot be written: {denied}")
    kb = open_knowledge_base(request.data, request.rules)
    plot = draw(kb, request)
    return plot, save(plot, request.out)


def draw(kb: KnowledgeBase, request: PlotRequest) -> Plot:
    scenario = SCENARIO_OF.get(request.kind, request.scenario)
    if request.kind in ("shapes", "pour"):
        selection = select(kb, scenario, request.episode, request.goal)
        worlds = episode_worlds([s.episode for s in selection.chosen], request.world)
        cases, selection = pour_cases(kb, selection, worlds)
        plot = (
            plot_shapes(kb, cases, batter_group(worlds.values()))
            if request.kind == "shapes"
            else plot_pour(cases)
        )
        plot.notes[:0] = selection.notes()
        return plot
    selected, notes = one_episode(kb, request, scenario)
    if request.kind == "timeline":
        plot = plot_timeline(kb, selected)
    elif request.kind == "trajectory":
        plot = trajectory(kb, request, selected)
    else:
        spec = episode_world(selected.episode, request.world)
        selected = only(
            complete(
                kb, one(selected), ("Start", "End"), SPREAD_INTERVAL, "the spoon is never grasped"
            )
        )
        plot = plot_sauce(kb, selected, spec)
    plot.notes[:0] = notes
    return plot


def trajectory(kb: KnowledgeBase, request: PlotRequest, selected: Selected) -> Plot:
    scenario = selected.episode.scenario
    spec = episode_world(selected.episode, request.world)
    model = None if request.model is None else BodyPoint(request.model, request.link)
    point, group = tool_and_group(spec, model)
    interval = TOOL_INTERVALS.get(scenario, WHOLE_EPISODE) if model is None else WHOLE_EPISODE
    why = f"no interval for {point.name}"
    selected = only(complete(kb, one(selected), ("Start", "End"), interval, why))
    return plot_trajectory(kb, selected, point, group)


def one_episode(
    kb: KnowledgeBase, request: PlotRequest, scenario: str | None
) -> tuple[Selected, list[str]]:
    """The one episode a figure of one episode draws: the first the goal selects."""
    if request.episode is None and request.goal is None:
        raise SelectionError(
            f"the {request.kind} plot draws one episode: give --episode ID or a --goal binding Ep"
        )
    selection = select(kb, scenario, request.episode, request.goal)
    chosen = selection.chosen
    notes = []
    if len(chosen) > 1:
        notes.append(
            f"the goal selects {len(chosen)} episodes; drawing the first, {chosen[0].episode.name}"
        )
    return chosen[0], notes


def one(selected: Selected) -> Selection:
    return Selection([selected])


def only(selection: Selection) -> Selected:
    return selection.chosen[0]
