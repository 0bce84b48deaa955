"""Training settings: a run's own iterations and snapshots."""

from __future__ import annotations

import pytest

from attentional.learning.config import TrainingConfig


def test_a_run_keeps_the_configured_snapshots_below_it_and_says_which_it_dropped():
    training, dropped = TrainingConfig().for_run(600_000)
    assert training.iterations == 600_000
    assert training.snapshots == (250_000, 500_000)
    assert dropped == (750_000,)
    assert training.checkpoints() == (250_000, 500_000, 600_000)


def test_snapshots_given_to_a_run_replace_the_configured_ones():
    training, dropped = TrainingConfig().for_run(3_000, [2_000, 1_000])
    assert training.snapshots == (1_000, 2_000) and dropped == ()


def test_a_snapshot_listed_twice_is_refused():
    with pytest.raises(ValueError, match="2000 is listed twice"):
        TrainingConfig().for_run(3_000, [2_000, 1_000, 2_000])


def test_snapshots_configured_above_the_configured_iterations_are_refused():
    # The flag refuses them (above); a config that says both at once is refused the same way.
    with pytest.raises(ValueError, match="snapshots: 5000 above the 2000 iterations"):
        TrainingConfig(iterations=2_000, snapshots=(1_000, 5_000))
    assert TrainingConfig(iterations=2_000).for_run()[1] == (250_000, 500_000, 750_000)


def test_a_snapshot_given_above_the_run_is_refused():
    with pytest.raises(ValueError, match="9000 above the run's iteration count, 3000"):
        TrainingConfig().for_run(3_000, [1_000, 9_000])


def test_a_run_is_checked_like_a_config():
    with pytest.raises(ValueError, match="iterations"):
        TrainingConfig().for_run(0)
