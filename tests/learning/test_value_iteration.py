"""Exact maps: value iteration and immediate rewards against hand-worked values; B-AI of eq. 2."""

from __future__ import annotations

import numpy as np
import pytest

from attentional.agent.attention import boundary_attention
from attentional.learning import value_iteration as value_iteration_module
from attentional.learning.config import TrainingConfig
from attentional.learning.joint_mdp import joint_subproblem
from attentional.learning.qlearning import q_learning
from attentional.learning.states import NO_MINUS, NO_MOBJ, mobj_state_of, offset_index
from attentional.learning.subproblems import build_subproblem
from attentional.learning.training import learner_rng
from attentional.learning.value_iteration import exact_q, immediate_reward, value_iteration
from attentional.world.grid import Motor
from attentional.world.layout import load_layout


def test_goto_values_by_hand(tiny, config):
    problem = build_subproblem("goto_B", tiny, config)
    q = value_iteration(problem, config.gamma)
    cols = tiny.num_cols

    def at(cell):
        return q[cell[0] * cols + cell[1]]

    assert at((3, 4))[Motor.S] == 20.0  # into B
    assert at((3, 3))[Motor.SE] == 20.0
    assert at((2, 3))[Motor.S] == pytest.approx(0.9 * 20)  # one step short
    assert at((3, 4))[Motor.STAY] == pytest.approx(0.9 * 20)
    assert at((3, 4))[Motor.E] == pytest.approx(-5 + 0.9 * 20)  # bump, then in
    # (2, 0) -> (3, 1) enters the Obj-: -1, then 3 moves to B: -1 + 0.9 * 0.9**2 * 20
    assert at((2, 0))[Motor.SE] == pytest.approx(-1 + 0.9 * 0.9**2 * 20)
    assert at((2, 0)).max() == pytest.approx(0.9**3 * 20)  # 4 moves around it instead


def test_energy_values_match_spec_figures(config):
    q = exact_q(build_subproblem("energy", load_layout("fig2"), config), config)[:, 0]
    # SPEC 2: V about +9.8 at 1000, +1.4 at 580, -0.2 at 500, -4.2 at 300.
    for energy, value in ((1000, 9.8), (580, 1.4), (500, -0.2), (300, -4.2)):
        assert q[energy] == pytest.approx(value, abs=0.05)
    # B-AI about 0 at 1000, 0.02 at 700, 0.19 at 580, 0.55 at 500, 0.99 at 300.
    for energy, index in ((1000, 0.0), (700, 0.02), (580, 0.19), (500, 0.55), (300, 0.99)):
        assert boundary_attention(q[energy]) == pytest.approx(index, abs=0.01)


def test_exact_boundary_attention_falls_as_energy_rises(config):
    q = exact_q(build_subproblem("energy", load_layout("fig2"), config), config)[:, 0]
    b_ai = np.array([boundary_attention(v) for v in q[1:]])
    assert np.all(np.diff(b_ai) < 0.0)
    assert b_ai[0] > 0.99 and b_ai[-1] < 1e-4


@pytest.mark.parametrize("seed", range(3))
def test_learned_boundary_attention_at_every_snapshot(seed, config):
    problem = build_subproblem("energy", load_layout("fig2"), config)
    snapshots = q_learning(problem, config, learner_rng(seed, "energy"))
    assert sorted(snapshots) == [250_000, 500_000, 750_000, 1_000_000]
    for q in snapshots.values():
        b_ai = np.array([boundary_attention(v) for v in q[:, 0]])
        assert b_ai[700:].max() < 0.05
        assert b_ai[1:451].min() > 0.5  # E = 0 is the terminal (depleted) state


def test_long_energy_episodes_leave_full_energy_untrained(config):
    """SPEC 2's reason for 20-step episodes: with 500 the states near 1000 stay near 0."""
    long = config.model_copy(update={"energy_episode_cap": 500})
    problem = build_subproblem("energy", load_layout("fig2"), long)
    q = q_learning(problem, long, learner_rng(0, "energy"), [250_000])[250_000]
    assert boundary_attention(q[1000, 0]) > 0.2


def test_avoid_sobj_exact_is_the_bump(config):
    q = exact_q(build_subproblem("avoid_sobj", load_layout("fig2"), config), config)
    north_blocked = 1 << 0
    assert q[north_blocked, Motor.N] == -5.0
    assert np.all(np.delete(q[north_blocked], Motor.N) == 0.0)
    assert np.all(q[0] == 0.0)
    assert np.all(q[255, 1:] == -5.0) and q[255, 0] == 0.0


def test_avoid_minus_exact_is_the_expected_touch(config):
    q = exact_q(build_subproblem("avoid_minus", load_layout("fig2"), config), config)
    p = config.minus_clutter_density
    assert np.all(q[NO_MINUS] == 0.0)  # every cell of the window is free
    at_se = offset_index((1, 1))
    assert q[at_se, Motor.SE] == -1.0
    assert q[at_se, Motor.E] == 0.0  # (0, 1) comes before (1, 1): known free
    first = offset_index((-1, -1))  # the first in order: every other neighbour is unknown
    assert q[first, Motor.E] == pytest.approx(-p)
    assert q[first, Motor.NW] == -1.0


def test_avoid_mobj_exact_by_hand(config):
    problem = build_subproblem("avoid_mobj", load_layout("fig2"), config)
    q = exact_q(problem, config)
    assert problem.exact_method == "value_iteration"
    # A collision can always be dodged, so the optimal value is 0 everywhere ...
    assert np.all(q.max(axis=1) == 0.0)
    # ... and Q is -10 exactly for the colliding moves: object east, moving W.
    state = mobj_state_of((0, 1), (0, -1))
    assert q[state, Motor.STAY] == -10.0 and q[state, Motor.E] == -10.0
    assert q[state, Motor.N] == 0.0 and q[state, Motor.W] == 0.0
    assert np.all(q[NO_MOBJ] == 0.0)


def test_immediate_reward_is_the_expected_reward(config):
    problem = build_subproblem("avoid_minus", load_layout("fig2"), config)
    assert np.allclose(immediate_reward(problem), (problem.probability * problem.reward).sum(2))


def test_value_iteration_reports_no_convergence(tiny):
    problem = build_subproblem("goto_B", tiny, TrainingConfig())
    with pytest.raises(RuntimeError, match="did not converge"):
        value_iteration(problem, 0.9, tolerance=0.0, max_sweeps=2)


@pytest.mark.parametrize("work_per_call", [1, 97, 5_000])
def test_value_iteration_in_calls_gives_the_same_bytes(work_per_call, tiny, monkeypatch):
    # The joint MDP has two outcomes per move: every kind of entry is summed.
    problem = joint_subproblem(tiny)
    whole = value_iteration(problem, 0.99)
    calls = []
    kernel = value_iteration_module._value_iteration_kernel

    def counted(*args):
        calls.append(args[-1])
        return kernel(*args)

    monkeypatch.setattr(value_iteration_module, "WORK_PER_CALL", work_per_call)
    monkeypatch.setattr(value_iteration_module, "_value_iteration_kernel", counted)
    assert value_iteration(problem, 0.99).tobytes() == whole.tobytes()
    entries = problem.num_states * problem.num_actions * problem.num_outcomes
    assert len(calls) > entries // work_per_call  # at least one call per sweep's worth
    assert set(calls) == {work_per_call}


def test_value_iteration_in_calls_counts_sweeps_as_one_call(tiny, monkeypatch):
    problem = build_subproblem("goto_B", tiny, TrainingConfig())
    monkeypatch.setattr(value_iteration_module, "WORK_PER_CALL", 7)
    with pytest.raises(RuntimeError, match="did not converge in 3 sweeps"):
        value_iteration(problem, 0.9, tolerance=0.0, max_sweeps=3)
