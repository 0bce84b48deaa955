"""Paired differences on a small table worked out by hand, and when one is shown."""

from __future__ import annotations

import numpy as np
import pytest

from attentional.engine.paired import paired_rows
from attentional.sessions.metrics import PAIRED_MEASURES, PairedMeasure, paired_difference
from attentional.summaries.paired import Difference, shown

STEPS, COLLISIONS = PAIRED_MEASURES[1], PAIRED_MEASURES[0]


def sessions(steps: list[int], collisions: list[int] | None = None) -> list[dict[str, int]]:
    collisions = collisions or [0] * len(steps)
    return [
        {"steps": s, "collisions_mobj": c, "deliveries": 10}
        for s, c in zip(steps, collisions, strict=True)
    ]


def test_the_difference_of_two_seeds_and_its_interval_by_hand() -> None:
    # Differences 2 and 4: a resample of two seeds has mean 2 (1/4), 3 (1/2) or 4 (1/4),
    # so the 2.5% and 97.5% points are 2 and 4, and the interval excludes 0.
    rng = np.random.default_rng(0)
    value, low, high, pairs = paired_difference(
        STEPS, sessions([100, 200]), sessions([102, 204]), rng, 4000
    )
    assert (value, low, high, pairs) == (3.0, 2.0, 4.0, 2)
    # Differences 0 and 4: the interval [0, 4] touches 0, so it does not exclude it.
    rng = np.random.default_rng(0)
    value, low, high, _ = paired_difference(
        STEPS, sessions([100, 200]), sessions([100, 204]), rng, 4000
    )
    assert (value, low, high) == (2.0, 0.0, 4.0)
    assert Difference(value=value, low=low, high=high, pairs=2).sign == 0


def test_a_pooled_measure_is_paired_seed_by_seed() -> None:
    # 1 and 3 collisions in 1000 steps each against none: 2 per 1000 steps, pooled;
    # the resamples give 1, 2 or 3.
    rng = np.random.default_rng(1)
    reference = sessions([1000, 1000], [0, 0])
    mine = sessions([1000, 1000], [1, 3])
    assert paired_difference(COLLISIONS, reference, mine, rng, 4000) == (2.0, 1.0, 3.0, 2)
    # Pooled, not the mean of per-session rates: 1 in 1000 and 3 in 3000 steps is
    # 4 / 4000 = 1 per 1000 steps (the mean of rates would be 1 too; 2 in 1000 and
    # 0 in 3000 gives 0.5, where the mean of rates gives 1).
    rng = np.random.default_rng(1)
    pooled = paired_difference(
        COLLISIONS, sessions([1000, 3000]), sessions([1000, 3000], [2, 0]), rng, 100
    )
    assert pooled[0] == pytest.approx(0.5)


def test_a_seed_without_a_value_leaves_its_pair_out() -> None:
    cycle = PairedMeasure("cycle", "cycle", "mean_recharge_cycle_length")
    reference = [{"mean_recharge_cycle_length": v} for v in (10.0, None, 30.0)]
    mine = [{"mean_recharge_cycle_length": v} for v in (12.0, 50.0, None)]
    value, _, _, pairs = paired_difference(cycle, reference, mine, np.random.default_rng(0), 100)
    assert (value, pairs) == (2.0, 1)
    nothing = paired_difference(cycle, reference[1:2], mine[2:], np.random.default_rng(0), 100)
    assert nothing[3] == 0 and all(np.isnan(nothing[:3]))


def difference(low: float, high: float) -> Difference:
    return Difference(value=(low + high) / 2, low=low, high=high, pairs=50)


def test_a_difference_is_shown_only_by_two_blocks_of_the_same_sign() -> None:
    up, down, either = difference(0.1, 0.5), difference(-0.5, -0.1), difference(-0.1, 0.3)
    assert [shown([up, up]), shown([down, down])] == [1, -1]
    assert [shown([up]), shown([up, either]), shown([up, down])] == [0, 0, 0]


def test_rows_are_paired_with_the_reference_at_their_level_block_by_block() -> None:
    table = {
        ("default", "exact"): [sessions([100, 200]), sessions([300, 400])],
        ("variant", "exact"): [sessions([102, 204]), sessions([299, 401])],
        ("variant", "1000"): [sessions([1, 2]), sessions([3, 4])],  # no reference at 1000
    }
    (row,) = paired_rows(table, "default", seed=0, stream=9, resamples=4000)
    assert (row.row, row.level, row.reference) == ("variant", "exact", "default")
    first, second = row.differences["steps"]
    assert (first.value, first.low, first.high) == (3.0, 2.0, 4.0)
    assert (second.value, second.low, second.high) == (0.0, -1.0, 1.0)
    assert row.shown("steps") == 0  # the second block's interval holds 0
    again = paired_rows(table, "default", seed=0, stream=9, resamples=4000)
    assert again == (row,)
