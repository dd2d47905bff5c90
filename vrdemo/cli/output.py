"""Printing answers: text tables, JSON and CSV."""

from __future__ import annotations

import csv
import io
import json
import shutil
from enum import StrEnum
from typing import Any

from rich.console import Console

from vrdemo.logic.values import plain, shown


class OutputFormat(StrEnum):
    table = "table"
    json = "json"
    csv = "csv"


def render(results: list[tuple[str, list[dict[str, Any]]]], output: OutputFormat) -> str:
    if output is OutputFormat.json:
        if len(results) == 1:
            return json.dumps([plain_row(r) for r in results[0][1]], indent=2) + "\n"
        return (
            json.dumps(
                [{"query": q, "answers": [plain_row(r) for r in rows]} for q, rows in results],
                indent=2,
            )
            + "\n"
        )
    if output is OutputFormat.csv:
        buffer = io.StringIO()
        for _, rows in results:
            columns = list(rows[0]) if rows else []
            writer = csv.writer(buffer, lineterminator="\n")
            writer.writerow(columns)
            for row in rows:
                writer.writerow([csv_cell(row[c]) for c in columns])
        return buffer.getvalue()
    return "".join(text_table(q, rows) for q, rows in results)


def plain_row(row: dict[str, Any]) -> dict[str, Any]:
    return {name: plain(value) for name, value in row.items()}


def csv_cell(value: Any) -> str:
    value = plain(value)
    return json.dumps(value) if isinstance(value, list | bool) or value is None else str(value)


def text_table(title: str, rows: list[dict[str, Any]]) -> str:
    from rich.table import Table

    heading = f"?- {title}  ({len(rows)} answer{'s' if len(rows) != 1 else ''})"
    columns = list(rows[0]) if rows else []
    buffer = io.StringIO()
    console = Console(
        file=buffer,
        width=max(100, min(200, shutil.get_terminal_size((120, 24)).columns)),
        no_color=True,
    )
    if not columns:
        console.print(heading + ("\ntrue" if rows else "\nfalse"), highlight=False)
        return buffer.getvalue() + "\n"
    console.print(heading, highlight=False)
    table = Table(show_edge=False, highlight=False)
    for column in columns:
        table.add_column(column, overflow="fold")
    for row in rows:
        table.add_row(*[shown(row[c]) for c in columns])
    console.print(table)
    return buffer.getvalue() + "\n"
