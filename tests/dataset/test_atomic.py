"""Writing into a hidden temporary and renaming it into place."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from vrdemo.dataset.atomic import (
    TEMP_SUFFIX,
    atomic_folder,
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
