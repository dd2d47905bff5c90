"""Atomic output, the rule for an existing OUT, bad selections and bad files, and the command."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from every_command import unstamp
from hand_made import write_info
from typer.testing import CliRunner

import vrdemo.export.lerobot as lerobot_module
from vrdemo.cli import app
from vrdemo.dataset import Dataset, EpisodeNameError
from vrdemo.dataset.atomic import TEMP_SUFFIX
from vrdemo.export import ExportError, export_events, export_lerobot
from vrdemo.kb import DatasetError

runner = CliRunner()


def copy_dataset(dataset: Path, to: Path) -> Path:
    """A copy to break (the source dataset is never changed)."""
    return Path(shutil.copytree(dataset, to / "copy", ignore=shutil.ignore_patterns(".*")))


def first(dataset: Path) -> tuple[str, str]:
    episode = min(Dataset.open(dataset).episodes.values(), key=lambda e: (e.scenario, e.id))
    return episode.scenario, episode.id


def test_a_failure_midway_leaves_nothing_that_looks_complete(
    dataset: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    written = []

    def failing_provenance(episode: object) -> dict[str, object]:
        written.append(len(written))
        if len(written) == 2:
            raise OSError("disk full (simulated)")
        return original(episode)  # type: ignore[arg-type]

    original = lerobot_module.provenance
    monkeypatch.setattr(lerobot_module, "provenance", failing_provenance)
    out = tmp_path / "export"
    with pytest.raises(OSError, match="simulated"):
        export_lerobot(dataset, out, scenario=first(dataset)[0])
    assert written == [0, 1]
    assert list(tmp_path.iterdir()) == []


def test_a_failed_forced_export_keeps_the_old_one(
    dataset: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "events.parquet"
    export_events(dataset, out)
    before = out.read_bytes()

    def broken(*args: object) -> list[object]:
        raise OSError("interrupted (simulated)")

    monkeypatch.setattr("vrdemo.export.events.episode_events", broken)
    with pytest.raises(OSError, match="simulated"):
        export_events(dataset, out, force=True)
    assert out.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["events.parquet"]


def test_an_existing_out_is_refused_unless_forced(dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "export"
    scenario = first(dataset)[0]
    export_lerobot(dataset, out, scenario=scenario)
    with pytest.raises(ExportError, match="--force"):
        export_lerobot(dataset, out, scenario=scenario)
    (out / "stale.txt").write_text("from before")
    export_lerobot(dataset, out, scenario=scenario, force=True)
    assert not (out / "stale.txt").exists()
    assert (out / "meta/info.json").is_file()
    assert [p.name for p in tmp_path.iterdir()] == ["export"]


def test_leftovers_of_a_killed_export_are_removed(dataset: Path, tmp_path: Path) -> None:
    dead = os.getpid() + 1_000_000  # above any pid the kernel hands out here
    leftover = tmp_path / f".export.new.{dead}{TEMP_SUFFIX}"
    (leftover / "meta").mkdir(parents=True)
    export_lerobot(dataset, tmp_path / "export", scenario=first(dataset)[0])
    assert [p.name for p in tmp_path.iterdir()] == ["export"]


def test_bad_selections_are_clear(dataset: Path, tmp_path: Path) -> None:
    scenario, _ = first(dataset)
    with pytest.raises(EpisodeNameError, match="no episode 999999 in scenario"):
        export_lerobot(dataset, tmp_path / "a", scenario=scenario, episodes=["999999"])
    with pytest.raises(EpisodeNameError, match="no scenario 'nosuch'"):
        export_lerobot(dataset, tmp_path / "a", scenario="nosuch")
    with pytest.raises(DatasetError, match="no such dataset folder"):
        export_lerobot(tmp_path / "missing", tmp_path / "a")
    empty = tmp_path / "empty"
    write_info(empty, ["pancake"])
    (empty / "scenario=pancake").mkdir()
    with pytest.raises(ExportError, match="no complete episode"):
        export_events(empty, tmp_path / "a.parquet")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty"]


def test_two_scenarios_need_a_choice(dataset: Path, tmp_path: Path) -> None:
    copy = copy_dataset(dataset, tmp_path)
    scenario, episode_id = first(copy)
    other = copy / "scenario=other" / f"episode={episode_id}"
    shutil.copytree(copy / f"scenario={scenario}" / f"episode={episode_id}", other)
    # The same episode under another scenario: its IRIs renamed in meta.json and events.ttl.
    for name in ("meta.json", "events.ttl"):
        text = (other / name).read_text()
        text = text.replace(f"{scenario}_{episode_id}", f"other_{episode_id}")
        (other / name).write_text(text.replace(f'"scenario": "{scenario}"', '"scenario": "other"'))
    unstamp(other)  # its files are no longer those its stamps record
    info = json.loads((copy / "dataset.json").read_text())
    (copy / "dataset.json").write_text(
        json.dumps(info | {"scenarios": [*info["scenarios"], "other"]})
    )
    with pytest.raises(ExportError, match="--scenario"):
        export_lerobot(copy, tmp_path / "out")
    export_lerobot(copy, tmp_path / "out", scenario="other")
    # An id that two scenarios have names neither: the scenario, or a fuller name, says which.
    with pytest.raises(EpisodeNameError, match="is in several scenarios"):
        export_events(copy, tmp_path / "both.parquet", episodes=[episode_id])
    names = [f"{scenario}_{episode_id}", f"vrlog:other_{episode_id}"]
    summary = export_events(copy, tmp_path / "both.parquet", episodes=names)
    assert summary.by_scenario == {scenario: 1, "other": 1}


def test_a_corrupt_file_is_named(dataset: Path, tmp_path: Path) -> None:
    copy = copy_dataset(dataset, tmp_path)
    scenario, episode_id = first(copy)
    frames = copy / f"scenario={scenario}" / f"episode={episode_id}" / "frames.parquet"
    frames.write_bytes(b"PAR1 this is not parquet")
    with pytest.raises(DatasetError) as caught:
        export_lerobot(copy, tmp_path / "out", scenario=scenario)
    assert caught.value.path == frames
    assert not (tmp_path / "out").exists()


def test_an_episode_without_its_targets_is_refused(dataset: Path, tmp_path: Path) -> None:
    """An episode folder without actions.parquet is incomplete (a dataset of schema 1, from
    before the recorder logged the hand's target, is refused by its dataset.json)."""
    copy = copy_dataset(dataset, tmp_path)
    scenario, _ = first(copy)
    lacking = sorted(copy.glob(f"scenario={scenario}/episode=*/actions.parquet"))
    for path in lacking:
        path.unlink()
    with pytest.raises(DatasetError, match="missing") as caught:
        export_lerobot(copy, tmp_path / "out", scenario=scenario)
    assert caught.value.path == lacking[0]
    assert not (tmp_path / "out").exists()
    result = runner.invoke(
        app,
        [
            "export",
            "lerobot",
            "--data",
            str(copy),
            "--scenario",
            scenario,
            "--out",
            str(tmp_path / "o"),
        ],
    )
    assert result.exit_code == 2 and f"{lacking[0]}: missing" in result.output
    assert "Traceback" not in result.output


def test_command_exports_and_reports(dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "events.nt"
    result = runner.invoke(app, ["export", "triples", "--data", str(dataset), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert f"{out}: {len(Dataset.open(dataset).episodes)} episodes" in result.output
    assert "triples" in result.output and out.is_file()


def test_command_errors_exit_2_without_traceback(dataset: Path, tmp_path: Path) -> None:
    copy = copy_dataset(dataset, tmp_path)
    scenario, episode_id = first(copy)
    events = copy / f"scenario={scenario}" / f"episode={episode_id}" / "events.ttl"
    events.write_text("@prefix : <x> . this is not turtle")
    unstamp(events.parent)  # else its stamp's size is named first
    cases = [
        (["events", "--data", str(tmp_path / "missing")], "no such dataset folder"),
        (["events", "--data", str(copy)], f"{events}: not valid RDF"),
        (["lerobot", "--data", str(dataset), "--episode", "999999"], "no episode 999999"),
    ]
    for args, message in cases:
        result = runner.invoke(app, ["export", *args, "--out", str(tmp_path / "o.parquet")])
        assert result.exit_code == 2, result.output
        assert message in result.output
        assert "Traceback" not in result.output
    assert not (tmp_path / "o.parquet").exists()


KILLED_EXPORT = """
import sys, time
from pathlib import Path
from vrdemo.export import export_lerobot

def stall(episode):
    Path(sys.argv[3]).write_text(episode.id)  # one episode is written: now kill me
    time.sleep(60)

export_lerobot(Path(sys.argv[1]), Path(sys.argv[2]), scenario=sys.argv[4], progress=stall)
"""


def test_a_killed_export_leaves_no_output(dataset: Path, tmp_path: Path) -> None:
    out, signal = tmp_path / "export", tmp_path / "one-episode-done"
    scenario = first(dataset)[0]
    command = [sys.executable, "-c", KILLED_EXPORT, str(dataset), str(out), str(signal)]
    child = subprocess.Popen([*command, scenario])
    try:
        deadline = time.monotonic() + 60
        while not signal.exists() and child.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert signal.exists(), "the export did not get through its first episode"
    finally:
        child.kill()
        child.wait()
    left = sorted(p.name for p in tmp_path.iterdir() if p != signal)
    assert not out.exists()
    assert len(left) == 1 and left[0].startswith(".export.") and left[0].endswith(TEMP_SUFFIX)
    export_lerobot(dataset, out, scenario=scenario)
    assert sorted(p.name for p in tmp_path.iterdir() if p != signal) == ["export"]
