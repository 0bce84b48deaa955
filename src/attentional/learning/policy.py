"""Greedy choices from a value map's row: the tie rule of SPEC 2 and 3.4 [ours], in one place.

The rule: the greedy actions of a row are those whose value is within
``tolerance`` (:data:`TIE_TOLERANCE` by default) of the row's best, in
action order; one of them is chosen uniformly at random, and randomness is
drawn only when there is more than one. A fixed tie order would bias every
route of an exact map (king moves have many equal-length paths) and, for a
learning map whose unexplored cells are all 0, pick STAY everywhere.

:func:`collect_ties` is the rule's definition; every greedy choice of the
project goes through it: the Q-learning kernel and its plain-Python twin,
the quality walks, the value-map pictures and the agent's route planning.
It is written in the subset of Python that numba compiles, so numba
kernels call its compiled version (:func:`compiled`); plain Python calls
:func:`tied_actions`, the same rule in Python's own terms, which a test
pins to it. Among ``count`` ties, a
kernel that draws uniforms ``u`` in [0, 1) takes the ``int(u * count)``-th;
Python code with a ``Generator`` takes the ``rng.integers(count)``-th
(:func:`random_tie`). This module imports numba only when a compiled
version is asked for.
"""

from __future__ import annotations

from collections.abc import Callable, MutableSequence, Sequence
from functools import cache
from typing import Any

import numpy as np

TIE_TOLERANCE = 1e-9
"""Values within this of the best tie [ours]; the default of every tie tolerance of the project."""


def collect_ties(values: Sequence[float], tolerance: float, ties: MutableSequence[int]) -> int:
    """Write the indices of the values within ``tolerance`` of the best into ``ties``, in order.

    Args:
        values: A row of action values (an array or a list), not empty.
        tolerance: How close to the best counts as a tie.
        ties: At least ``len(values)`` slots; the first ``count`` are written.

    Returns:
        ``count``, the number of ties (at least 1).
    """
    best = values[0]
    for b in range(1, len(values)):
        if values[b] > best:
            best = values[b]
    threshold = best - tolerance
    count = 0
    for b in range(len(values)):
        if values[b] >= threshold:
            ties[count] = b
            count += 1
    return count


@cache
def compiled(function: Callable[..., Any]) -> Any:
    """The numba-compiled version of a function of this module (one per process).

    It is inlined into the kernels that call it: a call per greedy choice cost the
    Q-learning kernel about an eighth of its instructions.
    """
    from numba import njit

    return njit(cache=True, inline="always")(function)


def tied_actions(values: Sequence[float], tolerance: float = TIE_TOLERANCE) -> list[int]:
    """Indices of the actions within ``tolerance`` of the best, in increasing order.

    :func:`collect_ties` in plain Python's own terms (``max`` and a comprehension: the
    agent asks at every step, and an index loop costs it several times as much); a
    test pins the two to each other.

    Args:
        values: One state's row of a Q table, ``(A,)``, as a list (or an array, more slowly).
        tolerance: How close to the best counts as a tie.
    """
    threshold = max(values) - tolerance
    return [action for action, value in enumerate(values) if value >= threshold]


def best_actions(values: np.ndarray, tolerance: float = TIE_TOLERANCE) -> np.ndarray:
    """:func:`tied_actions` of an array row, as an ``intp`` array."""
    return np.array(tied_actions(np.asarray(values, dtype=np.float64).tolist(), tolerance), np.intp)


def tie_mask(q: np.ndarray, tolerance: float = TIE_TOLERANCE) -> np.ndarray:
    """``(S, A)`` bool: whether each action of a Q table's row ties with that row's best."""
    mask = np.zeros(np.shape(q), dtype=np.bool_)
    for state, row in enumerate(np.asarray(q, dtype=np.float64).tolist()):
        mask[state, tied_actions(row, tolerance)] = True
    return mask


def random_tie(ties: Sequence[int], rng: np.random.Generator) -> int:
    """One of ``ties`` uniformly at random; the generator is drawn only when there are several.

    The ``rng.integers(len(ties))``-th, drawn by :func:`draw_below`.
    """
    if len(ties) == 1:
        return int(ties[0])
    return int(ties[draw_below(rng, len(ties))])


_UINT32_RANGE = 1 << 32
_LOW_32_BITS = _UINT32_RANGE - 1


def draw_below(rng: np.random.Generator, n: int) -> int:
    """``int(rng.integers(n))``, bit for bit, for ``n >= 1``, at about half its cost.

    numpy's ``Generator.integers`` draws an integer below ``n <= 2**32 - 1`` by
    Lemire's method on 32-bit outputs of the bit generator (its
    ``buffered_bounded_lemire_uint32``): ``m = u * n`` for a 32-bit ``u``, redrawn
    while the low 32 bits of ``m`` fall under ``(2**32 - n) % n``; the result is
    ``m >> 32``. This is that method over the bit generator's public ctypes interface,
    without the argument handling that costs most of a call for one small integer (the
    agent breaks a tie in about every step). ``n = 1`` draws nothing, as numpy does;
    larger ``n`` is handed to ``rng.integers``. Like any use of the ctypes interface it
    does not take the bit generator's lock: a generator is used by one thread at a time.
    A test pins it to ``rng.integers`` over many ``n`` and seeds.
    """
    if n == 1:
        return 0
    if not 1 < n < _UINT32_RANGE:
        return int(rng.integers(n))
    bits = rng.bit_generator.ctypes
    next_uint32, state = bits.next_uint32, bits.state
    m = next_uint32(state) * n
    if m & _LOW_32_BITS < n:  # the rejection test is needed only then
        threshold = (_UINT32_RANGE - n) % n
        while m & _LOW_32_BITS < threshold:
            m = next_uint32(state) * n
    return m >> 32


def greedy_action(
    values: np.ndarray, rng: np.random.Generator, tolerance: float = TIE_TOLERANCE
) -> int:
    """A greedy action, ties broken uniformly at random (the generator is used only for ties)."""
    return random_tie(tied_actions(np.asarray(values, dtype=np.float64).tolist(), tolerance), rng)
