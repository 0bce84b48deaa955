"""Generated layouts: obstacles, rewards and terminals drawn from a seed (SPEC 1.6 v2).

A generated layout has the make-up of the shipped ``fig2`` on a grid of any size from
:data:`MIN_SIDE` to 200 a side: 5-8 obstacles per 1500 cells, each a block (2-4 x 2-6
cells) or a wall with one or two gaps of one or two cells; 3-5 Obj+ and 3-5 Obj-; A and
B far apart (a shortest path of at least :data:`FAR_SHARE` of the longer side); C off
the A-B corridor, ``d(A, C) + d(C, B) >= d(A, B) + 10`` in shortest-path lengths with
both 8- and 4-connected moves; and every terminal reaching the others without entering
an Obj- or a static object (the check of every layout). A draw that misses one of
these is drawn again from the same generator, so that a seed always gives one layout.

The seed's generator is a stream of its own (never the one a simulation with the same
seed draws its moving objects from), and the result depends on the seed and the size
alone: same seed and size, same bytes.

This module makes the grid of cell kinds; :func:`attentional.world.layout.generated_layout`
makes it a :class:`~attentional.world.layout.Layout` and checks it like any layout.
"""

from __future__ import annotations

import math

import numpy as np

from attentional.world.grid import Cell, move_counts
from attentional.world.objects import CellKind

DEFAULT_ROWS = 30
"""Rows of a generated layout when none are given (the paper's 50 x 30)."""
DEFAULT_COLS = 50
"""Columns of a generated layout when none are given."""
MIN_SIDE = 15
"""The smallest side of a generated layout, cells (room for C's detour of 10)."""
MAX_SEED = 2**63 - 1
"""The largest seed of a generated layout."""
FAR_SHARE = 0.7
"""A-B shortest path as a share of the longer side minus one, at least [ours]."""
DETOUR = 10
"""Going by C is at least this many moves longer than going straight from A to B [SPEC 1.6]."""
MAX_DRAWS = 1000
"""Draws of one seed before giving up (seeds 0-99 of 30 x 50 needed at most 4, 1.4 on average)."""

_STREAM_KEY = 0x1A70
"""The spawn key that makes the layout stream differ from ``default_rng(seed)``."""


class GenerationError(ValueError):
    """No valid layout was drawn (a grid too small or too narrow for the constraints)."""


def generate_cells(
    seed: int, num_rows: int = DEFAULT_ROWS, num_cols: int = DEFAULT_COLS
) -> np.ndarray:
    """The cell kinds of the layout of ``seed``: a ``(num_rows, num_cols)`` int8 array.

    Raises:
        ValueError: For a seed outside 0 to :data:`MAX_SEED` or a side outside
            :data:`MIN_SIDE` to 200.
        GenerationError: If :data:`MAX_DRAWS` draws all miss a constraint.
    """
    if not 0 <= seed <= MAX_SEED:
        raise ValueError(f"the seed must be 0 to {MAX_SEED}, not {seed}")
    for side, name in ((num_rows, "rows"), (num_cols, "columns")):
        if not MIN_SIDE <= side <= 200:
            raise ValueError(f"a generated layout has {MIN_SIDE} to 200 {name}, not {side}")
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_STREAM_KEY,)))
    for _ in range(MAX_DRAWS):
        cells = draw_cells(rng, num_rows, num_cols)
        if cells is not None:
            return cells
    raise GenerationError(f"no layout of {num_cols}x{num_rows} met the constraints")


def draw_cells(rng: np.random.Generator, num_rows: int, num_cols: int) -> np.ndarray | None:
    """One draw from ``rng``: obstacles, terminals, then rewards; None when a constraint fails.

    The draw behind :func:`generate_cells`, which calls it until it gives cells; a world
    family (:mod:`attentional.world.families`) starts from one of its own and moves what
    the family is about.
    """
    cells = np.full((num_rows, num_cols), CellKind.FREE, dtype=np.int8)
    count = max(1, round(int(rng.integers(5, 9)) * num_rows * num_cols / 1500))
    for _ in range(count):
        if rng.random() < 0.5:
            _place_block(cells, rng)
        else:
            _place_wall(cells, rng)
    walls = cells == CellKind.SOBJ
    free = list(zip(*(axis.tolist() for axis in np.nonzero(~walls)), strict=True))
    if not free:
        return None
    # The terminals go in one 4-connected room holding most of the floor.
    seed_cell = free[int(rng.integers(len(free)))]
    room = move_counts(walls, seed_cell, connectivity=4) >= 0
    if room.sum() < 0.6 * len(free):
        return None
    room_cells = [cell for cell in free if room[cell]]
    a = room_cells[int(rng.integers(len(room_cells)))]
    from_a = {k: move_counts(walls, a, connectivity=k) for k in (8, 4)}
    far = math.ceil(FAR_SHARE * (max(num_rows, num_cols) - 1))
    b_options = [cell for cell in room_cells if from_a[8][cell] >= far]
    if not b_options:
        return None
    b = b_options[int(rng.integers(len(b_options)))]
    from_b = {k: move_counts(walls, b, connectivity=k) for k in (8, 4)}
    c_options = [
        cell
        for cell in room_cells
        if cell not in (a, b)
        and all(from_a[k][cell] + from_b[k][cell] >= from_a[k][b] + DETOUR for k in (8, 4))
    ]
    if not c_options:
        return None
    c = c_options[int(rng.integers(len(c_options)))]
    for cell, kind in (
        (a, CellKind.TERMINAL_A),
        (b, CellKind.TERMINAL_B),
        (c, CellKind.TERMINAL_C),
    ):
        cells[cell] = kind
    floor = [cell for cell in room_cells if cells[cell] == CellKind.FREE]
    if not _place_rewards(cells, floor, rng, a, (b, c)):
        return None
    return cells


def _place_block(cells: np.ndarray, rng: np.random.Generator) -> None:
    num_rows, num_cols = cells.shape
    height, width = int(rng.integers(2, 5)), int(rng.integers(2, 7))
    row = int(rng.integers(0, num_rows - height + 1))
    col = int(rng.integers(0, num_cols - width + 1))
    cells[row : row + height, col : col + width] = CellKind.SOBJ


def _place_wall(cells: np.ndarray, rng: np.random.Generator) -> None:
    """A straight wall across part of the grid, with one or two gaps of one or two cells."""
    is_horizontal = rng.random() < 0.5
    along, across = cells.shape[::-1] if is_horizontal else cells.shape
    length = int(rng.integers(max(4, along // 4), max(5, along * 2 // 3) + 1))
    start = int(rng.integers(0, along - length + 1))
    line = int(rng.integers(0, across))
    wall = np.ones(length, dtype=bool)
    for _ in range(int(rng.integers(1, 3))):
        width = int(rng.integers(1, 3))
        gap = int(rng.integers(1, max(2, length - width)))
        wall[gap : gap + width] = False
    positions = [start + i for i in range(length) if wall[i]]
    if is_horizontal:
        cells[line, positions] = CellKind.SOBJ
    else:
        cells[positions, line] = CellKind.SOBJ


def _place_rewards(
    cells: np.ndarray,
    floor: list[Cell],
    rng: np.random.Generator,
    start: Cell,
    others: tuple[Cell, ...],
) -> bool:
    """3-5 Obj+ and 3-5 Obj- on the room's floor, no Obj- cutting a terminal off."""
    plus_count, minus_count = int(rng.integers(3, 6)), int(rng.integers(3, 6))
    if len(floor) < 4 * (plus_count + minus_count):
        return False
    order = rng.permutation(len(floor))
    spots = iter(floor[i] for i in order.tolist())
    for _ in range(plus_count):
        cells[next(spots)] = CellKind.PLUS
    placed = 0
    for cell in spots:
        cells[cell] = CellKind.MINUS
        blocked = (cells == CellKind.SOBJ) | (cells == CellKind.MINUS)
        reach = move_counts(blocked, start, connectivity=4)
        if all(reach[other] >= 0 for other in others):
            placed += 1
            if placed == minus_count:
                return True
        else:
            cells[cell] = CellKind.FREE
    return False
