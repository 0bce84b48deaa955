"""The trace of a session (SPEC 3.6): every step's indices, winners, action and events.

Saved compactly as one ``.npz`` of plain arrays (loaded with
``allow_pickle=False``): per-goal arrays of shape ``(steps, goals)`` and
per-step arrays of shape ``(steps,)`` or ``(steps, 2)``; goal ids and names
are fixed-width unicode arrays, not objects.
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from attentional.errors import InputError
from attentional.io import atomic_path

EVENT_KEYS = (
    "collisions_mobj",
    "collisions_sobj",
    "picked",
    "delivered",
    "touched_plus",
    "touched_minus",
    "charged",
    "recharge",
    "moved",
)
"""The per-step events of the env's ``info`` that the trace keeps."""

GOAL_FIELDS = ("action_index", "sensory", "motor", "boundary")
NONE = -1
"""Index stored when no goal won a sub-space."""


_STEP_FIELDS = (
    "motor_goal",
    "motor_leaf",
    "gripper_leaf",
    "action",
    "position",
    "energy",
    "carrying",
    "switched",
    "suspended",
)


@dataclass
class Trace:
    """A growing record of one session; :meth:`arrays` freezes it.

    Attributes:
        goal_ids: Every goal's id, in the order of the per-goal columns.
        goal_names: Their display names.
        with_goals: Keep the per-goal indices (False: only the per-step fields and
            events, enough for the experiments' measures and cheaper).
    """

    goal_ids: list[str]
    goal_names: list[str]
    with_goals: bool = True
    _columns: dict[str, list[Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        names = (*_STEP_FIELDS, *EVENT_KEYS, *(GOAL_FIELDS if self.with_goals else ()))
        self._columns = {name: [] for name in names}

    def record(
        self,
        goal_values: dict[str, list[float]] | None,
        motor_goal: int,
        motor_leaf: int,
        gripper_leaf: int,
        action: tuple[int, int],
        position: tuple[int, int],
        energy: int,
        carrying: bool,
        switched: bool,
        suspended: bool,
        events: dict[str, Any],
    ) -> None:
        """Append one step (the state *before* the action, the events it caused)."""
        columns = self._columns
        for name, value in zip(
            _STEP_FIELDS,
            (
                motor_goal,
                motor_leaf,
                gripper_leaf,
                action,
                position,
                energy,
                carrying,
                switched,
                suspended,
            ),
            strict=True,
        ):
            columns[name].append(value)
        for key in EVENT_KEYS:
            columns[key].append(int(events.get(key, 0)))
        if self.with_goals:
            if goal_values is None:
                raise ValueError("this trace keeps the goals' indices: pass goal_values")
            for name in GOAL_FIELDS:
                columns[name].append(goal_values[name])

    def __len__(self) -> int:
        return len(self._columns["energy"])

    def arrays(self) -> dict[str, np.ndarray]:
        """The trace as named arrays (without the per-goal ones unless ``with_goals``)."""
        columns = self._columns
        out: dict[str, np.ndarray] = {
            "goal_ids": np.array(self.goal_ids, dtype=np.str_),
            "goal_names": np.array(self.goal_names, dtype=np.str_),
        }
        steps = len(self)
        if self.with_goals:
            for name in GOAL_FIELDS:
                out[name] = np.array(columns[name], dtype=np.float64).reshape(
                    steps, len(self.goal_ids)
                )
        for name in ("motor_goal", "motor_leaf", "gripper_leaf", "energy", *EVENT_KEYS):
            out[name] = np.array(columns[name], dtype=np.int64)
        for name in ("carrying", "switched", "suspended"):
            out[name] = np.array(columns[name], dtype=np.bool_)
        for name in ("action", "position"):
            out[name] = np.array(columns[name], dtype=np.int64).reshape(steps, 2)
        return out


def save_trace(arrays: dict[str, np.ndarray], path: str | Path) -> None:
    """Write a trace's arrays to ``path`` (``.npz``) atomically."""
    with atomic_path(path, suffix=".npz") as tmp, tmp.open("wb") as handle:
        np.savez_compressed(handle, **arrays)  # type: ignore[arg-type]


def load_trace(path: str | Path) -> dict[str, np.ndarray]:
    """Read a trace written by :func:`save_trace`.

    Raises:
        InputError: If the file is missing, not an npz of plain arrays, or lacks a field.
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in data.files}
    except FileNotFoundError:
        raise InputError(path, "no such trace file") from None
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as error:
        raise InputError(path, f"not a readable trace: {error}") from None
    missing = [key for key in ("goal_ids", *GOAL_FIELDS, "position", "energy") if key not in arrays]
    if missing:
        raise InputError(path, f"not a trace: missing {', '.join(missing)}")
    return arrays
