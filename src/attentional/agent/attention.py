"""The attention formulas: S-AI, M-AI, B-AI, their decay, and the priority.

Each formula is one small function with its source: eq. (1) and eq. (2) are
the paper's, the definitions of the sensory and motor indices and the decay
are SPEC 3.3's. All indices are in [0, 1].
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from attentional.world.grid import Cell


def boundary_attention(value: float) -> float:
    """B-AI of paper eq. (2): ``1 / (1 + exp(Val(E(t) - Emax/2)))``.

    Args:
        value: The energy map's value at the current energy (SPEC 2: the value
            at the centred energy ``E - Emax/2``; negative for low energies).

    Returns:
        About 1 when the value is very negative (near depletion), 0.5 at 0,
        about 0 when it is very positive (full battery).
    """
    # exp overflows past ~709; the limit is exact enough there.
    if value > 700.0:
        return 0.0
    return 1.0 / (1.0 + math.exp(value))


def novelty_of_moving(observed: Cell, predicted: Cell | None, seen_before: bool) -> float:
    """Novelty ``n_o`` of a moving object in range (SPEC 3.3, S-AI).

    1 if the object was never observed before; else the forward model's
    one-step error ``min(1, |p_o(t) - p̂_o(t)|_inf / 2)``; 0 when there was no
    prediction for this step (the object was out of sight the step before).
    """
    if not seen_before:
        return 1.0
    if predicted is None:
        return 0.0
    return novelty_of_error(max(abs(observed[0] - predicted[0]), abs(observed[1] - predicted[1])))


def novelty_of_error(error: int) -> float:
    """Novelty ``n_o`` of an object seen before, from its one-step error in cells (SPEC 3.3)."""
    return min(1.0, error / 2.0)


def novelty_of_static(seen_before: bool) -> float:
    """Novelty of a static object in range: 1 the first time it is observed, else 0 (SPEC 3.3)."""
    return 0.0 if seen_before else 1.0


def danger_of_moving(intended: Cell, predicted_next: Cell, attention_range: int = 3) -> float:
    """M-AI term ``k_o = max(0, 1 - d(c', p̂_o(t+1)) / R)`` for a moving object (SPEC 3.3).

    Args:
        intended: ``c'``, the cell the winning motor goal (without avoid goals) intends.
        predicted_next: The object's predicted cell at ``t + 1``.
        attention_range: R, in cells (paper: 3); d is the Chebyshev distance.
    """
    d = max(abs(intended[0] - predicted_next[0]), abs(intended[1] - predicted_next[1]))
    return max(0.0, 1.0 - d / attention_range)


def opportunity_of_plus(distance_to_plus: int, attention_range: int = 3) -> float:
    """M-AI of Collect Obj+: ``max(0, 1 - d(agent, nearest charged Obj+) / R)`` (SPEC 3.3)."""
    return max(0.0, 1.0 - distance_to_plus / attention_range)


def decayed(raw: float, previous: float, factor: float = 0.5, floor: float = 0.05) -> float:
    """Decay of S-AI and M-AI (SPEC 3.3): ``X(t) = max(raw(t), factor * X(t-1))``.

    A value below ``floor`` is 0, so a goal stops contributing once its event is over.
    """
    held = factor * previous
    value = raw if raw > held else held  # max(), without its call: this runs for every goal
    return value if value >= floor else 0.0


def priority(
    weight: float,
    sensory: float,
    motor: float,
    boundary: float,
    contributing_children: Iterable[float] = (),
) -> float:
    """The priority of paper eq. (1) (the paper's action index, ActInd).

    ``ActInd = (W + S-AI + M-AI + B-AI + sum ActInd_c) / (4 + n)``, the sum and
    ``n`` over the contributing children only.

    Args:
        weight: The intrinsic weight W.
        sensory: S-AI.
        motor: M-AI.
        boundary: B-AI.
        contributing_children: The action indices of the contributing children.
    """
    children = list(contributing_children)
    return (weight + sensory + motor + boundary + sum(children)) / (4 + len(children))
