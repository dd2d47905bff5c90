"""vrdemo: demonstrations of everyday manipulation, recorded in physics, queried with rules.

from vrdemo import KnowledgeBase
kb = KnowledgeBase.open("data/sample")
kb.consult("rules/pancake.dl")
kb.ask("pancake_success(Ep)")

The names below are imported when first used (PEP 562), so that ``import vrdemo.logic``,
the rule language alone, loads neither DuckDB nor pyarrow nor rdflib.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from vrdemo.kb import DatasetError, KnowledgeBase
    from vrdemo.logic import Program, RuleError

__version__ = "0.1.0"
__all__ = ["DatasetError", "KnowledgeBase", "Program", "RuleError", "__version__"]

EXPORTS = {
    "DatasetError": "vrdemo.kb",
    "KnowledgeBase": "vrdemo.kb",
    "Program": "vrdemo.logic",
    "RuleError": "vrdemo.logic",
}


def __getattr__(name: str) -> Any:
    module = EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'vrdemo' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
