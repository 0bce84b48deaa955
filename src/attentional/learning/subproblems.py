"""The sub-problem of every goal's value map, as flat tables (SPEC 2).

Each is a :class:`~attentional.learning.mdp.SubProblem`, a finite MDP that
both the Q-learning kernel (which samples an outcome) and value iteration
(which sums over them) read, so the learned and the exact maps solve the
same problem.

This module builds the maps over the static layout (``goto_*``,
``collect_plus_R_C``), the ``energy`` map and, in a world with needs beside
energy (``world.needs``), each need's boundary map and the goto map to its
station; :mod:`.avoidance` builds the three avoidance maps, :mod:`.avoid_ahead`
the k-step ``avoid_mobj`` map. :func:`build_subproblem` dispatches by goal name.
"""

from __future__ import annotations

import numpy as np

from attentional.errors import InputError, known_names
from attentional.learning import avoidance
from attentional.learning.avoid_ahead import avoid_mobj_ahead
from attentional.learning.config import ONE_STEP_HORIZON, TrainingConfig
from attentional.learning.mdp import StateEncoding, SubProblem
from attentional.learning.states import cell_state
from attentional.world.config import STATION_SYMBOLS, NeedConfig, WorldConfig
from attentional.world.grid import Cell, moves
from attentional.world.layout import Layout
from attentional.world.objects import (
    BUMP_REWARD,
    CELL_OBJECTS,
    CHARGE_REWARD,
    DELIVERY_REWARD,
    CellKind,
)

GOTO_TARGETS: dict[str, CellKind] = {
    "goto_A": CellKind.TERMINAL_A,
    "goto_B": CellKind.TERMINAL_B,
    "goto_C": CellKind.TERMINAL_C,
}
GOTO_REWARDS: dict[CellKind, float] = {
    CellKind.TERMINAL_A: DELIVERY_REWARD,
    CellKind.TERMINAL_B: DELIVERY_REWARD,
    CellKind.TERMINAL_C: CHARGE_REWARD,
}
"""Reward on entering a goto map's target: +20 at A and B, +10 at C (SPEC 2 table)."""
GOTO_PREFIX = "goto_"
_STATION_GOALS = {f"{GOTO_PREFIX}{symbol}": symbol for symbol in STATION_SYMBOLS}
"""The goto maps a need's station may have, by name: its symbol."""
COLLECT_PREFIX = "collect_plus_"
AVOID_GOALS = ("avoid_mobj", "avoid_sobj", "avoid_minus")
ENERGY_GOAL = "energy"
RESERVED_NEED_NAMES = (*AVOID_GOALS, "joint")
"""Names of value maps a need's boundary map (named by the need) must not take (``joint``:
the joint policy's table, :data:`~attentional.learning.joint.JOINT`)."""


def collect_goal_name(cell: Cell) -> str:
    """The collect map of the Obj+ at ``cell``, e.g. ``collect_plus_12_30``."""
    return f"{COLLECT_PREFIX}{cell[0]}_{cell[1]}"


def station_goal_name(station: str) -> str:
    """The goto map to a need's station: ``goto_W``, ``goto_F`` or ``goto_H``."""
    return f"{GOTO_PREFIX}{station}"


def goal_names(layout: Layout, world: WorldConfig | None = None) -> list[str]:
    """Every value map of a layout and world, in a fixed order.

    Goto (A, B, C, then each need's station in ``world.needs`` order), collect
    (row-major), avoid, energy, then each need's boundary map (named by the need).
    A world with energy alone (``world.needs`` empty, or no ``world``) has the maps
    it had before needs existed, in the same order.

    Raises:
        InputError: If a need is named like another value map (``avoid_mobj``, ``joint``,
            ``collect_plus_...``).
    """
    needs = world.needs if world is not None else ()
    for index, need in enumerate(needs):
        if need.name in RESERVED_NEED_NAMES or need.name.startswith(COLLECT_PREFIX):
            raise InputError(
                f"world.needs[{index}].name",
                f"{need.name!r} is the name of another value map (a need's map takes its name)",
            )
    collect = [collect_goal_name(cell) for cell in layout.plus_cells]
    stations = [station_goal_name(need.station) for need in needs]
    return [
        *GOTO_TARGETS,
        *stations,
        *collect,
        *AVOID_GOALS,
        ENERGY_GOAL,
        *(need.name for need in needs),
    ]


def is_cell_goal(goal: str) -> bool:
    """Whether a map's states are grid cells (the goto and collect maps, judged by quality)."""
    return goal in GOTO_TARGETS or goal in _STATION_GOALS or goal.startswith(COLLECT_PREFIX)


def need_of(goal: str, world: WorldConfig) -> NeedConfig | None:
    """The need whose boundary map (its name) or station's goto map ``goal`` is, if any."""
    for need in world.needs:
        if goal in (need.name, station_goal_name(need.station)):
            return need
    return None


def goal_target(goal: str, layout: Layout) -> Cell:
    """The target cell of a goto or collect map on ``layout``.

    Raises:
        ValueError: If the goal is not a goto or collect map of this layout.
    """
    if goal in GOTO_TARGETS:
        return layout.terminal(GOTO_TARGETS[goal])
    station = _STATION_GOALS.get(goal)
    if station is not None and layout.station(station) is not None:
        return layout.station(station)  # type: ignore[return-value]
    if goal in (collect_goal_name(cell) for cell in layout.plus_cells):
        row, col = goal.removeprefix(COLLECT_PREFIX).split("_")
        return int(row), int(col)
    raise ValueError(f"{goal!r} is not a goto or collect map of layout {layout.name!r}")


def build_subproblem(
    goal: str,
    layout: Layout,
    config: TrainingConfig | None = None,
    world: WorldConfig | None = None,
) -> SubProblem:
    """The sub-problem of one value map (SPEC 2 table).

    Args:
        goal: A name of :func:`goal_names`.
        layout: The static layout (used by the goto and collect maps).
        config: Training settings (episode caps, clutter densities, energy events).
        world: World settings (connectivity, battery, move cost, the needs beside energy).

    Raises:
        ValueError: For a goal that is not a map of this layout and world.
    """
    config = config if config is not None else TrainingConfig()
    world = world if world is not None else WorldConfig()
    need = need_of(goal, world)
    if need is not None and goal == need.name:
        return need_subproblem(need, config)
    if is_cell_goal(goal) and (goal not in _STATION_GOALS or need is not None):
        target = goal_target(goal, layout)
        kind = layout.kind_at(target)
        target_reward = GOTO_REWARDS.get(kind, CELL_OBJECTS[kind].reward_on_enter)
        if need is not None:
            target_reward = need.reward
        return cell_subproblem(goal, layout, target, target_reward, config.episode_cap, world)
    if goal == "avoid_sobj":
        return avoidance.avoid_sobj(config, world)
    if goal == "avoid_minus":
        return avoidance.avoid_minus(config, world)
    if goal == "avoid_mobj":
        if config.avoid_mobj_horizon > ONE_STEP_HORIZON:
            return avoid_mobj_ahead(config, world)
        return avoidance.avoid_mobj(config, world)
    if goal == ENERGY_GOAL:
        return energy_subproblem(config, world)
    raise ValueError(
        f"unknown value map {goal!r}"
        + known_names(goal, goal_names(layout, world), f"maps of {layout.name}")
    )


def cell_subproblem(
    goal: str,
    layout: Layout,
    target: Cell,
    target_reward: float,
    episode_cap: int,
    world: WorldConfig,
) -> SubProblem:
    """A goto or collect map: reach ``target`` over the static layout.

    States are cells (:func:`~attentional.learning.states.cell_state`); moves
    are the world's motor actions. Entering the target earns
    ``target_reward`` and ends the episode; a move into a static object or the
    border earns -5 and leaves the agent in place; entering a cell with a
    negative ``reward_on_enter`` (Obj-) earns it (-1); STAY earns 0. Other
    Obj+ cells are plain floor here. Static-object cells and the target are
    absorbing (never started from, never updated).
    """
    num_rows, num_cols = layout.shape
    num_states = num_rows * num_cols
    steps = moves(world.connectivity)
    blocked = np.array([obj.blocks_movement for obj in CELL_OBJECTS])[layout.cells]
    penalty = np.array([min(0.0, obj.reward_on_enter) for obj in CELL_OBJECTS])[layout.cells]
    next_state = np.zeros((num_states, len(steps), 1), dtype=np.int64)
    reward = np.zeros((num_states, len(steps), 1))
    is_terminal = np.zeros((num_states, len(steps), 1), dtype=np.bool_)
    target_state = cell_state(target, num_cols)
    starts: list[int] = []
    for row in range(num_rows):
        for col in range(num_cols):
            state = cell_state((row, col), num_cols)
            if blocked[row, col] or state == target_state:
                next_state[state, :, 0] = state
                is_terminal[state, :, 0] = state == target_state
                continue
            starts.append(state)
            for action, (d_row, d_col) in enumerate(steps):
                r, c = row + d_row, col + d_col
                if (d_row, d_col) == (0, 0):
                    next_state[state, action, 0] = state
                elif not (0 <= r < num_rows and 0 <= c < num_cols) or blocked[r, c]:
                    next_state[state, action, 0] = state
                    reward[state, action, 0] = BUMP_REWARD
                else:
                    entered = cell_state((r, c), num_cols)
                    next_state[state, action, 0] = entered
                    reward[state, action, 0] = float(penalty[r, c])
                    if entered == target_state:
                        reward[state, action, 0] += target_reward
                        is_terminal[state, action, 0] = True
    return SubProblem(
        goal=goal,
        encoding="cell",
        next_state=next_state,
        reward=reward,
        is_terminal=is_terminal,
        probability=np.ones((num_states, len(steps), 1)),
        start_states=np.array(starts, dtype=np.int64),
        episode_cap=episode_cap,
        target=target,
    )


def energy_reward(energy: int, max_energy: int) -> float:
    """Per-step reward of the energy map: ``(E - Emax/2) / (Emax/2)``, from -1 to +1 (SPEC 2)."""
    half = max_energy / 2
    return (energy - half) / half


def energy_subproblem(config: TrainingConfig, world: WorldConfig) -> SubProblem:
    """The ``energy`` map: a battery draining by one per step, with random Obj- and Obj+ events.

    States are the energy levels 0 .. max; there is one action ("carry on").
    A step from ``E`` drains the move cost, then with ``energy_p_minus`` adds
    the Obj- energy (-10), with ``energy_p_plus`` the Obj+ energy (+10), and
    else nothing (outcomes in that order), clamped to ``0 .. max``. Its
    reward is :func:`energy_reward` of ``E`` plus ``energy_depletion_reward``
    when the step ends at 0, which is terminal. State 0 is that terminal
    state: never started from, its values stay 0.
    """
    drain = world.move_cost
    events = (
        (config.energy_p_minus, CELL_OBJECTS[CellKind.MINUS].energy_on_enter),
        (config.energy_p_plus, CELL_OBJECTS[CellKind.PLUS].energy_on_enter),
        (1.0 - config.energy_p_minus - config.energy_p_plus, 0),
    )
    if events[2][0] < 0:
        raise ValueError("energy_p_minus + energy_p_plus must not exceed 1")
    return level_subproblem(ENERGY_GOAL, "energy", world.max_energy, drain, events, config)


def level_subproblem(
    goal: str,
    encoding: StateEncoding,
    capacity: int,
    drain: int,
    events: tuple[tuple[float, int], ...],
    config: TrainingConfig,
) -> SubProblem:
    """A boundary map over a level 0 .. ``capacity``: one action, draining every step.

    A step from ``L`` drains ``drain``, then adds each event's change with its
    probability (the outcomes, in order), clamped to ``0 .. capacity``. Its reward is
    :func:`energy_reward` of ``L`` plus ``energy_depletion_reward`` when the step ends
    at 0, which is terminal. State 0 is that terminal state: never started from, its
    values stay 0. Episodes of ``energy_episode_cap`` steps from a uniform start.
    """
    num_states = capacity + 1
    shape = (num_states, 1, len(events))
    next_state = np.zeros(shape, dtype=np.int64)
    reward = np.zeros(shape)
    is_terminal = np.zeros(shape, dtype=np.bool_)
    probability = np.zeros(shape)
    probability[0, 0, 0] = 1.0
    is_terminal[0, 0, :] = True
    for level in range(1, num_states):
        for k, (p, delta) in enumerate(events):
            after = min(max(level - drain + delta, 0), capacity)
            next_state[level, 0, k] = after
            probability[level, 0, k] = p
            reward[level, 0, k] = energy_reward(level, capacity)
            if after == 0:
                reward[level, 0, k] += config.energy_depletion_reward
                is_terminal[level, 0, k] = True
    return SubProblem(
        goal=goal,
        encoding=encoding,
        next_state=next_state,
        reward=reward,
        is_terminal=is_terminal,
        probability=probability,
        start_states=np.arange(1, num_states, dtype=np.int64),
        episode_cap=config.energy_episode_cap,
    )


def need_subproblem(need: NeedConfig, config: TrainingConfig) -> SubProblem:
    """A need's boundary map, named by the need: its level draining, as the ``energy`` map's.

    States are its levels 0 .. ``capacity``; there is one action ("carry on"). A
    step from ``L`` drains what a moving robot pays, ``step_cost + move_cost``
    (no Obj- or Obj+ events: they touch the energy alone), clamped at 0. Its
    reward is :func:`energy_reward` of ``L`` over the need's capacity (from -1 to
    +1) plus ``energy_depletion_reward`` when the step ends at 0, which is
    terminal; episodes of ``energy_episode_cap`` steps from a uniform start, as
    the ``energy`` map's. State 0 is that terminal state: never started from,
    its values stay 0.
    """
    drain = need.step_cost + need.move_cost
    return level_subproblem(need.name, "level", need.capacity, drain, ((1.0, 0),), config)
