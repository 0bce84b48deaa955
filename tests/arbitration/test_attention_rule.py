"""The paper's competition as a replaceable part: pinned decisions; a second rule in one file."""

from __future__ import annotations

import hashlib
from typing import ClassVar

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.agent.config import AgentConfig
from attentional.agent.context import StepContext
from attentional.agent.goals import GoalsTree
from attentional.arbitration import RULES, ArbitrationRule, Decision, make_rule, register_rule
from attentional.arbitration.base import gripper_action_of, gripper_leaf_of, motor_action_of
from attentional.attentional_agent import AttentionalAgent
from attentional.errors import InputError
from attentional.sessions.session import run_session
from attentional.world.layout import load_layout
from tests.agent.conftest import LANE, layout_of, value_maps_of

# Digests of (action, position, motor goal, motor leaf, gripper leaf) of four fig2 sessions
# with exact value maps and 5-15 generated moving objects, made by the agent before the
# competition became its own part (forward models learning every transition in sensor
# range, which on these sessions predicts what the earlier weighted counts predicted).
PINNED = {
    0: ("168f1800930b5356819e543656c69c79e1e9f0f86affbcc2bf6299fe308919d9", 1013),
    1: ("f1b152f678be42f344c1c06c9087b3ba92d3bd9ac25d06ea3d3ff4d747b78b04", 988),
    2: ("ae37c2f71e8c3e79780d2a0853585801e233719bf206597791c6752558a0611b", 988),
    3: ("a2c2fcd8c1ea6b60746580a90fc3b134d9fa8dc27bc67344eb87a58dc41a58d6", 1029),
}


@pytest.mark.parametrize("seed", sorted(PINNED))
def test_the_decisions_of_fixed_sessions_are_pinned_bit_for_bit(seed: int) -> None:
    layout = load_layout("fig2")
    agent = AttentionalAgent(
        layout, value_maps_of(layout), config=AgentConfig(fm_learning="everything"), seed=seed
    )
    result = run_session(gym.make(ENV_ID, layout=layout), agent, seed=seed)
    assert result.trace is not None
    trace = result.trace.arrays()
    digest = hashlib.sha256()
    for key in ("action", "position", "motor_goal", "motor_leaf", "gripper_leaf"):
        digest.update(np.ascontiguousarray(trace[key]).tobytes())
    assert (digest.hexdigest(), len(trace["energy"])) == PINNED[seed]


class TransportWins(ArbitrationRule):
    """A rule for the test only: Transport always holds both sub-spaces."""

    name: ClassVar[str] = "transport_wins"

    def decide(self, tree: GoalsTree, ctx: StepContext) -> Decision:
        for goal in tree.top:
            goal.evaluate(ctx)
        transport = tree["transport"]
        leaf = transport.descend()
        motor = motor_action_of(leaf, ctx)
        gripper_leaf = gripper_leaf_of(transport)
        return Decision(
            motor_action=motor,
            gripper_action=gripper_action_of(gripper_leaf, ctx),
            motor_goal="transport",
            motor_leaf=leaf.id if leaf is not None else None,
            gripper_goal="transport" if gripper_leaf is not None else None,
            gripper_leaf=gripper_leaf.id if gripper_leaf is not None else None,
            intended=ctx.percept.cell,
            reason="transport always wins",
            percept=ctx.percept,
        )


def test_a_second_rule_is_one_class_and_its_registration() -> None:
    register_rule(TransportWins)
    try:
        layout = layout_of(LANE, "lane")
        agent = AttentionalAgent(layout, value_maps_of(layout), seed=0, rule="transport_wins")
        env = gym.make(ENV_ID, layout=layout)
        result = run_session(env, agent, seed=0)
    finally:
        del RULES["transport_wins"]
    assert result.trace is not None
    trace = result.trace.arrays()
    ids = list(trace["goal_ids"])
    assert set(trace["motor_goal"].tolist()) == {ids.index("transport")}
    assert str(trace["rule"]) == "transport_wins"
    assert result.summary["deliveries"] == 10


def test_an_unknown_rule_is_an_input_error() -> None:
    with pytest.raises(InputError, match="unknown rule 'nope' \\(known: attention"):
        make_rule("nope")
