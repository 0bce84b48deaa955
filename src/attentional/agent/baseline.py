"""A scripted baseline: shortest paths on the static map, no attention, no value maps.

It walks a BFS shortest path to A (no item) or B (item), picks and drops
there, and goes to C to dock until full when energy falls below a threshold.
It ignores moving objects, so it collides with them: the behaviour the
Attentional Agent's avoidance goals exist to prevent. Used by the first demo
and as a reference in tests.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from attentional.world.grid import Cell, Gripper, moves
from attentional.world.layout import Layout
from attentional.world.shortest import distances_from


class ShortestPathPolicy:
    """Greedy descent of BFS distance fields to A, B and C.

    Args:
        layout: The static map.
        connectivity: 8 or 4, as the world's.
        recharge_below: Energy under which the robot heads for C.
        max_energy: Battery capacity (docking ends when full).
    """

    def __init__(
        self,
        layout: Layout,
        connectivity: int = 8,
        recharge_below: int = 300,
        max_energy: int = 1000,
    ) -> None:
        self.layout = layout
        self.moves = moves(connectivity)
        self.recharge_below = recharge_below
        self.max_energy = max_energy
        self._fields = {
            cell: distances_from(layout, cell, connectivity)
            for cell in (layout.terminal_a, layout.terminal_b, layout.terminal_c)
        }
        self._recharging = False

    def act(self, observation: dict[str, Any]) -> np.ndarray:
        """The ``(motor, gripper)`` action for an observation of the env."""
        here: Cell = (int(observation["position"][0]), int(observation["position"][1]))
        energy = int(observation["energy"][0])
        carrying = bool(observation["carrying"])
        layout = self.layout
        if energy < self.recharge_below:
            self._recharging = True
        if self._recharging and here == layout.terminal_c and energy >= self.max_energy:
            self._recharging = False
        gripper = Gripper.NONE
        if not carrying and here == layout.terminal_a:
            gripper = Gripper.PICK
            carrying = True
        elif carrying and here == layout.terminal_b:
            gripper = Gripper.DROP
            carrying = False
        if self._recharging:
            target = layout.terminal_c
        else:
            target = layout.terminal_b if carrying else layout.terminal_a
        return np.array([self._step_towards(here, target), gripper], dtype=np.int64)

    def _step_towards(self, here: Cell, target: Cell) -> int:
        field = self._fields[target]
        best_motor, best = 0, int(field[here])
        for motor, (d_row, d_col) in enumerate(self.moves):
            cell = (here[0] + d_row, here[1] + d_col)
            if self.layout.in_bounds(cell) and 0 <= field[cell] < best:
                best_motor, best = motor, int(field[cell])
        return best_motor
