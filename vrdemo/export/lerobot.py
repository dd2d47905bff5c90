"""Export to the LeRobot dataset format v3.0 (what ``lerobot.datasets.LeRobotDataset`` loads).

    OUT/meta/info.json                                  format, fps, features, totals, templates
    OUT/meta/stats.json                                 per feature: min max mean std count q01…q99
    OUT/meta/tasks.parquet                              task text (pandas index) -> task_index
    OUT/meta/episodes/chunk-000/file-000.parquet        one row per episode, with its stats
    OUT/meta/vrdemo/episode_000000.json                 sidecar: seed, skill parameters, outcome
    OUT/data/chunk-000/file-000.parquet                 one row per frame
    OUT/README.md                                       the dataset card

Episodes are read and written one at a time (vrdemo.export.frames), so memory holds one
episode whatever the dataset's size; the whole export is atomic (vrdemo.export.atomic).
Failed episodes are exported like the others; ``next.success`` says how each ended.

Where each episode came from (its source IRI, seed, outcome, demonstrator, skill parameters)
is in ``vrdemo/…`` columns of its own ``meta/episodes`` row (EPISODE_COLUMNS, with its
subtasks and events from when to when), which LeRobot's merge and
remove-feature keep, and the source IRI also in every frame (``vrdemo.source_iri``), which
survives every edit LeRobot's tools make: their delete and split rebuild episode rows from
a fixed set of columns and drop the others.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from vrdemo.dataset import Episode
from vrdemo.export.annotations import LANGUAGE_TYPES, Annotations, language_array
from vrdemo.export.atomic import atomic_output
from vrdemo.export.cameras import (
    CameraSpec,
    CameraVideos,
    EpisodeScene,
    ImageStats,
    parse_cameras,
    require_ffmpeg,
    video_feature,
)
from vrdemo.export.card import write_card
from vrdemo.export.events import episode_events
from vrdemo.export.files import CHUNK_FILE, COMPRESSION, RollingParquet
from vrdemo.export.frames import (
    ACTION_NAMES,
    STATE_NAMES,
    EpisodeFrames,
    Layout,
    episode_frames,
    plan_frames,
)
from vrdemo.export.provenance import provenance
from vrdemo.export.source import dataset_name
from vrdemo.export.stats import STAT_NAMES, Stats, StatsAggregate, as_json, feature_stats
from vrdemo.export.summary import ExportSummary, Progress
from vrdemo.recorded_world import episode_world

CODEBASE_VERSION = "v3.0"
ROBOT_TYPE = "vrdemo_hand"
CHUNKS_SIZE = 1000  # files per chunk folder (LeRobot's DEFAULT_CHUNK_SIZE)
DATA_FILES_SIZE_IN_MB = 100  # LeRobot's DEFAULT_DATA_FILE_SIZE_IN_MB
VIDEO_FILES_SIZE_IN_MB = 200  # LeRobot v3.0's default
DATA_PATH = "data/" + CHUNK_FILE
# LeRobot's create() writes this template unless told use_videos=False, cameras or not.
VIDEO_PATH = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
EPISODES_PATH = "meta/episodes/" + CHUNK_FILE
EPISODES_PER_ROW_GROUP = 64
SOURCE_FEATURE = "vrdemo.source_iri"
EPISODE_COLUMNS = pa.schema(
    [
        ("vrdemo/source_iri", pa.string()),
        ("vrdemo/scenario", pa.string()),
        ("vrdemo/source_episode", pa.string()),
        ("vrdemo/seed", pa.int64()),
        ("vrdemo/base_seed", pa.int64()),
        ("vrdemo/success", pa.bool_()),
        ("vrdemo/demonstrator", pa.string()),  # JSON, null where the recording has none
        ("vrdemo/params", pa.string()),  # JSON: the demonstrator's skill parameters
        ("vrdemo/outcome", pa.string()),  # JSON: all that was measured on the final state
        ("vrdemo/physics", pa.string()),  # JSON: time step, log rates, solver settings
        ("vrdemo/event_counts", pa.string()),  # JSON: events per class
        ("vrdemo/vrdemo_version", pa.string()),  # of the recording
        ("vrdemo/subtasks", pa.string()),  # JSON: [{start, end, text}] (annotations.py)
        ("vrdemo/events", pa.string()),  # JSON: [{event, type, objects, start, end}]
    ]
)
NO_STATS = ("string", "language")  # LeRobot computes no stats for these dtypes


def features(
    layout: Layout,
    labels: Sequence[str] = (),
    cameras: Sequence[CameraSpec] = (),
    fps: float = 0.0,
    language: bool = False,
) -> dict[str, dict[str, Any]]:
    """info.json's features, in the data files' column order (videos are not in the data
    files: LeRobot keeps them in videos/)."""

    def vector(dtype: str, names: list[str]) -> dict[str, Any]:
        return {"dtype": dtype, "shape": [len(names)], "names": names}

    def scalar(dtype: str) -> dict[str, Any]:
        return {"dtype": dtype, "shape": [1], "names": None}

    feats = {
        "observation.state": vector("float32", list(STATE_NAMES)),
        "observation.environment_state": vector("float32", layout.environment_names),
        "observation.particles": vector("float32", layout.particle_names),
        "observation.particles_mask": vector("float32", layout.slot_names),
        **{camera.key: video_feature(camera, fps) for camera in cameras},
        "action": vector("float32", list(ACTION_NAMES)),
        "next.success": scalar("bool"),
        "next.done": scalar("bool"),
        "timestamp": scalar("float32"),
        "frame_index": scalar("int64"),
        "episode_index": scalar("int64"),
        "index": scalar("int64"),
        "task_index": scalar("int64"),
        SOURCE_FEATURE: scalar("string"),
        **({"events.active": vector("float32", list(labels))} if labels else {}),
        "subtask_index": scalar("int64"),
        **(
            {name: {"dtype": "language", "shape": [1], "names": None} for name in LANGUAGE_TYPES}
            if language
            else {}
        ),
    }
    # A world without particles (or without other objects) has vectors of no values, which
    # LeRobot cannot hold (a fixed-size list needs a size of at least one): they are left out.
    return {name: feature for name, feature in feats.items() if feature["shape"] != [0]}


ARROW_TYPES = {
    "float32": pa.float32(),
    "int64": pa.int64(),
    "bool": pa.bool_(),
    "string": pa.string(),
}


def arrow_type(name: str, feature: dict[str, Any]) -> pa.DataType:
    if feature["dtype"] == "language":
        return LANGUAGE_TYPES[name]
    value = ARROW_TYPES[feature["dtype"]]
    if feature["shape"] == [1]:
        return value
    return pa.list_(value, feature["shape"][0])


def data_schema(feats: dict[str, dict[str, Any]]) -> pa.Schema:
    return pa.schema([(n, arrow_type(n, f)) for n, f in feats.items() if f["dtype"] != "video"])


def frame_columns(
    frames: EpisodeFrames,
    episode_index: int,
    first_index: int,
    task_index: int,
    episode: Episode,
    annotations: Annotations,
) -> dict[str, Any]:
    """One episode's values per feature (first axis: frames)."""
    n = len(frames)
    done = np.zeros(n, dtype=bool)
    done[-1] = True
    success = episode.meta.success
    return {
        "observation.state": frames.state,
        "observation.environment_state": frames.environment,
        "observation.particles": frames.particles,
        "observation.particles_mask": frames.mask,
        "action": frames.action,
        "next.success": done & success,
        "next.done": done,
        "timestamp": frames.timestamp.astype(np.float32),
        "frame_index": np.arange(n, dtype=np.int64),
        "episode_index": np.full(n, episode_index, dtype=np.int64),
        "index": np.arange(first_index, first_index + n, dtype=np.int64),
        "task_index": np.full(n, task_index, dtype=np.int64),
        SOURCE_FEATURE: np.full(n, episode.iri, dtype=object),
        **annotations.columns(episode, frames.timestamp),
    }


def to_table(columns: dict[str, np.ndarray], schema: pa.Schema) -> pa.Table:
    arrays = []
    for f in schema:
        values = columns[f.name]
        if isinstance(values, list):  # language rows, as dicts
            arrays.append(language_array(values, f.type))
        elif pa.types.is_fixed_size_list(f.type):
            flat = pa.array(values.reshape(-1), f.type.value_type)
            arrays.append(pa.FixedSizeListArray.from_arrays(flat, f.type.list_size))
        else:
            arrays.append(pa.array(values, f.type))
    return pa.Table.from_arrays(arrays, schema=schema)


def export_lerobot(
    data: Path,
    out: Path,
    *,
    scenario: str | None = None,
    episodes: list[str] | None = None,
    force: bool = False,
    progress: Progress | None = None,
    cameras: list[str] | None = None,
    language: bool = False,
) -> ExportSummary:
    """Export a dataset's episodes (of one scenario: a LeRobot dataset has one layout), with
    a video per camera of ``cameras`` (``NAME[:WxH]``, vrdemo.export.cameras) and, with
    ``language``, the subtasks as LeRobot 0.6's language columns (LeRobot 0.4 and 0.5 cannot
    read their dtype; vrdemo.export.annotations)."""
    views = parse_cameras(cameras or [])
    if views:
        require_ffmpeg()
    plan = plan_frames(data, scenario, episodes)
    selected, every, rate, layout = plan.episodes, plan.every, plan.rate, plan.layout
    annotations = Annotations(selected, episode_events)
    feats = features(layout, annotations.labels, views, rate, language)
    with atomic_output(out, reads=data, folder=True, force=force) as root:
        writer = LeRobotWriter(root, feats, ExportSummary(out), layout, views, rate, annotations)
        try:
            for episode in selected:
                writer.add(episode, episode_frames(episode, layout, every))
                if progress is not None:
                    progress(episode)
        finally:
            writer.close()
        writer.finish(rate, dataset_name(data), selected, every)
    return writer.summary


class LeRobotWriter:
    """Writes episodes as they come, then the files that sum them up."""

    def __init__(
        self,
        root: Path,
        feats: dict[str, dict[str, Any]],
        summary: ExportSummary,
        layout: Layout,
        cameras: list[CameraSpec],
        fps: float,
        annotations: Annotations,
    ) -> None:
        self.root = root
        self.annotations = annotations
        self.layout = layout
        self.cameras = cameras
        self.videos = (
            CameraVideos(root, cameras, fps, VIDEO_FILES_SIZE_IN_MB, CHUNKS_SIZE)
            if cameras
            else None
        )
        self.features = feats
        self.schema = data_schema(feats)
        self.data_files = RollingParquet(
            root / "data", self.schema, DATA_FILES_SIZE_IN_MB, CHUNKS_SIZE
        )
        self.episode_rows = EpisodeRows(root)
        self.aggregates = {
            n: StatsAggregate() for n, f in feats.items() if f["dtype"] not in NO_STATS
        }
        self.tasks: dict[str, int] = {}
        self.summary = summary

    def add(self, episode: Episode, frames: EpisodeFrames) -> None:
        episode_index, first = self.summary.episodes, self.summary.frames
        success = episode.meta.success
        instruction = episode.meta.instruction
        task_index = self.tasks.setdefault(instruction, len(self.tasks))
        columns = frame_columns(frames, episode_index, first, task_index, episode, self.annotations)
        table = to_table(columns, self.schema)  # without the columns this export leaves out
        chunk, file = self.data_files.write(table)
        stats = {
            name: feature_stats(columns[name])
            for name in table.column_names
            if self.features[name]["dtype"] not in NO_STATS
        }
        row = {
            "episode_index": episode_index,
            "tasks": [instruction],
            "length": len(frames),
            "data/chunk_index": chunk,
            "data/file_index": file,
            "dataset_from_index": first,
            "dataset_to_index": first + len(frames),
        }
        if self.videos is not None:
            row |= self.film(episode, frames, stats)
        for name, values in stats.items():
            self.aggregates[name].add(values)
        origin = {f"vrdemo/{k}": v for k, v in provenance(episode).items()}
        origin |= self.annotations.episode_fields(episode)
        self.episode_rows.add(row, stats, origin)
        self.summary.count(episode)
        self.summary.frames += len(frames)
        self.summary.succeeded += success
        self.summary.failed += not success

    def film(
        self, episode: Episode, frames: EpisodeFrames, stats: dict[str, Stats]
    ) -> dict[str, Any]:
        """Draw and encode every frame of the episode for each camera; the episode row's
        video fields. The per-camera image stats go into ``stats``."""
        assert self.videos is not None
        row = self.videos.start_episode()
        before = self.videos.file_sizes()
        scene = EpisodeScene(episode_world(episode), self.layout, self.cameras)
        image_stats = {camera.name: ImageStats() for camera in self.cameras}
        try:
            for k in range(len(frames)):
                images = scene.draw(frames, k)
                self.videos.add(images)
                for name, picture in images.items():
                    image_stats[name].add(picture)
        finally:
            scene.close()
        self.videos.end_episode(row, before)
        for camera in self.cameras:
            stats[camera.key] = image_stats[camera.name].result()
        return row

    def close(self) -> None:
        """Close the files still being written (on success before finish, or on failure)."""
        if self.videos is not None:
            self.videos.close()

    def finish(self, rate: float, source: str, episodes: list[Episode], every: int) -> None:
        self.data_files.close()
        self.episode_rows.close()
        root, summary = self.root, self.summary
        write_tasks(root / "meta/tasks.parquet", self.tasks)
        write_tasks(root / "meta/subtasks.parquet", self.annotations.texts, "subtask")
        stats = {name: a.result() for name, a in self.aggregates.items()}
        write_json(root / "meta/stats.json", as_json(stats))
        info = {
            "codebase_version": CODEBASE_VERSION,
            "robot_type": ROBOT_TYPE,
            "total_episodes": summary.episodes,
            "total_frames": summary.frames,
            "total_tasks": len(self.tasks),
            "chunks_size": CHUNKS_SIZE,
            "data_files_size_in_mb": DATA_FILES_SIZE_IN_MB,
            "video_files_size_in_mb": VIDEO_FILES_SIZE_IN_MB,
            "fps": int(rate) if float(rate).is_integer() else rate,
            "splits": {"train": f"0:{summary.episodes}"},
            "data_path": DATA_PATH,
            "video_path": VIDEO_PATH,
            "features": self.features,
        }
        write_json(root / "meta/info.json", info)
        write_card(root / "README.md", info, source, episodes, summary.succeeded, every)
        summary.bytes_written = sum(f.stat().st_size for f in root.rglob("*") if f.is_file())


class EpisodeRows:
    """meta/episodes/…parquet, written every EPISODES_PER_ROW_GROUP episodes."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.rows: list[dict[str, Any]] = []
        self.files: RollingParquet | None = None

    def add(self, row: dict[str, Any], stats: dict[str, Stats], origin: dict[str, Any]) -> None:
        for feature, per_stat in stats.items():
            for name in STAT_NAMES:
                row[f"stats/{feature}/{name}"] = per_stat[name]
        self.rows.append(row | origin)
        if len(self.rows) >= EPISODES_PER_ROW_GROUP:
            self.flush()

    def flush(self) -> None:
        if not self.rows:
            return
        files = self.files
        if files is None:
            schema = self.schema(self.rows[0])
            files = self.files = RollingParquet(
                self.root / "meta/episodes", schema, DATA_FILES_SIZE_IN_MB, CHUNKS_SIZE
            )
        chunk, file = files.place(len(self.rows))
        files.append(self.table(chunk, file, files.schema))
        self.rows.clear()

    def schema(self, row: dict[str, Any]) -> pa.Schema:
        fields = [
            ("episode_index", pa.int64()),
            ("tasks", pa.list_(pa.string())),
            ("length", pa.int64()),
            ("data/chunk_index", pa.int64()),
            ("data/file_index", pa.int64()),
            ("dataset_from_index", pa.int64()),
            ("dataset_to_index", pa.int64()),
        ]
        videos = [
            (key, pa.float64() if key.endswith("_timestamp") else pa.int64())
            for key in row
            if key.startswith("videos/")
        ]
        # Each stat's element type is that of its values (stats.py: LeRobot's types), nested
        # as deep as the values are (a camera's stats are (3, 1, 1): one per channel).
        stats = []
        for key, value in row.items():
            if key.startswith("stats/"):
                element = pa.from_numpy_dtype(value.dtype)
                for _ in range(value.ndim):
                    element = pa.list_(element)
                stats.append((key, element))
        tail = [("meta/episodes/chunk_index", pa.int64()), ("meta/episodes/file_index", pa.int64())]
        return pa.schema(fields + videos + stats + tail + list(EPISODE_COLUMNS))

    def table(self, chunk: int, file: int, schema: pa.Schema) -> pa.Table:
        rows = [
            {
                **{k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in r.items()},
                "meta/episodes/chunk_index": chunk,
                "meta/episodes/file_index": file,
            }
            for r in self.rows
        ]
        return pa.Table.from_pylist(rows, schema=schema)

    def close(self) -> None:
        self.flush()
        if self.files is not None:
            self.files.close()


def write_tasks(path: Path, tasks: dict[str, int], name: str = "task") -> None:
    """tasks.parquet as pandas writes ``DataFrame({"task_index": …}, index=tasks)`` (LeRobot
    reads it with ``pandas.read_parquet`` and looks tasks up in the index), the index named
    ``task`` so that readers without pandas see a ``task`` column. subtasks.parquet is the
    same with ``subtask`` (LeRobot 0.4 and 0.5 look a frame's ``subtask_index`` up in it)."""
    index = f"{name}_index"
    table = pa.table({index: pa.array(list(tasks.values()), pa.int64()), name: list(tasks)})
    pandas_metadata = {
        "index_columns": [name],
        "column_indexes": [
            {
                "name": None,
                "field_name": None,
                "pandas_type": "unicode",
                "numpy_type": "object",
                "metadata": {"encoding": "UTF-8"},
            }
        ],
        "columns": [
            {
                "name": index,
                "field_name": index,
                "pandas_type": "int64",
                "numpy_type": "int64",
                "metadata": None,
            },
            {
                "name": name,
                "field_name": name,
                "pandas_type": "unicode",
                "numpy_type": "object",
                "metadata": None,
            },
        ],
        "creator": {"library": "pyarrow", "version": pa.__version__},
        "pandas_version": "2.2.0",
    }
    table = table.replace_schema_metadata({"pandas": json.dumps(pandas_metadata)})
    path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(table, path, compression=COMPRESSION)


def write_json(path: Path, value: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(value, indent=4) + "\n", encoding="utf-8")
