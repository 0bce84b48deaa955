"""``negotiated_w``: the leader loop of Negotiated W-learning, worked by hand (SPEC 5)."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from attentional.agent.config import AgentConfig
from attentional.agent.goals import GoalsTree, LeafGoal
from attentional.agent.tree import load_tree
from attentional.arbitration.candidates import Candidate
from attentional.arbitration.negotiated_w import negotiate
from attentional.attentional_agent import AttentionalAgent
from tests.agent.conftest import LANE, STAY, E, S, layout_of, value_maps_of
from tests.arbitration.conftest import constant_map, decide, percept


def _candidates(avoid_e: float) -> list[Candidate]:
    """Transport proposes E, Power Monitor (drive 0.5) S, Avoid MObj STAY.

    Transport: Q(E) = 5, Q(S) = 1, Q(STAY) = 0. Power Monitor: Q(S) = 8, Q(E) = 2,
    Q(STAY) = 1. Avoid MObj: Q(E) = ``avoid_e``, Q(S) = -1, Q(STAY) = 0.
    """
    tree = GoalsTree.build(load_tree())

    def candidate(goal: str, leaf: str, values: dict[int, float], drive: float) -> Candidate:
        row = np.zeros(9)
        for action, value in values.items():
            row[action] = value
        found = tree[leaf]
        assert isinstance(found, LeafGoal)
        return Candidate(tree[goal], found, row, tuple(range(9)), drive, leaf)

    return [
        candidate("transport", "goto_B", {E: 5.0, S: 1.0, STAY: 0.0}, 1.0),
        candidate("power_monitor", "goto_C", {S: 8.0, E: 2.0, STAY: 1.0}, 0.5),
        candidate("collision_avoidance", "avoid_mobj", {E: avoid_e, S: -1.0, STAY: 0.0}, 1.0),
    ]


PROPOSALS = [E, S, STAY]


@pytest.mark.parametrize(
    ("avoid_e", "first", "expected"),
    [
        # Leader Transport (E): W_power = 0.5 (8 - 2) = 3, W_avoid = 0 - (-10) = 10 -> avoid, 10.
        # Leader avoid (STAY): W_transport = 5 - 0 = 5, W_power = 0.5 (8 - 1) = 3.5; none > 10.
        (-10.0, 0, (2, 10.0, 1)),
        # Leader Power (S): W_transport = 5 - 1 = 4, W_avoid = 0 - (-1) = 1 -> Transport, 4;
        # then W_power = 3, W_avoid = 10 -> avoid, 10; then 5 and 3.5 < 10.
        (-10.0, 1, (2, 10.0, 2)),
        # Leader avoid with W = 0: Transport's 5 beats it, then avoid's 10 beats 5.
        (-10.0, 2, (2, 10.0, 2)),
        # A milder hazard: leader Transport (E): W_power 3, W_avoid 2 -> Power, 3; leader Power
        # (S): W_transport 4, W_avoid 1 -> Transport, keeping 4; then W_power 3 and W_avoid 2
        # are not above 4 (though 3 beat the first leader's 0): Transport acts.
        (-2.0, 0, (0, 4.0, 2)),
    ],
)
def test_the_leader_loop_with_hand_worked_w(
    avoid_e: float, first: int, expected: tuple[int, float, int]
) -> None:
    assert negotiate(_candidates(avoid_e), PROPOSALS, first) == expected


def test_a_leader_that_nobody_beats_strictly_keeps_the_motor() -> None:
    # Everyone proposes E: every W is 0, never strictly above the first leader's 0.
    candidates = _candidates(-10.0)
    for first in range(3):
        assert negotiate(candidates, [E, E, E], first) == (first, 0.0, 0)


def test_the_first_leader_is_drawn_from_the_agent_stream() -> None:
    """With every W equal the first leader acts: it is the agent's draw, seed by seed."""
    layout = layout_of(LANE, "lane")
    value_maps = {
        **value_maps_of(layout),
        "goto_B": constant_map(layout, {E: 1.0}),
        "goto_C": constant_map(layout, {E: 1.0}),
    }
    order = ["avoid_sobj", "goto_C", "goto_B"]  # tie order: Collision-Avoidance, Power, Transport
    leaders = set()
    for seed in range(8):
        agent = AttentionalAgent(
            layout, value_maps, config=AgentConfig(rule="negotiated_w"), seed=seed
        )
        stream = copy.deepcopy(agent.rng)
        stream.integers(2)  # the choice without the avoid goals: goto_C or goto_B
        drawn = int(stream.integers(3))
        decision, _, _ = decide(agent, percept((2, 7), energy=300, carrying=True))
        assert decision.motor_leaf == order[drawn]
        assert decision.motor_action == E  # every proposal is E (avoid_sobj's ties guided)
        leaders.add(decision.motor_leaf)
    assert len(leaders) > 1
