"""The import rules of docs/architecture.md: what each package of vrdemo may import.

Every ``import vrdemo.<package>`` (at any depth, also inside functions) of every module is
checked against the table. A package missing from the table is not checked; one that is in
it may import only what its row names (``vrdemo`` itself is the version and the public API).
A row may also be a module of vrdemo's top level (``outputs``, ``recorded_world``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import vrdemo

PACKAGE = Path(vrdemo.__file__).parent

MAY_IMPORT: dict[str, set[str]] = {
    "logic": set(),
    "sim": set(),
    "dataset": set(),
    "ontology": set(),
    "kb": {"logic", "dataset", "ontology"},
    "demonstrators": {"sim"},
    "web": {"sim"},
    "devices": {"sim", "web", "dataset"},
    "record": {"vrdemo", "sim", "demonstrators", "devices", "dataset", "ontology"},
    "outputs": {"dataset"},
    "recorded_world": {"sim", "dataset"},
    "export": {"vrdemo", "kb", "dataset", "ontology", "outputs", "viz", "sim", "recorded_world"},
    "viz": {"kb", "logic", "sim", "dataset", "outputs", "recorded_world"},
    "studio": {"kb", "logic", "sim", "dataset", "viz", "web", "recorded_world"},
}


def modules(package: str) -> list[Path]:
    """The modules of a package of vrdemo, or the one module of that name."""
    single = PACKAGE / f"{package}.py"
    return [single] if single.is_file() else sorted((PACKAGE / package).rglob("*.py"))


def imported_packages(path: Path) -> set[str]:
    """The vrdemo packages a module imports (``vrdemo`` for ``from vrdemo import …``)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        for name in names:
            parts = name.split(".")
            if parts[0] == "vrdemo":
                found.add(parts[1] if len(parts) > 1 else "vrdemo")
    return found


def test_each_package_imports_only_the_layers_below_it() -> None:
    broken = []
    for package, allowed in MAY_IMPORT.items():
        for module in modules(package):
            wrong = imported_packages(module) - allowed - {package}
            if wrong:
                broken.append(f"{module.relative_to(PACKAGE.parent)} imports {sorted(wrong)}")
    assert not broken, "\n".join(broken)


def test_the_table_names_real_packages() -> None:
    assert all(
        (PACKAGE / package / "__init__.py").is_file() or (PACKAGE / f"{package}.py").is_file()
        for package in MAY_IMPORT
    )


def test_the_code_cites_only_documents_the_repository_has() -> None:
    """The code once cited sections of a design document the repository does not have; what
    was true of it is in docs/architecture.md (and each stage's docs/ page)."""
    root = PACKAGE.parent
    missing = "DESIGN" + ".md"
    texts = [root / "README.md"] + [
        path
        for folder in ("vrdemo", "tests", "bench", "docs", "rules", "worlds", ".ci")
        for path in sorted((root / folder).rglob("*"))
        if path.is_file() and path.suffix in {".py", ".md", ".dl", ".yaml", ".sh", ""}
    ]
    cited = [
        f"{path.relative_to(root)}:{number}"
        for path in texts
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1)
        if missing in line
    ]
    assert not cited, cited
