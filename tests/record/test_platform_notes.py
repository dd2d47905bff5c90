"""Episodes recorded on a machine whose platform facts are not those of the dataset's first
episode are flagged when they are recorded (a second node is simulated by faking the facts
the recorder writes into meta.json's `platform`)."""

from __future__ import annotations

from pathlib import Path

import pytest
from fake_scenes import FakeScenario
from typer.testing import CliRunner

import vrdemo.record
import vrdemo.record.episode
from vrdemo.cli import app
from vrdemo.record import RecordSettings, record_dataset
from vrdemo.record.dataset import platform_notes
from vrdemo.record.machine import machine_facts

SCENARIO = FakeScenario(name="pour", kind="pour", max_steps=60)


def other_node(monkeypatch: pytest.MonkeyPatch) -> str:
    """From now on, episodes are recorded as on a node of another C math library."""
    facts = machine_facts() | {"libm": "0000000000000000"}
    monkeypatch.setattr(vrdemo.record.episode, "machine_facts", lambda: facts)
    return f"libm: {machine_facts()['libm']} → 0000000000000000"


def record(out: Path, count: int) -> list:  # type: ignore[type-arg]
    return list(record_dataset(SCENARIO, out, count, 3, RecordSettings(log_rate_hz=60)))


def test_episodes_of_another_platform_are_named_with_what_differs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "d"
    assert platform_notes(out, record(out, 2)) == []  # one machine: nothing to say
    differs = other_node(monkeypatch)
    results = record(out, 4)  # 0 and 1 are complete; 2 and 3 on the other node
    assert platform_notes(out, results) == [
        f"2 episodes (pour_000002, pour_000003) recorded on another platform than the"
        f" dataset's first episode, pour_000000 ({differs}): the same seed gives other"
        " episodes there (docs/reproducibility.md)"
    ]


def test_vrdemo_record_says_so_when_it_records_them(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(vrdemo.record, "task_scenario", lambda task: SCENARIO)
    out = tmp_path / "d"
    args = ["record", "pour", "--out", str(out), "--seed", "3", "--rate", "60"]
    first = CliRunner().invoke(app, [*args, "-n", "1"])
    assert first.exit_code == 0, first.output
    assert "another platform" not in first.output
    differs = other_node(monkeypatch)
    second = CliRunner().invoke(app, [*args, "-n", "2"])
    assert second.exit_code == 0, second.output  # a note, not an error: the episode is whole
    said = " ".join(second.output.split())
    assert "note 1 episode (pour_000001) recorded on another platform" in said
    assert differs in said
