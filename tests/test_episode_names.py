"""Every command option that takes an episode takes all of its names, and lists close matches
for a name that is none (docs/dataset.md "Episode names").

The commands are found in the Typer app, not listed by hand: a new command with an episode
option fails test_every_episode_option_is_exercised until it has a recipe here, and the
recipe runs it with each name. The dataset is two short real episodes, one per scenario,
both with id 000000, so that the folder id needs --scenario and `vrdemo replay` can
re-simulate them.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import typer
from short_task import record_short
from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.cli.export import ExportKind
from vrdemo.kb import KnowledgeBase

STEPS = 120  # one simulated second at dt = 1/120 s
IRI = "http://vrdemo.org/kb/log#pizza_000000"
NAMES = {
    "folder id": ["000000", "--scenario", "pizza"],
    "number": ["0", "--scenario", "pizza"],
    "name": ["pizza_000000"],
    "CURIE": ["vrlog:pizza_000000"],
    "IRI": [IRI],
    "IRI in brackets": [f"<{IRI}>"],
}


@pytest.fixture(scope="module")
def data(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("names") / "data"
    for task in ("pancake", "pizza"):
        record_short(root, task, STEPS, 1, 3)
    return root


def exported_episodes(out: Path) -> set[str]:
    return set(pq.read_table(out).column("episode").to_pylist())


# Each command (or export kind) with an episode option: the arguments that run it over
# `data` into `out` with the episode given by `name`, and a check of what it wrote.
Recipe = Callable[[Path, Path, list[str]], list[str]]
Check = Callable[[Path], None]


def only_pizza_events(out: Path) -> None:
    assert exported_episodes(out) == {IRI}


def one_neem(out: Path) -> None:
    assert [p.name for p in out.iterdir() if p.is_dir()] == ["pizza_000000"]


def one_lerobot_episode(out: Path) -> None:
    assert pq.read_table(out / "meta" / "episodes").num_rows == 1


def one_robomimic_demo(out: Path) -> None:
    import h5py

    with h5py.File(out) as file:
        assert list(file["data"]) == ["demo_0"]


def replayed(out: Path) -> None:
    assert (out / "scenario=pizza" / "episode=000000" / "meta.json").is_file()
    assert not (out / "scenario=pancake").exists()


def exists(out: Path) -> None:
    assert out.exists()


def export(kind: str, suffix: str) -> Recipe:
    return lambda data, out, name: [
        "export",
        kind,
        "-d",
        str(data),
        "-o",
        f"{out}{suffix}",
        "--episode",
        *name,
    ]


RECIPES: dict[str, tuple[Recipe, str, Check]] = {
    "plot": (
        lambda data, out, name: [
            "plot",
            "timeline",
            "-d",
            str(data),
            "-o",
            f"{out}.png",
            "--episode",
            *name,
        ],
        ".png",
        exists,
    ),
    "render": (
        lambda data, out, name: [
            "render",
            "-d",
            str(data),
            "-o",
            f"{out}.gif",
            "--end",
            "0",
            "--episode",
            *name,
        ],
        ".gif",
        exists,
    ),
    "replay": (
        lambda data, out, name: ["replay", "-d", str(data), "--out", str(out), "--episode", *name],
        "",
        replayed,
    ),
    "export events": (export("events", ".parquet"), ".parquet", only_pizza_events),
    "export triples": (export("triples", ".nt"), ".nt", exists),
    "export neem": (export("neem", ""), "", one_neem),
    "export lerobot": (export("lerobot", ""), "", one_lerobot_episode),
    "export robomimic": (export("robomimic", ".hdf5"), ".hdf5", one_robomimic_demo),
}


def episode_options() -> dict[str, list[str]]:
    """Each command of the app with its options that take an episode, by command name."""
    group = typer.main.get_command(app)
    found = {}
    for name, command in group.commands.items():  # type: ignore[attr-defined]
        options = [
            opt
            for param in command.params
            for opt in param.opts
            if "episode" in param.name or "episode" in opt
        ]
        if options:
            found[name] = options
    return found


def test_every_episode_option_is_exercised() -> None:
    options = episode_options()
    recipes = {name.split()[0] for name in RECIPES}
    missing = sorted(set(options) - recipes)
    assert not missing, f"commands with an episode option that no recipe here runs: {missing}"
    assert set(options) == recipes, options
    exported = {name.split()[1] for name in RECIPES if name.startswith("export ")}
    assert exported == {kind.value for kind in ExportKind}


def run(args: list[str]) -> tuple[int, str]:
    result = CliRunner().invoke(app, args)
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    return result.exit_code, result.stdout + result.stderr


@pytest.mark.parametrize("form", list(NAMES))
@pytest.mark.parametrize("command", list(RECIPES))
def test_every_command_takes_every_name(
    data: Path, tmp_path: Path, command: str, form: str
) -> None:
    recipe, suffix, check = RECIPES[command]
    out = tmp_path / "out"
    code, output = run(recipe(data, out, NAMES[form]))
    assert code == 0, output
    check(Path(f"{out}{suffix}"))


@pytest.mark.parametrize("command", list(RECIPES))
def test_a_name_that_is_none_lists_close_matches(data: Path, tmp_path: Path, command: str) -> None:
    recipe, suffix, _ = RECIPES[command]
    out = tmp_path / "out"
    code, output = run(recipe(data, out, ["pizza_00000"]))
    flat = " ".join(output.split())
    assert code == 2 and "no episode pizza_00000" in flat and "close matches: pizza_000000" in flat
    code, output = run(recipe(data, out, ["000000"]))
    flat = " ".join(output.split())
    assert code == 2 and "is in several scenarios (pancake, pizza)" in flat, output
    assert not Path(f"{out}{suffix}").exists()


def test_the_knowledge_base_takes_every_name(data: Path) -> None:
    kb = KnowledgeBase.open(data)
    for form, name in NAMES.items():
        scenario = name[2] if len(name) > 1 else None
        assert kb.episode(name[0], scenario).iri == IRI, form
    [answer] = kb.ask("pose_at(pizza_000000, hand, 0.5, P)")
    assert answer["P"] == kb.ask(f"pose_at('{IRI}', hand, 0.5, P)")[0]["P"]
    with pytest.raises(Exception, match=r"pose_at/4: no episode pizza_00000 \(2 episodes; close"):
        kb.ask("pose_at(pizza_00000, hand, 0.5, P)")


def as_schema_2(data: Path, to: Path) -> Path:
    """A copy of ``data`` as vrdemo recorded it before schema 3: meta.json without its version,
    its demonstrator and its world (the files' stamps, which schema 2 did not have either)."""
    import json
    import shutil

    copy = Path(shutil.copytree(data, to, ignore=shutil.ignore_patterns(".*")))
    info = json.loads((copy / "dataset.json").read_text())
    (copy / "dataset.json").write_text(json.dumps(info | {"schema_version": 2}))
    for path in copy.glob("scenario=*/episode=*/meta.json"):
        meta = json.loads(path.read_text())
        for key in ("schema_version", "demonstrator", "world", "world_sha256", "files"):
            meta.pop(key, None)
        meta.pop("meta_sha256", None)
        path.write_text(json.dumps(meta, indent=2))
    return copy


def test_a_schema_2_dataset_reads_through_the_migration(data: Path, tmp_path: Path) -> None:
    """Every command reads a dataset of schema 2; those that rebuild the scene use the
    checkout's world file of the scenario, and say so; a replay of it is the episode."""
    old = as_schema_2(data, tmp_path / "old")
    (tmp_path / "rules.dl").write_text("")
    code, output = run(["query", str(tmp_path / "rules.dl"), "-d", str(old), "-g", "true"])
    assert code == 0, output
    trajectory = ["plot", "trajectory", "-d", str(old), "-o", str(tmp_path / "t.png")]
    code, output = run([*trajectory, "-e", "pizza_000000", "-g", "Start = 0.0, End = 0.9"])
    assert code == 0 and "keeps no world snapshot (episodes of schema 2" in output, output
    for command in ("plot", "render", "replay", "export events"):
        recipe, suffix, check = RECIPES[command]
        out = tmp_path / command
        code, output = run(recipe(old, out, ["vrlog:pizza_000000"]))
        assert code == 0, output
        check(Path(f"{out}{suffix}"))
        if command in ("render", "replay"):
            assert "keeps no world snapshot (episodes of schema 2" in output, command
    replayed = tmp_path / "replay" / "scenario=pizza" / "episode=000000"
    source = old / "scenario=pizza" / "episode=000000"
    for name in ("frames.parquet", "actions.parquet", "particles.parquet", "events.ttl"):
        assert (replayed / name).read_bytes() == (source / name).read_bytes(), name
    code, output = run(["check", str(old)])
    assert code == 0, output
