"""Every rule on a world with a need beside energy; priority's thresholds and order by hand."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.agent.config import AgentConfig
from attentional.arbitration import RULES
from attentional.attentional_agent import AttentionalAgent
from attentional.errors import InputError
from attentional.learning.joint import JOINT, joint_action
from attentional.learning.joint_space import joint_space
from attentional.sessions.config import load_config
from attentional.sessions.session import run_session
from attentional.world.config import WorldConfig
from tests.agent.conftest import NONE, STAY, Driver, N, layout_of, value_maps_of
from tests.agent.test_needs import LAYOUT, OASIS, WATER, WORLD, set_water
from tests.arbitration.conftest import decide, percept

MIDDLE = (2, 7)


def _priority(**settings: object) -> AttentionalAgent:
    config = AgentConfig(rule="priority", **settings)  # type: ignore[arg-type]
    return AttentionalAgent(LAYOUT, value_maps_of(LAYOUT, WORLD), config=config, world=WORLD)


@pytest.mark.parametrize(
    ("shares", "water", "winner", "leaf"),
    [
        # priority_low_needs = 0.3 of 200: below 60 the water monitor takes the motor.
        ((0.3,), 60, "transport", "goto_B"),
        ((0.3,), 59, "monitor_water", "goto_W"),
        # Empty: priority_low_energy's share, 0.58 of 200 = 116.
        ((), 116, "transport", "goto_B"),
        ((), 115, "monitor_water", "goto_W"),
    ],
)
def test_a_needs_threshold_is_its_share_of_its_capacity(
    shares: tuple[float, ...], water: int, winner: str, leaf: str
) -> None:
    agent = _priority(priority_low_needs=shares)
    decision, _, _ = decide(agent, percept(MIDDLE, carrying=True, needs=(water,)))
    assert (decision.motor_goal, decision.motor_leaf) == (winner, leaf)
    assert decision.suspended == ({"transport"} if winner != "transport" else frozenset())


@pytest.mark.parametrize(
    ("order", "winner", "leaf"),
    [((), "power_monitor", "goto_C"), (("water",), "monitor_water", "goto_W")],
)
def test_when_both_are_low_the_first_in_priority_order_is_served(
    order: tuple[str, ...], winner: str, leaf: str
) -> None:
    """Energy 500 (below 580) and water 50 (below 116): energy first by default."""
    agent = _priority(priority_order=order)
    decision, _, _ = decide(agent, percept(MIDDLE, energy=500, carrying=True, needs=(50,)))
    assert (decision.motor_goal, decision.motor_leaf) == (winner, leaf)


def test_the_served_need_keeps_the_motor_until_full_at_its_station() -> None:
    """Served first, water is restored at W to 199 (full less a step) before energy is."""
    config = AgentConfig(rule="priority", priority_order=("water",))
    driver = Driver(LAYOUT, world=WORLD, config=config)
    driver.step()
    driver.set_energy(500)
    set_water(driver, 50)
    served = driver.run_until(lambda d: d.world.levels[0] >= 199, limit=30)
    assert {s.motor_goal for s in served} == {"monitor_water"}
    assert served[-1].position == LAYOUT.station("W")
    after = driver.step()
    assert (after.motor_goal, after.motor_leaf) == ("power_monitor", "goto_C")


def test_priority_settings_that_do_not_fit_the_world_are_refused_naming_the_key() -> None:
    with pytest.raises(InputError, match=r"agent.priority_low_needs: holds 2 shares, and"):
        _priority(priority_low_needs=(0.3, 0.4))
    needs = "world.needs=[{name='water', station='W'}]"
    with pytest.raises(InputError, match=r"agent.priority_order: 'watr' is no need of the world"):
        load_config(overrides=[needs, "agent.priority_order=['watr']"])
    with pytest.raises(InputError, match="'water' is listed twice"):
        load_config(overrides=[needs, "agent.priority_order=['water', 'water']"])


@pytest.mark.parametrize("rule", sorted(RULES))
def test_every_rule_completes_a_session_on_a_world_with_a_need(rule: str) -> None:
    """The joint rule acts from a blank table of its states over (cell, item, energy bin,
    water bin, docked): it walks at random until a need runs out."""
    value_maps = value_maps_of(LAYOUT, WORLD)
    if rule == JOINT:
        value_maps[JOINT] = np.zeros((joint_space(LAYOUT, WORLD).num_states, 27))
    agent = AttentionalAgent(LAYOUT, value_maps, config=AgentConfig(rule=rule), world=WORLD)
    env = gym.make(ENV_ID, layout=LAYOUT, moving=3, config=WORLD)
    result = run_session(env, agent, seed=1)
    assert result.summary["outcome"] in {"success", "depleted", "truncated"}
    assert result.summary["steps"] > 0
    assert result.summary["deliveries"] >= (1 if rule != JOINT else 0)
    seen = {goal.id for goal in agent.goals}
    assert {"monitor_water", "goto_W", "dock_W"} <= seen


def test_the_joint_rule_reads_the_water_bin_and_docked_on_w() -> None:
    """Its table at (W, empty, energy 1000, water 200) says STAY, and once docked on W
    (the step before started and ended there) N; water 199 is in the same bin."""
    space = joint_space(LAYOUT, WORLD)
    w = LAYOUT.station("W")
    assert w is not None
    table = np.zeros((space.num_states, 27))
    table[space.state(w, False, (1000, 200), False), joint_action(STAY, NONE)] = 1.0
    table[space.state(w, False, (1000, 199), True), joint_action(N, NONE)] = 1.0
    value_maps = {**value_maps_of(LAYOUT, WORLD), JOINT: table}
    agent = AttentionalAgent(LAYOUT, value_maps, world=WORLD, rule=JOINT)
    env = gym.make(ENV_ID, layout=LAYOUT, moving=0, config=WORLD)
    observation, _ = env.reset(seed=0, options={"agent": w})
    motors = []
    for _ in range(2):
        action, decision = agent.act(observation)
        motors.append(decision.motor_action)
        observation, *_ = env.step(action)
    assert motors == [STAY, N]
    assert space.level_index((1000, 199)) == space.level_index((1000, 200)) == 19 * 20 + 19


def test_a_second_need_in_another_world_and_its_own_station() -> None:
    """Two needs beside energy (water at W, food at F): three monitors, each with its map."""
    layout = layout_of(OASIS.replace("...C", "F..C"), "oasis2")
    food = WATER.model_copy(update={"name": "food", "station": "F", "capacity": 150})
    world = WorldConfig(needs=(WATER, food))
    agent = AttentionalAgent(layout, value_maps_of(layout, world), world=world)
    env = gym.make(ENV_ID, layout=layout, moving=0, config=world)
    result = run_session(env, agent, seed=0)
    assert result.summary["outcome"] == "success"
    monitors = ["power_monitor", "monitor_water", "monitor_food"]
    assert [g.id for g in agent.tree.homeostatic] == monitors
    assert agent.value_maps["food"].shape == (151, 1)
