"""The estimators' one API (estimators/__init__.py): what outside code may import, the scikit-learn conventions
every estimator follows, and the one reset()/update() protocol of the online estimators and their blocks."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _is_module(name: str) -> bool:
    """Whether the dotted ``name`` is a module or package of this repository (not an attribute)."""
    path = ROOT.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def _private_estimator_imports(path: Path) -> list[str]:
    """The imports in ``path`` of an ``estimators`` module whose name starts with an underscore."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            modules = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            modules = [node.module, *(f"{node.module}.{alias.name}" for alias in node.names
                                      if _is_module(f"{node.module}.{alias.name}"))]
        else:
            continue
        for module in modules:
            parts = module.split(".")
            if parts[0] == "estimators" and any(p.startswith("_") and p != "__init__" for p in parts[1:]):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno} {module}")
    return found


def test_no_private_estimators_module_is_imported_from_outside() -> None:
    outside = [p for p in ROOT.rglob("*.py")
               if not {".venv", ".git", "estimators", "build"} & set(p.relative_to(ROOT).parts)]
    assert outside
    assert [hit for p in outside for hit in _private_estimator_imports(p)] == []
