"""Each figure from a dataset: written, non-empty, with the series the data call for."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from viz_data import LEFT_IN_BOTTLE, PANCAKES, PARTICLES

from vrdemo.dataset import Episode, EpisodeNameError
from vrdemo.kb import KnowledgeBase
from vrdemo.recorded_world import episode_worlds
from vrdemo.viz import PlotRequest, SelectionError, make_plot
from vrdemo.viz.plots import open_knowledge_base
from vrdemo.viz.pouring import pour_cases
from vrdemo.viz.render import Camera, render_episode
from vrdemo.viz.selection import select
from vrdemo.viz.timeline import episode_events


def plot(kind: str, data: Path, out: Path, **options: object) -> tuple[object, list[Path]]:
    figure, files = make_plot(PlotRequest(kind, data, out, **options))  # type: ignore[arg-type]
    for file in files:
        assert file.is_file() and file.stat().st_size > 1000
    return figure, files


def test_timeline_has_one_row_of_bars_per_event_class_and_objects(synthetic, tmp_path):
    data, _ = synthetic
    figure, files = plot("timeline", data, tmp_path / "t.png", episode="000001")
    assert [f.suffix for f in files] == [".png", ".svg"]
    (axes,) = figure.figure.axes
    assert len(axes.collections) == 5  # grasp bottle, grasp spatula, pour, two contacts
    assert [t.get_text() for t in axes.get_yticklabels()] == [
        "GraspingSomething: batter_bottle",
        "GraspingSomething: spatula",
        "ParticleTranslation: batter_bottle – batter",
        "TouchingSituation: batter – pancake_maker",
        "TouchingSituation: batter – spatula",
    ]
    bars = axes.collections[0].get_paths()
    assert len(bars) == 1 and np.allclose(bars[0].get_extents().x0, 1.0)
    legend = [t.get_text() for t in axes.get_legend().get_texts()]
    assert legend == ["GraspingSomething", "ParticleTranslation", "TouchingSituation"]
    assert axes.get_xlabel() == "simulation time (s)"


def test_timeline_shades_the_interval_a_goal_binds(synthetic, tmp_path):
    data, _ = synthetic
    figure, _ = plot(
        "timeline",
        data,
        tmp_path / "t.png",
        goal="grasp_spatula(Ep, G, _, _), slide_under(Ep, G, _, Start), End = 9.5",
    )
    (axes,) = figure.figure.axes
    assert "selected interval" in [t.get_text() for t in axes.get_legend().get_texts()]
    assert "the goal selects 4 episodes; drawing the first, pancake_000000" in figure.notes


def test_trajectory_draws_the_path_arrows_and_particles(synthetic, tmp_path):
    data, _ = synthetic
    figure, _ = plot("trajectory", data, tmp_path / "t.png", episode="2")
    (axes,) = figure.figure.axes
    assert len(axes.lines) == 1  # the blade's path, 8 s (sliding under) to 10 s (release)
    path = np.array(axes.lines[0].get_data_3d())
    assert path.shape == (3, 21)
    # the quiver and six particle clouds
    assert len(axes.collections) == 7
    assert figure.notes == ["21 poses of spatula blade between 8.00 s and 10.00 s"]
    assert axes.get_zlabel() == "z (m)"


def test_trajectory_of_the_spoon_head_with_the_sauce(synthetic, tmp_path):
    data, world = synthetic
    figure, _ = plot(
        "trajectory", data, tmp_path / "t.png", episode="0", scenario="pizza", world=world
    )
    (axes,) = figure.figure.axes
    assert len(axes.lines) == 1 and len(axes.collections) == 7
    assert figure.notes == ["61 poses of spoon head between 5.00 s and 11.00 s"]


def test_trajectory_of_another_model_over_a_goal_interval(synthetic, tmp_path):
    data, _ = synthetic
    figure, _ = plot(
        "trajectory",
        data,
        tmp_path / "t.png",
        episode="0",
        scenario="pancake",
        model="batter_bottle",
        goal="pour_batter(Ep, _, Start, End)",
    )
    (axes,) = figure.figure.axes
    x, _, _ = axes.lines[0].get_data_3d()
    # the interval the goal binds, as it is: the pour event, half a second of the 3 s drift
    assert np.isclose(x[-1] - x[0], PANCAKES[0].drift * 0.5 / 3.0, atol=1e-5)


def test_shapes_put_each_pancake_in_its_roundness_row(synthetic, tmp_path):
    data, _ = synthetic
    figure, files = plot("shapes", data, tmp_path / "s.png")
    assert [f.suffix for f in files] == [".png"]  # particle clouds: no SVG
    grid = np.array(figure.figure.axes).reshape(3, 2)
    drawn = [[len(a.collections) > 0 for a in row] for row in grid]
    assert drawn == [[True, False], [True, False], [True, True]]
    titles = [a.get_title().split(": roundness ") for a in grid.flat if a.get_title()]
    assert [episode for episode, _ in titles] == ["000000", "000001", "000002", "000003"]
    for (_, shown), case in zip(titles, PANCAKES, strict=True):
        assert abs(float(shown) - case.roundness) < 0.08  # 60 particles: nearly exact
    assert len(grid[0][0].lines) == 1  # the bottle opening's path
    # the pancake's particles only, as pancake_roundness measured them: not those in the bottle
    assert len(grid[0][0].collections[0].get_offsets()) == PARTICLES - LEFT_IN_BOTTLE


def test_pour_colours_each_episode_by_class_and_measures_the_drift(synthetic, tmp_path):
    data, _ = synthetic
    figure, _ = plot("pour", data, tmp_path / "p.png")
    plane, height = figure.figure.axes
    assert len(height.lines) == len(PANCAKES)
    assert len(plane.lines) == len(PANCAKES) + 1  # and the start marker
    colours = [line.get_color() for line in height.lines]
    assert colours == ["tab:red", "tab:blue", "tab:green", "tab:green"]
    assert figure.notes == [
        "roundness 0–0.25: 1 episodes, drift mean 10.0 cm, median 10.0 cm, max 10.0 cm",
        "roundness 0.25–0.6: 1 episodes, drift mean 4.0 cm, median 4.0 cm, max 4.0 cm",
        "roundness 0.6–1: 2 episodes, drift mean 0.7 cm, median 0.7 cm, max 1.0 cm",
    ]
    assert "drift mean 10.0 cm" in figure.figure.get_supxlabel()


def test_pour_is_drawn_while_the_bottle_is_held_tilted(synthetic, tmp_path):
    data, _ = synthetic
    figure, _ = plot("pour", data, tmp_path / "p.png", episode="1", scenario="pancake")
    _, height = figure.figure.axes
    t, _ = height.lines[0].get_data()
    assert np.isclose(t[0], 0.0) and np.isclose(t[-1], 3.0)  # 2 s to 5 s, not the 0.5 s event


def test_pour_of_the_episodes_a_goal_selects(synthetic, tmp_path):
    data, _ = synthetic
    goal = (
        "episode(Ep), grasp_spatula(Ep, _, T, _),"
        " pancake_model(P), pancake_roundness(Ep, P, T, Roundness), Roundness > 0.5"
    )
    figure, _ = plot("pour", data, tmp_path / "p.png", goal=goal)
    _, height = figure.figure.axes
    assert len(height.lines) == 2


def test_sauce_before_and_after_with_the_spoon_path(synthetic, tmp_path):
    data, world = synthetic
    figure, _ = plot("sauce", data, tmp_path / "s.png", episode="0", world=world)
    (axes,) = figure.figure.axes
    assert len(axes.collections) == 3  # sauce before, after, the spoon's arrows
    assert len(axes.lines) == 1 and len(axes.patches) == 1  # the path, the dough
    before, after = axes.collections[:2]
    assert "6.00 s" in before.get_label() and "8.00 s" in after.get_label()
    assert np.ptp(after.get_offsets()[:, 1]) > 0.09 > np.ptp(before.get_offsets()[:, 1])


@pytest.mark.parametrize(
    ("kind", "options", "message"),
    [
        (
            "timeline",
            {"episode": "000042"},
            "no episode 000042 (5 episodes; close matches: 000002",
        ),
        ("shapes", {"episode": "10"}, "no episode 10 in scenario pancake (4 episodes"),
        ("timeline", {"episode": "0"}, "is in several scenarios (pancake, pizza): name it"),
        ("timeline", {"goal": "episode(Ep), fail"}, "the goal has no answers: episode(Ep), fail"),
        ("pour", {"goal": "X = 1"}, "the goal does not bind Ep to an episode: X = 1"),
        ("pour", {"goal": "Ep = 3"}, "the goal binds Ep to 3, not an episode"),
        ("timeline", {}, "the timeline plot draws one episode: give --episode ID or a --goal"),
        ("sauce", {"goal": "episode(Ep), grasp_spatula(Ep, _, _, _)"}, "selects no pizza episode"),
    ],
)
def test_a_bad_selection_is_a_clear_error(synthetic, tmp_path, kind, options, message):
    data, _ = synthetic
    with pytest.raises((SelectionError, EpisodeNameError)) as error:
        make_plot(PlotRequest(kind, data, tmp_path / "x.png", **options))
    assert message in str(error.value)
    assert not (tmp_path / "x.png").exists()


def test_a_scenario_names_which_episode_an_id_means(synthetic, tmp_path):
    data, _ = synthetic
    figure, _ = plot("timeline", data, tmp_path / "t.png", episode="0", scenario="pizza")
    assert "pizza episode 000000" in figure.figure.axes[0].get_title()


# -- on data/sample, when the repository has it -------------------------------------------
def test_sample_timeline_has_a_row_per_event_class_and_objects(sample, tmp_path):
    kb = KnowledgeBase.open(sample)
    episode = next(iter(kb.episodes.values()))
    figure, _ = plot(
        "timeline", sample, tmp_path / "t.png", episode=episode.id, scenario=episode.scenario
    )
    rows = {e.row for e in episode_events(kb, episode.iri)}
    assert len(figure.figure.axes[0].collections) == len(rows) > 0


def test_sample_pour_draws_an_episode_per_measured_pancake(sample, tmp_path):
    kb = open_knowledge_base(sample, [])
    if not any(e.scenario == "pancake" for e in kb.episodes.values()):
        pytest.skip("data/sample has no pancake episodes")
    figure, _ = plot("pour", sample, tmp_path / "p.png")
    _, height = figure.figure.axes
    drawn = sum(1 for line in figure.notes if "episodes, drift" in line)
    assert 0 < len(height.lines) <= 30 and drawn > 0
    assert {line.get_color() for line in height.lines} <= {"tab:red", "tab:blue", "tab:green"}


def first_episode(data: Path, scenario: str) -> Episode:
    episodes = [e for e in KnowledgeBase.open(data).episodes.values() if e.scenario == scenario]
    if not episodes:
        pytest.skip(f"data/sample has no {scenario} episodes")
    return episodes[0]


def test_sample_trajectory_of_the_spatula(sample, tmp_path):
    episode = first_episode(sample, "pancake")
    figure, _ = plot(
        "trajectory", sample, tmp_path / "t.png", episode=episode.id, scenario="pancake"
    )
    (axes,) = figure.figure.axes
    assert len(axes.lines) == 1 and len(axes.lines[0].get_data_3d()[0]) > 1
    assert 2 <= len(axes.collections) <= 7  # the arrows and up to six particle clouds


def test_sample_shapes_draw_each_class_up_to_four(sample, tmp_path):
    first_episode(sample, "pancake")
    kb = open_knowledge_base(sample, [])
    selection = select(kb, "pancake")
    cases, _ = pour_cases(kb, selection, episode_worlds(s.episode for s in selection.chosen))
    figure, _ = plot("shapes", sample, tmp_path / "s.png")
    per_class = [sum(1 for c in cases if c.roundness_class == k) for k in range(3)]
    drawn = sum(1 for a in figure.figure.axes if a.collections)
    assert drawn == sum(min(4, n) for n in per_class) > 0


def test_sample_sauce(sample, tmp_path):
    episode = first_episode(sample, "pizza")
    figure, _ = plot("sauce", sample, tmp_path / "s.png", episode=episode.id)
    (axes,) = figure.figure.axes
    assert len(axes.collections) == 3 and len(axes.lines) == 1


def test_sample_render_frames(sample, tmp_path):
    episode = first_episode(sample, "pancake")
    files = render_episode(
        sample,
        episode.id,
        tmp_path / "f",
        fps=2,
        camera=Camera(32, 24),
        end=1.0,
        scenario="pancake",
    )
    assert len(files) == 3
