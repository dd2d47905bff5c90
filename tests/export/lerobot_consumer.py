"""Run inside LeRobot's own virtual environment (tests/export/lerobot_venv.py) by the slow
consumer tests: LeRobot's code reads, rewrites, merges and edits vrdemo's exports. Each
command prints one JSON object on its last line.

    python lerobot_consumer.py rewrite SRC DST EPISODES   LeRobot's writer copies SRC's first
                                                          EPISODES episodes, frame by frame
    python lerobot_consumer.py merge A B OUT              lerobot's aggregate_datasets
    python lerobot_consumer.py load ROOT                  LeRobotDataset + a DataLoader pass
    python lerobot_consumer.py edit ROOT OUT              delete, split, remove-feature
    python lerobot_consumer.py language ROOT WHEEL        the --language columns read with
                                                          the datasets features of a newer
                                                          lerobot's language.py (WHEEL)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import torch
from lerobot.datasets.aggregate import aggregate_datasets
from lerobot.datasets.dataset_tools import delete_episodes, remove_feature, split_dataset
from lerobot.datasets.lerobot_dataset import LeRobotDataset
from lerobot.datasets.utils import DEFAULT_FEATURES

SOURCE = "vrdemo.source_iri"


def open_dataset(root: Path, **options: Any) -> LeRobotDataset:
    return LeRobotDataset(f"vrdemo/{root.name}", root=root, **options)


def rewrite(src: Path, dst: Path, episodes: int) -> dict[str, Any]:
    """What LeRobot's own writer makes of the same frames (create, add_frame, save_episode)."""
    source = open_dataset(src)
    features = {k: v for k, v in source.meta.features.items() if k not in DEFAULT_FEATURES}
    copy = LeRobotDataset.create(
        "vrdemo/lerobot-written",
        fps=source.fps,
        features=features,
        root=dst,
        robot_type=source.meta.robot_type,
        use_videos=True,
    )
    rows = source.meta.episodes
    for e in range(episodes):
        for i in range(rows["dataset_from_index"][e], rows["dataset_to_index"][e]):
            item = source[i]
            frame: dict[str, Any] = {"task": item["task"]}
            for key, feature in features.items():
                value = item[key]
                if feature["dtype"] == "string":
                    frame[key] = value
                elif feature["dtype"] == "video":  # CHW floats in [0, 1] -> HWC uint8
                    frame[key] = (value.permute(1, 2, 0).numpy() * 255).round().astype(np.uint8)
                else:
                    frame[key] = value.numpy().astype(feature["dtype"]).reshape(feature["shape"])
            copy.add_frame(frame)
        copy.save_episode()
    copy.finalize()
    return {"episodes": copy.meta.total_episodes, "frames": copy.meta.total_frames}


def merge(a: Path, b: Path, out: Path) -> dict[str, Any]:
    aggregate_datasets(
        repo_ids=[f"vrdemo/{a.name}", f"vrdemo/{b.name}"],
        aggr_repo_id=f"vrdemo/{out.name}",
        roots=[a, b],
        aggr_root=out,
    )
    return load(out)


def load(root: Path) -> dict[str, Any]:
    """Load with LeRobotDataset, read every frame through a DataLoader (videos decoded), and
    a window of actions with delta_timestamps; report what a user would look at."""
    dataset = open_dataset(root)
    loader = torch.utils.data.DataLoader(dataset, batch_size=64, num_workers=0)
    frames, sources = 0, []
    for batch in loader:
        frames += len(batch["index"])
        sources += list(batch[SOURCE])
    window = open_dataset(root, delta_timestamps={"action": [0, 1 / dataset.fps, 2 / dataset.fps]})
    item = window[0]
    episodes = dataset.meta.episodes
    by_episode = {}
    for e in range(dataset.meta.total_episodes):
        first = episodes["dataset_from_index"][e]
        by_episode[e] = sources[first]
    columns = episodes.column_names
    provenance = {name: list(episodes[name]) for name in columns if name == "vrdemo/source_iri"}
    images = {k: list(dataset[0][k].shape) for k in dataset.meta.video_keys}
    return {
        "episodes": dataset.meta.total_episodes,
        "frames": frames,
        "total_frames": dataset.meta.total_frames,
        "sources": by_episode,
        "provenance": provenance,
        "window": list(item["action"].shape),
        "images": images,
        "stats_features": sorted(dataset.meta.stats),
    }


def edit(root: Path, out: Path) -> dict[str, Any]:
    """LeRobot's edit tools on an export: does each episode still name its source?"""
    dataset = open_dataset(root)
    deleted = delete_episodes(dataset, [0], output_dir=out / "deleted", repo_id="vrdemo/deleted")
    halves = split_dataset(dataset, splits={"train": 0.5, "val": 0.5}, output_dir=out / "split")
    removed = remove_feature(
        dataset,
        "observation.particles",
        output_dir=out / "removed",
        repo_id="vrdemo/removed",
    )
    report = {}
    for name, edited in (("deleted", deleted), ("removed", removed), *halves.items()):
        report[name] = load(Path(edited.root))
    return report


def language(root: Path, wheel: Path) -> dict[str, Any]:
    """Read an export made with --language through the ``datasets`` features that LeRobot
    0.6+ gives its language columns, taken from that release's own language.py (it needs only
    datasets and pyarrow; its one import of lerobot.utils.constants is given here)."""
    import types
    import zipfile

    import datasets
    from lerobot.datasets.utils import get_hf_features_from_features

    source = zipfile.ZipFile(wheel).read("lerobot/datasets/language.py").decode()
    constants = types.ModuleType("lerobot_constants")
    constants.LANGUAGE_PERSISTENT = "language_persistent"
    constants.LANGUAGE_EVENTS = "language_events"
    constants.LANGUAGE_COLUMNS = ("language_persistent", "language_events")
    sys.modules["lerobot_constants"] = constants
    module = types.ModuleType("lerobot_language")
    exec(
        compile(
            source.replace("lerobot.utils.constants", "lerobot_constants"), "language.py", "exec"
        ),
        module.__dict__,
    )
    info = json.loads((root / "meta/info.json").read_text())
    others = {k: v for k, v in info["features"].items() if v["dtype"] != "language"}
    for value in others.values():
        value["shape"] = tuple(value["shape"])
    features = get_hf_features_from_features(others)
    features["language_persistent"] = module.language_persistent_column_feature()
    features["language_events"] = module.language_events_column_feature()
    files = sorted(str(p) for p in (root / "data").glob("*/*.parquet"))
    table = datasets.Dataset.from_parquet(files, features=datasets.Features(features))
    first = table[0]
    return {
        "rows": len(table),
        "persistent": [
            (r["content"], r["style"], r["timestamp"]) for r in first["language_persistent"]
        ],
        "events": first["language_events"],
    }


def main() -> None:
    command, *args = sys.argv[1:]
    paths = [Path(a) for a in args]
    result = {
        "rewrite": lambda: rewrite(paths[0], paths[1], int(args[2])),
        "merge": lambda: merge(*paths),
        "load": lambda: load(paths[0]),
        "edit": lambda: edit(*paths),
        "language": lambda: language(*paths),
    }[command]()
    print(json.dumps(result, default=str))


if __name__ == "__main__":
    main()
