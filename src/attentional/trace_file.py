"""The session trace's file (SPEC 3.6), declared once: what ``trace.npz`` holds and its bounds.

``simulate`` writes it (:mod:`attentional.sessions.trace`); ``replay`` and the
session plots read it back. Both go through :data:`TRACE`, so that a trace is
checked the same way wherever it is read: every array's dtype and shape
against the others' (``steps``, ``goals``, ``objects``, ``needs``, the layout's
``rows`` and ``cols``), each dimension within what a session can be (a layout of
at most 200 x 200 cells, at most 10^6 steps, 1000 goals, 200 moving objects and
3 needs beside energy), and the values within their range (cell kinds, goal
indices, cells inside the layout, each need's level within its capacity), before
the viewer or a plot uses any of it.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from attentional.agent.tree import MAX_GOALS
from attentional.errors import InputError, shortened
from attentional.npz import ArraySpec, NpzKind, check_arrays, read_npz
from attentional.world.config import (
    MAX_ENERGY,
    MAX_MOVING_OBJECTS,
    MAX_NEEDS,
    MAX_STEPS,
    NEED_NAME_PATTERN,
    STATION_SYMBOLS,
)
from attentional.world.grid import NUM_GRIPPER_ACTIONS, moves
from attentional.world.layout import MAX_SIZE, MIN_SIZE
from attentional.world.objects import CELL_OBJECTS

FORMAT = 2
"""The trace format written and read by this version."""

STEP_WINNERS = ("motor_goal", "motor_leaf", "gripper_goal", "gripper_leaf")
"""Per step, the goal index that won each sub-space (-1 for none)."""
STEP_FLAGS = ("carrying", "switched", "suspended")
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
GOAL_FIELDS = ("priority", "sensory_attention", "motor_attention", "boundary_attention")
"""The per-goal columns of a detailed trace."""
MOBJ_FIELDS = ("mobj_ids", "mobj_cells", "mobj_predicted")
"""The moving objects' arrays of a detailed trace."""
NEED_FIELDS = ("max_energy", "need_names", "need_stations", "need_capacities", "need_levels")
"""The arrays of the needs beside energy (SPEC 1.8): only in the trace of a world with some."""

_COUNT = 2**31
"""Counts and ids stay below 2^31 (the replay page packs them in at most 32 bits)."""
_MOTOR_ACTIONS = max(len(moves(connectivity)) for connectivity in (4, 8))
_NAME_PATTERN = re.compile(NEED_NAME_PATTERN)
_NAME_CHARS = 16
"""The longest need's name (:data:`~attentional.world.config.NEED_NAME_PATTERN`)."""

_ARRAYS: dict[str, ArraySpec] = {
    "format": ArraySpec("int"),
    "rule": ArraySpec("str"),
    "layout_name": ArraySpec("str"),
    "layout_cells": ArraySpec("int", ("rows", "cols"), low=0, high=len(CELL_OBJECTS)),
    "goal_ids": ArraySpec("str", ("goals",)),
    "goal_names": ArraySpec("str", ("goals",)),
    "goal_parents": ArraySpec("int", ("goals",), low=-1, high="goals"),
    **{name: ArraySpec("int", ("steps",), low=-1, high="goals") for name in STEP_WINNERS},
    "energy": ArraySpec("int", ("steps",), low=0, high=MAX_ENERGY + 1),
    **{name: ArraySpec("bool", ("steps",)) for name in STEP_FLAGS},
    "action": ArraySpec("int", ("steps", 2), low=0, high=(_MOTOR_ACTIONS, NUM_GRIPPER_ACTIONS)),
    "position": ArraySpec("int", ("steps", 2), low=0, high=("rows", "cols")),
    # c' is one move from the agent's cell: at most one cell beyond the layout's edge.
    "intended": ArraySpec("int", ("steps", 2), low=-1, high=MAX_SIZE + 1),
    **{name: ArraySpec("int", ("steps",), low=0, high=_COUNT) for name in EVENT_KEYS},
    # On a stay, the moves other than STAY that were open; -1 elsewhere (absent in traces
    # written before it was added).
    "open_moves": ArraySpec("int", ("steps",), low=-1, high=_MOTOR_ACTIONS, required=False),
    **{name: ArraySpec("float", ("steps", "goals"), group="goals") for name in GOAL_FIELDS},
    "mobj_ids": ArraySpec("int", ("objects",), low=0, high=_COUNT, group="mobj"),
    "mobj_cells": ArraySpec(
        "int", ("steps", "objects", 2), low=0, high=("rows", "cols"), group="mobj"
    ),
    "mobj_predicted": ArraySpec(
        "int", ("steps", "objects", 2), low=-1, high=MAX_SIZE + 1, group="mobj"
    ),
    # Each level is checked against its need's capacity too (_check_needs).
    "max_energy": ArraySpec("int", (), low=1, high=MAX_ENERGY + 1, group="needs"),
    "need_names": ArraySpec("str", ("needs",), group="needs", max_chars=_NAME_CHARS),
    "need_stations": ArraySpec("str", ("needs",), group="needs", max_chars=1),
    "need_capacities": ArraySpec("int", ("needs",), low=1, high=MAX_ENERGY + 1, group="needs"),
    "need_levels": ArraySpec("int", ("steps", "needs"), low=0, high=MAX_ENERGY + 1, group="needs"),
}
_DIMS = {
    "rows": MAX_SIZE,
    "cols": MAX_SIZE,
    "steps": MAX_STEPS,
    "goals": MAX_GOALS,
    "objects": MAX_MOVING_OBJECTS,
    "needs": MAX_NEEDS - 1,
}


def _largest(arrays: dict[str, ArraySpec], dims: dict[str, int]) -> int:
    """Bytes of the largest file the dimensions allow (8 bytes an entry, strings aside)."""
    total = 0
    for spec in arrays.values():
        count = 1
        for dim in spec.shape:
            count *= dims[dim] if isinstance(dim, str) else int(dim) if isinstance(dim, int) else 1
        total += count * (4 * spec.max_chars if spec.number == "str" else 8)
    return total


TRACE = NpzKind(
    "trace",
    _ARRAYS,
    dims=_DIMS,
    min_dims={"rows": MIN_SIZE, "cols": MIN_SIZE, "steps": 1, "goals": 1, "needs": 1},
    max_bytes=_largest(_ARRAYS, _DIMS),
    version=("format", FORMAT),
    redo="simulate again",
)
"""The trace file. Its cap is the detailed trace of the largest session the bounds allow;
in practice the memory available binds first (:data:`~attentional.npz.MEMORY_SHARE`)."""


def read_trace_file(path: str | Path) -> dict[str, np.ndarray]:
    """A session trace, checked against :data:`TRACE` before and after its arrays are read.

    Raises:
        InputError: One line naming the file and the first array that is wrong.
    """
    path = Path(path)
    try:
        arrays = read_npz(path, "trace", TRACE)
    except FileNotFoundError:
        raise InputError(path, "no such trace file") from None
    _check_parents(path, arrays)
    _check_needs(path, arrays)
    return arrays


def check_trace(trace: dict[str, np.ndarray], source: str | Path = "<trace>") -> None:
    """Check arrays already in memory as a trace file is checked (:data:`TRACE`).

    Raises:
        InputError: Naming ``source`` and the first array that is wrong.
    """
    check_arrays(source, TRACE, trace)
    _check_parents(Path(source), trace)
    _check_needs(Path(source), trace)


def _check_parents(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Goals come parents first: each parent is an earlier goal, or -1 at the top level."""
    parents = np.asarray(arrays["goal_parents"])
    if np.any(parents >= np.arange(len(parents))):
        raise InputError(
            path,
            "not a readable trace: goal_parents must name an earlier goal (parents first) or -1",
        )


def _check_needs(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Needs' names and stations, each once; no level above its need's capacity (SPEC 1.8)."""
    if "need_levels" not in arrays:
        return
    names = [str(name) for name in arrays["need_names"]]
    for index, name in enumerate(names):
        if not _NAME_PATTERN.fullmatch(name) or name == "energy" or name in names[:index]:
            raise InputError(
                path,
                f"not a readable trace: need_names[{index}] is {shortened(repr(name))},"
                " not the name of another need (lower case, each once, not energy)",
            )
    stations = [str(station) for station in arrays["need_stations"]]
    for index, station in enumerate(stations):
        if station not in STATION_SYMBOLS or station in stations[:index]:
            raise InputError(
                path,
                f"not a readable trace: need_stations[{index}] is {shortened(repr(station))},"
                f" not one of {', '.join(STATION_SYMBOLS)} (each once)",
            )
    capacities = np.asarray(arrays["need_capacities"])
    levels = np.asarray(arrays["need_levels"])
    above = levels > capacities
    if above.any():
        step, need = (int(i) for i in np.argwhere(above)[0])
        raise InputError(
            path,
            f"not a readable trace: need_levels[{step}, {need}] holds {int(levels[step, need])},"
            f" above {names[need]}'s capacity {int(capacities[need])}",
        )
    max_energy = int(arrays["max_energy"])
    energy = np.asarray(arrays["energy"])
    if energy.size and int(energy.max()) > max_energy:
        step = int(np.argmax(energy > max_energy))
        raise InputError(
            path,
            f"not a readable trace: energy[{step}] holds {int(energy[step])},"
            f" above max_energy {max_energy}",
        )
