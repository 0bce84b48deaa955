"""``top_q`` (W = Q): the candidate whose map offers the largest value acts (SPEC 5)."""

from __future__ import annotations

import gymnasium as gym
import pytest

from attentional import ENV_ID
from attentional.agent.attention import boundary_attention
from attentional.agent.config import AgentConfig
from attentional.attentional_agent import AttentionalAgent
from attentional.sessions.session import run_session
from attentional.world.moving import MovingObject, patrol_path
from tests.agent.conftest import CROSSING, LANE, E, S, layout_of, value_maps_of
from tests.arbitration.conftest import constant_map, decide, percept


def _agent(goto_b: float, goto_c: float) -> AttentionalAgent:
    layout = layout_of(LANE, "lane")
    value_maps = {
        **value_maps_of(layout),
        "goto_B": constant_map(layout, {E: goto_b}),
        "goto_C": constant_map(layout, {S: goto_c}),
    }
    return AttentionalAgent(layout, value_maps, config=AgentConfig(rule="top_q"), seed=0)


@pytest.mark.parametrize(
    ("goto_b", "goto_c", "energy", "leaf", "action"),
    [
        # drive(300) = 0.985: Power Monitor offers 5 * 0.985 = 4.92 against Transport's 2.
        (2.0, 5.0, 300, "goto_C", S),
        # The same situation with goto_B's rewards 10 times larger: 20 > 4.92.
        (20.0, 5.0, 300, "goto_B", E),
        # Transport's 6 beats 4.92.
        (6.0, 5.0, 300, "goto_B", E),
        # A full battery: drive(1000) = 5.5e-5, so Power Monitor offers 0.0003 < 2.
        (2.0, 5.0, 1000, "goto_B", E),
    ],
)
def test_top_q_follows_the_map_of_larger_raw_value_times_the_drive(
    goto_b: float, goto_c: float, energy: int, leaf: str, action: int
) -> None:
    agent = _agent(goto_b, goto_c)
    decision, tree, _ = decide(agent, percept((2, 7), energy=energy, carrying=True))
    drive = boundary_attention(float(agent.value_maps["energy"][energy, 0]))
    assert tree["power_monitor"].boundary_attention == pytest.approx(drive)
    assert (goto_c * drive > goto_b) == (leaf == "goto_C")
    assert decision.motor_leaf == leaf
    assert decision.motor_action == action
    assert decision.intended == ((2, 8) if action == E else (3, 7))


def test_the_avoid_leaves_never_win_because_their_best_q_is_0() -> None:
    """By design (SPEC 5): an avoid map's best value is 0, a goto map's is positive.

    The same world, where the paper's rule hands the motor to Collision-Avoidance
    while an object crosses the lane, never gives it to an avoid leaf under top_q.
    """
    layout = layout_of(CROSSING, "crossing")
    value_maps = value_maps_of(layout)
    mobj = MovingObject(1, patrol_path((0, 7), (6, 7)), start=0)
    winners = {}
    for rule in ("attention", "top_q"):
        agent = AttentionalAgent(layout, value_maps, config=AgentConfig(rule=rule), seed=1)
        result = run_session(gym.make(ENV_ID, layout=layout, moving=[mobj]), agent, seed=1)
        assert result.trace is not None
        trace = result.trace.arrays()
        ids = list(trace["goal_ids"])
        winners[rule] = {ids[i] for i in trace["motor_goal"].tolist()}
        assert result.summary["deliveries"] == 10
    assert "collision_avoidance" in winners["attention"]
    assert "collision_avoidance" not in winners["top_q"]
    assert winners["top_q"] <= {"transport", "power_monitor"}
