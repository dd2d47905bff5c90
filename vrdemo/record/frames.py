"""Frame and particle logging: poses and bounding boxes of every link, poses of every particle.

Each logged step appends its rows in a fixed order (models by name, links by index; groups by
name, particles by id): the frame values as plain floats, the particle poses as the arrays
the readout made. The float32 tables are assembled and written once, at the end.

Frames and particles are logged on their own grids (RecordSettings): a particle costs one
PyBullet call per logged step (there is no batched read across bodies), a model's links a
few calls in all, so particles are logged less often by default than the models whose
trajectories people plot and policies learn from.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from vrdemo.dataset.layout import FRAMES_FILE, PARTICLES_FILE
from vrdemo.dataset.tables import FRAME_VALUE_COLUMNS, PAGE_CHECKSUMS, POSE_COLUMNS, SCHEMAS
from vrdemo.record.readout import Readout
from vrdemo.record.world_api import WorldLike
from vrdemo.sim.bullet import pb as p

# Row groups hold whole steps and about this many rows: a scan for one instant reads one
# group (a few hundred kB) and Parquet statistics on `step` let readers skip the rest.
ROW_GROUP_TARGET_ROWS = 32_768


class _StepLog:
    """Rows appended one logged step at a time, written as one sorted table."""

    def __init__(self, world: WorldLike) -> None:
        self._world = world
        self.steps: list[int] = []

    @property
    def last_step(self) -> int | None:
        return self.steps[-1] if self.steps else None

    def _step_columns(self, rows_per_step: int) -> dict[str, pa.Array]:
        steps = np.repeat(np.array(self.steps, dtype=np.int32), rows_per_step)
        return {"step": pa.array(steps), "t": pa.array(steps.astype(np.float64) * self._world.dt)}

    def _write(self, table: pa.Table, path: Path) -> None:
        rows_per_step = max(1, table.num_rows // max(1, len(self.steps)))
        steps_per_group = max(1, ROW_GROUP_TARGET_ROWS // rows_per_step)
        floats = [f.name for f in table.schema if f.type == pa.float32()]
        labels = [f.name for f in table.schema if pa.types.is_dictionary(f.type)]
        pq.write_table(
            table,
            path,
            compression="zstd",
            row_group_size=steps_per_group * rows_per_step,
            # Byte stream split puts the like bytes of float32 values together, which
            # halves the particle file under zstd; dictionaries only for the labels.
            use_dictionary=labels,
            use_byte_stream_split=floats,
            write_page_checksum=PAGE_CHECKSUMS,
        )


class FrameLogger(_StepLog):
    """frames.parquet: the pose and bounding box of every link of every model."""

    def __init__(self, world: WorldLike) -> None:
        super().__init__(world)
        self._models = sorted(world.models)
        self._links = {
            name: sorted(world.models[name].links.items(), key=lambda item: item[1])
            for name in self._models
        }
        # Per model, in row order: its body, its link indices, and those that are links
        # proper (read together with one getLinkStates; the base has its own call).
        plan = [
            (
                world.models[name].body_id,
                [index for _, index in self._links[name]],
                [index for _, index in self._links[name] if index >= 0],
            )
            for name in self._models
        ]
        # Fixed models (mass 0: the floor, the table, the maker, the bowls) never move, so
        # their rows are read at the first logged step and copied after that.
        fixed = [world.models[name].fixed for name in self._models]
        self._moving_plan = [entry for entry, f in zip(plan, fixed, strict=True) if not f]
        self._moving_rows = np.array(
            [not f for f, (_, indices, _) in zip(fixed, plan, strict=True) for _ in indices],
            dtype=bool,
        )
        self._plan = plan
        self._template: np.ndarray | None = None  # the first step's rows, float32
        # The moving models' values of every later step, as plain floats: the caches are cold
        # after a physics step, and a numpy block per step cost more than the reads (about
        # 40 against 20 µs a step, pizza world); the arrays are made once, at the end.
        self._moving_values: list[float] = []

    def log(self) -> None:
        """Append the current step's frame."""
        if self._template is None:
            self._template = _rows(self._read(self._plan, []))
        else:
            self._read(self._moving_plan, self._moving_values)
        self.steps.append(self._world.step_index)

    def check_fixed(self) -> None:
        """Raise if a fixed model moved during the episode: its rows were copied, not read,
        and would be wrong (a world may reset a fixed model only before the first step)."""
        if self._template is None or self._moving_rows.all():
            return
        fixed = ~self._moving_rows
        if not np.array_equal(_rows(self._read(self._plan, []))[fixed], self._template[fixed]):
            moved = [m for m in self._models if self._world.models[m].fixed]
            raise RuntimeError(f"a fixed model moved during the episode (one of {moved})")

    def _read(self, plan: list[tuple[int, list[int], list[int]]], into: list[float]) -> list[float]:
        """Append the values of the models in `plan`, read from PyBullet now, to `into`."""
        # Client ids passed by position: the reads are a few dozen PyBullet calls, and
        # per-row tuples and keyword arguments would cost as much as the calls.
        client = self._world.client
        base, aabb, link_states = p.getBasePositionAndOrientation, p.getAABB, p.getLinkStates
        extend = into.extend
        for body, indices, moving in plan:
            states = iter(link_states(body, moving, physicsClientId=client) if moving else ())
            for index in indices:
                if index < 0:
                    pose = base(body, client)
                else:
                    state = next(states)
                    pose = state[4], state[5]  # the link frame's world position, orientation
                extend(pose[0])
                extend(pose[1])
                low, high = aabb(body, index, client)
                extend(low)
                extend(high)
        return into

    def _values(self) -> np.ndarray:
        """(steps x rows, 13) float32: the fixed rows repeated, the moving ones as logged."""
        if self._template is None:
            return np.empty((0, len(FRAME_VALUE_COLUMNS)), dtype=np.float32)
        blocks = np.repeat(self._template[None], len(self.steps), axis=0)
        shape = (len(self.steps) - 1, int(self._moving_rows.sum()), len(FRAME_VALUE_COLUMNS))
        blocks[1:, self._moving_rows] = _rows(self._moving_values).reshape(shape)
        return blocks.reshape(-1, len(FRAME_VALUE_COLUMNS))

    def table(self) -> pa.Table:
        names = [(model, link) for model in self._models for link, _ in self._links[model]]
        values = self._values()
        return _table(
            SCHEMAS[FRAMES_FILE],
            self._step_columns(len(names)),
            {
                "model": _labels([m for m, _ in names], len(self.steps)),
                "link": _labels([link for _, link in names], len(self.steps)),
            },
            dict(zip(FRAME_VALUE_COLUMNS, values.T, strict=True)),
        )

    def write(self, directory: Path) -> None:
        self._write(self.table(), directory / FRAMES_FILE)


class ParticleLogger(_StepLog):
    """particles.parquet: the pose of every particle of every group (read through the
    `Readout`, which detection at the same step shares)."""

    def __init__(self, world: WorldLike, readout: Readout) -> None:
        super().__init__(world)
        self._readout = readout
        self._groups = sorted(world.particle_groups)
        # The readout's arrays of each logged step, kept as they are (cast once, at the end).
        self._poses: list[np.ndarray] = []

    def log(self) -> None:
        """Append the current step's particle poses (a world without particles logs none)."""
        if self._groups:
            self._poses.extend(self._readout.particle_poses(g) for g in self._groups)
            self.steps.append(self._world.step_index)

    def table(self) -> pa.Table:
        counts = [len(self._world.particle_groups[g].body_ids) for g in self._groups]
        groups = [g for g, n in zip(self._groups, counts, strict=True) for _ in range(n)]
        ids = np.concatenate(
            [np.arange(n, dtype=np.int32) for n in counts] or [np.empty(0, np.int32)]
        )
        values = _stack(self._poses, len(POSE_COLUMNS))
        return _table(
            SCHEMAS[PARTICLES_FILE],
            self._step_columns(sum(counts)),
            {
                "group": _labels(groups, len(self.steps)),
                "particle": pa.array(np.tile(ids, len(self.steps))),
            },
            dict(zip(POSE_COLUMNS, values.T, strict=True)),
        )

    def write(self, directory: Path) -> None:
        self._write(self.table(), directory / PARTICLES_FILE)


def _rows(values: list[float]) -> np.ndarray:
    """Flat floats as (N, 13) float32 frame rows."""
    return np.array(values, dtype=np.float32).reshape(-1, len(FRAME_VALUE_COLUMNS))


def _stack(blocks: list[np.ndarray], width: int) -> np.ndarray:
    if not blocks:
        return np.empty((0, width), dtype=np.float32)
    return np.concatenate(blocks, dtype=np.float32)


def _labels(per_step: list[str], steps: int) -> pa.DictionaryArray:
    """The same labels every step, as a dictionary column (dictionary sorted)."""
    dictionary = sorted(set(per_step))
    code = {label: i for i, label in enumerate(dictionary)}
    codes = np.tile(np.array([code[label] for label in per_step], dtype=np.int32), steps)
    return pa.DictionaryArray.from_arrays(pa.array(codes), pa.array(dictionary, pa.string()))


def _table(
    schema: pa.Schema,
    steps: dict[str, pa.Array],
    labels: dict[str, pa.Array],
    values: dict[str, np.ndarray],
) -> pa.Table:
    columns = {**steps, **labels, **{k: pa.array(v, pa.float32()) for k, v in values.items()}}
    return pa.table([columns[field.name] for field in schema], schema=schema)
