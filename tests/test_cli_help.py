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


@pytest.mark.parametrize(
    "command, text",
    [
        ("why", "when it has none, the condition that failed"),
        ("check", "step grids. Each bad file is printed as FILE: WHAT"),
        ("studio", "event timelines, a query console"),
    ],
)
def test_each_command_is_summed_up_on_one_line(command: str, text: str) -> None:
    """A summary wrapped in the source was broken off mid-sentence in `vrdemo --help`."""
    result = CliRunner().invoke(app, ["--help"], env={"COLUMNS": "250"})
    assert result.exit_code == 0
    (line,) = [line for line in result.stdout.splitlines() if f" {command} " in line]
    assert text in line
