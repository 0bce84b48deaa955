"""The joint policy's rule (SPEC 5): its own table at its own state, the Move primitive's filter."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.agent.config import AgentConfig
from attentional.agent.goals import GoalsTree
from attentional.agent.required_maps import RequiredMap
from attentional.agent.tree import load_tree
from attentional.arbitration import JointRule, make_rule
from attentional.attentional_agent import AttentionalAgent
from attentional.errors import InputError
from attentional.learning.config import TrainingConfig
from attentional.learning.joint import JOINT, JointConfig, joint_action
from attentional.learning.joint_space import joint_state, num_joint_states
from attentional.learning.joint_training import exact_joint_map, learned_joint_maps
from attentional.sessions.session import run_session
from attentional.world.config import WorldConfig
from attentional.world.layout import Layout
from attentional.world.moving import MovingObject
from tests.agent.conftest import LANE, layout_of, value_maps_of

STAY, N, NE, E, SE, S, SW, W, NW = range(9)
NONE, PICK, DROP = range(3)
CONFIG = JointConfig()

TERMINALS_ROW = """\
.......
.ABC...
.......
.......
.......
"""
"""A (1, 1), B (1, 2), C (1, 3) side by side."""


def blank_table(layout: Layout) -> np.ndarray:
    return np.zeros((num_joint_states(layout, CONFIG), 27))


def agent_with(
    layout: Layout,
    table: np.ndarray,
    world: WorldConfig | None = None,
    seed: int = 0,
    config: AgentConfig | None = None,
) -> AttentionalAgent:
    value_maps = {**value_maps_of(layout, world), JOINT: table}
    return AttentionalAgent(layout, value_maps, config=config, world=world, seed=seed, rule="joint")


def test_registered_under_its_name():
    assert isinstance(make_rule("joint"), JointRule)


def test_it_reads_both_actions_from_its_table_and_no_goal_acts():
    layout = layout_of(LANE, "lane")  # A (2, 0), B (2, 14), C (4, 7)
    table = blank_table(layout)
    start = joint_state(layout.terminal_a, False, 1000, False, layout, CONFIG)
    table[start, joint_action(SE, PICK)] = 1.0
    table[start, joint_action(E, NONE)] = 0.5
    after = joint_state((3, 1), True, 999, False, layout, CONFIG)
    table[after, joint_action(NE, DROP)] = 2.0
    env = gym.make(ENV_ID, layout=layout, moving=0)
    agent = agent_with(layout, table)
    observation, _ = env.reset(seed=0)
    action, decision = agent.act(observation)
    assert (decision.motor_action, decision.gripper_action) == (SE, PICK)
    assert (decision.motor_goal, decision.motor_leaf, decision.gripper_goal) == (None, None, None)
    assert decision.intended == (3, 1)
    # The goals were evaluated for the trace: idle Transport has W / 4 (SPEC 3.4).
    assert agent.goal("transport").priority == pytest.approx(20 / 52 / 4)
    observation, *_ = env.step(action)
    assert bool(observation["carrying"])
    _, decision = agent.act(observation)
    assert (decision.motor_action, decision.gripper_action) == (NE, DROP)


def test_the_move_primitive_filters_its_motor_action():
    layout = layout_of(LANE, "lane")
    # An object standing still at (2, 1), east of A: E is predicted occupied.
    standing = MovingObject(0, ((2, 1),))
    table = blank_table(layout)
    start = joint_state(layout.terminal_a, False, 1000, False, layout, CONFIG)
    table[start, joint_action(E, PICK)] = 2.0
    table[start, joint_action(NE, NONE)] = 1.0
    env = gym.make(ENV_ID, layout=layout, moving=[standing])
    for move_filter, expected in (("all", (NE, NONE)), ("goto", (NE, NONE)), ("none", (E, PICK))):
        observation, _ = env.reset(seed=0)
        agent = agent_with(layout, table, config=AgentConfig(move_filter=move_filter))
        _, decision = agent.act(observation)
        assert (decision.motor_action, decision.gripper_action) == expected, move_filter


def test_docked_means_the_step_before_started_and_ended_on_c():
    layout = layout_of(TERMINALS_ROW, "row")
    world = WorldConfig(max_energy=1000)
    table = blank_table(layout)
    a, b, c = layout.terminal_a, layout.terminal_b, layout.terminal_c
    for energy in range(995, 1001):
        table[joint_state(a, False, energy, False, layout, CONFIG), joint_action(E, NONE)] = 1
        table[joint_state(b, False, energy, False, layout, CONFIG), joint_action(E, NONE)] = 1
        table[joint_state(c, False, energy, False, layout, CONFIG), joint_action(STAY, NONE)] = 1
        table[joint_state(c, False, energy, True, layout, CONFIG), joint_action(S, NONE)] = 1
    env = gym.make(ENV_ID, layout=layout, moving=0, config=world)
    agent = agent_with(layout, table, world)
    for session in range(2):  # reset() forgets the step before
        observation, _ = env.reset(seed=session)
        agent.reset()
        motors = []
        for _ in range(4):
            action, decision = agent.act(observation)
            motors.append(decision.motor_action)
            observation, *_ = env.step(action)
        assert motors == [E, E, STAY, S]


def test_its_table_is_checked_when_the_agent_is_built():
    layout = layout_of(LANE, "lane")
    with pytest.raises(InputError, match=r"^value maps: no value map 'joint' for rule 'joint'$"):
        AttentionalAgent(layout, value_maps_of(layout), rule="joint")
    with pytest.raises(InputError, match=r"value map 'joint' has shape \(10, 27\), but rule "):
        agent_with(layout, np.zeros((10, 27)))
    required = JointRule().required_value_maps(
        GoalsTree.build(load_tree()), layout, AgentConfig(), WorldConfig()
    )
    assert required[JOINT] == RequiredMap((3040, 27), "rule 'joint'")
    assert required["goto_A"] == RequiredMap((75, 9), "goal 'Goto A'")  # its goals' maps too
    agent_with(layout, blank_table(layout))


def test_a_goal_map_missing_is_refused_when_the_agent_is_built():
    layout = layout_of(LANE, "lane")
    value_maps = {**value_maps_of(layout), JOINT: blank_table(layout)}
    del value_maps["energy"]
    with pytest.raises(InputError, match="no value map 'energy' for goal 'Power Monitor'"):
        AttentionalAgent(layout, value_maps, rule="joint")


SHORT_LANE = """\
.......
A.....B
.......
...C...
.......
"""
"""A (1, 0) and B (1, 6), 6 moves apart; C (3, 3)."""
SHORT_WORLD = WorldConfig(max_steps=300, transport_commands=1000)


def deliveries(layout: Layout, table: np.ndarray, seed: int = 0) -> int:
    """Deliveries in 300 steps of the joint rule with ``table`` (no moving objects)."""
    env = gym.make(ENV_ID, layout=layout, moving=0, config=SHORT_WORLD)
    agent = agent_with(layout, table, SHORT_WORLD, seed=seed)
    return int(run_session(env, agent, seed=seed, record_trace=False).summary["deliveries"])


def test_the_exact_table_delivers():
    layout = layout_of(SHORT_LANE, "short")
    exact = exact_joint_map(layout, TrainingConfig(), WorldConfig(), CONFIG).q
    # A round trip is 12 moves (PICK and DROP ride along with the moves): 25 in 300 steps.
    assert deliveries(layout, exact) == 25


def test_the_learned_table_improves_with_its_budget():
    layout = layout_of(SHORT_LANE, "short")
    budgets = (20_000, 1_000_000)
    found = {
        seed: [
            deliveries(layout, value_map.q, seed)
            for value_map in learned_joint_maps(
                layout, TrainingConfig(), WorldConfig(), seed, checkpoints=budgets
            )
        ]
        for seed in (0, 1)
    }
    for few, many in found.values():
        assert few < many, found
        assert many >= 3, found
