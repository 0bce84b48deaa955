"""The package-level imports of ``attentional``, drawn: ``python -m tests.imports_graph``.

Each package (``world``, ``learning``, ``agent``, ..., and each top-level module
such as ``errors``) is a node; an arrow ``a -> b`` says some module of ``a``
imports some module of ``b``, at the top or inside a function. The layer test
(``tests/test_layers.py``) reads the same graph.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import attentional

SOURCE = Path(attentional.__file__).parent


def package_of(module: str) -> str:
    """``attentional.engine.sweep`` -> ``engine``; ``attentional.errors`` -> ``errors``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "attentional"


def _module_name(path: Path) -> str:
    parts = path.relative_to(SOURCE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path, with_names: bool = False) -> set[str]:
    """Every ``attentional`` module a file imports, at the top or inside a function.

    With ``with_names``, ``from attentional.x import y`` also gives ``attentional.x.y``
    (``y`` may be a module).
    """
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            if with_names:
                found.update(f"{node.module}.{alias.name}" for alias in node.names)
    return {name for name in found if name.split(".")[0] == "attentional"}


def module_imports() -> dict[str, set[str]]:
    """``{module: the attentional modules it imports}`` for every module of the package."""
    return {_module_name(path): imported_modules(path) for path in sorted(SOURCE.rglob("*.py"))}


def package_graph() -> dict[str, set[str]]:
    """``{package: the other packages its modules import}`` (the root package left out)."""
    graph: dict[str, set[str]] = {}
    for module, imported in module_imports().items():
        source = package_of(module)
        if source == "attentional":
            continue
        targets = {package_of(name) for name in imported} - {source, "attentional"}
        graph.setdefault(source, set()).update(targets)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of more than one package (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for other in sorted(graph.get(node, ())):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            group = []
            while True:
                member = stack.pop()
                group.append(member)
                if member == node:
                    break
            if len(group) > 1:
                found.append(sorted(group))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def layers(graph: dict[str, set[str]]) -> list[list[str]]:
    """The packages from the bottom up: each layer imports only layers below it."""
    placed: dict[str, int] = {}

    def depth(node: str, seen: frozenset[str]) -> int:
        if node in placed:
            return placed[node]
        below = [depth(o, seen | {node}) for o in graph.get(node, ()) if o not in seen]
        placed[node] = 1 + max(below, default=-1)
        return placed[node]

    for node in graph:
        depth(node, frozenset())
    result: list[list[str]] = [[] for _ in range(max(placed.values(), default=-1) + 1)]
    for node, level in placed.items():
        result[level].append(node)
    return [sorted(layer) for layer in result]


def draw(graph: dict[str, set[str]]) -> str:
    """The graph as text: its layers from the top down, each package with its arrows."""
    lines = []
    for level, layer in reversed(list(enumerate(layers(graph)))):
        for package in layer:
            targets = ", ".join(sorted(graph.get(package, ()))) or "-"
            lines.append(f"{level:2d}  {package:12s} -> {targets}")
    found = cycles(graph)
    lines.append("circles: " + ("; ".join(" <-> ".join(group) for group in found) or "none"))
    return "\n".join(lines)


if __name__ == "__main__":
    sys.stdout.write(draw(package_graph()) + "\n")
