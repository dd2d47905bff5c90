"""The export's files against what LeRobot's own writer makes of the same frames (the
fixture tests/fixtures/lerobot-written/schema.json, written by the slow consumer test with
lerobot 0.4.4): the same features, column types and stats types, so that LeRobot's tools
read, merge and edit an export as they do a dataset of their own."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .lerobot_schema import summary

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "lerobot-written" / "schema.json"


def lerobot_written() -> dict[str, Any]:
    return json.loads(FIXTURE.read_text())


def test_features_and_info_are_lerobots(filmed: Path) -> None:
    ours, theirs = summary(filmed), lerobot_written()
    assert ours["features"] == theirs["features"]
    assert ours["info"] == theirs["info"]


def test_stats_have_the_types_lerobot_writes(filmed: Path) -> None:
    """min and max of bool features are booleans, of int64 features integers, counts are
    integers, and image stats are nested (3, 1, 1): LeRobot's merge concatenates these with
    its own and refuses to mix types."""
    assert summary(filmed)["stats"] == lerobot_written()["stats"]


def test_columns_have_the_types_lerobot_writes(filmed: Path) -> None:
    ours, theirs = summary(filmed), lerobot_written()
    assert ours["data"] == theirs["data"]
    extra = {k: v for k, v in ours["episodes"].items() if k not in theirs["episodes"]}
    assert {k: ours["episodes"][k] for k in theirs["episodes"]} == theirs["episodes"]
    assert extra and all(k.startswith("vrdemo/") for k in extra)  # the provenance columns


def test_tasks_are_indexed_by_their_text(filmed: Path) -> None:
    """LeRobot writes the task text as an unnamed pandas index (``__index_level_0__``); the
    export names it ``task`` so that readers without pandas see a column of that name.
    pandas reads both to the same frame, the text as its index."""
    ours, theirs = summary(filmed)["tasks"], lerobot_written()["tasks"]
    assert theirs == {
        "columns": ["task_index", "__index_level_0__"],
        "index_columns": ["__index_level_0__"],
    }
    assert ours == {"columns": ["task_index", "task"], "index_columns": ["task"]}
