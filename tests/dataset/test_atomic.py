"""Writing into a hidden temporary and renaming it into place."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from vrdemo.dataset import atomic
from vrdemo.dataset.atomic import (
    STALE_AFTER_S,
    TEMP_SUFFIX,
    atomic_folder,
    host_id,
    is_temp,
    remove_abandoned,
    temp_name,
    write_text_atomic,
)


def test_a_folder_appears_only_when_complete(tmp_path: Path) -> None:
    final = tmp_path / "episode=000000"
    with atomic_folder(final) as temp:
        (temp / "a.txt").write_text("a")
        assert is_temp(temp.name) and not final.exists()
    assert (final / "a.txt").read_text() == "a"
    assert os.listdir(tmp_path) == ["episode=000000"]


def test_a_failed_folder_leaves_nothing(tmp_path: Path) -> None:
    final = tmp_path / "episode=000001"
    with pytest.raises(RuntimeError), atomic_folder(final) as temp:
        (temp / "a.txt").write_text("a")
        raise RuntimeError("the physics died")
    assert os.listdir(tmp_path) == []


def test_a_file_is_replaced_whole(tmp_path: Path) -> None:
    path = tmp_path / "dataset.json"
    path.write_text("old")
    write_text_atomic(path, "new")
    assert path.read_text() == "new" and os.listdir(tmp_path) == ["dataset.json"]


def test_only_temporaries_of_dead_processes_are_removed(tmp_path: Path) -> None:
    ours = tmp_path / temp_name("episode=000000")
    dead = tmp_path / f".episode=000001.999999999{TEMP_SUFFIX}"
    other = tmp_path / ".hidden"
    for folder in (ours, dead, other):
        folder.mkdir()
    assert remove_abandoned(tmp_path) == [dead]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([ours.name, other.name])


OTHER_NODE = "0123456789ab"  # another machine's id (ours is a digest of this one's boot id)


def test_a_temporary_names_its_machine_and_its_process(tmp_path: Path) -> None:
    assert temp_name("episode=000000") == (
        f".episode=000000.{host_id()}-{os.getpid()}{TEMP_SUFFIX}"
    )
    assert host_id() != OTHER_NODE and len(host_id()) == 12


def test_another_machines_temporary_is_judged_by_its_age_not_by_a_pid_here(
    tmp_path: Path,
) -> None:
    # On shared storage a pid means nothing on another machine: 999999999 runs nowhere here,
    # but may be a live recording there; one of our own live pid may be dead there.
    live_there = tmp_path / f".episode=000000.{OTHER_NODE}-999999999{TEMP_SUFFIX}"
    ours_there = tmp_path / f".episode=000001.{OTHER_NODE}-{os.getpid()}{TEMP_SUFFIX}"
    old_there = tmp_path / f".episode=000002.{OTHER_NODE}-{os.getpid()}{TEMP_SUFFIX}"
    dead_here = tmp_path / f".episode=000003.{host_id()}-999999999{TEMP_SUFFIX}"
    for folder in (live_there, ours_there, old_there, dead_here):
        folder.mkdir()
    (live_there / "frames.parquet").write_bytes(b"being written")
    an_hour_ago = time.time() - STALE_AFTER_S - 60
    os.utime(old_there, (an_hour_ago, an_hour_ago))
    assert remove_abandoned(tmp_path) == sorted([old_there, dead_here])
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([live_there.name, ours_there.name])


def test_a_temporary_in_which_a_file_still_changes_is_kept(tmp_path: Path) -> None:
    export = tmp_path / f".out.lerobot.new.{OTHER_NODE}-1{TEMP_SUFFIX}"
    (export / "data").mkdir(parents=True)
    an_hour_ago = time.time() - STALE_AFTER_S - 60
    for path in (export, export / "data"):
        os.utime(path, (an_hour_ago, an_hour_ago))
    (export / "data" / "file-000.parquet").write_bytes(b"growing")  # written just now
    assert remove_abandoned(tmp_path) == []


def test_the_other_machine_sees_ours_as_we_see_its(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    ours = tmp_path / temp_name("episode=000000")  # alive, here
    ours.mkdir()
    monkeypatch.setattr(atomic, "host_id", lambda: OTHER_NODE)  # now run as the other node
    assert remove_abandoned(tmp_path) == []  # fresh: kept, whatever our pid is there
    an_hour_ago = time.time() - STALE_AFTER_S - 60
    os.utime(ours, (an_hour_ago, an_hour_ago))
    assert remove_abandoned(tmp_path) == [ours]
