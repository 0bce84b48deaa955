"""Greedy choices with ties (SPEC 2 and 3.4)."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

from attentional.learning import policy
from attentional.learning.policy import (
    TIE_TOLERANCE,
    best_actions,
    draw_below,
    greedy_action,
    tie_mask,
)


def test_best_actions_within_tolerance():
    values = np.array([1.0, 3.0, 3.0 - 1e-10, 2.999, 3.0])
    assert best_actions(values).tolist() == [1, 2, 4]
    assert best_actions(values, tolerance=0.01).tolist() == [1, 2, 3, 4]
    assert best_actions(values, tolerance=0.0).tolist() == [1, 4]


def test_greedy_action_breaks_ties_uniformly():
    rng = np.random.default_rng(0)
    values = np.array([0.0, 5.0, 5.0, 5.0, -1.0])
    counts = np.bincount([greedy_action(values, rng) for _ in range(3000)], minlength=5)
    assert counts[0] == counts[4] == 0
    assert all(900 < c < 1100 for c in counts[1:4])


def test_a_single_best_action_draws_nothing():
    rng = np.random.default_rng(0)
    before = rng.bit_generator.state
    assert greedy_action(np.array([0.0, 2.0, 1.0]), rng) == 1
    assert rng.bit_generator.state == before


@pytest.mark.parametrize("bit_generator", [np.random.PCG64, np.random.PCG64DXSM, np.random.Philox])
@pytest.mark.parametrize("seed", [0, 7])
def test_draw_below_is_generator_integers_bit_for_bit(bit_generator, seed):
    ours, numpy_s = (np.random.Generator(bit_generator(seed)) for _ in range(2))
    bounds = np.random.default_rng(99).integers(1, 40, size=5000).tolist()
    bounds += [2**31 + 1, 2**32 - 1, 3 * 10**9, 2**32, 2**40]  # rejections likely; the fallback
    for n in bounds:
        assert draw_below(ours, n) == int(numpy_s.integers(n)), n
    # The streams are in the same place afterwards, for 32-bit draws and for doubles.
    assert ours.integers(2**32 - 5) == numpy_s.integers(2**32 - 5)
    assert ours.random() == numpy_s.random()


def test_draw_below_one_draws_nothing():
    rng = np.random.default_rng(0)
    before = rng.bit_generator.state
    assert draw_below(rng, 1) == 0
    assert rng.bit_generator.state == before


def test_the_compiled_and_the_plain_tie_rule_agree():
    compiled = policy.compiled(policy.collect_ties)
    rng = np.random.default_rng(1)
    for _ in range(200):
        row = rng.integers(0, 3, size=9).astype(np.float64) + rng.choice([0.0, 1e-10, 1e-3], 9)
        fast, slow = np.zeros(9, dtype=np.int64), [0] * 9
        count = compiled(row, TIE_TOLERANCE, fast)
        assert count == policy.collect_ties(row.tolist(), TIE_TOLERANCE, slow)
        assert fast[:count].tolist() == slow[:count] == policy.tied_actions(row.tolist())
        assert best_actions(row).tolist() == slow[:count]


def test_a_tie_mask_marks_the_ties_of_every_row():
    q = np.array([[1.0, 1.0, 0.0], [0.0, 2.0, 2.0 - 1e-12], [5.0, 4.0, 3.0]])
    assert tie_mask(q).tolist() == [[True, True, False], [False, True, True], [True, False, False]]


def test_every_tolerance_default_is_the_one_constant():
    from attentional.agent.config import AgentConfig
    from attentional.agent.route_planning import best_action
    from attentional.learning.config import TrainingConfig
    from attentional.learning.quality import greedy_lengths, map_quality, optimal_lengths

    assert AgentConfig().tie_tolerance == TrainingConfig().tie_tolerance == TIE_TOLERANCE
    for function in (best_action, greedy_lengths, map_quality, optimal_lengths, best_actions):
        assert inspect.signature(function).parameters["tolerance"].default == TIE_TOLERANCE
