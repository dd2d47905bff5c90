"""What an export did, for the command line and the benchmark."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from vrdemo.dataset import Episode

Progress = Callable[[Episode], None]


@dataclass
class ExportSummary:
    out: Path
    episodes: int = 0
    frames: int = 0
    """LeRobot: frames written. Other exports: 0."""
    rows: int = 0
    """Triples or events written."""
    succeeded: int = 0
    failed: int = 0
    bytes_written: int = 0
    by_scenario: dict[str, int] = field(default_factory=dict)

    def count(self, episode: Episode) -> None:
        self.episodes += 1
        self.by_scenario[episode.scenario] = self.by_scenario.get(episode.scenario, 0) + 1
