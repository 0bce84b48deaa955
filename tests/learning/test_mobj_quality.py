"""The avoid_mobj quality figures: hand-worked on a map that always stays, then on real maps."""

from __future__ import annotations

import numpy as np
import pytest

from attentional.learning.config import TrainingConfig
from attentional.learning.mobj_quality import mobj_quality
from attentional.learning.states import NUM_MOBJ_STATES
from attentional.learning.subproblems import build_subproblem
from attentional.learning.training import exact_value_map, judge_avoid_mobj
from attentional.world.config import WorldConfig
from attentional.world.displacements import DisplacementChain, displacement_chain
from attentional.world.layout import load_layout

STANDING = np.zeros((NUM_MOBJ_STATES, 9))
STANDING[:, 0] = 1.0
"""A map whose greedy move is always STAY."""

CONSTANT_VELOCITY = DisplacementChain(np.eye(9) / 9)
"""Every move as often, and each object keeps its own for ever."""


def test_a_robot_that_stays_against_objects_at_constant_velocity() -> None:
    # One step: an object collides when offset + move = 0, one offset of 25 per move.
    one = mobj_quality(STANDING, CONSTANT_VELOCITY, episode_steps=1)
    assert one.collisions_per_episode == pytest.approx(1 / 25)
    assert one.collision_free == pytest.approx(24 / 25)
    # Two steps: a moving object also from offset -2 x move (8 of the 9 moves), one
    # standing on the robot collides twice in the same episode.
    two = mobj_quality(STANDING, CONSTANT_VELOCITY, episode_steps=2)
    assert two.collisions_per_episode == pytest.approx(2 / 25)
    assert two.collision_free == pytest.approx(1 - (8 / 9) * (2 / 25) - (1 / 9) * (1 / 25))


def test_a_map_of_the_wrong_shape_is_refused() -> None:
    with pytest.raises(ValueError, match="not an avoid_mobj map of R = 3"):
        mobj_quality(np.zeros((10, 9)), CONSTANT_VELOCITY)


def test_the_k_step_map_collides_less_when_the_prediction_is_wrong() -> None:
    layout, world = load_layout("fig2"), WorldConfig()
    figures = {}
    for horizon in (1, 3):
        config = TrainingConfig(avoid_mobj_horizon=horizon)
        problem = build_subproblem("avoid_mobj", layout, config, world)
        figures[horizon] = judge_avoid_mobj(exact_value_map(problem, layout, config), config, world)
    assert figures[3].collisions_per_episode < figures[1].collisions_per_episode / 4
    assert figures[3].collision_free > figures[1].collision_free
    for quality in figures.values():
        assert quality.collisions_per_episode >= 1.0 - quality.collision_free > 0.0
    # Judged as the objects move in this world: with no pauses and no turns to miss, the
    # one-step map (which never collides when it knows the next move) scores 1.
    straight = DisplacementChain(np.diag(displacement_chain(0.0, 0.0).shares))
    one_step = exact_value_map(
        build_subproblem("avoid_mobj", layout, TrainingConfig(), world), layout, TrainingConfig()
    )
    assert mobj_quality(one_step.q, straight).collisions_per_episode == pytest.approx(0.0)
