"""The joint policy's MDP: one table over the whole task (SPEC 5, the ``joint`` row).

The single "overall policy" the paper argues against (section 3.2 ii): one
Q-learner whose state is (cell, carrying, energy bin, docked) and whose
actions are every (motor, gripper) pair. It is a :class:`SubProblem` like
every value map's, so the same Q-learning kernel trains it (same alpha and
epsilon, its own gamma) and value iteration gives its exact table.

**States.** ``bin = min(num_bins - 1, E // bin_width)`` (``min(19, E // 50)``
by default); *docked* means the step before started and ended on C (the
agent has charged at least once in this stay), so it only exists on C. The
undocked states are numbered ``(bin * 2 + carrying) * num_cells + cell``, the
docked ones follow: ``num_bins * 2 * num_cells + bin * 2 + carrying``. No state is
docked off C (with the flag on every cell, half the states would be
impossible and so would half the exploring starts); the few that exist but
cannot happen (static-object cells, docked below what one charging step reaches) are never
started from.

**Actions.** ``motor * NUM_GRIPPER_ACTIONS + gripper`` (27 with king moves).

**Energy as a coarse state.** The state holds the bin, not the energy, so a
bin changes stochastically: the energy is taken as uniform over the bin's
values (1 .. width-1 in bin 0, since 0 is depletion; width * (bins - 1) ..
max in the last), the world's energy rules of SPEC 1.3 and 1.5 are applied
to each value (entering Obj-, charging on C, then the move cost), and the
next bin's probability is the share of values that land in it. A move
costing 1 thus leaves a bin with probability 1/50 (the expected 50 moves per
bin), entering an Obj- with 11/50, a charging step gains two bins. The exact
table is optimal for this binned MDP; the rule acts on the bin of the true
energy.

**Rewards [ours, SPEC 5].** +20 for DROP at B with the item, -5 for a bump,
-1 for entering an Obj-, +10 for the first charging step of a stay that
starts below ``charge_reward_below`` (as the share of the bin's energies
below it), -10 on depletion (terminal), 0 for Obj+: whether one is charged
is not in the state, so Obj+ cells are plain floor here (no energy either,
unless ``plus_energy``).
"""

from __future__ import annotations

from functools import cache
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from attentional.learning.mdp import SubProblem
from attentional.learning.subproblems import goal_names
from attentional.world.config import WorldConfig
from attentional.world.grid import NUM_GRIPPER_ACTIONS, Cell, Gripper, moves
from attentional.world.layout import Layout
from attentional.world.objects import (
    BUMP_REWARD,
    CELL_OBJECTS,
    CHARGE_REWARD,
    DELIVERY_REWARD,
)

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


def num_joint_states(layout: Layout, config: JointConfig) -> int:
    """Rows of the joint table: every (cell, carrying, bin), then the docked ones on C."""
    return (layout.num_rows * layout.num_cols + 1) * 2 * config.num_bins


def joint_state(
    cell: Cell, carrying: bool, energy: int, docked: bool, layout: Layout, config: JointConfig
) -> int:
    """The joint state of a situation (see the module docstring for the numbering).

    Args:
        cell: The agent's cell.
        carrying: Whether it carries the item.
        energy: Its energy (its bin is the state).
        docked: The step before started and ended on C (ignored off C).
        layout: The static layout.
        config: The bins.
    """
    bins = config.num_bins
    energy_bin = config.energy_bin(energy)
    num_cells = layout.num_rows * layout.num_cols
    if docked and cell == layout.terminal_c:
        return bins * 2 * num_cells + energy_bin * 2 + int(carrying)
    return (energy_bin * 2 + int(carrying)) * num_cells + cell[0] * layout.num_cols + cell[1]


def _bin_stride(docked: bool, layout: Layout) -> int:
    """How far apart :func:`joint_state` puts two consecutive bins of one situation."""
    return 2 if docked else 2 * layout.num_rows * layout.num_cols


def separate_budget(layout: Layout, iterations: int) -> int:
    """The separate value maps' total iterations: ``iterations`` times their number."""
    return iterations * len(goal_names(layout))


def joint_checkpoints(layout: Layout, iterations: int, config: JointConfig) -> tuple[int, ...]:
    """The joint table's training lengths: each budget multiple of the separate total."""
    total = separate_budget(layout, iterations)
    return tuple(sorted({multiple * total for multiple in config.budget_multiples}))


EnergyOutcome = tuple[int, bool, float]
"""``(next bin or -1 for depletion, the stay started below the charge threshold, probability)``."""
_Transition = tuple[int, float, tuple[EnergyOutcome, ...], bool]
"""Of one bin: the next state of bin 0, the reward without charging, the energy outcomes,
and whether the step is the first charging step of a stay."""


@cache
def energy_outcomes(
    energy_bin: int,
    enter_delta: int,
    charges: bool,
    cost: int,
    world: WorldConfig,
    config: JointConfig,
) -> tuple[EnergyOutcome, ...]:
    """Where a bin goes in one step, with the energy uniform over the bin's values.

    The world's order (SPEC 1.5): the entered cell's energy (Obj-), or the
    charge of a step that starts and ends on C, then the step's cost, clamped
    to ``0 .. max``; 0 is depletion.

    Args:
        energy_bin: The bin before the step.
        enter_delta: Energy of the entered cell (-10 for an Obj-, else 0).
        charges: The step starts and ends on C.
        cost: The move cost, or the idle cost for STAY.
        world: The battery and charge rate.
        config: The bins and the charge threshold.

    Returns:
        The distinct outcomes, in increasing order of next bin.
    """
    width, last = config.bin_width, config.num_bins - 1
    low = max(1, energy_bin * width)
    high = world.max_energy if energy_bin == last else energy_bin * width + width - 1
    high = min(high, world.max_energy)
    if low > high:  # a bin above the battery's capacity: never entered
        return ()
    energy = np.arange(low, high + 1)
    after = energy + enter_delta
    if charges:
        after = np.minimum(world.max_energy, after + world.charge_rate)
    after = np.clip(np.minimum(world.max_energy, after) - cost, 0, world.max_energy)
    bins = np.where(after <= 0, -1, np.minimum(last, after // width))
    below = energy < config.charge_reward_below
    outcomes: dict[tuple[int, bool], int] = {}
    for b, is_below in zip(bins.tolist(), below.tolist(), strict=True):
        key = (int(b), bool(is_below and charges))
        outcomes[key] = outcomes.get(key, 0) + 1
    count = len(energy)
    return tuple((b, is_below, n / count) for (b, is_below), n in sorted(outcomes.items()))


def joint_num_outcomes(layout: Layout, world: WorldConfig, config: JointConfig) -> int:
    """At most how many outcomes one (state, action) of the joint MDP has, without building it.

    The largest :func:`energy_outcomes` over every kind of energy step the
    layout's objects allow (entered energy, charging, move or idle cost): the
    ``K`` of :func:`joint_subproblem`'s tables, or more when a kind is never used.
    """
    present = [CELL_OBJECTS[int(kind)] for kind in np.unique(layout.cells)]
    deltas = {0} | {
        obj.energy_on_enter for obj in present if config.plus_energy or not obj.is_consumed_on_enter
    }
    charging = (False, True) if any(obj.is_charger for obj in present) else (False,)
    costs = {world.move_cost, world.idle_cost}
    return max(
        1,
        *(
            len(energy_outcomes(b, delta, charges, cost, world, config))
            for b in range(config.num_bins)
            for delta in deltas
            for charges in charging
            for cost in costs
        ),
    )


def joint_reward_bound(config: JointConfig) -> float:
    """A bound on ``|reward|`` of one joint step: every reward of the module docstring at once."""
    entered = max(abs(obj.reward_on_enter) for obj in CELL_OBJECTS)
    return (
        DELIVERY_REWARD + abs(BUMP_REWARD) + entered + CHARGE_REWARD + abs(config.depletion_reward)
    )


def joint_subproblem(
    layout: Layout, world: WorldConfig | None = None, config: JointConfig | None = None
) -> SubProblem:
    """The joint policy's MDP on a layout, as flat tables (see the module docstring).

    Static-object cells and the states not reachable from the session's start
    are never started from; static-object cells (and bins above the battery's
    capacity) are absorbing, never updated, their values stay 0.
    """
    world = world if world is not None else WorldConfig()
    config = config if config is not None else JointConfig()
    steps = moves(world.connectivity)
    bins = config.num_bins
    num_states = num_joint_states(layout, config)
    num_actions = len(steps) * NUM_GRIPPER_ACTIONS
    blocked = np.array([obj.blocks_movement for obj in CELL_OBJECTS])[layout.cells]
    # One row per (state of bin 0, action): what the step does apart from the energy.
    rows: list[tuple[int, int, int, int, float, tuple[int, bool, int], bool]] = []
    for row, col in zip(*np.nonzero(~blocked), strict=True):
        cell = (int(row), int(col))
        for carrying in (False, True):
            for docked in (False, True) if cell == layout.terminal_c else (False,):
                base = joint_state(cell, carrying, 0, docked, layout, config)
                stride = _bin_stride(docked, layout)
                for motor, step in enumerate(steps):
                    for gripper in Gripper:
                        rows.append(
                            (base, stride, joint_action(motor, int(gripper)),
                             *_transition(layout, world, config, cell, carrying, docked,
                                          motor, step, int(gripper), blocked))
                        )  # fmt: skip
    # The energy outcomes of each bin, per kind of step (entered energy, charging, cost).
    kinds = sorted({r[5] for r in rows})
    tables = {
        kind: [energy_outcomes(b, *kind, world, config) for b in range(bins)] for kind in kinds
    }
    width = max(len(outcomes) for per_bin in tables.values() for outcomes in per_bin)
    next_bin = np.zeros((len(kinds), bins, width), dtype=np.int64)
    below = np.zeros((len(kinds), bins, width), dtype=np.bool_)
    share = np.zeros((len(kinds), bins, width))
    for i, kind in enumerate(kinds):
        for b, outcomes in enumerate(tables[kind]):
            for k, (nb, is_below, p) in enumerate(outcomes):
                next_bin[i, b, k], below[i, b, k], share[i, b, k] = nb, is_below, p
    kind_index = {kind: i for i, kind in enumerate(kinds)}
    row_base = np.array([r[0] for r in rows], dtype=np.int64)
    row_stride = np.array([r[1] for r in rows], dtype=np.int64)
    action = np.array([r[2] for r in rows], dtype=np.int64)
    following = np.array([r[3] for r in rows], dtype=np.int64)
    next_stride = np.array([_bin_stride(r[5][1], layout) for r in rows], dtype=np.int64)
    fixed_reward = np.array([r[4] for r in rows])
    kind_of = np.array([kind_index[r[5]] for r in rows], dtype=np.int64)
    first_charge = np.array([r[6] for r in rows], dtype=np.bool_)

    shape = (num_states, num_actions, width)
    next_state = np.broadcast_to(np.arange(num_states)[:, None, None], shape).copy()
    reward = np.zeros(shape)
    is_terminal = np.zeros(shape, dtype=np.bool_)
    probability = np.zeros(shape)
    probability[:, :, 0] = 1.0
    state = row_base[:, None] + row_stride[:, None] * np.arange(bins)[None, :]  # (rows, bins)
    outcome_bin = next_bin[kind_of]  # (rows, bins, width)
    outcome_share = share[kind_of]
    used = np.any(outcome_share > 0, axis=2)  # bins above the battery's capacity stay absorbing
    s_idx, a_idx = state[used], np.broadcast_to(action[:, None], state.shape)[used]
    depleted = (outcome_bin < 0) & (outcome_share > 0)
    charge = np.where(below[kind_of] & first_charge[:, None, None], CHARGE_REWARD, 0.0)
    r = fixed_reward[:, None, None] + charge + np.where(depleted, config.depletion_reward, 0.0)
    target = np.where(
        outcome_bin >= 0,
        following[:, None, None] + next_stride[:, None, None] * outcome_bin,
        state[:, :, None],
    )
    next_state[s_idx, a_idx] = target[used]
    reward[s_idx, a_idx] = np.where(outcome_share > 0, r, 0.0)[used]
    is_terminal[s_idx, a_idx] = depleted[used]
    probability[s_idx, a_idx] = outcome_share[used]
    start = joint_state(layout.terminal_a, False, world.max_energy, False, layout, config)
    if config.starts == "session":
        starts = np.array([start], dtype=np.int64)
    else:
        starts = _reachable(next_state, probability, is_terminal, start)
    return SubProblem(
        goal=JOINT,
        encoding="joint",
        next_state=next_state,
        reward=reward,
        is_terminal=is_terminal,
        probability=probability,
        start_states=starts,
        episode_cap=config.episode_cap,
    )


def _transition(
    layout: Layout,
    world: WorldConfig,
    config: JointConfig,
    cell: Cell,
    carrying: bool,
    docked: bool,
    motor: int,
    step: Cell,
    gripper: int,
    blocked: np.ndarray,
) -> tuple[int, float, tuple[int, bool, int], bool]:
    """One (state, action) apart from the energy, in the world's order (SPEC 1.5).

    Returns:
        The next state of bin 0, the reward without charging and depletion, the kind of
        energy step ``(entered energy, charges, cost)`` for :func:`energy_outcomes`, and
        whether the step is the first charging step of a stay.
    """
    here = CELL_OBJECTS[layout.kind_at(cell)]
    reward = 0.0
    if gripper == Gripper.PICK and here.is_pickup and not carrying:
        carrying = True
    elif gripper == Gripper.DROP and here.is_dropoff and carrying:
        carrying = False
        reward += DELIVERY_REWARD
    target = (cell[0] + step[0], cell[1] + step[1])
    enter_delta = 0
    if not layout.in_bounds(target) or blocked[target]:
        reward += BUMP_REWARD
        target = cell
    elif target != cell:
        entered = CELL_OBJECTS[layout.kind_at(target)]
        if not entered.is_consumed_on_enter:
            reward += entered.reward_on_enter
            enter_delta = entered.energy_on_enter
        elif config.plus_energy:
            enter_delta = entered.energy_on_enter
    charges = target == cell and here.is_charger
    cost = world.move_cost if motor != 0 else world.idle_cost
    following = joint_state(target, carrying, 0, charges, layout, config)
    return following, reward, (enter_delta, charges, cost), charges and not docked


def _reachable(
    next_state: np.ndarray, probability: np.ndarray, is_terminal: np.ndarray, start: int
) -> np.ndarray:
    """States reachable from ``start`` with positive probability, in increasing order."""
    possible = (probability > 0) & ~is_terminal
    seen = np.zeros(next_state.shape[0], dtype=np.bool_)
    seen[start] = True
    frontier = np.array([start], dtype=np.int64)
    while frontier.size:
        reached = np.unique(next_state[frontier][possible[frontier]])
        frontier = reached[~seen[reached]]
        seen[frontier] = True
    return np.flatnonzero(seen).astype(np.int64)
