"""Answers with compound values shown as their text, for short expectations in tests."""

from __future__ import annotations

from typing import Any

from vrdemo.logic.values import Compound


def shown(value: Any) -> Any:
    """``value`` with every Compound replaced by its text (lists stay lists)."""
    if isinstance(value, Compound):
        return str(value)
    if isinstance(value, list):
        return [shown(v) for v in value]
    if isinstance(value, dict):
        return {k: shown(v) for k, v in value.items()}
    return value
