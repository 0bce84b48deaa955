"""Greedy choices from a value map's row: the ties of SPEC 2 and 3.4 [ours].

Actions within ``tolerance`` (1e-9 by default) of the best are equally good.
A fixed tie order would bias every route of an exact map (king moves have
many equal-length paths) and, for a learning map whose unexplored cells are
all 0, pick STAY everywhere; ties are therefore broken uniformly at random
from a seeded generator.
"""

from __future__ import annotations

import numpy as np

TIE_TOLERANCE = 1e-9
"""Default: values within this of the best tie [ours]."""


def best_actions(values: np.ndarray, tolerance: float = TIE_TOLERANCE) -> np.ndarray:
    """Indices of the actions within ``tolerance`` of the best, in increasing order.

    Args:
        values: One state's row of a Q table, ``(A,)``.
        tolerance: How close to the best counts as a tie.
    """
    values = np.asarray(values, dtype=np.float64)
    return np.flatnonzero(values >= values.max() - tolerance)


def greedy_action(
    values: np.ndarray, rng: np.random.Generator, tolerance: float = TIE_TOLERANCE
) -> int:
    """A greedy action, ties broken uniformly at random (the generator is used only for ties)."""
    candidates = best_actions(values, tolerance)
    if len(candidates) == 1:
        return int(candidates[0])
    return int(candidates[int(rng.integers(len(candidates)))])
