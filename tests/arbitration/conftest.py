"""Hand-made value maps and one decision of a rule on a built percept.

The layouts and the step-by-step driver are those of :mod:`tests.agent.conftest`;
here are value maps drawn by hand (the same values in every cell, or rising
toward a target) and :func:`decide`, which runs one decision of an agent's rule
on a percept made for the test, as :meth:`AttentionalAgent.act` would.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from attentional.agent.conditions import Situation, need_full_levels
from attentional.agent.context import StepContext
from attentional.agent.goals import GoalsTree
from attentional.agent.observer import Percept, TrackedObject
from attentional.arbitration import Decision
from attentional.attentional_agent import AttentionalAgent
from attentional.world.grid import Cell, moves
from attentional.world.layout import Layout
from attentional.world.objects import CellKind


def constant_map(layout: Layout, values: dict[int, float]) -> np.ndarray:
    """A goto-shaped map with the same action values in every cell (others 0)."""
    row = np.zeros(len(moves(8)))
    for action, value in values.items():
        row[action] = value
    return np.tile(row, (layout.num_rows * layout.num_cols, 1))


def toward(layout: Layout, target: Cell, scale: float) -> np.ndarray:
    """A goto map worth ``scale * 0.9 ** d`` for a move whose next cell is ``d`` from ``target``."""
    q = np.zeros((layout.num_rows * layout.num_cols, len(moves(8))))
    for row in range(layout.num_rows):
        for col in range(layout.num_cols):
            for action, (d_row, d_col) in enumerate(moves(8)):
                d = max(abs(row + d_row - target[0]), abs(col + d_col - target[1]))
                q[row * layout.num_cols + col, action] = scale * 0.9**d
    return q


def zero_avoid_maps(value_maps: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The same value maps with every avoid map 0 (so only the goto goals weigh)."""
    return {
        name: np.zeros_like(table) if name.startswith("avoid_") else table
        for name, table in value_maps.items()
    }


def percept(
    cell: Cell,
    energy: int = 1000,
    carrying: bool = False,
    moving: Sequence[TrackedObject] = (),
    step: int = 10,
    needs: tuple[int, ...] = (),
) -> Percept:
    """A percept with everything static already seen (no novelty); ``needs``: the levels of
    the needs beside energy."""
    return Percept(
        step=step,
        cell=cell,
        energy=energy,
        carrying=carrying,
        deliveries=0,
        moving=tuple(moving),
        new_static={kind: () for kind in (CellKind.SOBJ, CellKind.PLUS, CellKind.MINUS)},
        charged_plus=frozenset(),
        needs=needs,
    )


def context(agent: AttentionalAgent, seen: Percept) -> StepContext:
    """The step context the agent would build for this percept."""
    situation = Situation(
        seen,
        agent.layout,
        agent.world.max_energy,
        agent.world.transport_commands,
        agent.world.idle_cost,
        need_full_levels(agent.world),
    )
    return StepContext(
        seen,
        situation,
        agent.layout,
        agent.moves,
        agent.value_maps,
        agent.config,
        agent.rng,
        hazards={},
        sensor_range=agent.world.sensor_range,
    )


def decide(agent: AttentionalAgent, seen: Percept) -> tuple[Decision, GoalsTree, StepContext]:
    """One decision of the agent's rule on a fresh goals tree, for this percept."""
    tree = GoalsTree.build(agent.tree_spec, agent.world)
    ctx = context(agent, seen)
    return agent.rule.decide(tree, ctx), tree, ctx
