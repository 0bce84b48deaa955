"""``priority``: avoid if ``c'`` is unsafe, else Power Monitor when low, else Transport."""

from __future__ import annotations

import pytest

from attentional.agent.config import AgentConfig
from attentional.agent.observer import TrackedObject
from attentional.attentional_agent import AttentionalAgent
from tests.agent.conftest import (
    LANE,
    MINUS_LANE,
    PICK,
    RECHARGE_TRIP,
    SOBJ_LANE,
    Driver,
    E,
    beeline_map,
    layout_of,
    value_maps_of,
)
from tests.arbitration.conftest import constant_map, decide, percept


def _agent(text: str = LANE, low: float = 0.58, **maps: object) -> AttentionalAgent:
    layout = layout_of(text)
    value_maps = {**value_maps_of(layout), **maps}
    config = AgentConfig(rule="priority", priority_low_energy=low)
    return AttentionalAgent(layout, value_maps, config=config, seed=0)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("low", "energy", "winner"),
    [(0.58, 580, "transport"), (0.58, 579, "power_monitor"), (0.7, 700, "transport"),
     (0.7, 699, "power_monitor"), (0.0, 1, "transport")],
)
def test_power_monitor_takes_the_motor_exactly_below_the_threshold(
    low: float, energy: int, winner: str
) -> None:
    decision, _, _ = decide(_agent(low=low), percept((2, 7), energy=energy, carrying=True))
    assert decision.motor_goal == winner
    assert decision.motor_leaf == ("goto_B" if winner == "transport" else "goto_C")
    assert decision.suspended == ({"transport"} if winner == "power_monitor" else frozenset())


def test_power_monitor_keeps_the_motor_until_docked_full_then_transport_resumes() -> None:
    layout = layout_of(RECHARGE_TRIP)
    driver = Driver(layout, config=AgentConfig(rule="priority"))
    first = driver.step()
    assert first.decision.gripper_action == PICK and first.motor_goal == "transport"
    driver.set_energy(579)
    switch = driver.step()
    assert switch.motor_goal == "power_monitor" and switch.decision.switched
    driver.set_energy(900)  # above the threshold again: still recharging (latched)
    trip = driver.run_until(lambda d: d.world.energy >= 1000, limit=40)
    assert {step.motor_goal for step in trip} == {"power_monitor"}
    assert all(step.decision.suspended == {"transport"} for step in trip)
    assert trip[-1].position == layout.terminal_c and trip[-1].motor_leaf == "dock"
    after = driver.step()
    assert after.position == layout.terminal_c
    assert after.motor_goal == "transport" and after.motor_leaf == "goto_B"
    assert after.decision.suspended == frozenset()


@pytest.mark.parametrize(("text", "leaf"), [(SOBJ_LANE, "avoid_sobj"), (MINUS_LANE, "avoid_minus")])
def test_an_intended_static_hazard_hands_the_motor_to_its_avoid_leaf(text: str, leaf: str) -> None:
    layout = layout_of(text)
    agent = _agent(text, goto_B=beeline_map(layout, layout.terminal_b))
    decision, _, _ = decide(agent, percept((2, 3), carrying=True))
    assert decision.intended == (2, 4)  # the beeline's next cell: the hazard
    assert decision.motor_goal == "collision_avoidance" and decision.motor_leaf == leaf
    # The avoid leaf refuses the hazard; its ties go the way Transport's map prefers.
    assert decision.motor_action in (2, 4)  # NE or SE


def _mobj(predicted: tuple[int, int]) -> TrackedObject:
    return TrackedObject(1, (predicted[0] - 1, predicted[1]), (1, 0), predicted, 0.0, True)


@pytest.mark.parametrize(
    ("predicted", "leaf"),
    [((1, 7), "avoid_mobj"), ((3, 5), "avoid_mobj"), ((0, 7), "goto_B"), ((2, 8), "goto_B")],
)
def test_an_mobj_predicted_within_one_cell_of_the_intended_cell_is_unsafe(
    predicted: tuple[int, int], leaf: str
) -> None:
    layout = layout_of(LANE)
    agent = _agent(goto_B=constant_map(layout, {E: 1.0}))
    decision, _, _ = decide(agent, percept((2, 5), carrying=True, moving=[_mobj(predicted)]))
    if predicted == (2, 8):
        # Two cells from c' = (2, 6): safe.
        assert decision.intended == (2, 6)
    assert decision.motor_leaf == leaf


def test_an_mobj_beside_a_terminal_does_not_make_the_terminal_unsafe() -> None:
    layout = layout_of(LANE)
    agent = _agent(goto_B=constant_map(layout, {E: 1.0}))
    decision, _, _ = decide(agent, percept((2, 13), carrying=True, moving=[_mobj((1, 14))]))
    assert decision.intended == layout.terminal_b
    assert decision.motor_leaf == "goto_B"


def test_an_mobj_comes_before_a_static_hazard() -> None:
    layout = layout_of(SOBJ_LANE)
    agent = _agent(SOBJ_LANE, goto_B=beeline_map(layout, layout.terminal_b))
    decision, _, _ = decide(agent, percept((2, 3), carrying=True, moving=[_mobj((1, 4))]))
    assert decision.intended == (2, 4)
    assert decision.motor_leaf == "avoid_mobj"


def test_the_threshold_is_a_share_of_the_capacity_so_it_means_the_same_in_every_world() -> None:
    from attentional.world.config import WorldConfig

    layout = layout_of(LANE)
    config = AgentConfig(rule="priority")  # 0.58
    for max_energy, below, at in ((1000, 579, 580), (250, 144, 145)):
        world = WorldConfig(max_energy=max_energy)
        agent = AttentionalAgent(layout, value_maps_of(layout, world), config=config, world=world)
        for energy, winner in ((below, "power_monitor"), (at, "transport")):
            agent.reset()
            decision, _, _ = decide(agent, percept((2, 7), energy=energy, carrying=True))
            assert decision.motor_goal == winner, (max_energy, energy)


def test_a_threshold_in_energy_units_is_refused_with_its_share() -> None:
    from attentional.errors import InputError
    from attentional.sessions.config import load_config

    with pytest.raises(InputError, match=r"is now a share of the need's capacity.*is 0\.58"):
        load_config(overrides=["agent.priority_low_energy=580"])
