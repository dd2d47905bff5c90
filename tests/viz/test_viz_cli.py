"""`vrdemo plot` and `vrdemo render` from the command line: files, messages, exit codes."""

from __future__ import annotations

from typer.testing import CliRunner

from vrdemo.cli import app

runner = CliRunner()


def run(*args: str) -> tuple[int, str, str]:
    result = runner.invoke(app, list(args))
    return result.exit_code, result.stdout, result.stderr


def test_plot_writes_png_and_svg_and_prints_the_drift(synthetic, tmp_path):
    data, _ = synthetic
    code, out, _ = run("plot", "pour", "--data", str(data), "--out", str(tmp_path / "p.png"))
    assert code == 0
    assert "roundness 0–0.25: 1 episodes, drift mean 10.0 cm" in out
    assert (tmp_path / "p.png").is_file() and (tmp_path / "p.svg").is_file()


def test_plot_with_a_goal(synthetic, tmp_path):
    data, _ = synthetic
    code, out, _ = run(
        "plot",
        "trajectory",
        "--data",
        str(data),
        "--out",
        str(tmp_path / "t.png"),
        "--goal",
        "grasp_spatula(Ep, _, Start, End)",
        "--episode",
        "000003",
    )
    assert code == 0, out
    assert "between 7.00 s and 10.00 s" in out


def test_a_bad_selection_exits_2_without_a_traceback(synthetic, tmp_path):
    data, _ = synthetic
    out = str(tmp_path / "x.png")
    for args, message in [
        (("--episode", "9"), "data: no episode 9 (5 episodes"),
        (("--goal", "episode(Ep), fail"), "error: the goal has no answers"),
        (("--goal", "X = 1"), "error: the goal does not bind Ep"),
        (("--goal", "nope(Ep)"), "existence error: unknown predicate nope/1"),
    ]:
        code, _, err = run("plot", "timeline", "--data", str(data), "--out", out, *args)
        assert code == 2, err
        assert message in err and "Traceback" not in err


def test_render_writes_a_gif(synthetic, tmp_path):
    data, _ = synthetic
    out = tmp_path / "e.gif"
    code, text, _ = run(
        "render",
        "--data",
        str(data),
        "--episode",
        "2",
        "--out",
        str(out),
        "--fps",
        "1",
        "--end",
        "2",
        "--width",
        "32",
        "--height",
        "24",
    )
    assert code == 0 and f"wrote {out}" in text


def test_render_of_an_unknown_episode_exits_2(synthetic, tmp_path):
    data, _ = synthetic
    code, _, err = run(
        "render", "--data", str(data), "--episode", "5", "--out", str(tmp_path / "e.gif")
    )
    assert code == 2 and "data: no episode 5 (5 episodes" in err


def test_scenario_tells_which_episode_an_id_means(synthetic, tmp_path):
    data, _ = synthetic
    args = ("plot", "timeline", "--data", str(data), "--out", str(tmp_path / "t.png"))
    code, _, err = run(*args, "--episode", "0")
    assert code == 2 and "is in several scenarios (pancake, pizza)" in err
    assert "pancake_000000 or give its scenario" in " ".join(err.split())
    code, out, _ = run(*args, "--episode", "0", "--scenario", "pizza")
    assert code == 0 and "6 events in 6 rows" in out
