"""Moving objects: cyclic paths, the patrol and loop kinds, and the seeded generator (SPEC 1.4)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from attentional.world.grid import Cell, are_adjacent_or_equal, distance
from attentional.world.layout import Layout
from attentional.world.objects import CELL_OBJECTS
from attentional.world.shortest import distances_from

MIN_PATROL_LENGTH = 2
"""The shortest generated patrol segment, in moves (route changes keep to it too)."""
MAX_PATROL_LENGTH = 11
"""The longest generated patrol segment, in moves (route changes keep to it too)."""
PATROL_SHARE = 0.6
"""Share of generated paths that are patrols; the others are loops."""
PATROL_DIRECTIONS: tuple[Cell, ...] = ((0, 1), (1, 0), (1, 1), (1, -1))
"""The directions of a generated patrol's first leg (each walked back and forth)."""
MIN_LOOP_SIDE = 1
"""The shortest side of a generated loop's rectangle, in moves."""
MAX_LOOP_SIDE = 5
"""The longest side of a generated loop's rectangle, in moves."""

PathKind = Literal["patrol", "loop", "cells"]

MAX_MOBJ_ID = 2**31 - 1
"""The largest moving-object id (ids are observed as int64 within ``[0, MAX_MOBJ_ID]``)."""


@dataclass(frozen=True)
class RouteChange:
    """A new route of a moving object from a given step on (SPEC 1.4 v2).

    Made and checked by :func:`attentional.world.routes.with_route_changes`, which
    says how the object continues on the new route.

    Attributes:
        at: The number of steps the world has made when the change applies (0: before
            the first step). The object's advance in step ``at + 1`` is the first on
            the new route.
        path: The new cycle of cells.
        entry: Index into ``path`` of the object's cell at ``at``: its next advance
            goes to ``path[(entry + 1) % len(path)]``.
    """

    at: int
    path: tuple[Cell, ...]
    entry: int


@dataclass(frozen=True)
class MovingObject:
    """One moving object (MObj) and the cyclic path it follows.

    Attributes:
        id: A unique non-negative identifier, seen by the agent's sensors.
        path: The cells of the cycle; each step the object advances to the
            next one (wrapping around). Consecutive cells are adjacent or
            equal (a pause).
        start: Index into ``path`` of the object's cell at reset.
        erratic: Whether the object may pause instead of advancing (with the
            world's ``p_pause`` per step).
        kind: How the path was made, for display.
        changes: Its route changes, in increasing order of step (non-erratic objects
            only); ``path`` is its route until the first.
    """

    id: int
    path: tuple[Cell, ...]
    start: int = 0
    erratic: bool = False
    kind: PathKind = "cells"
    changes: tuple[RouteChange, ...] = ()


def patrol_path(start: Cell, end: Cell) -> tuple[Cell, ...]:
    """A straight segment walked back and forth: ``start .. end .. (back)``.

    Raises:
        ValueError: If the segment is not horizontal, vertical or diagonal,
            or has fewer than two cells.
    """
    d_row, d_col = end[0] - start[0], end[1] - start[1]
    if (d_row, d_col) == (0, 0):
        raise ValueError("a patrol needs two different end cells")
    if d_row != 0 and d_col != 0 and abs(d_row) != abs(d_col):
        raise ValueError("a patrol must be horizontal, vertical or diagonal")
    length = distance(start, end)
    step = (int(np.sign(d_row)), int(np.sign(d_col)))
    forward = [(start[0] + i * step[0], start[1] + i * step[1]) for i in range(length + 1)]
    return tuple(forward + forward[-2:0:-1])


def loop_path(top_left: Cell, bottom_right: Cell, clockwise: bool = True) -> tuple[Cell, ...]:
    """The perimeter of a rectangle, walked clockwise or counter-clockwise from its top-left.

    Raises:
        ValueError: If the rectangle is not at least 2x2 with top-left above and left of
            bottom-right.
    """
    (r0, c0), (r1, c1) = top_left, bottom_right
    if r1 <= r0 or c1 <= c0:
        raise ValueError("a loop needs top_left above and left of bottom_right")
    top = [(r0, c) for c in range(c0, c1)]
    right = [(r, c1) for r in range(r0, r1)]
    bottom = [(r1, c) for c in range(c1, c0, -1)]
    left = [(r, c0) for r in range(r1, r0, -1)]
    cycle = top + right + bottom + left
    if not clockwise:
        cycle = [cycle[0], *cycle[:0:-1]]
    return tuple(cycle)


def path_fault(layout: Layout, path: Sequence[Cell]) -> tuple[int, str] | None:
    """The first fault of a path on a layout, as ``(index of the cell, what is wrong)``.

    A path must be non-empty, stay on the grid, avoid static objects and the
    terminals, and have adjacent (or equal) consecutive cells, the last
    included (it is a cycle).
    """
    if not path:
        return 0, "the path has no cells"
    for index, cell in enumerate(path):
        if not layout.in_bounds(cell):
            size = f"{layout.num_cols}x{layout.num_rows}"
            return index, f"path cell {list(cell)} is off the {size} grid"
        obj = CELL_OBJECTS[layout.cells[cell]]
        if obj.blocks_movement:
            return index, f"path cell {list(cell)} goes through a wall ({obj.name})"
        if obj.is_terminal:
            return index, f"path cell {list(cell)} enters {obj.name}"
    for index, cell in enumerate(path):
        following = path[(index + 1) % len(path)]
        if not are_adjacent_or_equal(cell, following):
            return (index + 1) % len(path), (
                f"path cells {list(cell)} and {list(following)} are not adjacent"
            )
    return None


@dataclass(frozen=True)
class PlacementPools:
    """Where generated moving objects may be anchored on a layout.

    Attributes:
        corridor: Cells on a shortest A->B, B->C or C->A path that a path may use.
        free: Every cell a path may use (not SObj, not a terminal).
    """

    corridor: tuple[Cell, ...]
    free: tuple[Cell, ...]


_POOLS: dict[tuple[str, int], PlacementPools] = {}


def placement_pools(layout: Layout, connectivity: int = 8) -> PlacementPools:
    """The anchor cells of :func:`generate_moving_objects` (six BFS, kept per layout content).

    The corridors are the shortest paths of the world's own moves (``connectivity``).
    """
    key = (layout.content_hash(), connectivity)
    if key not in _POOLS:
        _POOLS[key] = _placement_pools(layout, connectivity)
    return _POOLS[key]


def _placement_pools(layout: Layout, connectivity: int) -> PlacementPools:
    a, b, c = layout.terminal_a, layout.terminal_b, layout.terminal_c
    corridor: set[Cell] = set()
    for src, dst in ((a, b), (b, c), (c, a)):
        corridor.update(
            _corridor_cells(
                distances_from(layout, src, connectivity), distances_from(layout, dst, connectivity)
            )
        )
    free = tuple(
        (r, col)
        for r in range(layout.num_rows)
        for col in range(layout.num_cols)
        if path_fault(layout, [(r, col)]) is None
    )
    usable = set(free)
    return PlacementPools(tuple(sorted(corridor & usable)), free)


def generate_moving_objects(
    layout: Layout,
    rng: np.random.Generator,
    count: int | None = None,
    count_range: tuple[int, int] = (5, 15),
    erratic_fraction: float = 0.2,
    corridor_fraction: float = 0.8,
    first_id: int = 0,
    pools: PlacementPools | None = None,
) -> tuple[MovingObject, ...]:
    """Draw moving objects for a layout (SPEC 1.4).

    Each object is a patrol (a segment of 3 to 12 cells) or a loop (a
    rectangle of sides 2 to 6). With probability ``corridor_fraction`` it is
    placed through a cell of a shortest A->B, B->C or C->A path, so that
    paths cross the corridors the robot uses.

    Args:
        layout: The static layout.
        rng: The generator to draw from.
        count: How many objects; drawn uniformly from ``count_range`` when None.
        count_range: Inclusive bounds of the count.
        erratic_fraction: Share of objects that pause at random.
        corridor_fraction: Share of objects placed across a corridor.
        first_id: The id of the first object.
        pools: The layout's :func:`placement_pools`, if already computed.

    Returns:
        The objects, ids ``first_id, first_id + 1, ...``; on a layout so cramped that
        no valid path is found in 200 tries, that object is left out.
    """
    if count is None:
        count = int(rng.integers(count_range[0], count_range[1] + 1))
    pools = pools if pools is not None else placement_pools(layout)
    if not pools.free:
        return ()
    objects: list[MovingObject] = []
    for index in range(count):
        for _attempt in range(200):
            use_corridor = bool(pools.corridor) and rng.random() < corridor_fraction
            pool = pools.corridor if use_corridor else pools.free
            anchor = pool[int(rng.integers(len(pool)))]
            path, kind = _random_path_through(anchor, rng)
            if path_fault(layout, path) is None:
                break
        else:
            continue  # no valid path in 200 tries (a cramped layout): this object is left out
        objects.append(
            MovingObject(
                id=first_id + index,
                path=path,
                start=int(rng.integers(len(path))),
                erratic=bool(rng.random() < erratic_fraction),
                kind=kind,
            )
        )
    return tuple(objects)


def _corridor_cells(dist_from_src: np.ndarray, dist_from_dst: np.ndarray) -> list[Cell]:
    """Cells on some shortest path between the two sources of the distance arrays."""
    best = int(dist_from_src.max(initial=0, where=dist_from_dst == 0))
    on_path = (dist_from_src >= 0) & (dist_from_dst >= 0) & (dist_from_src + dist_from_dst == best)
    rows, cols = np.nonzero(on_path)
    return list(zip(rows.tolist(), cols.tolist(), strict=True))


def _random_path_through(
    anchor: Cell, rng: np.random.Generator
) -> tuple[tuple[Cell, ...], PathKind]:
    if rng.random() < PATROL_SHARE:
        d_row, d_col = PATROL_DIRECTIONS[int(rng.integers(len(PATROL_DIRECTIONS)))]
        length = int(rng.integers(MIN_PATROL_LENGTH, MAX_PATROL_LENGTH + 1))
        before = int(rng.integers(length + 1))
        start = (anchor[0] - before * d_row, anchor[1] - before * d_col)
        end = (start[0] + length * d_row, start[1] + length * d_col)
        return patrol_path(start, end), "patrol"
    height = int(rng.integers(MIN_LOOP_SIDE, MAX_LOOP_SIDE + 1))
    width = int(rng.integers(MIN_LOOP_SIDE, MAX_LOOP_SIDE + 1))
    # The anchor lies on the top or left side of the rectangle.
    if rng.random() < 0.5:
        shift = int(rng.integers(width + 1))
        top_left = (anchor[0], anchor[1] - shift)
    else:
        shift = int(rng.integers(height + 1))
        top_left = (anchor[0] - shift, anchor[1])
    bottom_right = (top_left[0] + height, top_left[1] + width)
    return loop_path(top_left, bottom_right, clockwise=bool(rng.random() < 0.5)), "loop"
