"""What opening a dataset learns of each episode's stamps from meta.json's last bytes (the
sizes every reader compares a file with before it reads it), without parsing meta.json: the
same as meta.json's ``files`` says, however the file is laid out."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from every_command import EPISODE, SAMPLE, unstamp

from vrdemo.dataset import Dataset, DatasetError
from vrdemo.dataset.layout import EVENTS_FILE
from vrdemo.dataset.models import META_TAIL_BYTES
from vrdemo.dataset.stamps import check_episode_file


@pytest.fixture
def root(tmp_path: Path) -> Path:
    if not (SAMPLE / "dataset.json").is_file():
        pytest.skip("data/sample is not in this checkout")
    shutil.copytree(SAMPLE / EPISODE, tmp_path / "D" / EPISODE)
    shutil.copy(SAMPLE / "dataset.json", tmp_path / "D")
    return tmp_path / "D"


def opened(root: Path) -> tuple[dict[str, int] | None, dict[str, int] | None]:
    """The sizes Dataset.open read, and those meta.json's parse gives."""
    [episode] = Dataset.open(root).episodes.values()
    files = episode.meta.files
    parsed = None if files is None else {name: stamp.size for name, stamp in files.items()}
    return dict(episode.stamp_sizes or {}) or None, parsed


def rewrite(root: Path, change) -> None:  # type: ignore[no-untyped-def]
    path = root / EPISODE / "meta.json"
    meta = json.loads(path.read_text())
    path.write_text(change(meta))


def test_the_recorders_layout_is_read_from_its_last_bytes(root: Path) -> None:
    read, parsed = opened(root)
    assert read == parsed and read is not None
    assert set(read) == {"frames.parquet", "actions.parquet", "particles.parquet", EVENTS_FILE}


@pytest.mark.parametrize(
    "layout",
    [
        lambda meta: json.dumps(meta),  # on one line
        lambda meta: json.dumps(meta, indent=4),
        lambda meta: json.dumps({"schema_version": 3, "files": meta["files"], **meta}, indent=2),
        lambda meta: json.dumps({**meta, "note": "x" * META_TAIL_BYTES}, indent=2),
    ],
    ids=["one-line", "indent-4", "files-first", "long-field-after-files"],
)
def test_another_layout_is_parsed_to_the_same_sizes(root: Path, layout) -> None:  # type: ignore[no-untyped-def]
    rewrite(root, layout)
    read, parsed = opened(root)
    assert read == parsed and read is not None


def test_an_episode_without_stamps_has_no_sizes(root: Path) -> None:
    unstamp(root / EPISODE)
    assert opened(root) == (None, None)


def test_a_file_of_another_size_than_its_stamp_is_named(root: Path) -> None:
    [episode] = Dataset.open(root).episodes.values()
    events = root / EPISODE / EVENTS_FILE
    assert check_episode_file(episode, EVENTS_FILE) == events
    recorded = episode.recorded_size(EVENTS_FILE)
    events.write_bytes(events.read_bytes() + b"# again\n")
    with pytest.raises(DatasetError) as raised:
        check_episode_file(episode, EVENTS_FILE)
    assert str(raised.value) == f"{events}: {recorded + 8} bytes, but meta.json records {recorded}"


def test_a_world_of_another_dt_than_the_grids_is_named(root: Path) -> None:
    from vrdemo.dataset import world_digest

    def other_dt(meta: dict) -> str:  # type: ignore[type-arg]
        meta["world"]["physics"]["dt"] = 0.01
        meta["world_sha256"] = world_digest(meta["world"])
        return json.dumps(meta, indent=2)

    rewrite(root, other_dt)
    [episode] = Dataset.open(root).episodes.values()
    with pytest.raises(DatasetError) as raised:
        episode.world  # noqa: B018 (read on first use)
    dt = episode.meta.physics.dt
    assert str(raised.value) == (
        f"{episode.meta_path}: physics.dt: {dt}, but the world snapshot's physics.dt is 0.01"
    )
