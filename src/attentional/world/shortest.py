"""Shortest paths on the static layout: BFS with the configured connectivity (SPEC 1.1).

These lengths are the "shortest" references of SPEC 2 (a value map's path ratio)
and SPEC 4.1 (the ratio to the shortest path). Only static objects and the
border block; moving objects are ignored.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Sequence

import numpy as np

from attentional.world.grid import UNREACHABLE, Cell, move_counts
from attentional.world.layout import Layout

__all__ = ["UNREACHABLE", "distances_from", "shortest_length", "tour_length"]


def distances_from(
    layout: Layout, start: Cell, connectivity: int = 8, avoid_minus: bool = False
) -> np.ndarray:
    """Number of moves from ``start`` to every cell.

    Args:
        layout: The static layout.
        start: The source cell.
        connectivity: 8 (king moves) or 4.
        avoid_minus: Treat Obj- cells as blocked too (reachability checks).

    Returns:
        An int64 array of the layout's shape, :data:`UNREACHABLE` (-1) where
        no path exists and for blocked cells.
    """
    return move_counts(layout.blocked_cells(avoid_minus), start, connectivity)


def shortest_length(layout: Layout, start: Cell, goal: Cell, connectivity: int = 8) -> int:
    """Moves on a shortest path from ``start`` to ``goal``; -1 if none exists."""
    return int(_kept_distances_from(layout, start, connectivity)[goal])


@functools.lru_cache(maxsize=256)
def _kept_distances_from(layout: Layout, start: Cell, connectivity: int) -> np.ndarray:
    """:func:`distances_from`, searched once per layout, cell and connectivity (read-only).

    Every session's measures ask for the same few tours between the terminals.
    """
    counts = distances_from(layout, start, connectivity)
    counts.setflags(write=False)
    return counts


def tour_length(layout: Layout, waypoints: Sequence[Cell], connectivity: int = 8) -> int:
    """Moves on a shortest path visiting ``waypoints`` in order; -1 if a leg is impossible.

    Example: ``tour_length(layout, [a, b, c, a])`` is the A->B->C->A round trip.
    """
    total = 0
    for here, there in itertools.pairwise(waypoints):
        leg = shortest_length(layout, here, there, connectivity)
        if leg < 0:
            return UNREACHABLE
        total += leg
    return total
