"""The joint policy: one table over the whole task (SPEC 5, the ``joint`` row), its settings.

The single "overall policy" the paper argues against (section 3.2 ii): one
Q-learner whose state is (cell, carrying, the bin of every need's level,
docked) and whose actions are every (motor, gripper) pair. Its MDP is a
:class:`~attentional.learning.mdp.SubProblem` like every value map's, so the
same Q-learning kernel trains it (same alpha and epsilon, its own gamma) and
value iteration gives its exact table. :mod:`.joint_space` numbers its states
and bins the levels (and counts its size before anything is made),
:mod:`.joint_mdp` builds the MDP.

**Actions.** ``motor * NUM_GRIPPER_ACTIONS + gripper`` (27 with king moves).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from attentional.learning.subproblems import goal_names
from attentional.world.config import WorldConfig
from attentional.world.grid import NUM_GRIPPER_ACTIONS
from attentional.world.layout import Layout

JOINT = "joint"
"""The joint policy's value-map name (files ``joint-{iterations}.npz``, ``joint-exact.npz``)."""

JointStarts = Literal["reachable", "session"]


class JointConfig(BaseModel):
    """Settings of the joint policy's MDP and training (SPEC 5). Defaults are SPEC.md's."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    gamma: float = Field(
        0.99,
        ge=0.0,
        lt=1.0,
        description=(
            "Discount [ours, SPEC 5: with 0.9 even the exact joint policy barely delivers]."
        ),
    )
    bin_width: int = Field(50, gt=0, description="Energy units per bin [ours, SPEC 5].")
    num_bins: int = Field(
        20, ge=1, description="Energy bins; the last holds everything above [ours, SPEC 5]."
    )
    charge_reward_below: int = Field(
        580,
        ge=0,
        description=(
            "The first charging step of a stay earns +10 only when the stay starts below this"
            " energy [ours, SPEC 5: priority_low_energy, the attention agent's crossover]."
        ),
    )
    depletion_reward: float = Field(
        -10.0, description="Reward of the step that empties the battery (terminal) [ours, SPEC 5]."
    )
    plus_energy: bool = Field(
        False,
        description=(
            "Whether entering an Obj+ adds its +10 energy in the MDP [ours]. Off: whether an"
            " Obj+ is charged is not in the state, so counting on it would be wrong whenever"
            " it is regrowing."
        ),
    )
    starts: JointStarts = Field(
        "reachable",
        description=(
            "Exploring starts [ours]: 'reachable', uniformly over the states reachable from"
            " the session's start (no docked state off C, none below what charging allows);"
            " 'session', always A, empty, full battery, undocked."
        ),
    )
    episode_cap: int = Field(
        50,
        gt=0,
        description=(
            "Steps after which an episode is cut (a time limit: the last update bootstraps)"
            " [ours]. Not the goto maps' 500: the first positive values of this MDP come from"
            " charging at C at low energy and rise through the bins, so long greedy episodes"
            " circle near C burning energy and a few states take most updates (fig2, 500: the"
            " top 1% of states took half of them, and 1,100M updates delivered nothing); with"
            " 50 every bin gets its share and values still cross the layout by bootstrapping"
            " from one episode to the next."
        ),
    )
    budget_multiples: tuple[int, ...] = Field(
        (1, 100),
        min_length=1,
        description=(
            "Training lengths as multiples of the separate maps' total iterations (the sum over"
            " every value map of the layout) [ours, SPEC 5]."
        ),
    )

    def energy_bin(self, energy: int) -> int:
        """The bin of an energy level: ``min(num_bins - 1, energy // bin_width)``."""
        return min(self.num_bins - 1, max(0, energy) // self.bin_width)


def joint_action(motor: int, gripper: int) -> int:
    """The joint action of a (motor, gripper) pair."""
    return motor * NUM_GRIPPER_ACTIONS + gripper


def split_action(action: int) -> tuple[int, int]:
    """``(motor, gripper)`` of a joint action."""
    return divmod(action, NUM_GRIPPER_ACTIONS)


def separate_budget(layout: Layout, iterations: int, world: WorldConfig | None = None) -> int:
    """The separate value maps' total iterations: ``iterations`` times their number."""
    return iterations * len(goal_names(layout, world))


def joint_checkpoints(
    layout: Layout, iterations: int, config: JointConfig, world: WorldConfig | None = None
) -> tuple[int, ...]:
    """The joint table's training lengths: each budget multiple of the separate total."""
    total = separate_budget(layout, iterations, world)
    return tuple(sorted({multiple * total for multiple in config.budget_multiples}))
