"""The commands' help shows its text as written: brackets in it are text, not Rich markup
(`.[ray]` and `[default: data/sample]` were shown as `.` and nothing)."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from vrdemo.cli import app


@pytest.mark.parametrize(
    "command, text",
    [
        ("query", "[default: data/sample]"),
        ("why", "[default: data/sample]"),
        ("studio", "[default: data/sample]"),
        ("studio", "[default: rules/]"),
        ("record", "'.[ray]'"),
    ],
)
def test_bracketed_help_text_is_shown(command: str, text: str) -> None:
    result = CliRunner().invoke(app, [command, "--help"], env={"COLUMNS": "200"})
    assert result.exit_code == 0
    assert text in " ".join(result.stdout.split())
