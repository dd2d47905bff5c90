"""The summary of a recording counts successes and failures by the measured outcome."""

from __future__ import annotations

import io
from pathlib import Path

from fake_scenes import FakeScenario
from rich.console import Console

from vrdemo.record import RecordSettings, record_dataset
from vrdemo.record.report import follow, print_summary


def test_summary_counts_measured_outcomes_and_skips(tmp_path: Path) -> None:
    scenario = FakeScenario(max_steps=300)
    console = Console(file=io.StringIO(), width=120)
    list(record_dataset(scenario, tmp_path, 1, 9, RecordSettings()))
    summary = follow(record_dataset(scenario, tmp_path, 3, 9, RecordSettings()), 3, console)
    # Base seed 9: episodes 0 and 2 pour (success), episode 1 does not; 0 was already there.
    assert (summary.skipped, summary.recorded) == (1, 2)
    assert (summary.successes, summary.failures) == (1, 1)
    assert summary.sim_seconds == 2 * 300 / 240
    print_summary(summary, "pour", console)
    text = console.file.getvalue()  # type: ignore[attr-defined]
    assert "pour: measured outcomes" in text and "success" in text
