"""Every command that reads a dataset (query, why, info, plot, render, export, replay, studio,
check) meets a bad dataset with one line naming the file and what is wrong; plot, render and
export take every name of an episode (tests/test_episode_names.py runs every command that
takes an episode with every name).

Here because the synthetic dataset of viz_data.py serves all of them: its episodes have raw
data, event graphs and recorded worlds (docs/dataset.md). `vrdemo replay` meets each fault
before it simulates anything; `vrdemo check` names every bad file (the synthetic episodes'
step grids are not a recorder's, so it names more) and exits with 1.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.dataset import world_digest
from vrdemo.viz import PlotRequest, make_plot

runner = CliRunner()
EPISODE = "pancake_000001"
IRI = f"http://vrdemo.org/kb/log#{EPISODE}"
NAMES = [
    ("000001", ["--scenario", "pancake"]),
    ("1", ["--scenario", "pancake"]),
    (EPISODE, []),
    (f"vrlog:{EPISODE}", []),
    (IRI, []),
]


def run(*args: str) -> tuple[int, str]:
    result = runner.invoke(app, list(args))
    return result.exit_code, result.stdout + result.stderr


@pytest.mark.parametrize(("name", "extra"), NAMES)
def test_plot_render_and_export_take_every_name(synthetic, tmp_path, name, extra):
    data, _ = synthetic
    plot = ("plot", "timeline", "--data", str(data), "--out", str(tmp_path / "t.png"))
    code, output = run(*plot, "--episode", name, *extra)
    assert code == 0, output
    scenario = extra[1] if extra else None
    figure, _ = make_plot(
        PlotRequest("timeline", data, tmp_path / "t.png", name, scenario=scenario)
    )
    assert "pancake episode 000001" in figure.figure.axes[0].get_title()
    render = ("render", "--data", str(data), "--out", str(tmp_path / "r.gif"), "--end", "0")
    code, output = run(*render, "--episode", name, *extra)
    assert code == 0 and "wrote" in output, output
    events = tmp_path / "e.parquet"
    code, output = run(
        "export", "events", "--data", str(data), "--out", str(events), "--episode", name, *extra
    )
    assert code == 0, output
    assert set(pq.read_table(events).column("episode").to_pylist()) == {IRI}


def commands(data: Path, out: Path) -> dict[str, list[str]]:
    """Each command over ``data``, drawing or exporting episode pancake_000001."""
    return {
        "query": ["query", str(out / "none.dl"), "--data", str(data), "--goal", "true"],
        "info": ["info", str(data)],
        "plot": [
            "plot",
            "trajectory",
            "--data",
            str(data),
            "--out",
            str(out / "t.png"),
            "--episode",
            EPISODE,
        ],
        "render": [
            "render",
            "--data",
            str(data),
            "--out",
            str(out / "r.gif"),
            "--episode",
            EPISODE,
            "--end",
            "0",
        ],
        "export": ["export", "events", "--data", str(data), "--out", str(out / "e.parquet")],
        "why": ["why", str(out / "none.dl"), "true", "--data", str(data)],
        "replay": ["replay", "--data", str(data), "--episode", EPISODE, "--out", str(out / "r")],
        "studio": ["studio", str(data), "--port", "0", "--rules", str(out)],
        "check": ["check", str(data)],
    }


READS_WORLD = {"plot", "render", "replay", "check"}
EXIT_CODE = {"check": 1}  # check names every fault; the others stop at the first


def folder(data: Path) -> Path:
    return data / "scenario=pancake" / "episode=000001"


def edit_meta(data: Path, change: Callable[[dict], None]) -> Path:
    path = folder(data) / "meta.json"
    meta = json.loads(path.read_text())
    change(meta)
    path.write_text(json.dumps(meta, indent=2))
    return path


def not_a_dataset(data: Path) -> tuple[Path, str]:
    shutil.rmtree(data)
    data.mkdir()
    (data / "notes.txt").write_text("not a dataset")
    return data, "not a vrdemo dataset"


def missing_file(data: Path) -> tuple[Path, str]:
    path = folder(data) / "actions.parquet"
    path.unlink()
    return path, "missing (the episode is incomplete)"


def extra_file(data: Path) -> tuple[Path, str]:
    path = folder(data) / "frames.parquet.bak"
    path.write_bytes(b"")
    return path, "not an episode file"


def dataset_version(data: Path) -> tuple[Path, str]:
    """A dataset of schema 1, which had no actions.parquet: refused, not migrated."""
    path = data / "dataset.json"
    path.write_text(json.dumps(json.loads(path.read_text()) | {"schema_version": 1}))
    return path, "schema_version: 1, but this vrdemo reads schema 3 (and 2 through a migration)"


def meta_version(data: Path) -> tuple[Path, str]:
    """An episode of a later vrdemo's schema."""
    path = edit_meta(data, lambda meta: meta.update(schema_version=7))
    return path, "schema_version: 7, but this vrdemo reads schema 3"


def bad_world(data: Path) -> tuple[Path, str]:
    def change(meta: dict) -> None:
        meta["world"]["objects"]["spatula"]["mass"] = -1.0
        meta["world_sha256"] = world_digest(meta["world"])

    return edit_meta(data, change), "world.objects.spatula.mass: must be > 0"


def edited_world(data: Path) -> tuple[Path, str]:
    path = edit_meta(data, lambda meta: meta["world"]["objects"]["spatula"].update(mass=9.0))
    return path, "world_sha256: does not match the world snapshot"


DATASET_FAULTS = [not_a_dataset, missing_file, extra_file, dataset_version, meta_version]
WORLD_FAULTS = [bad_world, edited_world]  # only the commands that draw the world read it


@pytest.mark.parametrize("fault", DATASET_FAULTS + WORLD_FAULTS, ids=lambda f: f.__name__)
@pytest.mark.parametrize("command", list(commands(Path(), Path())))
def test_a_bad_dataset_is_one_line_naming_the_file(
    synthetic, tmp_path, monkeypatch, fault, command
):
    if fault in WORLD_FAULTS and command not in READS_WORLD:
        pytest.skip(f"{command} does not read the world (the studio: tests/studio)")
    data = Path(
        shutil.copytree(synthetic[0], tmp_path / "data", ignore=shutil.ignore_patterns(".*"))
    )
    (tmp_path / "none.dl").write_text("")
    path, message = fault(data)

    def serving(_: float) -> None:  # a studio that serves a bad dataset stops at once
        raise KeyboardInterrupt

    monkeypatch.setattr("vrdemo.cli.studio.time.sleep", serving)
    code, output = run(*commands(data, tmp_path)[command])
    lines = [" ".join(line.split()) for line in output.splitlines()]
    assert code == EXIT_CODE.get(command, 2), output
    assert any(f"{path}: {message}" in line for line in lines), output
    assert "Traceback" not in output
    assert not (tmp_path / "r").exists()
