"""What every rule must do where its definition allows: deliver, recharge when low, obey the
Move primitive, and leave every goal's priorities in the trace (SPEC 5)."""

from __future__ import annotations

import gymnasium as gym
import pytest

from attentional import ENV_ID
from attentional.agent.config import AgentConfig
from attentional.arbitration import RULES
from attentional.attentional_agent import AttentionalAgent
from attentional.sessions.session import run_session
from attentional.world.moving import MovingObject, patrol_path
from tests.agent.conftest import (
    CROSSING,
    LANE,
    RECHARGE_TRIP,
    STAY,
    Driver,
    layout_of,
    value_maps_of,
)

SHIPPED = ["attention", "priority", "top_q", "greatest_mass", "greatest_mass_norm", "negotiated_w"]
COMMITTED = {"attention", "priority"}
"""The rules that hold Power Monitor until docked full (commitment; priority's latch)."""


def test_the_shipped_rules_are_registered() -> None:
    assert set(SHIPPED) <= set(RULES)


@pytest.mark.parametrize("rule", SHIPPED)
def test_every_rule_delivers_all_ten_items_on_an_open_lane(rule: str) -> None:
    layout = layout_of(LANE, "lane")
    agent = AttentionalAgent(layout, value_maps_of(layout), config=AgentConfig(rule=rule))
    result = run_session(gym.make(ENV_ID, layout=layout), agent, seed=0)
    assert result.summary["outcome"] == "success"
    assert result.summary["deliveries"] == 10
    assert result.summary["bumps_sobj"] == 0


@pytest.mark.parametrize("rule", [rule for rule in SHIPPED if rule != "greatest_mass"])
def test_every_rule_recharges_when_low(rule: str) -> None:
    """From 150 units (B-AI 1.00) with the item at A, too little for the 10 trips, the
    robot reaches C and charges before it runs out.

    Only the rules with a latch (attention's commitment, priority's "until docked
    full") must stay until full; the others leave C once the drive-weighted
    offer of Dock (10 * B-AI) falls below what Transport offers, by definition.
    """
    layout = layout_of(RECHARGE_TRIP)
    driver = Driver(layout, config=AgentConfig(rule=rule))
    driver.step()  # PICK at A
    driver.set_energy(150)
    charging = driver.run_until(lambda d: bool(d.steps[-1].info["charged"]), limit=120)
    assert not any(step.info["depleted"] for step in charging)
    on_c = driver.run_until(lambda d: d.position != layout.terminal_c, limit=20)
    assert all(step.decision.motor_action == STAY for step in on_c[:-1])
    leaving = on_c[-1].energy  # the energy at the step that leaves C
    if rule in COMMITTED:
        assert leaving >= 1000
    else:
        assert leaving > 150 + 100
    while not driver.done:
        driver.step()
    assert driver.steps[-1].info["deliveries"] == 10


def test_greatest_mass_cannot_turn_to_c_by_design() -> None:
    """Its sum weighs Power Monitor's map at most 10/52 (times a drive of 1) against
    Transport's 20/52: with maps of the same reward scale the compromise route bends
    toward C but never enters it unless it passes over it, so here the robot runs out
    without one charging step (greatest_mass_norm, whose maps are divided by their
    rewards, gives Power Monitor twice the say and recharges: the test above)."""
    layout = layout_of(RECHARGE_TRIP)
    driver = Driver(layout, config=AgentConfig(rule="greatest_mass"))
    driver.step()
    driver.set_energy(150)
    while not driver.done:
        driver.step()
    assert driver.steps[-1].info["depleted"]
    assert not any(step.info["charged"] for step in driver.steps)
    assert min(abs(s.position[0] - 6) + abs(s.position[1] - 12) for s in driver.steps) <= 2


@pytest.mark.parametrize("rule", SHIPPED)
def test_every_rule_obeys_the_move_primitive_and_evaluates_every_goal(rule: str) -> None:
    layout = layout_of(CROSSING, "crossing")
    mobj = MovingObject(1, patrol_path((0, 7), (6, 7)), start=0)
    driver = Driver(layout, moving=[mobj], config=AgentConfig(rule=rule), seed=2)
    terminals = {layout.terminal_a, layout.terminal_b, layout.terminal_c}
    tops = [goal.id for goal in driver.agent.tree.top]
    for _ in range(200):
        if driver.done:
            break
        step = driver.step()
        decision = step.decision
        leaf = driver.agent.goal(decision.motor_leaf) if decision.motor_leaf else None
        assert leaf is not None
        while leaf.parent is not None:
            leaf = leaf.parent
        assert leaf.id == decision.motor_goal
        d_row, d_col = driver.agent.moves[decision.motor_action]
        target = (step.position[0] + d_row, step.position[1] + d_col)
        if decision.motor_action != STAY:
            assert target not in set(step.predicted()) - terminals
        # Every top-level goal was evaluated: its priority is at least W / 4.
        assert all(step.priority(goal) > 0 for goal in tops)
    assert driver.steps[-1].info["deliveries"] >= 1
