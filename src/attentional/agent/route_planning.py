"""Route planning and the Move primitive (SPEC 3.4; paper section 2).

Every motor leaf takes the best action of its value map among the moves the
Move primitive allows: not into a cell predicted occupied by a moving object
at t+1, and not a predicted swap with one (for the leaves that
``agent.move_filter`` names: all motor leaves by default). Avoid leaves also
refuse static objects, the border and Obj- cells, always. Ties (actions within a tolerance of the
best) are broken by a guide map where one is given, then at random.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from attentional.agent.observer import Percept
from attentional.learning.policy import TIE_TOLERANCE, random_tie, tied_actions
from attentional.world.grid import Cell
from attentional.world.layout import Layout
from attentional.world.objects import CELL_OBJECTS, CellKind

STAY = 0


def is_terminal_cell(layout: Layout, cell: Cell) -> bool:
    """A terminal (A, B, C) or a need's station (W, F, H): moving objects never enter it."""
    return layout.in_bounds(cell) and CELL_OBJECTS[layout.kind_at(cell)].is_terminal


HazardCache = dict[Cell, list[bool]]
"""Per cell: whether each move's target is an SObj, the border or an Obj- (one layout and moves)."""


def _hazards(
    layout: Layout, here: Cell, moves: Sequence[Cell], cache: HazardCache | None
) -> list[bool]:
    """Per motor action from ``here``: whether its target is an SObj, the border or an Obj-."""
    flags = cache.get(here) if cache is not None else None
    if flags is None:
        flags = [
            (d_row, d_col) != (0, 0)
            and (
                layout.is_blocked((here[0] + d_row, here[1] + d_col))
                or layout.kind_at((here[0] + d_row, here[1] + d_col)) == CellKind.MINUS
            )
            for d_row, d_col in moves
        ]
        if cache is not None:
            cache[here] = flags
    return flags


def allowed_moves(
    percept: Percept,
    moves: Sequence[Cell],
    layout: Layout,
    refuse_hazards: bool = False,
    cache: HazardCache | None = None,
    refuse_predicted: bool = True,
) -> list[int]:
    """Motor actions the Move primitive allows from the agent's cell.

    Args:
        percept: The agent's estimate (its cell, the predicted MObj cells).
        moves: The ``(d_row, d_col)`` of each motor action.
        layout: The static layout.
        refuse_hazards: Refuse SObj, border and Obj- cells (avoid leaves).
        cache: Where to keep the static hazard flags of each cell (the agent's own, for one
            layout and one set of moves); none: worked out each call.
        refuse_predicted: Refuse a cell predicted occupied by a moving object at t+1, and a
            predicted swap (the prediction filter; ``agent.move_filter`` says which leaves).

    Returns:
        The allowed action indices, in action order (possibly empty).
    """
    here = percept.cell
    hazards = _hazards(layout, here, moves, cache) if refuse_hazards else None
    if not percept.moving or not refuse_predicted or not _is_any_near(here, percept):
        if hazards is None:
            return list(range(len(moves)))
        return [a for a, hazard in enumerate(hazards) if not hazard]
    # Moving objects never enter the terminals nor the needs' stations (SPEC 1.4): a
    # prediction there is ignored.
    predicted = {cell for cell in percept.predicted if not is_terminal_cell(layout, cell)}
    # A swap: an object now at the target cell is predicted to move onto the agent's cell.
    swapping = (
        set()
        if is_terminal_cell(layout, here)
        else {obj.cell for obj in percept.moving if obj.predicted_next == here}
    )
    allowed = []
    for action, (d_row, d_col) in enumerate(moves):
        target = (here[0] + d_row, here[1] + d_col)
        if target in predicted or (target != here and target in swapping):
            continue
        if hazards is not None and hazards[action]:
            continue
        allowed.append(action)
    return allowed


def open_moves(
    percept: Percept, moves: Sequence[Cell], layout: Layout, cache: HazardCache | None = None
) -> int:
    """How many moves other than STAY are *open*: allowed by the Move primitive at its strictest.

    Open is what an avoid leaf is allowed under ``agent.move_filter = "all"``: a
    target inside the grid, not an SObj or an Obj-, not predicted occupied by a
    moving object at t+1 and not a predicted swap with one (the percept's own
    predictions). It depends neither on the arbitration rule nor on
    ``agent.move_filter``, so that the measures that read it (a stay with a move
    open, SPEC 4.2) compare across them. None open: the robot is boxed in.
    """
    allowed = allowed_moves(
        percept, moves, layout, refuse_hazards=True, cache=cache, refuse_predicted=True
    )
    return sum(moves[action] != (0, 0) for action in allowed)


def _is_any_near(here: Cell, percept: Percept) -> bool:
    """Whether a moving object is, or is predicted, within one cell of ``here``.

    Otherwise no move's target (one cell away at most) can be predicted occupied or swapped.
    """
    row, col = here
    for obj in percept.moving:
        for r, c in (obj.cell, obj.predicted_next):
            if -1 <= r - row <= 1 and -1 <= c - col <= 1:
                return True
    return False


def best_action(
    values: np.ndarray,
    allowed: Sequence[int],
    rng: np.random.Generator,
    tolerance: float = TIE_TOLERANCE,
    guide: np.ndarray | None = None,
) -> int:
    """The allowed action of highest value; STAY when none is allowed.

    Ties follow the rule of :mod:`attentional.learning.policy`, among the allowed actions.

    Args:
        values: The value map's action values at the current state.
        allowed: The allowed actions, in action order.
        rng: The agent's generator, for random tie-breaking (drawn only on a tie).
        tolerance: Actions within this of the best tie.
        guide: Action values of another map that break ties first (avoid leaves:
            the map of the motor goal that would win without the avoid goals).
    """
    if not allowed:
        return STAY
    row = values.tolist()
    if len(allowed) == len(row):  # every move allowed (they are in action order): the row's ties
        tied = tied_actions(row, tolerance)
    else:
        tied = [allowed[i] for i in tied_actions([row[action] for action in allowed], tolerance)]
    if guide is not None and len(tied) > 1:
        steer = guide.tolist()
        tied = [tied[i] for i in tied_actions([steer[action] for action in tied], tolerance)]
    return random_tie(tied, rng)
