"""A world with a need beside energy (water, station W): its monitor, by hand and in sessions."""

from __future__ import annotations

import copy
import math

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.agent.attention import boundary_attention
from attentional.agent.config import AgentConfig
from attentional.agent.goals import Commitment
from attentional.agent.needs import with_needs
from attentional.agent.tree import load_tree
from attentional.attentional_agent import AttentionalAgent
from attentional.errors import InputError
from attentional.sessions.session import run_session
from attentional.world.config import NeedConfig, WorldConfig
from tests.agent.conftest import PICK, STAY, Driver, layout_of, value_maps_of

OASIS = """\
...............
...............
A.............B
...............
...C.......W...
"""
"""Open 5x15: A (2, 0), B (2, 14), C (4, 3), W (4, 11)."""
LAYOUT = layout_of(OASIS, "oasis")
WATER = NeedConfig(name="water", station="W", capacity=200, step_cost=1, restore_rate=50)
WORLD = WorldConfig(needs=(WATER,))
W_62 = {"transport": 20 / 62, "power_monitor": 10 / 62, "monitor_water": 10 / 62}
"""The weights once the water monitor (value 10, its reward) joins the seven of SPEC 3.1."""


def set_water(driver: Driver, level: int) -> None:
    """Set the water, in the world and in the observation the agent will see next."""
    driver.world.levels[0] = level
    driver.observation["needs"] = np.array(driver.world.levels, dtype=np.int64)


def test_a_one_need_world_keeps_the_shipped_tree_as_it_is() -> None:
    tree = load_tree()
    assert with_needs(tree, WorldConfig()) is tree


def test_the_water_monitor_is_shaped_like_power_monitor_and_commits_like_it() -> None:
    tree = with_needs(load_tree(), WORLD)
    added = [(g.id, g.parent, g.kind, g.behaviour, g.target, g.value_map) for g in tree.goal[-4:]]
    assert added == [
        ("monitor_water", None, "selector", None, None, None),
        ("restore_water", "monitor_water", "sequence", None, None, None),
        ("goto_W", "restore_water", "leaf", "goto", "W", "goto_W"),
        ("dock_W", "restore_water", "leaf", "dock", "W", None),
    ]
    monitor = tree.goal[-4]
    assert (monitor.label, monitor.value, monitor.boundary_map) == ("Water Monitor", 10.0, "water")
    assert monitor.boundary_variable == "water"
    assert tree.tie_order == ("collision_avoidance", "power_monitor", "monitor_water", "transport")
    commitments = {g: (c.suspends, c.until) for g, c in tree.commitments().items()}
    assert commitments == {
        "power_monitor": ("transport", ("at_C", "full")),
        "monitor_water": ("transport", ("at_W", "full_W")),
    }
    weights = tree.intrinsic_weights()
    assert {g: weights[g] for g in W_62} == pytest.approx(W_62)
    assert with_needs(tree, WORLD) is tree  # the water is watched already: nothing added
    agent = AttentionalAgent(LAYOUT, value_maps_of(LAYOUT, WORLD), world=WORLD)
    assert agent.tree.committing == [agent.goal("power_monitor"), agent.goal("monitor_water")]
    assert agent.goal("monitor_water").commitment == Commitment(
        "transport", (("at_W", False), ("full_W", False))
    )
    assert agent.tree.homeostatic == [agent.goal("power_monitor"), agent.goal("monitor_water")]


def test_each_monitors_b_ai_comes_from_its_own_boundary_map() -> None:
    """Val = -ln 3 in the water map gives B-AI 1 / (1 + 1/3) = 0.75; ln 3 in the energy
    map gives 0.25; each monitor's priority is (W + B) / 4 (no child contributes)."""
    value_maps = value_maps_of(LAYOUT, WORLD)
    value_maps["water"] = np.full((201, 1), -math.log(3))
    value_maps["energy"] = np.full((1001, 1), math.log(3))
    agent = AttentionalAgent(LAYOUT, value_maps, world=WORLD)
    env = gym.make(ENV_ID, layout=LAYOUT, moving=[], config=WORLD)
    observation, _ = env.reset(seed=0)
    agent.act(observation)
    water, power = agent.goal("monitor_water"), agent.goal("power_monitor")
    assert water.boundary_attention == pytest.approx(0.75)
    assert power.boundary_attention == pytest.approx(0.25)
    assert water.priority == pytest.approx((W_62["monitor_water"] + 0.75) / 4)
    assert power.priority == pytest.approx((W_62["power_monitor"] + 0.25) / 4)


def test_the_exact_water_map_is_the_level_draining_by_one_a_step() -> None:
    """V(1) = r(1) - 10 and V(L) = r(L) + 0.9 V(L - 1), r(L) = (L - 100) / 100."""
    exact = value_maps_of(LAYOUT, WORLD)["water"][:, 0]
    value = (1 - 100) / 100 - 10
    for level in range(2, 126):
        value = (level - 100) / 100 + 0.9 * value
    assert exact[125] == pytest.approx(value)
    driver = Driver(LAYOUT, world=WORLD)
    set_water(driver, 125)
    driver.step()
    assert driver.agent.goal("monitor_water").boundary_attention == pytest.approx(
        boundary_attention(value)
    )


def test_the_water_monitor_takes_the_motor_when_water_is_low_and_docks_at_w() -> None:
    driver = Driver(LAYOUT, world=WORLD)
    assert driver.step().decision.gripper_action == PICK
    set_water(driver, 60)
    switch = driver.step()
    assert (switch.motor_goal, switch.motor_leaf) == ("monitor_water", "goto_W")
    assert switch.decision.switched and switch.decision.suspended == {"transport"}
    trip = driver.run_until(lambda d: d.position == LAYOUT.station("W"), limit=20)
    assert {(s.motor_goal, s.motor_leaf) for s in trip} == {("monitor_water", "goto_W")}
    docked = driver.run_until(lambda d: d.world.levels[0] >= 199, limit=10)
    assert {(s.motor_goal, s.motor_leaf, s.decision.motor_action) for s in docked} == {
        ("monitor_water", "dock_W", STAY)
    }
    assert all(s.decision.suspended == {"transport"} for s in docked)
    assert [s.info["restored"] for s in docked[:2]] == [(50,), (50,)]
    after = driver.step()
    assert (after.motor_goal, after.motor_leaf) == ("transport", "goto_B")
    assert after.decision.suspended == frozenset()
    while not driver.done:
        driver.step()
    assert driver.steps[-1].info["deliveries"] == 10


def test_a_quiet_power_monitor_does_not_draw_the_robot_off_w() -> None:
    """While the water monitor holds Transport, Power Monitor competes only once its B-AI is
    above switch_min_boundary (0.05): at 770 units (B-AI about 0.005) it outweighs the
    water monitor of a robot docked at W, yet the robot stays; at 450 it leaves for C."""
    driver = Driver(LAYOUT, world=WORLD)
    driver.step()
    driver.set_energy(770)
    set_water(driver, 110)
    driver.run_until(lambda d: d.position == LAYOUT.station("W"), limit=20)
    docked = driver.run_until(lambda d: d.world.levels[0] >= 199, limit=10)
    assert {(s.motor_goal, s.motor_leaf) for s in docked} == {("monitor_water", "dock_W")}
    water, power = (docked[-1].indices[g] for g in ("monitor_water", "power_monitor"))
    assert 0.0 < water[3] < power[3] < 0.05 and water[0] < power[0]  # B-AI, then priority
    assert driver.step().motor_goal == "transport"
    set_water(driver, 110)
    driver.run_until(lambda d: d.position == LAYOUT.station("W"), limit=20)
    driver.set_energy(450)
    alarmed = driver.step()
    assert alarmed.motor_goal == "power_monitor" and alarmed.indices["power_monitor"][3] > 0.05
    assert alarmed.decision.suspended == {"transport"}


@pytest.mark.parametrize(
    ("need", "energy", "idle_cost", "steps", "depleted_need"),
    [
        (WATER.model_copy(update={"capacity": 30, "step_cost": 10}), 1000, 0, 3, "water"),
        (WATER, 3, 1, 3, "energy"),
    ],
)
def test_depletion_of_either_need_ends_the_session(
    need: NeedConfig, energy: int, idle_cost: int, steps: int, depleted_need: str
) -> None:
    """30 units of water at 10 a step, or 3 of energy at 1 a step: 3 steps either way."""
    world = WorldConfig(needs=(need,), max_energy=energy, idle_cost=idle_cost)
    agent = AttentionalAgent(LAYOUT, value_maps_of(LAYOUT, world), world=world)
    env = gym.make(ENV_ID, layout=LAYOUT, moving=[], config=world)
    result = run_session(env, agent, seed=0)
    assert result.summary["outcome"] == "depleted"
    assert result.summary["steps"] == steps
    assert env.unwrapped.world.depleted_need == depleted_need  # type: ignore[attr-defined]


def test_a_world_with_needs_is_refused_what_does_not_fit_in_one_line() -> None:
    value_maps = value_maps_of(LAYOUT, WORLD)
    missing = {name: q for name, q in value_maps.items() if name != "water"}
    with pytest.raises(InputError, match="no value map 'water' for goal 'Water Monitor'"):
        AttentionalAgent(LAYOUT, missing, world=WORLD)
    short = {**value_maps, "water": value_maps["water"][:100]}
    with pytest.raises(InputError, match=r"'water' has shape \(100, 1\).*\(201, 1\)"):
        AttentionalAgent(LAYOUT, short, world=WORLD)
    dry = layout_of(OASIS.replace("W", "."), "dry")
    with pytest.raises(InputError, match=r"world.needs\[0\] has its station at W"):
        AttentionalAgent(dry, value_maps, world=WORLD)
    tree = load_tree()
    taken = tree.model_copy(
        update={"goal": (*tree.goal[:-1], tree.goal[-1].model_copy(update={"id": "dock_W"}))}
    )
    with pytest.raises(InputError, match="goal id 'dock_W' is taken"):
        AttentionalAgent(LAYOUT, value_maps, tree=taken, world=WORLD)
    config = AgentConfig(priority_order=("food",))
    with pytest.raises(InputError, match=r"agent\.priority_order: 'food' is no need of the world"):
        AttentionalAgent(LAYOUT, value_maps, config=config, world=WORLD)


def test_a_condition_of_a_station_the_world_has_not_is_refused() -> None:
    tree = load_tree()
    dock = next(g for g in tree.goal if g.id == "dock")
    goals = tuple(g.model_copy(update={"when": ("at_F",)}) if g is dock else g for g in tree.goal)
    with pytest.raises(InputError, match=r"'at_F', and world\.needs has no need at station F"):
        with_needs(tree.model_copy(update={"goal": goals}), WORLD)


def test_a_quiet_held_commitment_does_not_take_the_motor_from_the_active_one() -> None:
    """Water commits (60 units), then, water back at 150 (quiet: B-AI below 0.05, its
    commitment still held) and the battery at 450, Power Monitor switches in and docks at
    C until full, though the water monitor's priority passes its own on the way: only
    the goal that holds the motor by commitment competes freely. Then the water monitor,
    still holding, is served until full; only then Transport. Held commitments that took
    the motor from each other left each station after a step and kept Transport
    suspended (needs-3 seed 0: 4 deliveries in 5000 steps; now 10 in 4077)."""
    driver = Driver(LAYOUT, world=WORLD)
    driver.step()
    set_water(driver, 60)
    assert driver.step().motor_goal == "monitor_water"
    set_water(driver, 150)
    driver.set_energy(450)
    switch = driver.step()
    assert switch.motor_goal == "power_monitor" and switch.decision.switched
    assert switch.decision.suspended == {"transport"}
    driver.run_until(lambda d: d.position == LAYOUT.terminal_c, limit=20)
    charging = driver.run_until(lambda d: d.world.energy >= 999, limit=20)
    assert {(s.motor_goal, s.motor_leaf) for s in charging} == {("power_monitor", "dock")}
    water = [s.indices["monitor_water"] for s in charging]
    assert all(index[3] < 0.05 for index in water)  # quiet all along
    assert any(w[0] > s.indices["power_monitor"][0] for w, s in zip(water, charging, strict=True))
    going = driver.step()
    assert (going.motor_goal, going.motor_leaf) == ("monitor_water", "goto_W")
    driver.run_until(lambda d: d.position == LAYOUT.station("W"), limit=20)
    driver.run_until(lambda d: d.world.levels[0] >= 199, limit=10)
    assert driver.step().motor_goal == "transport"


def test_an_agent_of_a_world_with_needs_is_copied_with_everything_it_keeps() -> None:
    """A robot's experience chain carries on copies of it (SPEC 3.5): the copy acts alike."""
    driver = Driver(LAYOUT, world=WORLD)
    driver.step()
    set_water(driver, 60)
    twin = copy.deepcopy(driver.agent)
    _, mine = driver.agent.act(driver.observation)
    _, theirs = twin.act(driver.observation)
    assert (theirs.motor_goal, theirs.motor_leaf) == (mine.motor_goal, mine.motor_leaf)
    # E and SE tie on the way from A to W; the copy's generator draws what the agent's does.
    assert theirs.motor_action == mine.motor_action in {3, 4}
