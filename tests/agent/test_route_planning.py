"""The Move primitive's filter and the tie rules of route planning (SPEC 3.4)."""

from __future__ import annotations

import numpy as np

from attentional.agent.observer import Percept, TrackedObject
from attentional.agent.route_planning import allowed_moves, best_action, open_moves
from attentional.world.grid import moves
from attentional.world.objects import CellKind
from tests.agent.conftest import NE, NW, SE, STAY, SW, E, N, S, W, layout_of

ROOM = """\
.......
..#....
..-....
A......
.....BC
"""
"""SObj (1, 2) and Obj- (2, 2) next to the cell (2, 3) used below."""


def _percept(cell: tuple[int, int], *moving: TrackedObject) -> Percept:
    return Percept(
        step=0,
        cell=cell,
        energy=1000,
        carrying=False,
        deliveries=0,
        moving=moving,
        new_static={kind: () for kind in (CellKind.SOBJ, CellKind.PLUS, CellKind.MINUS)},
        charged_plus=frozenset(),
    )


def test_no_move_into_a_cell_predicted_occupied() -> None:
    layout = layout_of(ROOM)
    # An MObj at (1, 5) predicted to go to (2, 4), east of the agent at (2, 3).
    mobj = TrackedObject(1, (1, 5), (1, -1), (2, 4), 0.0, True)
    allowed = allowed_moves(_percept((2, 3), mobj), moves(8), layout)
    assert E not in allowed
    assert allowed == [STAY, N, NE, SE, S, SW, W, NW]  # walls and Obj- are allowed here


def test_no_predicted_swap() -> None:
    layout = layout_of(ROOM)
    # An MObj on (2, 4) predicted to step onto the agent's cell (2, 3).
    mobj = TrackedObject(1, (2, 4), (0, -1), (2, 3), 0.0, True)
    allowed = allowed_moves(_percept((2, 3), mobj), moves(8), layout)
    assert E not in allowed  # the swap
    assert STAY not in allowed  # it is predicted onto the agent's own cell
    assert allowed == [N, NE, SE, S, SW, W, NW]


def test_avoid_leaves_also_refuse_sobj_border_and_obj_minus() -> None:
    layout = layout_of(ROOM)
    allowed = allowed_moves(_percept((2, 3)), moves(8), layout, refuse_hazards=True)
    assert NW not in allowed  # SObj (1, 2)
    assert W not in allowed  # Obj- (2, 2)
    assert allowed == [STAY, N, NE, E, SE, S, SW]
    corner = allowed_moves(_percept((0, 6)), moves(8), layout, refuse_hazards=True)
    assert corner == [STAY, S, SW, W]  # the border


def test_open_moves_are_those_allowed_at_the_strictest_stay_apart() -> None:
    layout = layout_of(ROOM)
    assert open_moves(_percept((2, 3)), moves(8), layout) == 6  # not NW (SObj), not W (Obj-)
    # An MObj predicted onto (2, 4), east of the agent: E is closed too.
    mobj = TrackedObject(1, (1, 5), (1, -1), (2, 4), 0.0, True)
    assert open_moves(_percept((2, 3), mobj), moves(8), layout) == 5
    # Predicted onto the agent's own cell: STAY is refused, and was never counted.
    swap = TrackedObject(1, (2, 4), (0, -1), (2, 3), 0.0, True)
    assert open_moves(_percept((2, 3), swap), moves(8), layout) == 5
    assert open_moves(_percept((0, 6)), moves(8), layout) == 3  # S, SW, W: the border
    assert open_moves(_percept((0, 6)), moves(4), layout) == 2  # rook moves: S, W


BOX = """\
..#.#
A.#.#
..#.#
.....
B...C
"""
"""The cell (0, 3) has one way out, south (1, 3)."""


def test_boxed_in_when_the_one_way_out_is_predicted_occupied() -> None:
    layout = layout_of(BOX)
    coming = TrackedObject(1, (2, 3), (-1, 0), (1, 3), 0.0, True)
    leaving = TrackedObject(1, (2, 3), (1, 0), (3, 3), 0.0, True)
    assert open_moves(_percept((0, 3), leaving), moves(8), layout) == 1
    assert open_moves(_percept((0, 3), coming), moves(8), layout) == 0


def test_best_action_among_the_allowed_and_stay_when_none_is() -> None:
    rng = np.random.default_rng(0)
    values = np.array([0.0, 5.0, 1.0, 2.0, 3.0, 4.0, 0.0, 0.0, 0.0])
    assert best_action(values, [STAY, E, SE], rng) == SE
    assert best_action(values, list(range(9)), rng) == N
    assert best_action(values, [], rng) == STAY


def test_ties_are_broken_by_the_guide_then_at_random() -> None:
    values = np.zeros(9)
    guide = np.array([0.0, 0.0, 1.0, 3.0, 3.0, 0.0, 0.0, 0.0, 0.0])
    rng = np.random.default_rng(0)
    assert best_action(values, list(range(9)), rng, guide=guide) in (E, SE)
    assert best_action(values, [STAY, NE, S], rng, guide=guide) == NE
    picks = {best_action(values, [N, E, S], np.random.default_rng(seed)) for seed in range(40)}
    assert picks == {N, E, S}  # uniformly at random, not the first
    # Within the tolerance counts as a tie; beyond it does not.
    close = np.array([0.0, 1.0, 1.0 - 1e-12, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    picks = {best_action(close, [N, NE], np.random.default_rng(seed)) for seed in range(40)}
    assert picks == {N, NE}
    apart = np.array([0.0, 1.0, 1.0 - 1e-6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert {best_action(apart, [N, NE], np.random.default_rng(s)) for s in range(10)} == {N}
