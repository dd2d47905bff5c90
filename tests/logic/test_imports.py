"""The rule language alone is light: ``import vrdemo.logic`` (and ``import vrdemo``) loads
none of the data libraries, which the package's exports import when first used."""

from __future__ import annotations

import subprocess
import sys

HEAVY = ("duckdb", "pyarrow", "rdflib", "numpy", "pyoxigraph")


def loaded_after(code: str) -> list[str]:
    probe = f"{code}\nimport sys\nprint(sorted({{m.split('.')[0] for m in sys.modules}}))"
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True
    ).stdout
    return [name for name in HEAVY if f"'{name}'" in out]


def test_the_rule_language_imports_no_data_library() -> None:
    code = "import vrdemo.logic\nvrdemo.logic.Program.from_text('p(1).').ask('p(X)')"
    assert loaded_after(code) == []


def test_the_package_exports_lazily() -> None:
    assert loaded_after("import vrdemo\nvrdemo.Program, vrdemo.RuleError") == []
    assert "duckdb" in loaded_after("import vrdemo\nvrdemo.KnowledgeBase")
