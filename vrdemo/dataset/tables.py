"""The episode's three Parquet tables as the recorder writes them, and the check of one file's
footer against them (docs/dataset.md).

:data:`SCHEMAS` is the one statement of each table's columns and types: the recorder builds its
tables from it, ``vrdemo check`` compares a file's schema with it exactly, and the readers check
the columns they read (:func:`check_table` with ``columns``). Reading a footer costs a fraction
of a millisecond and no data page; a file whose footer does not read, lacks a column, has a
column of another kind or not the rows meta.json recorded is a DatasetError naming it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, Final

import pyarrow as pa
import pyarrow.parquet as pq

from vrdemo.dataset.episodes import Episode
from vrdemo.dataset.errors import DatasetError
from vrdemo.dataset.layout import ACTIONS_FILE, FRAMES_FILE, PARTICLES_FILE
from vrdemo.dataset.models import EpisodeMeta, FileStamp
from vrdemo.dataset.stamps import check_episode_file

POSE_COLUMNS: Final = ("x", "y", "z", "qx", "qy", "qz", "qw")
AABB_COLUMNS: Final = (
    "aabb_min_x",
    "aabb_min_y",
    "aabb_min_z",
    "aabb_max_x",
    "aabb_max_y",
    "aabb_max_z",
)
FRAME_VALUE_COLUMNS: Final = POSE_COLUMNS + AABB_COLUMNS
ACTION_COLUMNS: Final = (*POSE_COLUMNS, "grip")

_LABELS = pa.dictionary(pa.int32(), pa.string())
_STEP = [("step", pa.int32()), ("t", pa.float64())]
SCHEMAS: Final = {
    FRAMES_FILE: pa.schema(
        [*_STEP, ("model", _LABELS), ("link", _LABELS)]
        + [(c, pa.float32()) for c in FRAME_VALUE_COLUMNS]
    ),
    PARTICLES_FILE: pa.schema(
        [*_STEP, ("group", _LABELS), ("particle", pa.int32())]
        + [(c, pa.float32()) for c in POSE_COLUMNS]
    ),
    ACTIONS_FILE: pa.schema([*_STEP] + [(c, pa.float32()) for c in ACTION_COLUMNS]),
}
"""Each table's columns, in the order written: ``step`` (int32) and ``t`` (float64) first,
labels as int32-keyed dictionaries of strings, values as float32."""

READ_COLUMNS: Final = {
    FRAMES_FILE: ("step", "t", "model", "link", *FRAME_VALUE_COLUMNS),
    PARTICLES_FILE: ("step", "t", "group", "particle", "x", "y", "z"),
    ACTIONS_FILE: ("step", *ACTION_COLUMNS),
}
"""The columns the readers need of each table (the raw store, the exports, the studio): a
table is read only once its footer has them, of the kinds of type the recorder writes."""

PAGE_CHECKSUMS: Final = True
"""The recorder writes a CRC-32 into every page header (about 100 bytes a file): a reader that
verifies them (pyarrow's ``page_checksum_verification``, as ``vrdemo check`` and the exports
read) finds a flipped byte in a page, which would otherwise decode as another value."""


def check_table(
    path: Path,
    rows: int | None = None,
    columns: Iterable[str] | None = None,
    meta: EpisodeMeta | None = None,
) -> int:
    """Check a table's footer against :data:`SCHEMAS` (the file's kind is its name): every
    column, of exactly its type; with ``columns``, only those, each of a type of the same kind
    (an int64 ``step`` reads as well as an int32 one). The file must have ``rows`` rows when
    given (meta.json's count), else at least one: every episode logs its first and last step
    (only a world without particles has a particles table without rows). With ``meta``, the
    footer must also be of meta.json's step grid (:func:`check_footer_grid`). Returns the
    count."""
    try:
        metadata = pq.ParquetFile(path).metadata
        schema = metadata.schema.to_arrow_schema()
    except PermissionError:
        raise DatasetError(path, "cannot read: Permission denied") from None
    except (OSError, pa.ArrowException) as error:
        raise DatasetError(path, f"not a readable Parquet file: {reason(error)}") from None
    expected = SCHEMAS[path.name]
    exact = columns is None
    for name in expected.names if columns is None else columns:
        index = schema.get_field_index(name)
        if index < 0:
            raise DatasetError(path, f'column "{name}": missing')
        found, wanted = schema.field(index).type, expected.field(name).type
        if found != wanted if exact else kind(found) != kind(wanted):
            raise DatasetError(path, f'column "{name}": of type {found}, expected {wanted}')
    if exact and schema.names != expected.names:
        extra = [name for name in schema.names if name not in expected.names]
        what = f'a column "{extra[0]}" the recorder does not write' if extra else "columns"
        raise DatasetError(path, f"{what} (expected {', '.join(expected.names)} in order)")
    if rows is not None and metadata.num_rows != rows:
        raise DatasetError(path, f"{metadata.num_rows} rows, meta.json records {rows}")
    if metadata.num_rows == 0 and rows is None:
        raise DatasetError(path, "no rows (an episode logs at least its first and last step)")
    if meta is not None:
        check_footer_grid(path, metadata, meta)
    return metadata.num_rows


def grid_steps(steps: int, every: int) -> int:
    """How many steps a grid logs: step 0, every ``every``-th, and the final step ``steps``."""
    return steps // every + 1 + (steps % every != 0)


def check_footer_grid(path: Path, metadata: pq.FileMetaData, meta: EpisodeMeta) -> None:
    """What a reader checks of a table's step grid from its footer alone (no data page): its
    rows are those meta.json's grid logs (the steps of ``steps`` and ``log_every_steps``, or
    ``particle_log_every_steps`` for particles; one row a step for actions, each group's
    particles a step for particles, the same whole number of rows a step for frames), and its
    first and last ``step`` and ``t`` (the row groups' statistics) are 0 and meta.json's
    ``steps`` and ``steps × dt``. A grid with steps missing or out of place inside it is left to
    ``vrdemo check``, which reads the column."""
    physics, rows = meta.physics, metadata.num_rows
    if path.name == PARTICLES_FILE:
        per_step = sum(group.count for group in meta.particle_groups.values())
        every = physics.particle_log_every_steps or physics.log_every_steps
    else:
        per_step = 1 if path.name == ACTIONS_FILE else 0  # frames: some rows a step
        every = physics.log_every_steps
    logged = grid_steps(meta.steps, every)
    grid = f"the {logged} steps of meta.json's grid (0 to {meta.steps}, every {every})"
    if path.name == PARTICLES_FILE and per_step == 0:
        return  # a world without particles: no rows (check_table), no grid
    if per_step and rows != logged * per_step:
        what = "one row" if per_step == 1 else f"{per_step} particles"
        raise DatasetError(path, f"{rows} rows, but {grid} hold {logged * per_step} ({what} each)")
    if not per_step and rows % logged:
        raise DatasetError(path, f"{rows} rows, not the same number at each of {grid}")
    first, last = column_range(metadata, "step")
    if first is not None and (first, last) != (0, meta.steps):
        raise DatasetError(
            path,
            f'column "step": from {first} to {last}, but meta.json\'s grid is from 0'
            f" to {meta.steps}",
        )
    _, end = column_range(metadata, "t")
    expected = meta.steps * physics.dt
    if end is not None and abs(end - expected) > 1e-9 + physics.dt * 1e-6:
        raise DatasetError(
            path, f'column "t": ends at {end}, but meta.json\'s steps × physics.dt is {expected}'
        )


def column_range(metadata: pq.FileMetaData, column: str) -> tuple[Any, Any]:
    """The least and greatest value of a column by the row groups' statistics (None, None
    where a row group has none: a file another writer wrote)."""
    lows, highs = [], []
    for group in range(metadata.num_row_groups):
        row_group = metadata.row_group(group)
        for index in range(row_group.num_columns):
            chunk = row_group.column(index)
            if chunk.path_in_schema == column:
                stats = chunk.statistics
                if stats is None or not stats.has_min_max:
                    return None, None
                lows.append(stats.min)
                highs.append(stats.max)
    return (min(lows), max(highs)) if lows else (None, None)


def kind(type_: pa.DataType) -> str:
    """integer, number or text: what a reader needs of a column's type."""
    if pa.types.is_dictionary(type_):
        type_ = type_.value_type
    if pa.types.is_integer(type_):
        return "integer"
    if pa.types.is_floating(type_):
        return "number"
    return "text" if pa.types.is_string(type_) or pa.types.is_large_string(type_) else str(type_)


def reason(error: Exception) -> str:
    """An Arrow error's message on one line."""
    return " ".join(str(error).split()) or type(error).__name__


def expected_rows(name: str, stamp: FileStamp | None, meta: EpisodeMeta) -> int | None:
    """The rows a table must have: its stamp's, else none is known (except that a world
    without particles has a particles table without rows)."""
    if stamp is not None:
        return stamp.rows
    if name == PARTICLES_FILE and not meta.particle_groups:
        return 0
    return None


def check_episode_table(episode: Episode, name: str, columns: Iterable[str] | None = None) -> int:
    """The check every reader makes of an episode's table before it reads it, a stat and the
    footer (well under a millisecond): the size meta.json's stamp records, the ``columns`` it
    reads (all, exactly, when None) of the recorder's kinds, and the stamped rows (else at
    least one). Raises the DatasetError ``vrdemo check`` gives; returns the rows."""
    meta = episode.meta
    stamp = meta.files.get(name) if meta.files is not None else None
    path = check_episode_file(episode, name)
    return check_table(path, expected_rows(name, stamp, meta), columns, meta)


def check_episode_tables(episode: Episode) -> None:
    """What ``vrdemo info`` checks of every episode's tables, at the cost of a ``stat`` each
    where meta.json stamps them: their sizes (a truncated or rewritten table has another);
    an episode without stamps has its footers checked instead (:func:`check_episode_table`,
    for the columns the readers need), several times a meta.json's parse."""
    files = episode.meta.files
    for name, columns in READ_COLUMNS.items():
        if files is not None:
            check_episode_file(episode, name)
        else:
            check_episode_table(episode, name, columns)


def read_episode_table(episode: Episode, name: str, columns: Sequence[str]) -> pa.Table:
    """``columns`` of an episode's table, after :func:`check_episode_table`, every page's CRC
    verified where the recorder wrote one (:data:`PAGE_CHECKSUMS`)."""
    check_episode_table(episode, name, columns)
    return read_pages(episode.folder / name, columns)


def read_pages(path: Path, columns: Sequence[str] | None = None) -> pa.Table:
    """Every page of a table's ``columns`` (all when None) decoded, CRCs verified."""
    try:
        return pq.read_table(path, columns=columns, page_checksum_verification=True)
    except PermissionError:
        raise DatasetError(path, "cannot read: Permission denied") from None
    except (OSError, pa.ArrowException) as error:
        raise DatasetError(path, f"a page does not read: {reason(error)}") from None
