"""The replay device: the live loop driven by a recorded episode's actions.parquet, or by a
script of targets (a CSV file of waypoints with the same columns, e.g. worlds/cup.targets.csv).

At each control tick it commands the target of the current step — a recording's row of the
latest logged step at or before it (targets hold between rows), a script's straight line
between its waypoints — and saves the take once the world reaches the last row's step: a
replayed episode ends at the step its source ended. A recording's rows are taken as they are
(float32, the precision the live loop commands), so a take replayed at the control grid it
was recorded with repeats it (docs/demonstrate.md says how exactly). It reads no input and shows
nothing; `pace=False` (the default for `vrdemo replay`) runs it as fast as the machine can.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pyarrow as pa

from vrdemo.dataset.episodes import Episode, episode_at
from vrdemo.dataset.layout import ACTIONS_FILE
from vrdemo.dataset.tables import read_episode_table
from vrdemo.devices.base import Control, DeviceError, Status, Take, TakeEvent

COLUMNS = ("x", "y", "z", "qx", "qy", "qz", "qw", "grip")


class Targets:
    """A table of commanded targets: steps (K,) ascending and values (K, 8) float32."""

    def __init__(
        self, steps: np.ndarray, values: np.ndarray, source: str, interpolate: bool = False
    ) -> None:
        if len(steps) == 0:
            raise DeviceError(f"{source}: no targets")
        if np.any(np.diff(steps) <= 0):
            raise DeviceError(f"{source}: the steps must increase")
        if steps[0] != 0:
            raise DeviceError(f"{source}: the first target must be at step 0, not {steps[0]}")
        self.steps = steps.astype(np.int64)
        # A recording's targets are float32 and taken as they are; a script's are waypoints.
        self.values = values.astype(np.float64 if interpolate else np.float32)
        self.source = source
        self.interpolate = interpolate

    @classmethod
    def read(cls, path: Path, dt: float | None = None) -> Targets:
        """actions.parquet (or any Parquet file with step and the target columns), or a
        CSV script with a header: step or t (seconds: needs `dt`), then x y z qx qy qz qw
        grip. A recorded episode's actions.parquet is read as every reader of it reads it
        (:meth:`of_episode`)."""
        if path.suffix == ".csv":
            return cls._read_csv(path, dt)
        episode = episode_at(path.parent) if path.name == ACTIONS_FILE else None
        if episode is not None:
            return cls.of_episode(episode)
        import pyarrow.parquet as pq

        try:
            table = pq.read_table(path, columns=["step", *COLUMNS])
        except (OSError, KeyError, ValueError) as error:
            raise DeviceError(f"{path}: cannot read the targets ({error})") from None
        return cls.of_table(table, str(path))

    @classmethod
    def of_episode(cls, episode: Episode) -> Targets:
        """A recorded episode's commands, its actions.parquet checked first as every reader
        checks a table (vrdemo.dataset.tables: its stamp's size, its footer's columns, rows
        and step grid, then every page's CRC): a DatasetError naming the file otherwise."""
        table = read_episode_table(episode, ACTIONS_FILE, ["step", *COLUMNS])
        return cls.of_table(table, str(episode.actions))

    @classmethod
    def of_table(cls, table: pa.Table, source: str) -> Targets:
        steps = table.column("step").to_numpy()
        values = np.column_stack([table.column(c).to_numpy() for c in COLUMNS])
        return cls(steps, values, source)

    @classmethod
    def _read_csv(cls, path: Path, dt: float | None) -> Targets:
        try:
            with path.open(newline="", encoding="utf-8") as handle:
                rows = list(csv.DictReader(handle))
        except OSError as error:
            raise DeviceError(f"{path}: cannot read: {error.strerror}") from None
        if not rows:
            raise DeviceError(f"{path}: no targets")
        header = set(rows[0])
        missing = [c for c in COLUMNS if c not in header]
        if missing or not ({"step", "t"} & header):
            raise DeviceError(f"{path}: the header needs step or t, and {', '.join(COLUMNS)}")
        steps, values = [], []
        for line, row in enumerate(rows, start=2):
            try:
                if "step" in row and row["step"] not in ("", None):
                    steps.append(int(row["step"]))
                elif dt is None:
                    raise DeviceError(f"{path}:{line}: t needs the world's dt")
                else:
                    steps.append(round(float(row["t"]) / dt))
                values.append([float(row[c]) for c in COLUMNS])
            except ValueError as error:
                raise DeviceError(f"{path}:{line}: not a number ({error})") from None
        return cls(np.array(steps), np.array(values), str(path), interpolate=True)

    @property
    def last_step(self) -> int:
        return int(self.steps[-1])

    def at(self, step: int) -> np.ndarray:
        """The target at `step`: a recording's latest row at or before it; between a
        script's waypoints, the straight line (quaternions normalised)."""
        row = max(int(np.searchsorted(self.steps, step, side="right")) - 1, 0)
        if not self.interpolate or row + 1 >= len(self.steps):
            return self.values[row]
        start, stop = self.steps[row], self.steps[row + 1]
        w = (step - start) / (stop - start)
        value = (1.0 - w) * self.values[row] + w * self.values[row + 1]
        value[3:7] /= np.linalg.norm(value[3:7])
        return value


class ReplayDevice:
    name = "replay"

    def __init__(self, targets: Targets) -> None:
        self.targets = targets
        self._take: Take | None = None

    def begin(self, take: Take) -> None:
        self._take = take

    def read(self) -> Control:
        assert self._take is not None, "read before begin"
        step = self._take.world.step_index
        if step >= self.targets.last_step:
            return Control(events=frozenset({TakeEvent.SAVE}))
        row = self.targets.at(step)
        pose = (
            (float(row[0]), float(row[1]), float(row[2])),
            (float(row[3]), float(row[4]), float(row[5]), float(row[6])),
        )
        return Control(pose=pose, grip=float(row[7]))

    def show(self, status: Status) -> None:
        pass

    def end(self, outcome: str) -> None:
        pass

    def close(self) -> None:
        pass
