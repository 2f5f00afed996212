"""The package's shape (CONTRIBUTING.md): modules small enough to hold one concept, and
modules that meet only through public names."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "blockwave"
MODULES = sorted(PACKAGE.rglob("*.py"))
MAX_LINES = 450  # one concept with its docstring fits; more has always meant several


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported_module(node: ast.ImportFrom, importer: Path) -> str:
    """The absolute name of the module an ``import from`` reads (relative ones resolved)."""
    if node.level == 0:
        return node.module or ""
    package = _module_name(importer).split(".")
    if importer.name != "__init__.py":
        package = package[:-1]
    base = package[: len(package) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_module_holds_one_concept_in_at_most_450_lines(path):
    lines = len(path.read_text(encoding="utf-8").splitlines())
    assert lines <= MAX_LINES, f"{path.relative_to(PACKAGE)} has {lines} lines: split it along its concepts"


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_private_name_is_imported_from_another_module(path):
    private = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and _imported_module(node, path).startswith("blockwave"):
            private += [alias.name for alias in node.names if alias.name.startswith("_")]
    assert not private, f"{path.relative_to(PACKAGE)} imports private names {private}: make them public"


def test_every_module_states_what_it_is():
    """Every module opens with a docstring (its equations and sources, or its role)."""
    bare = [str(p.relative_to(PACKAGE)) for p in MODULES if ast.get_docstring(ast.parse(p.read_text("utf-8"))) is None]
    assert not bare, f"modules without a docstring: {bare}"
