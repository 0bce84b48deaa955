"""Cells, moves and distances on the grid (SPEC 1.1)."""

from __future__ import annotations

from enum import IntEnum
from typing import Literal

Cell = tuple[int, int]
"""A grid cell as ``(row, col)``, row 0 at the top."""

Connectivity = Literal[4, 8]


class Motor(IntEnum):
    """Motor actions of the 8-connected world (king moves)."""

    STAY = 0
    N = 1
    NE = 2
    E = 3
    SE = 4
    S = 5
    SW = 6
    W = 7
    NW = 8


class Gripper(IntEnum):
    """Gripper actions."""

    NONE = 0
    """Do nothing."""
    PICK = 1
    """Load the item (works at terminal A without the item)."""
    DROP = 2
    """Unload the item (a delivery at terminal B)."""


NUM_GRIPPER_ACTIONS = len(Gripper)

_KING_MOVES: tuple[Cell, ...] = (
    (0, 0),
    (-1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
)
_ROOK_MOVES: tuple[Cell, ...] = ((0, 0), (-1, 0), (0, 1), (1, 0), (0, -1))

MOVE_NAMES: dict[int, tuple[str, ...]] = {
    8: ("STAY", "N", "NE", "E", "SE", "S", "SW", "W", "NW"),
    4: ("STAY", "N", "E", "S", "W"),
}


def moves(connectivity: int) -> tuple[Cell, ...]:
    """The ``(d_row, d_col)`` of each motor action; index 0 is STAY.

    Args:
        connectivity: 8 for king moves, 4 for rook moves.

    Raises:
        ValueError: For any other connectivity.
    """
    if connectivity == 8:
        return _KING_MOVES
    if connectivity == 4:
        return _ROOK_MOVES
    raise ValueError(f"connectivity must be 4 or 8, not {connectivity}")


def distance(a: Cell, b: Cell, connectivity: int = 8) -> int:
    """Chebyshev distance for 8-connectivity, Manhattan for 4."""
    d_row, d_col = abs(a[0] - b[0]), abs(a[1] - b[1])
    return max(d_row, d_col) if connectivity == 8 else d_row + d_col


def are_adjacent_or_equal(a: Cell, b: Cell) -> bool:
    """Whether ``b`` is ``a`` or one of its 8 neighbours (moving-object paths)."""
    return max(abs(a[0] - b[0]), abs(a[1] - b[1])) <= 1
