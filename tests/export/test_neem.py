"""NEEMs for KnowRob 2: the JSON loaded and its triples checked against KnowRob's validation
rules (in Python, check_neem, and in SWI-Prolog as KnowRob would load them, when swipl is
installed), the tf documents against the recorded poses, the metadata file."""

from __future__ import annotations

import json
import shutil
import subprocess
from collections import Counter
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
import pytest

from vrdemo.dataset import Dataset
from vrdemo.export import check_neem, export_neem
from vrdemo.export.neem import DUL, RDF_TYPE, SOMA

VALIDATION = Path(__file__).with_name("neem_validation.pl")


@pytest.fixture(scope="module")
def neems(dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("neem") / "neems"
    first = {}
    for e in sorted(Dataset.open(dataset).episodes.values(), key=lambda e: e.id):
        first.setdefault(e.scenario, e.name)
    export_neem(dataset, out, episodes=sorted(set(first.values())))
    return out


def folders(neems: Path) -> list[Path]:
    found = sorted(p for p in neems.iterdir() if p.is_dir())
    assert found
    return found


def triples(folder: Path) -> list[dict[str, Any]]:
    text = (folder / "triples.json").read_text()
    assert text.endswith("]")  # nothing after the array: KnowRob's reader needs that
    return json.loads(text)


def test_the_triples_are_knowrobs_interchange_format(neems: Path) -> None:
    for folder in folders(neems):
        for t in triples(folder):
            assert set(t) in ({"s", "p", "o"}, {"s", "p", "o", "since", "until"})
            assert isinstance(t["s"], str) and isinstance(t["p"], str)
            assert isinstance(t["o"], str | int | float)
            if "since" in t:
                assert 0 <= t["since"] <= t["until"]


def test_every_event_is_an_action_or_a_state_with_its_interval(dataset: Path, neems: Path) -> None:
    episodes = Dataset.open(dataset).episodes
    for folder in folders(neems):
        graph = triples(folder)
        meta = json.loads((folder / "meta.json").read_text())
        episode = episodes[meta["vrdemo"]["source_iri"]]
        types = Counter(t["o"] for t in graph if t["p"] == RDF_TYPE)
        counts = {k.split(":")[-1]: v for k, v in episode.meta.events.items()}
        actions = counts.get("GraspingSomething", 0) + counts.get("ParticleTranslation", 0)
        states = counts.get("TouchingSituation", 0) + counts.get("SupportingSituation", 0)
        assert types[SOMA + "PhysicalAction"] == actions + 1  # and the episode's whole action
        assert types[SOMA + "State"] == states
        assert types[SOMA + "Holding"] == counts.get("GraspingSomething", 0)
        assert types[SOMA + "SupportState"] == counts.get("SupportingSituation", 0)
        assert types[SOMA + "Episode"] == 1
        begins = sorted(t["o"] for t in graph if t["p"] == SOMA + "hasIntervalBegin")
        assert len(begins) == actions + states + 1
        supported = [t for t in graph if t["p"] == SOMA + "isSupportedBy"]
        assert len(supported) == counts.get("SupportingSituation", 0)
        assert all("since" in t for t in supported)


def test_knowrobs_validation_rules_pass(neems: Path) -> None:
    for folder in folders(neems):
        assert check_neem(folder) == []


@pytest.mark.skipif(shutil.which("swipl") is None, reason="SWI-Prolog (swipl) is not installed")
def test_knowrobs_validation_rules_pass_in_prolog(neems: Path) -> None:
    for folder in folders(neems):
        done = run_prolog(folder)
        assert done.returncode == 0, done.stdout + done.stderr
        lines = dict(line.split() for line in done.stdout.splitlines() if line[0] != " ")
        assert int(lines["action"]) > 1 and int(lines["physical_object"]) > 3


def run_prolog(folder: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [
            "swipl",
            "-q",
            "-g",
            "main",
            "-t",
            "halt",
            str(VALIDATION),
            "--",
            str(folder / "triples.json"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_the_rules_find_what_is_missing(neems: Path, tmp_path: Path) -> None:
    """Without the roles, or without an action's interval, both checks say so."""
    folder = tmp_path / "broken"
    shutil.copytree(folders(neems)[0], folder)
    graph = triples(folder)
    first_interval = next(t for t in graph if t["p"] == DUL + "hasTimeInterval")
    kept = [t for t in graph if t["p"] != DUL + "classifies" and t is not first_interval]
    (folder / "triples.json").write_text(json.dumps(kept))
    problems = check_neem(folder)
    assert any("has no role" in p for p in problems)
    assert any("has no time interval" in p for p in problems)
    if shutil.which("swipl"):
        done = run_prolog(folder)
        assert done.returncode == 1
        assert "participants_without_role 0" not in done.stdout


def test_tf_documents_are_the_recorded_poses(dataset: Path, neems: Path) -> None:
    episodes = Dataset.open(dataset).episodes
    for folder in folders(neems):
        meta = json.loads((folder / "meta.json").read_text())
        episode = episodes[meta["vrdemo"]["source_iri"]]
        with (folder / "tf.json").open() as stream:
            documents = [json.loads(line) for line in stream]
        assert [d["header"]["seq"] for d in documents] == list(range(len(documents)))
        stamps = [datetime.fromisoformat(d["header"]["stamp"]["$date"]) for d in documents]
        assert stamps == sorted(stamps)
        frames = pq.read_table(episode.frames).to_pylist()
        row = frames[len(frames) // 2]
        name = episode.iri.rsplit("#", 1)[-1] + f"_{row['model']}"
        if row["link"] != "base":
            name += f"_{row['link']}"
        at = round(row["t"], 3)
        match = [
            d
            for d in documents
            if d["child_frame_id"] == name
            and abs(datetime.fromisoformat(d["header"]["stamp"]["$date"]).timestamp() - at) < 1e-6
        ]
        assert match, name
        translation = match[0]["transform"]["translation"]
        assert [translation[c] for c in "xyz"] == pytest.approx([row[c] for c in "xyz"])
        assert all(d["header"]["frame_id"] == "world" for d in documents)
        frames_named = {d["child_frame_id"] for d in documents}
        for group in episode.meta.particle_groups:  # groups as their centroid
            assert episode.iri.rsplit("#", 1)[-1] + f"_{group}" in frames_named


def test_each_neem_carries_its_metadata(dataset: Path, neems: Path) -> None:
    episodes = Dataset.open(dataset).episodes
    for folder in folders(neems):
        meta = json.loads((folder / "meta.json").read_text())
        for key in (
            "created_by",
            "model_version",
            "description",
            "keywords",
            "name",
            "activity",
            "environment",
            "agent",
        ):
            assert meta[key], key
        episode = episodes[meta["vrdemo"]["source_iri"]]
        assert folder.name == f"{episode.scenario}_{episode.id}"
        assert meta["activity"]["name"] == episode.meta.instruction
        assert meta["vrdemo"]["success"] == episode.meta.success
        assert meta["vrdemo"]["triples"] == len(triples(folder))


def test_same_dataset_same_neems(dataset: Path, neems: Path, tmp_path: Path) -> None:
    again = tmp_path / "again"
    export_neem(dataset, again, episodes=[p.name for p in folders(neems)])  # pancake_000000
    for path in sorted(p for p in neems.rglob("*") if p.is_file()):
        assert (again / path.relative_to(neems)).read_bytes() == path.read_bytes(), path
    assert np.array_equal(
        sorted(p.name for p in again.iterdir()), sorted(p.name for p in neems.iterdir())
    )
