"""The trace of a session (SPEC 3.6): every step's priorities, winners, action and events.

Saved compactly as one ``.npz`` of plain arrays (loaded with
``allow_pickle=False``), format 2:

- ``format`` (2), ``rule``, ``layout_name`` (scalars) and ``layout_cells``
  (rows x cols, the cell kinds of :class:`~attentional.world.objects.CellKind`);
- ``goal_ids``, ``goal_names`` (fixed-width unicode) and ``goal_parents`` (the
  index of each goal's parent, -1 at the top level), goals parents first;
- per goal, ``(steps, goals)``: ``priority``, ``sensory_attention``,
  ``motor_attention``, ``boundary_attention`` (only in a detailed trace);
- per step: ``motor_goal``, ``motor_leaf``, ``gripper_goal``, ``gripper_leaf``
  (goal index, -1 for none), ``energy``, ``carrying``, ``switched``,
  ``suspended``, the events of :data:`EVENT_KEYS` and ``open_moves`` (on a
  step whose motor action is STAY, the moves other than STAY that were open,
  :func:`~attentional.agent.route_planning.open_moves`; -1 on the other steps,
  where it is not worked out; a trace written before it was added lacks it);
  ``(steps, 2)``:
  ``action``, ``position`` and ``intended`` (``c'``);
- moving objects (only in a detailed trace): ``mobj_ids`` ``(n,)``,
  ``mobj_cells`` ``(steps, n, 2)`` (true cells at the start of each step) and
  ``mobj_predicted`` ``(steps, n, 2)`` (the agent's predicted next cell of the
  objects in sensor range, -1 elsewhere);
- the needs beside energy (only in a world with ``world.needs``, SPEC 1.8):
  ``max_energy`` (scalar), ``need_names``, ``need_stations`` (W, F or H) and
  ``need_capacities`` ``(needs,)`` in ``world.needs``' order, and
  ``need_levels`` ``(steps, needs)``. A one-need world's trace has none of them
  (the same bytes as before needs).

Positions, energy, the needs' levels and carrying are the state *before* the
step's action; events are what the action caused.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from attentional.agent.goals import GoalsTree
from attentional.arbitration import Decision
from attentional.io import atomic_path
from attentional.trace_file import (
    EVENT_KEYS,
    FORMAT,
    GOAL_FIELDS,
    STEP_FLAGS,
    STEP_WINNERS,
    read_trace_file,
)

__all__ = ["EVENT_KEYS", "FORMAT", "GOAL_FIELDS", "NONE", "Trace", "load_trace", "save_trace"]
from attentional.world.config import NeedConfig
from attentional.world.grid import Cell
from attentional.world.layout import Layout

NONE = -1
"""Index stored when no goal won a sub-space, and coordinate of an unseen prediction."""

_WINNERS = STEP_WINNERS
_FLAGS = STEP_FLAGS
_PAIRS = ("action", "position", "intended")
_STEP_FIELDS = (*_WINNERS, "energy", *_FLAGS, *_PAIRS, *EVENT_KEYS, "open_moves")
"""The fields of a row of :meth:`Trace.record`, in order."""


@dataclass
class Trace:
    """A growing record of one session; :meth:`arrays` freezes it.

    Attributes:
        tree: The goals of the session (their order is the trace's goal order).
        layout: The static layout.
        mobj_ids: The ids of the session's moving objects.
        rule: The arbitration rule's name.
        detailed: Keep the per-goal indices and the moving objects (False: only
            the per-step fields and events, enough for the experiments' measures).
        needs: The world's needs beside energy (``world.needs``); their levels are
            kept when there are any.
        max_energy: The battery's capacity (kept with the needs).
    """

    tree: GoalsTree
    layout: Layout
    mobj_ids: tuple[int, ...] = ()
    rule: str = "attention"
    detailed: bool = True
    needs: tuple[NeedConfig, ...] = ()
    max_energy: int = 1000
    _steps: list[tuple[Any, ...]] = field(default_factory=list)
    _goal_rows: list[tuple[list[float], ...]] = field(default_factory=list)
    _mobj_rows: list[tuple[list[Cell], list[Cell]]] = field(default_factory=list)
    _need_rows: list[tuple[int, ...]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._slot = {object_id: i for i, object_id in enumerate(self.mobj_ids)}

    def record(
        self,
        tree: GoalsTree,
        decision: Decision,
        state: tuple[Cell, int, bool],
        events: dict[str, Any],
        mobj_cells: list[Cell] | None = None,
        open_moves: int = NONE,
        levels: tuple[int, ...] = (),
    ) -> None:
        """Append one step.

        Args:
            tree: The agent's goals after the decision.
            decision: The decision of the step.
            state: ``(position, energy, carrying)`` before the action.
            events: The env's ``info`` of the step.
            mobj_cells: The moving objects' true cells before the step (detailed traces).
            open_moves: On a stay, the moves other than STAY that were open (-1: not
                worked out).
            levels: The levels of the needs beside energy before the action, in
                ``world.needs``' order (one per need of :attr:`needs`).
        """
        # One row per step, in the order of _STEP_FIELDS; arrays() turns rows into columns.
        index = tree.index
        position, energy, carrying = state
        self._steps.append(
            (
                index(decision.motor_goal),
                index(decision.motor_leaf),
                index(decision.gripper_goal),
                index(decision.gripper_leaf),
                energy,
                carrying,
                decision.switched,
                bool(decision.suspended),
                (decision.motor_action, decision.gripper_action),
                position,
                decision.intended,
                *[int(events.get(key, 0)) for key in EVENT_KEYS],
                open_moves,
            )
        )
        if self.needs:
            if len(levels) != len(self.needs):
                raise ValueError(f"{len(levels)} levels for {len(self.needs)} needs")
            self._need_rows.append(tuple(levels))
        if self.detailed:
            goals = tree.goals
            self._goal_rows.append(
                (
                    [g.priority for g in goals],
                    [g.sensory_attention for g in goals],
                    [g.motor_attention for g in goals],
                    [g.boundary_attention for g in goals],
                )
            )
            predicted = [(NONE, NONE)] * len(self.mobj_ids)
            if decision.percept is not None:
                for obj in decision.percept.moving:
                    slot = self._slot.get(obj.id)
                    if slot is not None:
                        predicted[slot] = obj.predicted_next
            self._mobj_rows.append((list(mobj_cells or ()), predicted))

    def __len__(self) -> int:
        return len(self._steps)

    def arrays(self) -> dict[str, np.ndarray]:
        """The trace as named arrays (format 2; see the module docstring)."""
        goals = self.tree.goals
        steps = len(self)
        columns = _columns(self._steps, _STEP_FIELDS)
        out: dict[str, np.ndarray] = {
            "format": np.array(FORMAT, dtype=np.int64),
            "rule": np.array(self.rule, dtype=np.str_),
            "layout_name": np.array(self.layout.name, dtype=np.str_),
            "layout_cells": np.asarray(self.layout.cells, dtype=np.int8),
            "goal_ids": np.array([g.id for g in goals], dtype=np.str_),
            "goal_names": np.array([g.name for g in goals], dtype=np.str_),
            "goal_parents": np.array(
                [self.tree.index(g.parent.id if g.parent else None) for g in goals], dtype=np.int64
            ),
        }
        for name in (*_WINNERS, "energy", *EVENT_KEYS, "open_moves"):
            out[name] = np.array(columns[name], dtype=np.int64)
        for name in _FLAGS:
            out[name] = np.array(columns[name], dtype=np.bool_)
        for name in _PAIRS:
            out[name] = np.array(columns[name], dtype=np.int64).reshape(steps, 2)
        if self.detailed:
            per_goal = _columns(self._goal_rows, GOAL_FIELDS)
            for name in GOAL_FIELDS:
                out[name] = np.array(per_goal[name], dtype=np.float64).reshape(steps, len(goals))
            count = len(self.mobj_ids)
            out["mobj_ids"] = np.array(self.mobj_ids, dtype=np.int64)
            per_object = _columns(self._mobj_rows, ("mobj_cells", "mobj_predicted"))
            for name in ("mobj_cells", "mobj_predicted"):
                out[name] = np.array(per_object[name], dtype=np.int64).reshape(steps, count, 2)
        if self.needs:
            out["max_energy"] = np.array(self.max_energy, dtype=np.int64)
            out["need_names"] = np.array([need.name for need in self.needs], dtype=np.str_)
            out["need_stations"] = np.array([need.station for need in self.needs], dtype=np.str_)
            out["need_capacities"] = np.array(
                [need.capacity for need in self.needs], dtype=np.int64
            )
            out["need_levels"] = np.array(self._need_rows, dtype=np.int64).reshape(
                steps, len(self.needs)
            )
        return out


def _columns(rows: list[tuple[Any, ...]], names: tuple[str, ...]) -> dict[str, list[Any]]:
    """Rows of fields as one list per field name (empty lists for no rows)."""
    if not rows:
        return {name: [] for name in names}
    return {name: list(column) for name, column in zip(names, zip(*rows, strict=True), strict=True)}


def save_trace(arrays: dict[str, np.ndarray], path: str | Path) -> None:
    """Write a trace's arrays to ``path`` (``.npz``) atomically."""
    with atomic_path(path, suffix=".npz") as tmp, tmp.open("wb") as handle:
        np.savez_compressed(handle, **arrays)  # type: ignore[arg-type]


def load_trace(path: str | Path) -> dict[str, np.ndarray]:
    """Read a trace written by :func:`save_trace`, detailed or not.

    Raises:
        InputError: If the file is missing, not an npz of plain arrays, of another
            format, or an array is missing or wrong (:data:`~attentional.trace_file.TRACE`).
    """
    return read_trace_file(path)
