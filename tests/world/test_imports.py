"""Imports run one way (world <- ... <- viz): world/ never imports viz/, and no cycles in world/."""

from __future__ import annotations

from pathlib import Path

import attentional.world
from tests.imports_graph import imported_modules

WORLD = Path(attentional.world.__file__).parent


def _imported(path: Path) -> set[str]:
    """Every ``attentional`` module (or name) a world file imports."""
    return imported_modules(path, with_names=True)


def world_modules() -> dict[str, set[str]]:
    """``{module: the world modules it imports}`` for every module of world/."""
    names = {f"attentional.world.{path.stem}": path for path in WORLD.glob("*.py")}
    names["attentional.world"] = names.pop("attentional.world.__init__")
    return {
        name: {other for other in _imported(path) if other in names and other != name}
        for name, path in names.items()
    }


def test_world_never_imports_viz() -> None:
    offenders = {
        path.name: sorted(m for m in _imported(path) if m.startswith("attentional.viz"))
        for path in WORLD.glob("*.py")
    }
    assert {name: found for name, found in offenders.items() if found} == {}


def test_no_import_cycle_inside_world() -> None:
    graph = world_modules()
    graph.pop("attentional.world")  # the package re-exports its modules: not a cycle
    for imported in graph.values():
        imported.discard("attentional.world")
    done: set[str] = set()

    def visit(module: str, stack: list[str]) -> None:
        if module in stack:
            raise AssertionError(" -> ".join([*stack[stack.index(module) :], module]))
        if module in done:
            return
        for other in sorted(graph[module]):
            visit(other, [*stack, module])
        done.add(module)

    for module in sorted(graph):
        visit(module, [])

