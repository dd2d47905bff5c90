"""An export into a folder the user cannot write is a clean error naming the folder.

The tests run as root in CI, where permission bits do not stop a write; the refusal is
simulated by making the temporary's creation raise PermissionError, as the kernel would for
another user. The real case runs too where the tests are not root."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.export import ExportError, export_events, export_lerobot

runner = CliRunner()


def deny(monkeypatch: pytest.MonkeyPatch, folder: Path) -> None:
    """Creating anything in ``folder`` fails as for a user without write permission."""
    for name in ("mkdir", "touch"):
        original = getattr(Path, name)

        def refuse(path: Path, *args: object, _original=original, **kwargs: object) -> None:
            if path.parent == folder:
                raise PermissionError(13, "Permission denied", str(path))
            _original(path, *args, **kwargs)

        monkeypatch.setattr(Path, name, refuse)


def test_an_unwritable_folder_is_named_before_anything_is_read(
    dataset: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    deny(monkeypatch, tmp_path)
    with pytest.raises(ExportError, match=f"{tmp_path}: cannot write events.parquet here"):
        export_events(dataset, tmp_path / "events.parquet")
    with pytest.raises(ExportError, match="cannot write le here: Permission denied"):
        export_lerobot(dataset, tmp_path / "le", scenario="pancake")
    result = runner.invoke(
        app, ["export", "triples", "--data", str(dataset), "--out", str(tmp_path / "all.nt")]
    )
    assert result.exit_code == 2
    assert result.stderr == f"error: {tmp_path}: cannot write all.nt here: Permission denied\n"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into any folder")
def test_a_read_only_folder_for_real(dataset: Path, tmp_path: Path) -> None:
    folder = tmp_path / "read-only"
    folder.mkdir(mode=0o555)
    result = runner.invoke(
        app, ["export", "events", "--data", str(dataset), "--out", str(folder / "e.parquet")]
    )
    assert result.exit_code == 2
    assert "cannot write e.parquet here: Permission denied" in result.stderr
