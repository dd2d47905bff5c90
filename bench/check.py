"""What verifying a dataset costs, and what each check finds.

    python bench/check.py [--data data/sample] [--flips 200] [--seed 7]

Three tables, all measured in this process on the same files, each with its peer measured in
the same run (the machine is shared: absolute times drift, ratios less):

1. ``vrdemo check`` per episode without hashes (the peer), with hashes, a knowledge base's
   first open (no triple cache) and reading every byte, on a copy of the dataset whose
   meta.json files are given stamps (data/sample predates them);
2. the parts of one episode's check: stat of the five files, the SHA-256 of its bytes, the
   footers, every page read with CRCs verified (against the same read without verification),
   events.ttl parsed, the step grids; and the readers' cheap footer check against the
   timeline query the raw store makes on a file's first touch anyway;
3. ``--flips`` copies of one frames.parquet with 16 consecutive bytes inverted at a random
   offset in its data pages, written without and with page checksums: how many read back
   silently different, how many pyarrow (verifying CRCs) and DuckDB refuse, and how many the
   SHA-256 stamp catches.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import duckdb
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from rdflib import Graph

from vrdemo.dataset.check import CheckReport, check_dataset, check_episode, check_grid
from vrdemo.dataset.episodes import Dataset
from vrdemo.dataset.models import dump
from vrdemo.dataset.stamps import file_sha256, sealed, stamp_files
from vrdemo.dataset.tables import READ_COLUMNS, SCHEMAS, check_episode_tables, check_table
from vrdemo.kb import KnowledgeBase


def best(run: Callable[[], object], repeat: int = 3) -> float:
    """The best of ``repeat`` wall-clock times of ``run`` (seconds)."""
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        run()
        times.append(time.perf_counter() - started)
    return min(times)


def stamped_copy(data: Path, work: Path) -> Path:
    """A copy of ``data`` whose meta.json files carry stamps (data/sample predates them)."""
    root = Path(shutil.copytree(data, work / "stamped", ignore=shutil.ignore_patterns(".*")))
    for episode in Dataset.open(root).episodes.values():
        meta = sealed(episode.meta.model_copy(update={"files": stamp_files(episode.folder)}))
        episode.meta_path.write_text(dump(meta), encoding="utf-8")
    return root


def episode_files(data: Path) -> list[Path]:
    return sorted(data.glob("scenario=*/episode=*/*"))


def cold_open(data: Path) -> None:
    shutil.rmtree(data / ".vrdemo-cache", ignore_errors=True)
    KnowledgeBase.open(data)


def whole_check(data: Path) -> None:
    episodes = len(Dataset.open(data).episodes)
    size = sum(p.stat().st_size for p in episode_files(data))
    plain = best(lambda: check_dataset(data, hashes=False), 2)
    rows = [
        ("vrdemo check --no-hashes (peer)", plain),
        ("vrdemo check (hashes)", best(lambda: check_dataset(data, hashes=True), 2)),
        ("KnowledgeBase.open, no triple cache", best(lambda: cold_open(data), 2)),
        ("every file's bytes read", best(lambda: [p.read_bytes() for p in episode_files(data)])),
    ]
    print(f"## vrdemo check, {episodes} stamped episodes, {size / 1e6:.1f} MB")
    print("| what | ms per episode | ratio |")
    print("|---|---:|---:|")
    for name, seconds in rows:
        print(f"| {name} | {seconds / episodes * 1e3:.1f} | {seconds / plain:.2f} |")
    print()


def info(data: Path) -> None:
    """What vrdemo info reads of every episode: its meta.json (the peer), then its tables
    checked as info checks them (check_episode_tables: sizes where stamped, else footers)."""
    episodes = list(Dataset.open(data).episodes.values())
    stamped = sum(e.meta.files is not None for e in episodes)
    meta = best(lambda: [e.meta for e in Dataset.open(data).episodes.values()], 7)
    tables = best(lambda: [check_episode_tables(e) for e in episodes], 7)
    print(f"## vrdemo info's reads, {len(episodes)} episodes ({stamped} stamped)")
    print("| what | ms per episode | ratio |")
    print("|---|---:|---:|")
    print(
        f"| dataset opened, every meta.json read (peer) | {meta / len(episodes) * 1e3:.3f} | 1.00 |"
    )
    print(f"| its tables checked | {tables / len(episodes) * 1e3:.3f} | {tables / meta:.3f} |")
    print()


def parts(data: Path) -> None:
    episode = next(iter(Dataset.open(data).episodes.values()))
    files = sorted(episode.folder.iterdir())
    tables = [episode.frames, episode.actions, episode.particles]
    meta = episode.meta
    size = sum(p.stat().st_size for p in files)
    connection = duckdb.connect()

    def timeline(path: Path) -> None:
        connection.execute(
            "SELECT step, min(t) FROM read_parquet($f) GROUP BY step ORDER BY step",
            {"f": [str(path)]},
        ).fetchall()

    rows = [
        ("stat of the five files", lambda: [p.stat() for p in files]),
        ("the recorder's stamps (stamp_files)", lambda: stamp_files(episode.folder)),
        ("SHA-256 of every byte", lambda: [file_sha256(p) for p in files]),
        ("the three tables' footers, exact schemas", lambda: [check_table(p) for p in tables]),
        (
            "footers, the columns the raw store reads",
            lambda: [check_table(p, columns=READ_COLUMNS[p.name]) for p in tables[::2]],
        ),
        (
            "the raw store's timeline queries (frames, particles)",
            lambda: [timeline(p) for p in tables[::2]],
        ),
        ("every page read, CRCs not verified", lambda: [pq.read_table(p) for p in tables]),
        (
            "every page read, CRCs verified",
            lambda: [pq.read_table(p, page_checksum_verification=True) for p in tables],
        ),
        ("events.ttl parsed (rdflib)", lambda: Graph().parse(str(episode.events))),
        (
            "step grids",
            lambda: [check_grid(p, pq.read_table(p), meta) for p in tables],
        ),
        (
            "the whole episode's check",
            lambda: check_episode(episode, True, CheckReport(data)),
        ),
    ]
    print(f"## One episode's check: {episode.folder.name}, {size / 1e3:.0f} kB")
    print("| part | ms |")
    print("|---|---:|")
    for name, run in rows:
        print(f"| {name} | {best(run, 5) * 1e3:.2f} |")
    print()


def flips(data: Path, count: int, seed: int) -> None:
    source = next(iter(Dataset.open(data).episodes.values())).frames
    original = pq.read_table(source)
    work = Path(tempfile.mkdtemp(prefix="vrdemo-flips-"))
    rng = np.random.default_rng(seed)
    connection = duckdb.connect()
    print(f"## {count} copies of {source.parent.name}/frames.parquet, 16 bytes inverted each")
    print("| written | silently different | refused by pyarrow (CRC) | by DuckDB | by SHA-256 |")
    print("|---|---:|---:|---:|---:|")
    try:
        for checksums in (False, True):
            path = work / f"crc-{checksums}.parquet"
            pq.write_table(
                original.cast(SCHEMAS["frames.parquet"]),
                path,
                compression="zstd",
                use_dictionary=["model", "link"],
                use_byte_stream_split=[c for c in original.column_names if c[0] in "xqa"],
                write_page_checksum=checksums,
            )
            clean, digest = path.read_bytes(), file_sha256(path)
            footer = pq.ParquetFile(path).metadata.serialized_size + 8
            different = pyarrow_refused = duckdb_refused = hash_found = 0
            broken = work / "broken.parquet"
            for _ in range(count):
                data_bytes = bytearray(clean)
                offset = int(rng.integers(4, len(clean) - footer - 16))
                for i in range(offset, offset + 16):
                    data_bytes[i] ^= 0xFF
                broken.write_bytes(bytes(data_bytes))
                hash_found += file_sha256(broken) != digest
                try:
                    table = pq.read_table(broken, page_checksum_verification=True)
                    different += not table.equals(pq.read_table(path))
                except (OSError, pa.ArrowException):
                    pyarrow_refused += 1
                try:
                    connection.execute(
                        "SELECT sum(x + y + z + qx + qy + qz + qw) FROM read_parquet(?)",
                        [str(broken)],
                    ).fetchall()
                except duckdb.Error:
                    duckdb_refused += 1
            label = "with page checksums" if checksums else "without"
            print(
                f"| {label} | {different} | {pyarrow_refused} | {duckdb_refused} | {hash_found} |"
            )
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=Path("data/sample"))
    parser.add_argument("--flips", type=int, default=200)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    load = os.getloadavg()[0]
    print(
        f"machine: {os.cpu_count()} CPUs, load {load:.1f}, Python {platform.python_version()}, "
        f"pyarrow {pa.__version__}, duckdb {duckdb.__version__}\n"
    )
    work = Path(tempfile.mkdtemp(prefix="vrdemo-check-"))
    try:
        data = stamped_copy(args.data, work)
        whole_check(data)
        info(data)
        info(args.data)
        parts(data)
        flips(data, args.flips, args.seed)
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
