"""Action logging: the hand's commanded target (pose and grip) at every logged step, to Parquet.

The row of step k is the target in force once the demonstrator has acted on the state of
step k (`world.hand.target` after `demo.act()` at step k): the command that drives the hand
from step k to k + 1, which is what a policy learning from the frame of step k must output.
At the episode's final step the demonstrator commands nothing more, and the row holds the
target it last commanded. So actions.parquet has exactly the steps of frames.parquet.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from vrdemo.dataset.layout import ACTIONS_FILE
from vrdemo.dataset.tables import ACTION_COLUMNS, PAGE_CHECKSUMS, SCHEMAS
from vrdemo.record.world_api import WorldLike


class ActionLogger:
    def __init__(self, world: WorldLike) -> None:
        self._world = world
        self._steps: list[int] = []
        # Plain floats per row: eight values a step cost less as a tuple than as an array.
        self._rows: list[tuple[float, ...]] = []

    @property
    def last_step(self) -> int | None:
        return self._steps[-1] if self._steps else None

    def log(self) -> None:
        """Append the hand's current target for the current step."""
        position, orientation, grip = self._world.hand.target
        self._steps.append(self._world.step_index)
        self._rows.append((*position, *orientation, grip))

    def table(self) -> pa.Table:
        steps = np.array(self._steps, dtype=np.int32)
        values = np.array(self._rows, dtype=np.float32).reshape(-1, len(ACTION_COLUMNS))
        columns = [pa.array(steps), pa.array(steps.astype(np.float64) * self._world.dt)]
        columns += [pa.array(np.ascontiguousarray(values[:, i])) for i in range(values.shape[1])]
        return pa.Table.from_arrays(columns, schema=SCHEMAS[ACTIONS_FILE])

    def write(self, directory: Path) -> None:
        pq.write_table(
            self.table(),
            directory / ACTIONS_FILE,
            compression="zstd",
            use_dictionary=False,
            use_byte_stream_split=list(ACTION_COLUMNS),
            write_page_checksum=PAGE_CHECKSUMS,
        )
