"""The packages of ``attentional`` import one way: agent/ (the goals and their parts) sits
below arbitration/ (the rules), and the agent that assembles both sits above them."""

from __future__ import annotations

import ast
from pathlib import Path

import attentional

SRC = Path(attentional.__file__).parent


def part_of(module: str) -> str:
    """The package (or top-level module) of ``attentional`` a module belongs to."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "attentional"


def package_imports() -> dict[str, set[str]]:
    """``{part: the other parts it imports}``, from every file's imports, at the top or inside
    a function (``from attentional.x import y`` counts for ``x``)."""
    graph: dict[str, set[str]] = {}
    for path in SRC.rglob("*.py"):
        relative = path.relative_to(SRC.parent).with_suffix("")
        here = part_of(".".join(relative.parts).removesuffix(".__init__"))
        found = graph.setdefault(here, set())
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            found.update(
                part_of(name)
                for name in names
                if name.startswith("attentional.") and part_of(name) != here
            )
    return graph


def reachable(graph: dict[str, set[str]], start: str) -> set[str]:
    """Every part ``start`` imports, directly or through others."""
    seen: set[str] = set()
    todo = [start]
    while todo:
        for other in graph.get(todo.pop(), set()):
            if other not in seen:
                seen.add(other)
                todo.append(other)
    return seen


def test_arbitration_imports_the_agent_parts_and_they_never_import_it_back() -> None:
    graph = package_imports()
    assert "agent" in graph["arbitration"]
    # Not directly, nor through any other package: no circle between the two.
    assert "arbitration" not in reachable(graph, "agent")
    assert "agent" not in reachable(graph, "agent")


def test_the_assembled_agent_sits_above_both() -> None:
    graph = package_imports()
    assert {"agent", "arbitration"} <= graph["attentional_agent"]
    assert "attentional_agent" not in reachable(graph, "agent") | reachable(graph, "arbitration")
