"""The console view of a recording: a progress bar while it runs, a summary at the end."""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, field

from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from vrdemo.record.dataset import EpisodeResult


@dataclass
class Summary:
    recorded: int = 0
    skipped: int = 0
    successes: int = 0
    failures: int = 0
    errors: list[str] = field(default_factory=list)
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0
    recorded_results: list[EpisodeResult] = field(default_factory=list)

    def add(self, result: EpisodeResult) -> None:
        if result.skipped:
            self.skipped += 1
        elif result.error is not None:
            self.errors.append(f"episode {result.episode_id}: {result.error}")
        else:
            self.recorded += 1
            self.recorded_results.append(result)
            self.sim_seconds += result.sim_seconds
            self.successes += bool(result.success)
            self.failures += not result.success


def follow(results: Iterable[EpisodeResult], total: int, console: Console) -> Summary:
    """Consume the results with a progress bar (episodes, simulated seconds per wall second)."""
    summary = Summary()
    began = time.perf_counter()
    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("episodes  {task.fields[rate]} sim s / wall s"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console, transient=False) as progress:
        task = progress.add_task("recording", total=total, rate="-")
        for result in results:
            summary.add(result)
            summary.wall_seconds = time.perf_counter() - began
            rate = summary.sim_seconds / summary.wall_seconds if summary.sim_seconds else 0.0
            progress.update(task, advance=1, rate=f"{rate:.2f}" if summary.recorded else "-")
    return summary


def print_summary(
    summary: Summary, scenario: str, console: Console, notes: Iterable[str] = ()
) -> None:
    table = Table(title=f"{scenario}: measured outcomes")
    for column in ("recorded", "already complete", "success", "failure", "errors"):
        table.add_column(column, justify="right")
    table.add_row(
        str(summary.recorded),
        str(summary.skipped),
        str(summary.successes),
        str(summary.failures),
        str(len(summary.errors)),
    )
    console.print(table)
    for line in summary.errors:
        console.print(f"[red]error[/red] {escape(line)}")  # a message is not markup
    for line in notes:
        console.print(f"[yellow]note[/yellow] {escape(line)}")
