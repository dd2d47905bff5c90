"""The raw store: a dataset's Parquet frame and particle tables, read in place with DuckDB.

Nothing is loaded whole. Each read names the episode files it needs and selects one instant
or one interval; since rows are sorted by step, DuckDB's filter pushdown skips the row groups
that cannot hold them. Every value that comes from a rule (times, model and group names)
reaches DuckDB as a bound parameter or as a column of a registered Arrow table of requests,
never as SQL text; file paths come from the dataset's own episode list.

Reads are batched: each method takes a list of requests and answers them with one query, so
that a rule asking for the roundness of 500 pancakes costs one DuckDB round trip, not 500.

"The state at instant T" is the last logged step with ``t <= T``, in the episode's own
simulation seconds. Reads find those steps first, from each file's timeline (its logged steps
and their times, read once per file and kept: recorded files never change), so that the
read itself joins on constant steps and DuckDB skips the row groups that cannot hold them.
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path
from typing import Any

import duckdb
import numpy as np
import pyarrow as pa

from vrdemo.dataset import Dataset, DatasetError, Episode
from vrdemo.dataset.tables import READ_COLUMNS, check_episode_table

NO_STEP = -1
"""The step of a request for an instant before the file's first logged step."""


class RawStore:
    """DuckDB over the Parquet files of a dataset's episodes (vrdemo.dataset finds them)."""

    def __init__(self, dataset: Dataset) -> None:
        self.dataset = dataset
        self.root = dataset.root
        self.episodes = dataset.episodes
        self.connection = duckdb.connect()
        self.round_trips = 0  # DuckDB queries run, for tests and benchmarks
        self.timelines: dict[str, tuple[np.ndarray, np.ndarray]] = {}  # file: steps, times
        self.folders: dict[Path, Episode] | None = None  # by folder, made on first need
        self.checked: set[str] = set()  # files whose size and footer have been checked

    @classmethod
    def open(cls, root: str | Path) -> RawStore:
        return cls(Dataset.open(root))

    def episode(self, iri: str) -> Episode | None:
        return self.episodes.get(str.__str__(iri))

    def in_folder(self, folder: Path) -> Episode:
        """The episode whose files are in ``folder`` (every file the store reads is one's)."""
        if self.folders is None:
            self.folders = {e.folder: e for e in self.episodes.values()}
        return self.folders[folder]

    # -- particles ------------------------------------------------------------------------
    def particles_at(self, requests: list[tuple[Episode, str, float]]) -> list[np.ndarray]:
        """For each (episode, group, T): an (N, 4) array of particle id, x, y, z at T,
        sorted by particle id (empty when the group has no particles logged by then)."""
        if not requests:
            return []
        files = [str(e.particles) for e, _, _ in requests]
        steps = self.steps_at(files, [t for _, _, t in requests])
        rows = self.query(
            """
            SELECT q.i, p.particle, p.x, p.y, p.z
            FROM requests q JOIN read_parquet($files, filename = true) p
              ON p.filename = q.file AND p.step = q.step AND p."group" = q.name
            ORDER BY q.i, p.particle
            """,
            [(f, name, s) for f, (_, name, _), s in zip(files, requests, steps, strict=True)],
            ("file", "name", "step"),
        )
        return split_by_request(rows, len(requests), 4)

    # -- frames ---------------------------------------------------------------------------
    def poses_at(self, requests: list[tuple[Episode, str, str, float]]) -> list[np.ndarray | None]:
        """For each (episode, model, link, T): x, y, z, qx, qy, qz, qw at T, or None."""
        if not requests:
            return []
        files = [str(e.frames) for e, _, _, _ in requests]
        steps = self.steps_at(files, [t for _, _, _, t in requests])
        rows = self.query(
            """
            SELECT q.i, p.x, p.y, p.z, p.qx, p.qy, p.qz, p.qw
            FROM requests q JOIN read_parquet($files, filename = true) p
              ON p.filename = q.file AND p.step = q.step AND p.model = q.name AND p.link = q.link
            ORDER BY q.i
            """,
            [
                (f, model, link, s)
                for f, (_, model, link, _), s in zip(files, requests, steps, strict=True)
            ],
            ("file", "name", "link", "step"),
        )
        poses = split_by_request(rows, len(requests), 8)
        return [p[0] if len(p) else None for p in poses]

    def boxes_at(self, requests: list[tuple[Episode, str, float]]) -> list[np.ndarray | None]:
        """For each (episode, model, T): the model's bounding box at T, the union of its
        links' boxes, as min x, y, z then max x, y, z; None when the model is not logged."""
        if not requests:
            return []
        files = [str(e.frames) for e, _, _ in requests]
        steps = self.steps_at(files, [t for _, _, t in requests])
        rows = self.query(
            """
            SELECT q.i, min(p.aabb_min_x), min(p.aabb_min_y), min(p.aabb_min_z),
                   max(p.aabb_max_x), max(p.aabb_max_y), max(p.aabb_max_z)
            FROM requests q JOIN read_parquet($files, filename = true) p
              ON p.filename = q.file AND p.step = q.step AND p.model = q.name
            GROUP BY q.i
            ORDER BY q.i
            """,
            [(f, model, s) for f, (_, model, _), s in zip(files, requests, steps, strict=True)],
            ("file", "name", "step"),
        )
        boxes = split_by_request(rows, len(requests), 7)
        return [b[0] if len(b) else None for b in boxes]

    def trajectories(
        self, requests: list[tuple[Episode, str, str, float, float]]
    ) -> list[np.ndarray]:
        """For each (episode, model, link, start, end): a (K, 8) array of t, x, y, z, qx, qy,
        qz, qw over the logged steps with start <= t <= end, in time order."""
        if not requests:
            return []
        rows = self.query(
            """
            SELECT q.i, p.t, p.x, p.y, p.z, p.qx, p.qy, p.qz, p.qw
            FROM requests q JOIN read_parquet($files, filename = true) p
              ON p.filename = q.file AND p.model = q.name AND p.link = q.link
             AND p.t >= q.t0 AND p.t <= q.t1
            ORDER BY q.i, p.step
            """,
            [(str(e.frames), m, link, float(t0), float(t1)) for e, m, link, t0, t1 in requests],
            ("file", "name", "link", "t0", "t1"),
        )
        return split_by_request(rows, len(requests), 9)

    # -- instants --------------------------------------------------------------------------
    def steps_at(self, files: list[str], times: list[float]) -> list[int]:
        """For each (file, T): the last logged step with t <= T, or NO_STEP."""
        self.read_timelines(sorted(set(files) - self.timelines.keys()))
        found = []
        for file, t in zip(files, times, strict=True):
            steps, step_times = self.timelines[file]
            k = int(np.searchsorted(step_times, t, side="right")) - 1  # times grow with steps
            found.append(int(steps[k]) if k >= 0 else NO_STEP)
        return found

    def read_timelines(self, files: list[str]) -> None:
        """The logged steps and their times of each file, in one query (two columns only)."""
        if not files:
            return
        rows = self.query(
            """
            SELECT p.filename, p.step, min(p.t) AS t
            FROM read_parquet($files, filename = true) p
            GROUP BY p.filename, p.step
            ORDER BY p.filename, p.step
            """,
            [(f,) for f in files],
            ("file",),
        )
        names, steps, times = rows["filename"], rows["step"], rows["t"]
        empty = (np.empty(0, np.int32), np.empty(0, np.float64))
        self.timelines |= dict.fromkeys(files, empty)  # a file with no rows has no steps
        starts = [0, *(np.flatnonzero(names[1:] != names[:-1]) + 1), len(names)]
        for a, b in itertools.pairwise(starts):
            if b > a:
                self.timelines[str(names[a])] = (steps[a:b], times[a:b])

    # -- the one way to run a batched query -----------------------------------------------
    def query(self, sql: str, requests: list[tuple[Any, ...]], columns: tuple[str, ...]) -> Any:
        """Run ``sql`` with the requests as the Arrow table ``requests`` (column ``i`` is the
        request's index) and ``$files`` as the list of files they name."""
        table = pa.table(
            {"i": pa.array(range(len(requests)), pa.int32())}
            | {c: [r[k] for r in requests] for k, c in enumerate(columns)}
        )
        files = sorted({r[0] for r in requests})
        for file in files:
            if file not in self.checked:  # its stamp and footer, before DuckDB reads it
                path = Path(file)
                episode = self.in_folder(path.parent)
                check_episode_table(episode, path.name, READ_COLUMNS[path.name])
                self.checked.add(file)
        self.round_trips += 1
        cursor = self.connection.cursor()
        try:
            cursor.register("requests", table)
            return cursor.execute(sql, {"files": literal_paths(files)}).fetchnumpy()
        except duckdb.Error as error:  # damage past the footer: a page that does not decode
            raise DatasetError(
                culprit(files, error), f"cannot be read: {first_line(error)}"
            ) from None
        finally:
            cursor.close()


def literal_paths(files: list[str]) -> list[str]:
    """The paths for DuckDB's read_parquet, which reads each as a glob pattern: a dataset in
    a folder named ``data[12]`` would otherwise read ``data1``'s files (and find none of its
    own), one named ``a*`` every folder that starts with ``a``. Each wildcard is put in
    brackets, the glob's way of writing it literally; the ``filename`` column then gives the
    path as it is."""
    return [re.sub(r"([*?\[])", r"[\1]", f) for f in files]


def split_by_request(rows: dict[str, np.ndarray], count: int, width: int) -> list[np.ndarray]:
    """Cut a result whose first column is the request index into one array per request."""
    names = list(rows)
    index = rows[names[0]]
    values = (
        np.column_stack([rows[n].astype(np.float64) for n in names[1:]])
        if len(index)
        else (np.empty((0, width - 1)))
    )
    bounds = np.searchsorted(index, np.arange(count + 1))
    return [values[a:b] for a, b in itertools.pairwise(bounds)]


def culprit(files: list[str], error: Exception) -> str:
    """The file a DuckDB error is about (its message names it), else the first file."""
    text = str(error)
    return next((f for f in files if f in text), files[0] if files else "<dataset>")


def first_line(error: Exception) -> str:
    return str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
