"""The packages' layers: imports run downwards only, bouncestick <- tracking <- coupling <- bouncestick_cli.

Each package may import the packages below it and never one above (a function-level import counts too):
the plugin is usable alone, and the tracker without the scenes. Found by parsing every source file."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAYERS = ["bouncestick", "tracking", "coupling", "bouncestick_cli"]


def imported_packages(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            out.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out


def test_every_import_runs_downwards():
    upward = []
    for level, package in enumerate(LAYERS):
        above = set(LAYERS[level + 1:])
        for path in sorted((ROOT / package).rglob("*.py")):
            for name in sorted(imported_packages(path) & above):
                upward.append(f"{path.relative_to(ROOT)} imports {name}")
    assert not upward, "imports that run upwards:\n" + "\n".join(upward)


def test_the_parser_sees_every_package():
    assert imported_packages(ROOT / "tests" / "test_layers.py") >= {"ast"}  # the parser reads imports at all
    assert "coupling" in imported_packages(ROOT / "bouncestick_cli" / "__init__.py")
