"""A goal's sub-problem as a finite MDP in flat arrays (SPEC 2).

A :class:`SubProblem` has ``num_states x num_actions`` entries: for each
state and action, up to ``num_outcomes`` outcomes, each with its
probability, next state, reward and whether it ends the episode. Both the
Q-learning kernel (which samples an outcome) and value iteration (which sums
over them) read the same tables, so the learned and the exact maps solve
the same problem. The builders are :mod:`.subproblems` and :mod:`.avoidance`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from attentional.world.grid import Cell

StateEncoding = Literal[
    "cell", "sobj_mask", "minus_offset", "mobj_offset_displacement", "energy", "level", "joint"
]
"""Which encoder of :mod:`attentional.learning.states` numbers a map's states."""
ExactMethod = Literal["value_iteration", "immediate_reward"]
"""How a map's exact reference is made (SPEC 2)."""


@dataclass(frozen=True, eq=False)
class SubProblem:
    """A goal's sub-problem as a finite MDP in flat arrays.

    Outcome ``k`` of ``(state, action)`` happens with ``probability[s, a, k]``
    (padding outcomes have probability 0); a sampler draws ``u`` uniform in
    [0, 1) and takes the first ``k`` with ``u < cumulative[s, a, k]``.

    Attributes:
        goal: The value map's name, e.g. ``"goto_B"``.
        encoding: How states are numbered (see :mod:`attentional.learning.states`).
        next_state: ``(S, A, K)`` int64.
        reward: ``(S, A, K)`` float64.
        is_terminal: ``(S, A, K)`` bool: the outcome ends the episode (no bootstrap).
        probability: ``(S, A, K)`` float64, summing to 1 over ``K``.
        start_states: The states an exploring start draws from, uniformly.
        episode_cap: Steps after which an episode is cut; the last update bootstraps.
        exact_method: How the exact reference map is computed.
        target: The target cell of a goto or collect map, else None.
        cumulative: Derived from ``probability`` (see above).
    """

    goal: str
    encoding: StateEncoding
    next_state: np.ndarray
    reward: np.ndarray
    is_terminal: np.ndarray
    probability: np.ndarray
    start_states: np.ndarray
    episode_cap: int
    exact_method: ExactMethod = "value_iteration"
    target: Cell | None = None
    cumulative: np.ndarray = field(init=False, repr=False)
    """``(S, A, K)`` cumulative probabilities, exactly 1 from the last possible outcome on."""

    def __post_init__(self) -> None:
        shape = self.next_state.shape
        if len(shape) != 3 or any(
            a.shape != shape for a in (self.reward, self.is_terminal, self.probability)
        ):
            raise ValueError(
                "next_state, reward, is_terminal and probability need one (S, A, K) shape"
            )
        cumulative = np.cumsum(self.probability, axis=2)
        # From the last outcome that can happen on, the cumulative is exactly 1.
        k = np.arange(shape[2])
        last = shape[2] - 1 - np.argmax((self.probability > 0)[:, :, ::-1], axis=2)
        cumulative[k[None, None, :] >= last[:, :, None]] = 1.0
        arrays = {
            "next_state": np.ascontiguousarray(self.next_state, dtype=np.int64),
            "reward": np.ascontiguousarray(self.reward, dtype=np.float64),
            "is_terminal": np.ascontiguousarray(self.is_terminal, dtype=np.bool_),
            "probability": np.ascontiguousarray(self.probability, dtype=np.float64),
            "start_states": np.ascontiguousarray(self.start_states, dtype=np.int64),
            "cumulative": cumulative,
        }
        for name, array in arrays.items():
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def num_states(self) -> int:
        """Number of states."""
        return int(self.next_state.shape[0])

    @property
    def num_actions(self) -> int:
        """Number of actions."""
        return int(self.next_state.shape[1])

    @property
    def num_outcomes(self) -> int:
        """Outcomes per state and action (1 for a deterministic problem)."""
        return int(self.next_state.shape[2])
