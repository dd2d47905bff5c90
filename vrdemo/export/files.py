"""Parquet files written row group by row group, rolling over to the next file by size.

LeRobot v3.0 keeps many episodes per file: ``chunk-{chunk:03d}/file-{file:03d}.parquet``, a new
file once the current one would pass ``limit_mb``, a new chunk after ``chunks_size`` files
(as LeRobotDataset._save_episode_data decides). Nothing is held but the row group in hand.
"""

from __future__ import annotations

from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

CHUNK_FILE = "chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
COMPRESSION = "zstd"


class RollingParquet:
    def __init__(self, root: Path, schema: pa.Schema, limit_mb: float, chunks_size: int) -> None:
        self.root = root
        self.schema = schema
        self.limit_bytes = limit_mb * 1024 * 1024
        self.chunks_size = chunks_size
        self.chunk_index = 0
        self.file_index = 0
        self.rows_in_file = 0
        self.writer: pq.ParquetWriter | None = None
        self.bytes_written = 0

    @property
    def path(self) -> Path:
        name = CHUNK_FILE.format(chunk_index=self.chunk_index, file_index=self.file_index)
        return self.root / name

    def write(self, table: pa.Table) -> tuple[int, int]:
        """Append ``table`` (one episode, or a batch of rows) whole to the current file, or to
        a new one if it would make the current one pass the size limit; return the file's
        (chunk_index, file_index)."""
        placed = self.place(table.num_rows)
        self.append(table)
        return placed

    def place(self, rows: int) -> tuple[int, int]:
        """Choose the file the next ``rows`` rows go to (rolling over if they would not fit)."""
        if self.writer is not None and self.rows_in_file:
            size = self.path.stat().st_size
            if size + size / self.rows_in_file * rows >= self.limit_bytes:
                self._close()
                if self.file_index == self.chunks_size - 1:
                    self.chunk_index, self.file_index = self.chunk_index + 1, 0
                else:
                    self.file_index += 1
        if self.writer is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            # Dictionary encoding of float vectors finds no repeats and costs three quarters
            # of the write time (measured: 0.67 s against 0.15 s for 4 episodes).
            self.writer = pq.ParquetWriter(
                self.path, self.schema, compression=COMPRESSION, use_dictionary=False
            )
            self.rows_in_file = 0
        return self.chunk_index, self.file_index

    def append(self, table: pa.Table) -> None:
        """Write ``table`` to the file :meth:`place` chose, as one row group."""
        assert self.writer is not None, "place() first"
        self.writer.write_table(table.cast(self.schema))
        self.rows_in_file += table.num_rows

    def _close(self) -> None:
        if self.writer is not None:
            self.writer.close()
            self.bytes_written += self.path.stat().st_size
            self.writer = None

    def close(self) -> None:
        self._close()
