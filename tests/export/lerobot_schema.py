"""What a LeRobot v3.0 dataset's files look like, without their values: feature dtypes and
ranks, column types of the episode and data files, the JSON types of stats.json. Run with
pyarrow alone, in vrdemo's environment and in LeRobot's (the slow consumer tests write the
summary of what LeRobot's own writer made as tests/fixtures/lerobot-written/schema.json).
Sizes are left out (shapes depend on the dataset), so that summaries of two datasets with one
layout compare equal.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq


def leaf_type(value: Any) -> tuple[str, int]:
    """The JSON type of a nested list's leaves, and its depth."""
    depth = 0
    while isinstance(value, list):
        depth += 1
        value = value[0] if value else None
    return type(value).__name__, depth


def parquet_columns(folder: Path) -> dict[str, str]:
    first = sorted(folder.glob("*/*.parquet"))[0]
    schema = pq.read_schema(first)
    return {field.name: str(field.type).split("[")[0] for field in schema}


def summary(root: Path) -> dict[str, Any]:
    info = json.loads((root / "meta/info.json").read_text())
    stats = json.loads((root / "meta/stats.json").read_text())
    tasks = pq.read_schema(root / "meta/tasks.parquet")
    return {
        "info": {
            key: type(value).__name__ for key, value in sorted(info.items()) if key != "features"
        },
        "features": {
            name: {
                "dtype": feature["dtype"],
                "rank": len(feature["shape"]),
                "names": None if feature["names"] is None else "list",
                "info": {k: type(v).__name__ for k, v in sorted(feature.get("info", {}).items())},
            }
            for name, feature in info["features"].items()
        },
        "stats": {
            feature: {stat: list(leaf_type(values)) for stat, values in per_stat.items()}
            for feature, per_stat in sorted(stats.items())
        },
        "episodes": parquet_columns(root / "meta/episodes"),
        "data": parquet_columns(root / "data"),
        "tasks": {
            "columns": tasks.names,
            "index_columns": json.loads(tasks.metadata[b"pandas"])["index_columns"],
        },
    }


if __name__ == "__main__":
    json.dump(summary(Path(sys.argv[1])), sys.stdout, indent=1, sort_keys=True)
