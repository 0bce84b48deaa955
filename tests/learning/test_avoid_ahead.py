"""The k-step avoid_mobj map against rows worked out by hand, and learned as it is solved."""

from __future__ import annotations

import numpy as np
import pytest

from attentional.learning.avoid_ahead import avoid_mobj_ahead, reach_probability
from attentional.learning.avoidance import avoid_mobj
from attentional.learning.config import TrainingConfig
from attentional.learning.mobj_quality import mobj_quality
from attentional.learning.states import DISPLACEMENTS, mobj_state_of
from attentional.learning.subproblems import build_subproblem
from attentional.learning.training import learned_value_maps
from attentional.learning.value_iteration import exact_q
from attentional.world.config import WorldConfig
from attentional.world.displacements import DisplacementChain, displacement_chain
from attentional.world.grid import moves
from attentional.world.layout import load_layout

STAY, N, NE, E, SE, S, SW, W, NW = range(9)
WEST, EAST = (0, -1), (0, 1)


def _keeps_on_three_in_four() -> DisplacementChain:
    """Moving east or west, an object keeps on with 3/4 and turns back with 1/4."""
    joint = np.zeros((9, 9))
    west, east = DISPLACEMENTS.index(WEST), DISPLACEMENTS.index(EAST)
    joint[west, west] = joint[east, east] = 0.375
    joint[west, east] = joint[east, west] = 0.125
    return DisplacementChain(joint)


def _exact_row(horizon: int, chain: DisplacementChain | None = None) -> np.ndarray:
    config = TrainingConfig(avoid_mobj_horizon=horizon)
    if horizon == 1:
        problem = avoid_mobj(config, WorldConfig())
    else:
        problem = avoid_mobj_ahead(config, WorldConfig(), chain or _keeps_on_three_in_four())
    return exact_q(problem, config)[mobj_state_of((0, 2), WEST)]


def test_the_chance_that_an_object_reaches_a_standing_robot() -> None:
    chain = _keeps_on_three_in_four()
    assert reach_probability((0, 2), WEST, 1, chain) == 0.0
    assert reach_probability((0, 1), WEST, 1, chain) == 1.0
    assert reach_probability((0, 2), WEST, 2, chain) == pytest.approx(0.75)
    # W, W, W with 3/4 each but the first; E, W, W comes back to (0, 1) only.
    assert reach_probability((0, 3), WEST, 3, chain) == pytest.approx(0.5625)
    assert reach_probability((1, 2), WEST, 5, chain) == 0.0  # never leaves its row
    assert reach_probability((0, 2), WEST, 0, chain) == 0.0


def test_an_object_two_cells_away_heading_for_the_robot() -> None:
    """The one-step map is flat but for the move into the object; the k-step map steps aside.

    The object is at (0, 2), moving west: next at (0, 1), then on to (0, 0) with 3/4.
    """
    one_step = _exact_row(1)
    assert one_step.tolist() == [0, 0, 0, -10, 0, 0, 0, 0, 0]  # E: into (0, 1)
    # k = 2: staying is reached next with 3/4 (-7.5); E collides (-10) and, the robot
    # staying put, is reached too (-7.5); every other move is out of its way.
    two_steps = _exact_row(2)
    assert two_steps == pytest.approx([-7.5, 0, 0, -17.5, 0, 0, 0, 0, 0], abs=1e-9)
    # k = 3: W, to (0, -1), is reached in two more moves with 3/4 x 3/4.
    three_steps = _exact_row(3)
    assert three_steps == pytest.approx([-7.5, 0, 0, -17.5, 0, 0, 0, -5.625, 0], abs=1e-9)
    assert np.argmax(three_steps) != STAY and three_steps[STAY] < three_steps[N]


def test_the_one_step_horizon_is_spec_2_s_map() -> None:
    layout = load_layout("fig2")
    one = build_subproblem("avoid_mobj", layout, TrainingConfig())
    assert one.num_outcomes == 1
    assert np.array_equal(one.next_state, avoid_mobj(TrainingConfig(), WorldConfig()).next_state)
    with pytest.raises(ValueError, match="k >= 2"):
        avoid_mobj_ahead(TrainingConfig(), WorldConfig())


def test_the_world_s_k_step_map_is_an_mdp_that_learning_and_value_iteration_solve() -> None:
    layout = load_layout("fig2")
    config = TrainingConfig(avoid_mobj_horizon=3, snapshots=())
    problem = build_subproblem("avoid_mobj", layout, config)
    assert problem.num_states == 226 and problem.num_actions == len(moves(8))
    np.testing.assert_allclose(problem.probability.sum(axis=2), 1.0)
    # A move's cost is its expectation over the object's next moves: one reward per state
    # and move, whatever the outcome.
    possible = problem.probability > 0
    first = np.broadcast_to(problem.reward[:, :, :1], problem.reward.shape)
    assert np.array_equal(problem.reward[possible], first[possible])
    # Moves onto cells the object reaches cost more the longer the look-ahead.
    exact = exact_q(problem, config)
    two = TrainingConfig(avoid_mobj_horizon=2)
    shorter = exact_q(build_subproblem("avoid_mobj", layout, two), two)
    assert (exact < -1e-9).sum() > (shorter < -1e-9).sum() > 89  # 89: the one-step map's
    # A million updates (the paper's) learn a policy as good as value iteration's.
    learned = learned_value_maps(problem, layout, config, seed=0)[-1].q
    chain = displacement_chain(0.05, 0.2)
    solved, found = mobj_quality(exact, chain), mobj_quality(learned, chain)
    assert found.collisions_per_episode == pytest.approx(solved.collisions_per_episode, abs=1e-4)
    state = mobj_state_of((0, 2), WEST)
    assert np.argmax(learned[state]) not in (STAY, E, W)
