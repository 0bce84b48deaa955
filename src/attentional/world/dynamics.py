"""The rules of the world: one step in the order of SPEC 1.5, and the rewards of its events.

:class:`World` holds the mutable state (agent, energy and the levels of the other
needs, item, moving objects, Obj+ regeneration) and knows nothing of observations,
learning or agents; the Gymnasium environment wraps it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attentional.world.config import WorldConfig
from attentional.world.grid import Cell, Gripper, moves
from attentional.world.layout import Layout
from attentional.world.moving import MovingObject
from attentional.world.objects import (
    BUMP_REWARD,
    CELL_OBJECTS,
    CHARGE_REWARD,
    DELIVERY_REWARD,
    MOVING_COLLISION_REWARD,
    SYMBOL_TO_KIND,
)


@dataclass(slots=True)
class StepEvents:
    """What happened in one step. Its reward is the sum of its events' rewards (SPEC 1.2).

    Attributes:
        picked: The item was loaded at A.
        delivered: The item was dropped at B (a delivery).
        bumped: The move hit a static object or the border; the agent stayed.
        mobj_collisions: Ids of the moving objects the agent collided with.
        moved: The agent's cell changed.
        touched_plus: The agent entered a charged Obj+ (and used it up).
        touched_minus: The agent entered an Obj-.
        charged: Energy added by docking on C this step.
        dock_rewarded: This step earned the +10 of the first charging step of a stay.
        energy_delta: Energy after the step minus energy before.
        depleted: Energy, or another need, reached 0.
        restored: Per need beside energy (``world.needs``), the level its station added.
        need_reward: The rewards of the needs' stations earned this step.
        depleted_need: The first need at 0 (``"energy"`` first), or ``""``.
    """

    picked: bool = False
    delivered: bool = False
    bumped: bool = False
    mobj_collisions: tuple[int, ...] = ()
    moved: bool = False
    touched_plus: bool = False
    touched_minus: bool = False
    charged: int = 0
    dock_rewarded: bool = False
    energy_delta: int = 0
    depleted: bool = False
    enter_reward: float = 0.0
    """The summed ``reward_on_enter`` of the cell entered (Obj+, Obj-)."""
    restored: tuple[int, ...] = ()
    need_reward: float = 0.0
    depleted_need: str = ""

    @property
    def reward(self) -> float:
        """The step's reward: the sum of the rewards of its events (SPEC 1.2)."""
        return (
            DELIVERY_REWARD * self.delivered
            + BUMP_REWARD * self.bumped
            + MOVING_COLLISION_REWARD * len(self.mobj_collisions)
            + self.enter_reward
            + CHARGE_REWARD * self.dock_rewarded
            + self.need_reward
        )


PAUSE_BLOCK = 256
"""Steps of erratic pauses drawn from the generator at a time."""

_BLOCKS = [obj.blocks_movement for obj in CELL_OBJECTS]
_ENERGY_ON_ENTER = [obj.energy_on_enter for obj in CELL_OBJECTS]
_REWARD_ON_ENTER = [obj.reward_on_enter for obj in CELL_OBJECTS]
_IS_CONSUMED = [obj.is_consumed_on_enter for obj in CELL_OBJECTS]
_IS_PICKUP = [obj.is_pickup for obj in CELL_OBJECTS]
_IS_DROPOFF = [obj.is_dropoff for obj in CELL_OBJECTS]
_IS_CHARGER = [obj.is_charger for obj in CELL_OBJECTS]


class World:
    """The GridWorld's state and its step function (SPEC 1.2-1.5).

    Args:
        layout: The static layout.
        moving_objects: The MObjs and their paths (checked by the caller).
        config: The world's settings.
        rng: The generator for erratic pauses.
    """

    def __init__(
        self,
        layout: Layout,
        moving_objects: Sequence[MovingObject],
        config: WorldConfig,
        rng: np.random.Generator,
    ) -> None:
        self.layout = layout
        self.config = config
        self.moving_objects = tuple(moving_objects)
        self.rng = rng
        self._moves = moves(config.connectivity)
        self._kinds: list[list[int]] = layout.cells.tolist()
        self._paths = [obj.path for obj in self.moving_objects]
        self._erratic = [i for i, obj in enumerate(self.moving_objects) if obj.erratic]
        self._lengths = [len(path) for path in self._paths]
        self._num_rows, self._num_cols = layout.shape
        # Pauses of erratic objects are drawn in blocks of steps (one generator call per block).
        self._pauses: list[list[bool]] = []
        self._pause_row = 0
        self.agent: Cell = layout.terminal_a
        self.energy = config.max_energy
        self.carrying = False
        self.deliveries = 0
        self.steps = 0
        self.path_index = [obj.start % len(obj.path) for obj in self.moving_objects]
        self.mobj_cells: list[Cell] = [
            path[i] for path, i in zip(self._paths, self.path_index, strict=True)
        ]
        # Route changes still to come, per object, and the step of the next one (-1: none).
        self._changes = [list(obj.changes) for obj in self.moving_objects]
        self._next_change_at = self._first_pending_change()
        # Step number from which each used-up Obj+ is charged again.
        self.ready_at: dict[Cell, int] = {}
        self._stay_rewarded = False
        # The needs beside energy: their levels (full at the start), stations and stays.
        self.needs = config.needs
        self.levels: list[int] = [need.capacity for need in config.needs]
        self._station_kinds = [int(SYMBOL_TO_KIND[need.station]) for need in config.needs]
        self._need_rewarded = [False] * len(config.needs)

    @property
    def is_success(self) -> bool:
        """All transport commands are done."""
        return self.deliveries >= self.config.transport_commands

    @property
    def is_depleted(self) -> bool:
        """The battery, or another need, is empty."""
        return self.energy <= 0 or any(level <= 0 for level in self.levels)

    @property
    def depleted_need(self) -> str:
        """The first need at 0, energy first, or ``""``."""
        if self.energy <= 0:
            return "energy"
        return next((n.name for n, v in zip(self.needs, self.levels, strict=True) if v <= 0), "")

    @property
    def is_truncated(self) -> bool:
        """The step limit is reached."""
        return self.steps >= self.config.max_steps

    def is_charged(self, cell: Cell, step: int | None = None) -> bool:
        """Whether the Obj+ at ``cell`` can be collected in step ``step`` (default: the next).

        Steps count from 1; collected in step s, an Obj+ is empty in steps
        s + 1 .. s + plus_regen_steps and charged again from s + plus_regen_steps + 1.
        """
        return self.ready_at.get(cell, 0) <= (self.steps + 1 if step is None else step)

    def step(self, motor: int, gripper: int) -> StepEvents:
        """Advance the world one step (SPEC 1.5, in that order).

        Args:
            motor: Index into the motor moves (0 is STAY).
            gripper: A :class:`~attentional.world.grid.Gripper` value.

        Returns:
            The step's events.
        """
        config = self.config
        self.steps += 1
        here = self.agent
        kind_here = self._kinds[here[0]][here[1]]

        # 2. Gripper, at the cell where the step starts.
        picked = delivered = False
        if gripper == Gripper.PICK and _IS_PICKUP[kind_here] and not self.carrying:
            self.carrying = picked = True
        elif gripper == Gripper.DROP and _IS_DROPOFF[kind_here] and self.carrying:
            self.carrying = False
            delivered = True
            self.deliveries += 1

        # 3. Moving objects advance, all at once (on their new routes from a change on).
        if self.steps - 1 == self._next_change_at:
            self._change_routes()
        old_cells = self.mobj_cells
        self._advance_moving_objects()
        new_cells = self.mobj_cells

        # 4. Motor.
        d_row, d_col = self._moves[motor]
        target = (here[0] + d_row, here[1] + d_col)
        bumped = False
        hit: list[int] = []
        num_rows, num_cols = self._num_rows, self._num_cols
        if (
            not (0 <= target[0] < num_rows and 0 <= target[1] < num_cols)
            or _BLOCKS[self._kinds[target[0]][target[1]]]
        ):
            bumped = True
        elif target in new_cells or here in new_cells:
            for i, new in enumerate(new_cells):
                if new == target or (old_cells[i] == target and new == here):
                    hit.append(i)
        if not bumped and not hit:
            self.agent = target
        elif here in new_cells:
            # The agent stayed at X: an MObj that enters X runs into it.
            for i, new in enumerate(new_cells):
                if new == here and i not in hit:
                    hit.append(i)

        # 5. Entering effects, charging, energy cost, depletion.
        energy_before = self.energy
        moved = self.agent != here
        touched_plus = touched_minus = dock_rewarded = False
        enter_reward = 0.0
        charged = 0
        if moved:
            self._stay_rewarded = False
            cell = self.agent
            kind = self._kinds[cell[0]][cell[1]]
            if _IS_CONSUMED[kind]:
                if self.is_charged(cell, self.steps):  # ``self.steps`` counts this step already
                    self.ready_at[cell] = self.steps + config.plus_regen_steps + 1
                    touched_plus = True
                    self.energy = min(config.max_energy, self.energy + _ENERGY_ON_ENTER[kind])
                    enter_reward += _REWARD_ON_ENTER[kind]
            elif _ENERGY_ON_ENTER[kind] or _REWARD_ON_ENTER[kind]:
                touched_minus = _ENERGY_ON_ENTER[kind] < 0
                self.energy = min(config.max_energy, self.energy + _ENERGY_ON_ENTER[kind])
                enter_reward += _REWARD_ON_ENTER[kind]
        elif _IS_CHARGER[kind_here]:
            charged = min(config.charge_rate, config.max_energy - self.energy)
            self.energy += charged
            if not self._stay_rewarded and (charged > 0 or not config.charge_reward_needs_charge):
                dock_rewarded = self._stay_rewarded = True
        self.energy -= config.move_cost if motor != 0 else config.idle_cost
        self.energy = max(0, min(config.max_energy, self.energy))
        restored: tuple[int, ...] = ()
        need_reward = 0.0
        if self.needs:
            restored, need_reward = self._step_needs(kind_here, moved, motor)

        return StepEvents(
            picked=picked,
            delivered=delivered,
            bumped=bumped,
            mobj_collisions=tuple(self.moving_objects[i].id for i in sorted(hit)),
            moved=moved,
            touched_plus=touched_plus,
            touched_minus=touched_minus,
            charged=charged,
            dock_rewarded=dock_rewarded,
            energy_delta=self.energy - energy_before,
            depleted=self.is_depleted,
            enter_reward=enter_reward,
            restored=restored,
            need_reward=need_reward,
            depleted_need=self.depleted_need,
        )

    def _step_needs(self, kind_here: int, moved: bool, motor: int) -> tuple[tuple[int, ...], float]:
        """Restore, reward and spend the needs beside energy, as energy is (SPEC 1.8).

        Returns:
            The level each station added, and the rewards earned.
        """
        restored = []
        reward = 0.0
        for i, need in enumerate(self.needs):
            level = self.levels[i]
            added = 0
            if moved:
                self._need_rewarded[i] = False
            elif kind_here == self._station_kinds[i]:
                added = min(need.restore_rate, need.capacity - level)
                level += added
                if not self._need_rewarded[i] and (
                    added > 0 or not self.config.charge_reward_needs_charge
                ):
                    self._need_rewarded[i] = True
                    reward += need.reward
            level -= need.step_cost + (need.move_cost if motor != 0 else 0)
            self.levels[i] = max(0, min(need.capacity, level))
            restored.append(added)
        return tuple(restored), reward

    def _first_pending_change(self) -> int:
        return min((pending[0].at for pending in self._changes if pending), default=-1)

    def _change_routes(self) -> None:
        """Put the objects whose route changes now on their new routes (SPEC 1.4 v2).

        Where each enters its new route was worked out when the change was made
        (:func:`attentional.world.routes.entry_index`).
        """
        done = self.steps - 1
        for i, pending in enumerate(self._changes):
            if pending and pending[0].at == done:
                change = pending.pop(0)
                self._paths[i] = change.path
                self._lengths[i] = len(change.path)
                self.path_index[i] = change.entry
        self._next_change_at = self._first_pending_change()

    def _advance_moving_objects(self) -> None:
        lengths = self._lengths
        index = [(i + 1) % n for i, n in zip(self.path_index, lengths, strict=True)]
        if self._erratic and self.config.p_pause > 0:
            if self._pause_row >= len(self._pauses):
                block = self.rng.random((PAUSE_BLOCK, len(self._erratic))) < self.config.p_pause
                self._pauses = block.tolist()
                self._pause_row = 0
            pauses = self._pauses[self._pause_row]
            self._pause_row += 1
            for i, pause in zip(self._erratic, pauses, strict=True):
                if pause:
                    index[i] = self.path_index[i]
        self.path_index = index
        self.mobj_cells = [path[i] for path, i in zip(self._paths, index, strict=True)]
