"""The plan of a training run: table sizes counted by hand, bounds that the real run keeps."""

from __future__ import annotations

import pytest

from attentional.learning.config import TrainingConfig
from attentional.learning.joint import JointConfig
from attentional.learning.joint_mdp import joint_subproblem
from attentional.learning.plan import (
    JOINT_BUILD_BYTES_PER_ENTRY,
    MDP_BYTES_PER_ENTRY,
    byte_size,
    joint_plan,
    parse_byte_size,
    separate_plan,
    sweep_bound,
)
from attentional.learning.subproblems import build_subproblem
from attentional.learning.value_iteration import value_iteration
from attentional.world.config import WorldConfig
from attentional.world.layout import load_layout


def test_joint_plan_of_fig2_by_hand():
    plan = joint_plan(load_layout("fig2"), TrainingConfig(), WorldConfig(), exact=True)
    (table,) = plan.tables
    assert table.num_states == (50 * 30 + 1) * 2 * 20  # every (cell, carrying, bin), docked on C
    assert table.num_actions == 9 * 3  # king moves times (none, pick, drop)
    assert table.q_bytes == 60_040 * 27 * 8
    entries = 60_040 * 27 * table.num_outcomes
    assert table.mdp_bytes == entries * MDP_BYTES_PER_ENTRY
    assert plan.peak_bytes == entries * JOINT_BUILD_BYTES_PER_ENTRY  # the build is the peak
    # 1 + log(1e-12 / 46) / log(0.99): every reward at once bounds one step at 46.
    assert table.work == "at most 3,132 sweeps of value iteration"


def test_joint_plan_counts_what_the_builder_makes(tiny):
    problem = joint_subproblem(tiny)
    (table,) = joint_plan(tiny, TrainingConfig(), WorldConfig(), exact=False).tables
    assert (table.num_states, table.num_actions) == problem.next_state.shape[:2]
    assert table.num_outcomes >= problem.num_outcomes
    assert table.mdp_bytes >= problem.next_state.size * MDP_BYTES_PER_ENTRY
    # Learned: a Q table for each of the 4 checkpoints and the one learning; 7 maps of tiny.
    assert table.num_q_tables == 5
    assert table.work == f"{7 * 1_000_000:,} Q-learning updates"


def test_separate_plan_reads_each_goals_tables(tiny):
    config = TrainingConfig()
    plan = separate_plan(tiny, ["goto_B", "avoid_sobj"], config, WorldConfig(), exact=True)
    goto, avoid = plan.tables
    assert (goto.num_states, goto.num_actions, goto.num_outcomes) == (25, 9, 1)
    assert avoid.work == "its expected immediate rewards"
    assert plan.peak_bytes == max(goto.peak_bytes, avoid.peak_bytes)
    shape = build_subproblem("avoid_sobj", tiny, config).next_state.shape
    assert (avoid.num_states, avoid.num_actions, avoid.num_outcomes) == shape


def test_sweep_bound_by_hand():
    assert sweep_bound(0.5, 1e-3, 1.0, 1000) == 1 + 10  # log2(1000) = 9.97
    assert sweep_bound(0.5, 1e-3, 1.0, 4) == 4  # never above the cap
    assert sweep_bound(0.9, 1.0, 0.5, 1000) == 1  # one sweep moves Q by at most 0.5


@pytest.mark.parametrize("goal", ["goto_B", "energy"])
def test_value_iteration_converges_within_the_sweep_bound(goal, tiny):
    config = TrainingConfig()
    problem = build_subproblem(goal, tiny, config)
    bound = sweep_bound(config.gamma, 1e-9, float(abs(problem.reward).max()), 10**6)
    if goal == "goto_B":  # rewards up to 20: 1 + ceil(log(1e-9 / 20) / log(0.9)) = 1 + 226
        assert bound == 227
    value_iteration(problem, config.gamma, tolerance=1e-9, max_sweeps=bound)  # no error


def test_joint_reward_bound_holds_on_its_tables(tiny):
    problem = joint_subproblem(tiny, config=JointConfig())
    plan = joint_plan(tiny, TrainingConfig(), WorldConfig(), exact=True)
    assert abs(problem.reward).max() <= 46.0
    assert plan.tables[0].work.startswith("at most ")


@pytest.mark.parametrize(
    ("text", "size"),
    [("8G", 8 << 30), ("512M", 512 << 20), ("1.5GB", 3 << 29), ("2GiB", 2 << 30), ("1000", 1000)],
)
def test_parse_byte_size(text, size):
    assert parse_byte_size(text) == size


@pytest.mark.parametrize("text", ["0", "8X", "", "-1G", "nanG", "infG"])
def test_parse_byte_size_refuses(text):
    with pytest.raises(ValueError, match="size"):
        parse_byte_size(text)


def test_byte_size():
    assert byte_size(1536) == "1.5 KB"
    assert byte_size(12 << 30) == "12.0 GB"
    assert byte_size(7) == "7 B"
