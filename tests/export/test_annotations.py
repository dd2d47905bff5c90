"""Events as annotations: subtasks made from an episode's actions, active-event columns, and
how both reach the LeRobot export (subtask_index + meta/subtasks.parquet for LeRobot 0.4 and
0.5, language_persistent / language_events for LeRobot 0.6 and later)."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hand_made import write_meta

from vrdemo.dataset import Dataset, Episode
from vrdemo.export import export_lerobot
from vrdemo.export.annotations import (
    LANGUAGE_TYPES,
    Event,
    active,
    subtask_at,
    subtasks,
)
from vrdemo.export.events import episode_events

MODELS = {"batter_bottle": "knowrob:Mondamin", "spatula": "knowrob:Spatula"}


@pytest.fixture
def pancake(tmp_path: Path) -> Episode:
    """An episode whose meta.json names the bottle and the spatula."""
    folder = tmp_path / "episode=000000"
    folder.mkdir()
    write_meta(folder, "pancake", "000000", models=MODELS)
    return Episode("pancake", "000000", str(folder))


def grasp(thing: str, start: float, end: float) -> Event:
    return Event("GraspingSomething", (thing, "hand"), start, end, f"g-{thing}-{start}")


def translation(source: str, start: float, end: float) -> Event:
    return Event("ParticleTranslation", (source, "batter"), start, end, f"t-{source}-{start}")


def test_subtasks_cover_the_episode_from_its_actions(pancake: Episode) -> None:
    events = [
        grasp("batter_bottle", 1.6, 7.6),
        translation("batter_bottle", 3.9, 5.0),
        Event("TouchingSituation", ("spatula", "table"), 0.0, 20.0, "touch"),  # a state
        grasp("spatula", 10.3, 16.0),
        translation("spatula", 13.2, 13.6),
    ]
    pieces = subtasks(pancake, events, 17.0)
    assert [(p.start, p.end, p.text) for p in pieces] == [
        (0.0, 1.6, "reach for the batter bottle"),
        (1.6, 3.9, "grasp the batter bottle"),
        (3.9, 5.0, "pour the batter out of the batter bottle"),
        (5.0, 7.6, "hold the batter bottle"),
        (7.6, 10.3, "reach for the spatula"),
        (10.3, 13.2, "grasp the spatula"),
        (13.2, 13.6, "drop the batter off the spatula"),
        (13.6, 16.0, "hold the spatula"),
        (16.0, 17.0, "move the hand"),
    ]
    at = subtask_at(pieces, np.array([0.0, 1.59, 1.6, 4.0, 16.5, 17.0]))
    assert at.tolist() == [0, 0, 1, 2, 8, 8]


def test_a_container_not_held_is_taken_from(pancake: Episode) -> None:
    pieces = subtasks(pancake, [translation("batter_bottle", 1.0, 2.0)], 3.0)
    assert [p.text for p in pieces] == [
        "move the hand",
        "take the batter out of the batter bottle",
        "move the hand",
    ]
    assert subtasks(pancake, [], 2.0)[0].text == "move the hand"


def test_active_columns_mark_each_event_over_its_interval() -> None:
    events = [grasp("spatula", 0.1, 0.3), grasp("spatula", 0.5, 0.6), translation("spatula", 0, 1)]
    labels = sorted({e.label for e in events})
    times = np.arange(8) / 10
    matrix = active(events, labels, times)
    assert matrix.dtype == np.float32
    assert matrix[:, labels.index("GraspingSomething(spatula, hand)")].tolist() == [
        0,
        1,
        1,
        1,
        0,
        1,
        1,
        0,
    ]
    assert matrix[:, labels.index("ParticleTranslation(spatula, batter)")].tolist() == [1] * 8


@pytest.fixture(scope="module")
def annotated(dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("annotated") / "export"
    scenario = min(e.scenario for e in Dataset.open(dataset).episodes.values())
    export_lerobot(dataset, out, scenario=scenario, language=True)
    return out


def test_the_export_carries_each_episodes_events_and_subtasks(
    dataset: Path, annotated: Path
) -> None:
    info = json.loads((annotated / "meta/info.json").read_text())
    labels = info["features"]["events.active"]["names"]
    data = pq.read_table(annotated / "data/chunk-000/file-000.parquet").to_pydict()
    texts = {
        r["subtask_index"]: r["subtask"]
        for r in pq.read_table(annotated / "meta/subtasks.parquet").to_pylist()
    }
    episodes = Dataset.open(dataset).episodes
    rows = pq.read_table(annotated / "meta/episodes/chunk-000/file-000.parquet").to_pylist()
    for row in rows:
        frames = range(row["dataset_from_index"], row["dataset_to_index"])
        times = np.array([data["timestamp"][k] for k in frames], dtype=np.float64)
        matrix = np.array([data["events.active"][k] for k in frames])
        events = episode_events(episodes[row["vrdemo/source_iri"]])
        assert json.loads(row["vrdemo/events"]) == [
            {k: e[k] for k in ("event", "type", "objects", "start", "end")}
            | {"type": e["type_name"]}
            for e in events
        ]
        for e in events:  # every event marks its label over its interval
            label = f"{e['type_name']}({', '.join(e['objects'])})"
            inside = (times >= e["start"]) & (times <= e["end"])
            assert (matrix[inside, labels.index(label)] == 1).all()
        pieces = json.loads(row["vrdemo/subtasks"])
        assert pieces[0]["start"] == 0 and all(
            a["end"] == b["start"] for a, b in itertools.pairwise(pieces)
        )
        for k, t in zip(frames, times, strict=True):  # the frame's subtask is the one in progress
            text = texts[data["subtask_index"][k]]
            assert any(p["start"] <= t + 1e-4 and p["text"] == text for p in pieces)
        persistent = [data["language_persistent"][k] for k in frames]
        assert all(rows == persistent[0] for rows in persistent)
        assert [(r["content"], r["style"], r["role"]) for r in persistent[0]] == [
            (p["text"], "subtask", "assistant") for p in pieces
        ]
        assert all(data["language_events"][k] == [] for k in frames)


def test_language_columns_have_lerobots_types(annotated: Path) -> None:
    """The row structs of lerobot.datasets.language (lerobot 0.6 and later), as LeRobot's
    language_persistent_arrow_type() and language_events_arrow_type() build them."""
    schema = pq.read_schema(annotated / "data/chunk-000/file-000.parquet")
    info = json.loads((annotated / "meta/info.json").read_text())
    for name, expected in LANGUAGE_TYPES.items():
        assert info["features"][name] == {"dtype": "language", "shape": [1], "names": None}
        assert schema.field(name).type.equals(expected, check_metadata=False) or str(
            schema.field(name).type
        ).replace("element", "item") == str(expected)
    persistent = LANGUAGE_TYPES["language_persistent"].value_type
    assert [f.name for f in persistent] == [
        "role",
        "content",
        "style",
        "timestamp",
        "camera",
        "tool_calls",
    ]
    assert persistent.field("timestamp").type == pa.float32()
    assert not persistent.field("role").nullable and not persistent.field("timestamp").nullable
    stats = json.loads((annotated / "meta/stats.json").read_text())
    assert "language_persistent" not in stats and "subtask_index" in stats


def test_without_language_the_export_reads_in_lerobot_0_4(dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "plain"
    scenario = min(e.scenario for e in Dataset.open(dataset).episodes.values())
    export_lerobot(
        dataset,
        out,
        scenario=scenario,
        episodes=[min(e.id for e in Dataset.open(dataset).of_scenario(scenario))],
    )
    features = json.loads((out / "meta/info.json").read_text())["features"]
    assert "language_persistent" not in features
    assert features["subtask_index"]["dtype"] == "int64"
    assert (out / "meta/subtasks.parquet").is_file()
