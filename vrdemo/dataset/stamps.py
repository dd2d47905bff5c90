"""File stamps: the size, content hash and row count of each episode file, written into
meta.json's ``files`` by the recorder and compared by the readers and ``vrdemo check``.

meta.json is written last and stamps the four other files; it cannot hold its own file's hash,
so it holds the hash of its fields (``meta_sha256``, :func:`sealed`). What a comparison costs
decides who makes it (docs/performance.md, "Checking a dataset"):

- sizes: one ``stat`` a file; every reader compares a file's size before it reads it
  (:func:`check_episode_file`; the event graphs' readers too);
- rows: a Parquet footer, which a reader of the table reads anyway (vrdemo.dataset.tables);
- hashes: every byte, about 4 ms a recorded episode here; only when asked (``vrdemo check``,
  ``verify_hashes``), never on every open of a dataset of 50,000 episodes.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Final

import pyarrow.parquet as pq

from vrdemo.dataset.episodes import Episode
from vrdemo.dataset.errors import DatasetError
from vrdemo.dataset.layout import ACTIONS_FILE, EVENTS_FILE, FRAMES_FILE, META_FILE, PARTICLES_FILE
from vrdemo.dataset.models import EpisodeMeta, FileStamp, dump, read_json_object, world_digest

STAMPED_FILES: Final = (FRAMES_FILE, ACTIONS_FILE, PARTICLES_FILE, EVENTS_FILE)
TABLES: Final = (FRAMES_FILE, ACTIONS_FILE, PARTICLES_FILE)
_CHUNK: Final = 1 << 20


def file_sha256(path: Path) -> str:
    """The SHA-256 of a file's content, read in 1 MB chunks (memory stays small)."""
    digest = hashlib.sha256()
    with path.open("rb") as stream:
        while chunk := stream.read(_CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


def stamp_files(folder: Path) -> dict[str, FileStamp]:
    """The stamps of an episode folder's four data files, as the recorder writes them."""
    stamps = {}
    for name in STAMPED_FILES:
        path = folder / name
        rows = pq.ParquetFile(path).metadata.num_rows if name in TABLES else None
        stamps[name] = FileStamp(size=path.stat().st_size, sha256=file_sha256(path), rows=rows)
    return stamps


def sealed(meta: EpisodeMeta) -> EpisodeMeta:
    """``meta`` with its ``meta_sha256``: the digest of its other fields as written."""
    fields = json.loads(dump(meta.model_copy(update={"meta_sha256": None})))
    return meta.model_copy(update={"meta_sha256": world_digest(fields)})


def check_sealed(path: Path) -> None:
    """A meta.json's fields are those its ``meta_sha256`` was taken of (when it has one)."""
    fields = read_json_object(path)
    recorded = fields.pop("meta_sha256", None)
    if recorded is not None and world_digest(fields) != recorded:
        raise DatasetError(path, "does not match the fields (was it edited?)", "meta_sha256")


def check_size(path: Path | str, recorded: int | None) -> None:
    """The file exists and has the size its stamp records (nothing to compare without one)."""
    try:
        size = os.stat(path).st_size
    except FileNotFoundError:
        raise DatasetError(path, "missing (the episode is incomplete)") from None
    except OSError as error:
        raise DatasetError(path, f"cannot read: {error.strerror or error}") from None
    if recorded is not None and size != recorded:
        raise DatasetError(path, f"{size} bytes, but {META_FILE} records {recorded}")


def check_episode_file(episode: Episode, name: str) -> Path:
    """The path of an episode's file ``name`` once a ``stat`` found it with the size its stamp
    records (what every reader of the file checks before it reads it; the stamp's size comes
    from the bytes of meta.json that opening the dataset read: no meta.json is parsed)."""
    check_size(f"{episode.location}{os.sep}{name}", episode.recorded_size(name))
    return episode.folder / name


def check_episode_files(episodes: Iterable[Episode], name: str) -> None:
    """:func:`check_episode_file` of the file ``name`` of every episode (a ``stat`` each, on
    the folder's text: no Path is made)."""
    for episode in episodes:
        check_size(f"{episode.location}{os.sep}{name}", episode.recorded_size(name))


def check_hash(path: Path, stamp: FileStamp) -> None:
    """The file's content is the one its stamp records (its size first: cheaper)."""
    check_size(path, stamp.size)
    try:
        found = file_sha256(path)
    except OSError as error:
        raise DatasetError(path, f"cannot read: {error.strerror or error}") from None
    if found != stamp.sha256:
        raise DatasetError(
            path,
            f"content changed since it was recorded (SHA-256 {found[:12]}…, {META_FILE}"
            f" records {stamp.sha256[:12]}…)",
        )


def check_stamped_names(meta_path: Path, files: dict[str, FileStamp]) -> None:
    """meta.json stamps exactly the four data files."""
    if sorted(files) != sorted(STAMPED_FILES):
        raise DatasetError(
            meta_path,
            f"stamps {', '.join(sorted(files)) or 'nothing'}, expected {', '.join(STAMPED_FILES)}",
            "files",
        )
