"""Every command that reads a dataset, run in-process over one dataset, for the tests that
ask all of them the same question (tests/test_permissions.py, tests/test_readers_agree.py)."""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterable
from pathlib import Path

import pytest
from typer.testing import CliRunner

SAMPLE = Path(__file__).resolve().parents[1] / "data" / "sample"
EPISODE = "scenario=pancake/episode=000001"
OTHER = "scenario=pizza/episode=000000"

Outcome = tuple[int, str, str | None]
"""A command's exit code, its output, and the name of an exception it ended with that is no
clean exit (None when it ended cleanly)."""


def sample_dataset(root: Path, stamped: bool = True) -> Path:
    """The dataset the commands are run over: EPISODE (pancake 000001, which they name) and
    OTHER (pizza 000000) of data/sample, copied to ``root``; with ``stamped`` False, without
    the file stamps in their meta.json, as vrdemo recorded before it stamped files (readers
    then check the tables' footers where they check a stamp's size otherwise)."""
    if not (SAMPLE / "dataset.json").is_file():
        pytest.skip("data/sample is not in this checkout")
    for episode in (EPISODE, OTHER):
        shutil.copytree(SAMPLE / episode, root / episode)
        if not stamped:
            unstamp(root / episode)
    shutil.copy(SAMPLE / "dataset.json", root)
    return root


def unstamp(episode: Path) -> None:
    """Take the file stamps out of an episode's meta.json (as recorded before vrdemo wrote
    them)."""
    meta_path = episode / "meta.json"
    meta = json.loads(meta_path.read_text())
    for stamp in ("files", "meta_sha256"):
        meta.pop(stamp, None)
    meta_path.write_text(json.dumps(meta, indent=2))


def commands(root: Path, scratch: Path, out: Path) -> dict[str, list[str]]:
    """Each command's arguments, by a short name, over the dataset at ``root`` (with
    episode pancake 000001), writing into ``out``; rule files go into ``scratch``."""
    rdf, raw = scratch / "rdf.dl", scratch / "raw.dl"
    rdf.write_text("?- rdf_has(Ep, rdf:type, knowrob:'RobotExperiment').\n")
    raw.write_text(
        "?- rdf_has(Ep, rdf:type, knowrob:'RobotExperiment'), pose_at(Ep, hand, 1.0, P).\n"
        "?- particle_count(vrlog:pancake_000001, batter, 5.0, N).\n"
    )
    data = ["--data", str(root)]
    one = [*data, "--episode", "000001", "--scenario", "pancake"]
    pancake = [*data, "--scenario", "pancake", "--force", "--out"]
    return {
        "info": ["info", str(root)],
        "query": ["query", str(rdf), *data],
        "query-raw": ["query", str(raw), *data],
        "events": ["export", "events", *data, "--force", "--out", str(out / "e.parquet")],
        "triples": ["export", "triples", *data, "--force", "--out", str(out / "t.nt")],
        "lerobot": ["export", "lerobot", *pancake, str(out / "le")],
        "robomimic": ["export", "robomimic", *pancake, str(out / "r.hdf5")],
        "neem": ["export", "neem", *pancake, str(out / "neem")],
        "timeline": ["plot", "timeline", *one, "--out", str(out / "t.png")],
        "shapes": ["plot", "shapes", *data, "--out", str(out / "s.png")],
        "render": ["render", *one, "--end", "0.2", "--out", str(out / "r.gif")],
        "frames": ["render", *one, "--end", "0.2", "--out", str(out / "frames")],
        "check": ["check", str(root)],
    }


def run(args: list[str]) -> Outcome:
    from vrdemo.cli import app

    result = CliRunner().invoke(app, args)
    unexpected = result.exception is not None and not isinstance(result.exception, SystemExit)
    return result.exit_code, result.output, type(result.exception).__name__ if unexpected else None


def studio(root: Path) -> Outcome:
    """What the studio does with the dataset: its data opened (as before it serves), every
    episode's replay built (as its page asks for them); a refusal is what the page shows."""
    from vrdemo.dataset import DatasetError
    from vrdemo.kb import KnowledgeBase
    from vrdemo.studio.episodes import ReplayError, StudioData

    try:
        data = StudioData(root, KnowledgeBase.open(root))
        for key in data.episodes:
            data.replay(key)
    except (DatasetError, ReplayError) as error:
        return 2, str(error), None
    except Exception as error:  # what the tests report
        return 1, str(error), type(error).__name__
    return 0, "", None


def every_command(
    root: Path, scratch: Path, out: Path, skip: Iterable[str] = ()
) -> dict[str, Outcome]:
    """Every command's outcome over the dataset at ``root``, the studio's too (``studio``),
    but those named in ``skip``."""
    skipped = set(skip)
    outcomes = {
        name: run(args)
        for name, args in commands(root, scratch, out).items()
        if name not in skipped
    }
    return outcomes if "studio" in skipped else outcomes | {"studio": studio(root)}
