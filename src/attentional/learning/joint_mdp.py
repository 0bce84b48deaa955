"""The joint policy's MDP on a layout and world, as flat tables (SPEC 5, the ``joint`` row).

Its states, their level bins and how the bins change are :mod:`.joint_space`'s;
this module applies the world's step to each (state, action) in the world's
order (SPEC 1.5): the gripper, the move (a bump stays), the entered cell,
charging on C or restoring on a need's station, the step's cost.

**Rewards [ours, SPEC 5].** +20 for DROP at B with the item, -5 for a bump,
-1 for entering an Obj-, +10 for the first charging step of a stay that starts
below ``charge_reward_below`` (as the share of the bin's energies below it), a
need's station reward for the first restoring step of a stay on its station that
starts below the same share of its capacity (``charge_reward_below /
max_energy``), -10 when the energy or any need reaches 0 (terminal), 0 for Obj+:
whether one is charged is not in the state, so Obj+ cells are plain floor here
(no energy either, unless ``plus_energy``).
"""

from __future__ import annotations

import numpy as np

from attentional.errors import InputError
from attentional.learning.joint import JOINT, JointConfig, joint_action
from attentional.learning.joint_space import (
    JOINT_MAX_BYTES,
    JointSpace,
    StepKinds,
    joint_refusal,
    joint_space,
)
from attentional.learning.mdp import SubProblem
from attentional.world.config import WorldConfig
from attentional.world.grid import NUM_GRIPPER_ACTIONS, Cell, Gripper, moves
from attentional.world.layout import Layout
from attentional.world.objects import BUMP_REWARD, CELL_OBJECTS, DELIVERY_REWARD


def joint_subproblem(
    layout: Layout,
    world: WorldConfig | None = None,
    config: JointConfig | None = None,
    max_bytes: int | None = JOINT_MAX_BYTES,
) -> SubProblem:
    """The joint policy's MDP on a layout, as flat tables (see the module docstring).

    Static-object cells and the states not reachable from the session's start
    are never started from; static-object cells (and bins above a need's
    capacity) are absorbing, never updated, their values stay 0.

    Args:
        layout: The static layout.
        world: The world's settings (connectivity, battery, costs, needs).
        config: The joint's settings (bins, rewards, starts).
        max_bytes: The most its making may take (2 GiB by default; None: no limit, the
            caller has checked the memory it has, as ``attentional train --joint`` does).

    Raises:
        InputError: Before anything is allocated, when making it would take more than
            ``max_bytes`` (:func:`~.joint_space.joint_refusal`), or the layout lacks a
            need's station.
    """
    world = world if world is not None else WorldConfig()
    config = config if config is not None else JointConfig()
    if max_bytes is not None:
        refusal = joint_refusal(layout, world, config, max_bytes)
        if refusal is not None:
            raise InputError(f"rule {JOINT!r}", refusal)
    space = joint_space(layout, world, config)
    steps = moves(world.connectivity)
    num_levels = space.num_levels
    num_states = space.num_states
    num_actions = len(steps) * NUM_GRIPPER_ACTIONS
    blocked = np.array([obj.blocks_movement for obj in CELL_OBJECTS])[layout.cells]
    # One row per (state of level index 0, action): what the step does apart from the levels.
    rows: list[tuple[int, int, int, int, float, StepKinds, bool, bool, float]] = []
    for row, col in zip(*np.nonzero(~blocked), strict=True):
        cell = (int(row), int(col))
        for carrying in (False, True):
            for docked in (False, True) if cell in space.stations else (False,):
                base = space.state_at(cell, carrying, 0, docked)
                stride = space.stride(docked)
                for motor, step in enumerate(steps):
                    for gripper in Gripper:
                        rows.append(
                            (base, stride, joint_action(motor, int(gripper)),
                             *_transition(space, layout, world, config, cell, carrying, docked,
                                          motor, step, int(gripper), blocked))
                        )  # fmt: skip
    # The outcomes of each level index, per kind of step (entered energy, restoring, costs).
    kinds = sorted({r[5] for r in rows})
    tables = {kind: [space.outcomes(index, kind) for index in range(num_levels)] for kind in kinds}
    width = max(len(outcomes) for per_index in tables.values() for outcomes in per_index)
    next_index = np.zeros((len(kinds), num_levels, width), dtype=np.int64)
    below = np.zeros((len(kinds), num_levels, width), dtype=np.bool_)
    share = np.zeros((len(kinds), num_levels, width))
    for i, kind in enumerate(kinds):
        for index, outcomes in enumerate(tables[kind]):
            for k, (following_index, is_below, p) in enumerate(outcomes):
                next_index[i, index, k] = following_index
                below[i, index, k], share[i, index, k] = is_below, p
    kind_index = {kind: i for i, kind in enumerate(kinds)}
    row_base = np.array([r[0] for r in rows], dtype=np.int64)
    row_stride = np.array([r[1] for r in rows], dtype=np.int64)
    action = np.array([r[2] for r in rows], dtype=np.int64)
    following = np.array([r[3] for r in rows], dtype=np.int64)
    next_stride = np.array([space.stride(r[7]) for r in rows], dtype=np.int64)
    fixed_reward = np.array([r[4] for r in rows])
    kind_of = np.array([kind_index[r[5]] for r in rows], dtype=np.int64)
    first_restore = np.array([r[6] for r in rows], dtype=np.bool_)
    restore_reward = np.array([r[8] for r in rows])

    shape = (num_states, num_actions, width)
    next_state = np.broadcast_to(np.arange(num_states)[:, None, None], shape).copy()
    reward = np.zeros(shape)
    is_terminal = np.zeros(shape, dtype=np.bool_)
    probability = np.zeros(shape)
    probability[:, :, 0] = 1.0
    levels = np.arange(num_levels)[None, :]
    state = row_base[:, None] + row_stride[:, None] * levels  # (rows, levels)
    outcome_index = next_index[kind_of]  # (rows, levels, width)
    outcome_share = share[kind_of]
    used = np.any(outcome_share > 0, axis=2)  # bins above a capacity stay absorbing
    s_idx, a_idx = state[used], np.broadcast_to(action[:, None], state.shape)[used]
    depleted = (outcome_index < 0) & (outcome_share > 0)
    restoring = below[kind_of] & first_restore[:, None, None]
    bonus = np.where(restoring, restore_reward[:, None, None], 0.0)
    r = fixed_reward[:, None, None] + bonus + np.where(depleted, config.depletion_reward, 0.0)
    target = np.where(
        outcome_index >= 0,
        following[:, None, None] + next_stride[:, None, None] * outcome_index,
        state[:, :, None],
    )
    next_state[s_idx, a_idx] = target[used]
    reward[s_idx, a_idx] = np.where(outcome_share > 0, r, 0.0)[used]
    is_terminal[s_idx, a_idx] = depleted[used]
    probability[s_idx, a_idx] = outcome_share[used]
    full = (world.max_energy, *(need.capacity for need in world.needs))
    start = space.state(layout.terminal_a, False, full, False)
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
    space: JointSpace,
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
) -> tuple[int, float, StepKinds, bool, bool, float]:
    """One (state, action) apart from the levels, in the world's order (SPEC 1.5, 1.8).

    Returns:
        The next state of level index 0, the reward without restoring and depletion,
        the kind of step of each need (:data:`~.joint_space.StepKinds`), whether the
        step is the first restoring step of a stay, whether the next state is docked
        (the step stays on a station), and the reward of this station's first
        restoring step.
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
    stays = target == cell
    station = space.stations.index(cell) if stays and cell in space.stations else -1
    kinds = [(enter_delta, station == 0, world.move_cost if motor != 0 else world.idle_cost)]
    for index, need in enumerate(world.needs, start=1):
        cost = need.step_cost + (need.move_cost if motor != 0 else 0)
        kinds.append((0, station == index, cost))
    docks = station >= 0
    following = space.state_at(target, carrying, 0, docks)
    bonus = space.station_rewards[station] if docks else 0.0
    return following, reward, tuple(kinds), docks and not docked, docks, bonus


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
