"""Greedy choices with ties (SPEC 2 and 3.4)."""

from __future__ import annotations

import numpy as np

from attentional.learning.policy import best_actions, greedy_action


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
