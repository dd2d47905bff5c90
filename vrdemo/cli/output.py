"""Printing answers: text tables, JSON and CSV.

Answer text is data, never markup: cells go to Rich as :class:`rich.text.Text` (an answer
``[a, b]`` or ``'[/x]'`` is shown as it is), and a lone surrogate, which no output encoding
takes, is shown escaped as the rule language writes it (``\\xD800\\``). Answers with a
value too long for a cell (or on several lines) are printed as ``Var = value`` lines
instead of a table, each value whole, as a Prolog top level prints them."""

from __future__ import annotations

import csv
import io
import json
import shutil
import sys
from enum import StrEnum
from typing import Any

from rich.console import Console
from rich.text import Text

from vrdemo.logic.values import plain, printable, shown

LONG_CELL = 200
"""Answers with a value longer than this (characters) are printed as lines, not a table."""


class OutputFormat(StrEnum):
    table = "table"
    json = "json"
    csv = "csv"


def render(
    results: list[tuple[str, list[dict[str, Any]]]],
    output: OutputFormat,
    namespaces: dict[str, str] | None = None,
) -> str:
    """The answers of each query, in the format asked for; ``namespaces`` (namespace →
    prefix: the program's) for IRIs shown as CURIEs in tables. Integers are written
    whole, however long (Python's guard of 4,300 digits lifted here: the engine bounds
    them, ``--max-digits``)."""
    guard = sys.get_int_max_str_digits()
    sys.set_int_max_str_digits(0)
    try:
        return rendered(results, output, namespaces)
    finally:
        sys.set_int_max_str_digits(guard)


def rendered(
    results: list[tuple[str, list[dict[str, Any]]]],
    output: OutputFormat,
    namespaces: dict[str, str] | None,
) -> str:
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
    return "".join(text_table(q, rows, namespaces or {}) for q, rows in results)


def plain_row(row: dict[str, Any]) -> dict[str, Any]:
    return {name: plain(value) for name, value in row.items()}


def csv_cell(value: Any) -> str:
    value = plain(value)
    if isinstance(value, list | bool) or value is None:
        return json.dumps(value)
    return printable(str(value))


def text_table(title: str, rows: list[dict[str, Any]], namespaces: dict[str, str]) -> str:
    from rich.table import Table

    heading = f"?- {title}  ({len(rows)} answer{'s' if len(rows) != 1 else ''})"
    columns = list(rows[0]) if rows else []
    buffer = io.StringIO()
    heading = printable(heading)
    if not columns:
        return heading + ("\ntrue" if rows else "\nfalse") + "\n\n"
    cells = [[shown(row[c], namespaces) for c in columns] for row in rows]
    if any(len(cell) > LONG_CELL or "\n" in cell for line in cells for cell in line):
        answers = [
            "\n".join(f"{c} = {cell}" for c, cell in zip(columns, line, strict=True))
            for line in cells
        ]
        return heading + "\n" + "\n\n".join(answers) + "\n\n"
    buffer = io.StringIO()
    console = Console(
        file=buffer,
        width=max(100, min(200, shutil.get_terminal_size((120, 24)).columns)),
        no_color=True,
    )
    console.print(Text(heading))
    table = Table(show_edge=False, highlight=False)
    for column in columns:
        table.add_column(Text(column), overflow="fold")
    for line in cells:
        table.add_row(*[Text(cell) for cell in line])
    console.print(table)
    return buffer.getvalue() + "\n"
