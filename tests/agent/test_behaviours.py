"""The Avoid MObj leaf reads its map at the nearest MObj, or a k-step map at every MObj in range."""

from __future__ import annotations

from typing import Any

import numpy as np

from attentional.agent.behaviours import AvoidMobj
from attentional.agent.config import AgentConfig
from attentional.agent.context import StepContext
from attentional.agent.observer import Percept, TrackedObject
from attentional.learning.states import NO_MOBJ, NUM_MOBJ_STATES, mobj_state_of
from attentional.world.grid import moves
from attentional.world.objects import CellKind
from tests.agent.conftest import LANE, layout_of

TABLE = np.random.default_rng(5).normal(size=(NUM_MOBJ_STATES, 9))
"""A map whose every row differs."""


def _context(horizon: int, *moving: TrackedObject) -> StepContext:
    percept = Percept(
        step=0,
        cell=(2, 7),
        energy=1000,
        carrying=False,
        deliveries=0,
        moving=moving,
        new_static={kind: () for kind in (CellKind.SOBJ, CellKind.PLUS, CellKind.MINUS)},
        charged_plus=frozenset(),
    )
    situation: Any = None  # the leaf's values do not read it
    return StepContext(
        percept,
        situation,
        layout_of(LANE),
        moves(8),
        {"avoid_mobj": TABLE},
        AgentConfig(avoid_mobj_horizon=horizon),
        np.random.default_rng(0),
    )


# The agent at (2, 7): two objects in range, one in sight but 3 cells away.
NEAR = TrackedObject(1, (2, 9), (0, -1), (2, 8), 0.0, True)  # offset (0, 2), moving W
NEARER = TrackedObject(2, (1, 6), (1, 0), (2, 6), 0.0, True)  # offset (-1, -1), moving S
FAR = TrackedObject(3, (2, 4), (0, 1), (2, 5), 0.0, False)  # offset (0, -3)


def test_the_one_step_map_is_read_at_the_nearest_object() -> None:
    leaf = AvoidMobj("avoid_mobj")
    values = leaf.values(_context(1, NEAR, NEARER, FAR))
    assert values is not None
    assert np.array_equal(values, TABLE[mobj_state_of((-1, -1), (1, 0))])


def test_a_k_step_map_adds_its_values_over_the_objects_in_range() -> None:
    leaf = AvoidMobj("avoid_mobj")
    both = leaf.values(_context(3, NEAR, NEARER, FAR))
    expected = TABLE[mobj_state_of((0, 2), (0, -1))] + TABLE[mobj_state_of((-1, -1), (1, 0))]
    assert both is not None and np.allclose(both, expected)
    one = leaf.values(_context(3, NEAR, FAR))
    assert one is not None and np.array_equal(one, TABLE[mobj_state_of((0, 2), (0, -1))])
    none = leaf.values(_context(3, FAR))
    assert none is not None and np.array_equal(none, TABLE[NO_MOBJ])
