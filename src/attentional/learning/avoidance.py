"""The sub-problems of the three avoidance maps (SPEC 2 table).

Each is a small MDP over the local state the map sees, not over a layout:

- ``avoid_sobj`` and ``avoid_minus`` live in *random clutter* [ours]: every
  cell the state does not show is, independently, a hazard with the
  configured density (``sobj_clutter_density``, ``minus_clutter_density``).
  After a move, the cells that were visible stay as they were and the newly
  visible ones are drawn; the probabilities of the next states are computed
  exactly, so Q-learning samples and value iteration sums the same model.
- ``avoid_mobj``: one moving object passes near on a straight path, at
  constant velocity (its displacement never changes), in an open arena; the
  collision rules are SPEC 1.5's. An object that leaves the window (5x5 for
  R = 3) does not come back: "none" is absorbing with reward 0.

The window of ``avoid_minus`` and ``avoid_mobj`` is that of the attention
range R the maps are built for (``TrainingConfig.attention_range``).

Episodes last ``avoid_episode_cap`` steps (20) and have no terminal state.
"""

from __future__ import annotations

import itertools

import numpy as np

from attentional.learning.config import TrainingConfig
from attentional.learning.mdp import SubProblem
from attentional.learning.states import (
    DEFAULT_WINDOW,
    DISPLACEMENTS,
    NEIGHBOURS,
    NUM_DISPLACEMENTS,
    NUM_SOBJ_STATES,
    Window,
    window,
)
from attentional.world.config import WorldConfig
from attentional.world.grid import Cell, distance, moves
from attentional.world.objects import BUMP_REWARD, CELL_OBJECTS, MOVING_COLLISION_REWARD, CellKind

Outcome = tuple[int, float, float]
"""``(next_state, reward, probability)`` of one outcome."""

_STAY = (0, 0)


def _add(a: Cell, b: Cell) -> Cell:
    return a[0] + b[0], a[1] + b[1]


def pack_outcomes(
    goal: str,
    encoding: str,
    outcomes: list[list[list[Outcome]]],
    episode_cap: int,
    exact_method: str,
) -> SubProblem:
    """Pad per-(state, action) outcome lists into the flat tables of a :class:`SubProblem`."""
    num_states, num_actions = len(outcomes), len(outcomes[0])
    width = max(len(cell) for row in outcomes for cell in row)
    shape = (num_states, num_actions, width)
    next_state = np.zeros(shape, dtype=np.int64)
    reward = np.zeros(shape)
    probability = np.zeros(shape)
    for state, row in enumerate(outcomes):
        for action, cell in enumerate(row):
            next_state[state, action, :] = cell[-1][0]  # padding repeats the last outcome
            for k, (following, r, p) in enumerate(cell):
                next_state[state, action, k] = following
                reward[state, action, k] = r
                probability[state, action, k] = p
    return SubProblem(
        goal=goal,
        encoding=encoding,  # type: ignore[arg-type]
        next_state=next_state,
        reward=reward,
        is_terminal=np.zeros(shape, dtype=np.bool_),
        probability=probability,
        start_states=np.arange(num_states, dtype=np.int64),
        episode_cap=episode_cap,
        exact_method=exact_method,  # type: ignore[arg-type]
    )


def sobj_outcomes(mask: int, move: Cell, density: float) -> list[Outcome]:
    """Outcomes of ``move`` from neighbour mask ``mask`` in static clutter of ``density``.

    A move into a set bit is a bump (-5, nothing changes); STAY changes
    nothing; any other move shifts the neighbourhood: cells that were visible
    keep their state, the old cell is free, the new ones are drawn.
    """
    if move == _STAY:
        return [(mask, 0.0, 1.0)]
    if mask >> NEIGHBOURS.index(move) & 1:
        return [(mask, BUMP_REWARD, 1.0)]
    known = 0
    fresh: list[int] = []
    for bit, neighbour in enumerate(NEIGHBOURS):
        old = _add(move, neighbour)
        if old == _STAY:
            continue
        if distance(_STAY, old) <= 1:
            known |= (mask >> NEIGHBOURS.index(old) & 1) << bit
        else:
            fresh.append(bit)
    result: list[Outcome] = []
    for drawn in itertools.product((0, 1), repeat=len(fresh)):
        following = known
        p = 1.0
        for bit, is_blocked in zip(fresh, drawn, strict=True):
            following |= is_blocked << bit
            p *= density if is_blocked else 1.0 - density
        if p > 0:
            result.append((following, 0.0, p))
    return result


def avoid_sobj(config: TrainingConfig, world: WorldConfig) -> SubProblem:
    """``avoid_sobj``: 256 neighbour masks x the motor moves; -5 on a bump."""
    steps = moves(world.connectivity)
    outcomes = [
        [sobj_outcomes(mask, move, config.sobj_clutter_density) for move in steps]
        for mask in range(NUM_SOBJ_STATES)
    ]
    return pack_outcomes(
        "avoid_sobj", "sobj_mask", outcomes, config.avoid_episode_cap, "immediate_reward"
    )


def minus_outcomes(
    state: int, move: Cell, density: float, seen: Window = DEFAULT_WINDOW
) -> list[Outcome]:
    """Outcomes of ``move`` in ``avoid_minus`` state ``state`` in Obj- clutter of ``density``.

    The state tells that the window cells (of ``seen``, the window of R)
    before the nearest Obj- (in :attr:`Window.order`) are free and that one
    is an Obj-; the cells after it are unknown. After the move, the nearest
    Obj- of the new window is the first, in that order, of its cells that is
    a known Obj- or an unknown one drawn as Obj-. Entering an Obj- earns its
    ``reward_on_enter`` (-1); the agent then stands on it (offset 0, 0).
    """
    if move == _STAY:
        return [(state, 0.0, 1.0)]
    status: dict[Cell, str] = {}
    nearest = None if state == seen.no_minus else seen.index_offset(state)
    passed = nearest is None
    for offset in seen.order:
        if offset == nearest:
            status[offset], passed = "minus", True
        else:
            status[offset] = "unknown" if passed and nearest is not None else "free"
    entering = CELL_OBJECTS[CellKind.MINUS].reward_on_enter
    result: list[Outcome] = []
    remaining = 1.0
    for offset in seen.order:
        old = _add(move, offset)
        here = status[old] if seen.contains(old) else "unknown"
        if here == "free":
            continue
        p = remaining if here == "minus" else remaining * density
        r = entering if offset == _STAY else 0.0
        if p > 0:
            result.append((seen.offset_index(offset), r, p))
        remaining -= p
        if here == "minus":
            remaining = 0.0
            break
    if remaining > 0:
        result.append((seen.no_minus, 0.0, remaining))
    return result


def avoid_minus(config: TrainingConfig, world: WorldConfig) -> SubProblem:
    """``avoid_minus``: nearest Obj- offset in the window of R (or none) x the motor moves.

    -1 on entering an Obj-; R is ``config.attention_range``.
    """
    steps = moves(world.connectivity)
    seen = window(config.attention_range)
    outcomes = [
        [minus_outcomes(state, move, config.minus_clutter_density, seen) for move in steps]
        for state in range(seen.num_minus_states)
    ]
    return pack_outcomes(
        "avoid_minus", "minus_offset", outcomes, config.avoid_episode_cap, "immediate_reward"
    )


def mobj_step(offset: Cell, displacement: Cell, move: Cell) -> tuple[Cell, bool]:
    """Where the object is from the agent after ``move``, and whether they collided.

    SPEC 1.5 step 4, with the agent at the origin X: the object goes to
    ``N = offset + displacement``; a move onto ``N``, or a swap (``N = X``
    while the agent moves onto the object's old cell), is a collision and
    the agent stays; an agent that stays (for any reason) is hit when
    ``N = X``; an agent that leaves X is not. One collision at most.

    Returns:
        ``(N - the agent's new cell, collided)``.
    """
    new_object = _add(offset, displacement)
    agent = _STAY
    if move == _STAY:
        collided = new_object == _STAY
    else:
        collided = move == new_object or (new_object == _STAY and move == offset)
        if not collided:
            agent = move
    return (new_object[0] - agent[0], new_object[1] - agent[1]), collided


def mobj_outcome(
    offset: Cell, displacement: Cell, move: Cell, seen: Window = DEFAULT_WINDOW
) -> Outcome:
    """The one outcome of ``move`` with an object at ``offset`` moving by ``displacement``.

    The object keeps its displacement (SPEC 2's one-step map: constant velocity);
    the step is :func:`mobj_step`'s. An object that leaves ``seen`` (the window
    of R) is "none".
    """
    relative, collided = mobj_step(offset, displacement, move)
    following = (
        seen.mobj_state_of(relative, displacement) if seen.contains(relative) else seen.no_mobj
    )
    return following, MOVING_COLLISION_REWARD if collided else 0.0, 1.0


def avoid_mobj(config: TrainingConfig, world: WorldConfig) -> SubProblem:
    """``avoid_mobj``: window offsets x 9 displacements (+ none) x motor moves; -10 on a collision.

    SPEC 2's one-step map (``avoid_mobj_horizon = 1``): the object at constant
    velocity. The window is that of R = ``config.attention_range`` (25 offsets
    for R = 3). The k-step map is :func:`.avoid_ahead.avoid_mobj_ahead`.
    """
    steps = moves(world.connectivity)
    seen = window(config.attention_range)
    outcomes: list[list[list[Outcome]]] = [[] for _ in range(seen.num_mobj_states)]
    for index in range(seen.num_offsets):
        for d_index in range(NUM_DISPLACEMENTS):
            state = index * NUM_DISPLACEMENTS + d_index
            offset, displacement = seen.index_offset(index), DISPLACEMENTS[d_index]
            outcomes[state] = [[mobj_outcome(offset, displacement, move, seen)] for move in steps]
    outcomes[seen.no_mobj] = [[(seen.no_mobj, 0.0, 1.0)] for _ in steps]
    return pack_outcomes(
        "avoid_mobj",
        "mobj_offset_displacement",
        outcomes,
        config.avoid_episode_cap,
        "value_iteration",
    )
