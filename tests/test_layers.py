"""Imports run one way between the packages (drawn by ``python -m tests.imports_graph``)."""

from __future__ import annotations

import pytest

from tests.imports_graph import cycles, draw, package_graph

GRAPH = package_graph()


@pytest.mark.parametrize(
    ("package", "never"),
    [
        ("engine", {"experiments", "cli"}),  # the engine knows nothing of any experiment
        ("sessions", {"engine", "experiments", "cli"}),  # a session knows nothing of the engine
        ("experiments", {"cli"}),
        ("world", {"learning", "agent", "arbitration", "sessions", "engine", "viz"}),
        ("learning", {"agent", "arbitration", "sessions", "engine", "experiments", "viz"}),
        ("agent", {"sessions", "engine", "experiments", "viz", "cli"}),
        ("arbitration", {"sessions", "engine", "experiments", "viz", "cli"}),
        # plain data that the engine, the experiments and viz/ read: it reads none of them
        (
            "summaries",
            {"world", "learning", "agent", "arbitration", "sessions", "engine", "experiments"}
            | {"viz", "cli"},
        ),
    ],
)
def test_a_package_never_imports_those_above_it(package: str, never: set[str]) -> None:
    assert GRAPH[package] & never == set(), draw(GRAPH)


def test_no_circle_between_packages() -> None:
    assert cycles(GRAPH) == [], draw(GRAPH)


def _reachable(start: str) -> set[str]:
    """Every package ``start`` imports, directly or through others."""
    seen: set[str] = set()
    todo = [start]
    while todo:
        for other in GRAPH.get(todo.pop(), set()):
            if other not in seen:
                seen.add(other)
                todo.append(other)
    return seen


def test_the_rules_sit_above_the_agent_s_parts_and_the_assembled_agent_above_both() -> None:
    assert "agent" in GRAPH["arbitration"]
    assert "arbitration" not in _reachable("agent")  # not directly, nor through another
    assert {"agent", "arbitration"} <= GRAPH["attentional_agent"]
    assert "attentional_agent" not in _reachable("agent") | _reachable("arbitration")


def test_the_cycle_finder_finds_a_circle() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []
