"""Only vrdemo.dataset spells the dataset's layout: every other module reads and writes datasets
through it (docs/architecture.md).

The test walks every module of the package outside vrdemo/dataset and fails on a string that
names a dataset file or a Hive partition (docstrings aside: prose may name the files).
"""

from __future__ import annotations

import ast
from pathlib import Path

import vrdemo
from vrdemo.dataset.layout import EPISODE_FILES, EPISODE_KEY, INFO_FILE, SCENARIO_KEY

PACKAGE = Path(vrdemo.__file__).parent
LAYOUT_STRINGS = (*EPISODE_FILES, INFO_FILE, f"{SCENARIO_KEY}=", f"{EPISODE_KEY}=")
OTHER_FORMATS = {("vrdemo/export/neem.py", "meta.json")}
"""Files of other formats that share a name with a dataset's file (a NEEM has a meta.json)."""


def docstrings(tree: ast.AST) -> set[int]:
    """The ids of the string constants that stand alone as statements: the docstrings of
    modules, classes and functions, and those written under a constant."""
    return {
        id(node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
    }


def spells(text: str, layout: str) -> bool:
    """Whether a string spells a piece of the layout: a partition anywhere, a file name as the
    whole string or beside a slash (prose that names a file, such as a dataset card's, is
    not a path)."""
    if layout.endswith("="):
        return layout in text
    return text == layout or f"/{layout}" in text or f"{layout}/" in text


def layout_strings(path: Path, root: Path = PACKAGE.parent) -> list[str]:
    """``file:line: 'string'`` for each layout string of a module (docstrings aside)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = docstrings(tree)
    nodes = sorted(ast.walk(tree), key=lambda node: getattr(node, "lineno", 0))
    return [
        f"{path.relative_to(root)}:{node.lineno}: {text!r}"
        for node in nodes
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in skip
        for text in LAYOUT_STRINGS
        if spells(node.value, text) and (str(path.relative_to(root)), text) not in OTHER_FORMATS
    ]


def test_no_module_outside_vrdemo_dataset_spells_the_layout() -> None:
    modules = [
        p for p in sorted(PACKAGE.rglob("*.py")) if p.relative_to(PACKAGE).parts[0] != "dataset"
    ]
    assert len(modules) > 50  # the walk found the package
    found = [hit for module in modules for hit in layout_strings(module)]
    assert not found, "layout strings outside vrdemo/dataset:\n" + "\n".join(found)


def test_the_check_finds_code_and_spares_docstrings(tmp_path: Path) -> None:
    probe = tmp_path / "probe.py"
    probe.write_text(
        '"""meta.json in a docstring is prose."""\n'
        'NAME = "frames.parquet"\n'
        '"""A constant\'s docstring: scenario=."""\n'
        'def f(s):\n    """scenario= in prose."""\n    return f"{s}/episode=1", "the meta.json"\n'
        'GLOB = "*/events.ttl"\n'
    )
    assert layout_strings(probe, tmp_path) == [
        "probe.py:2: 'frames.parquet'",
        "probe.py:6: 'episode='",
        "probe.py:7: 'events.ttl'",
    ]
