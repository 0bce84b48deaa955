"""Scenario tests on tiny hand-made maps (issue 4, "What it must show"), asserting each step.

Each scenario runs the agent through the Gymnasium env with the layout's exact
maps (:class:`tests.agent.conftest.Driver`, or :func:`run_session` and its trace);
where a scenario needs a low battery, the energy is set in the world and in the
observation between two steps.
"""

from __future__ import annotations

import itertools

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.agent.attention import danger_of_moving
from attentional.agent.config import AgentConfig
from attentional.agent.goals import GoalState
from attentional.attentional_agent import AttentionalAgent
from attentional.sessions.session import run_session, watch_moving_objects
from attentional.world.config import WorldConfig
from attentional.world.grid import Cell
from attentional.world.layout import load_layout
from attentional.world.moving import MovingObject, loop_path, patrol_path
from tests.agent.conftest import (
    ALCOVE,
    CROSSING,
    DROP,
    LANE,
    PICK,
    RECHARGE_TRIP,
    STAY,
    W_POWER,
    Driver,
    Step,
    layout_of,
    value_maps_of,
)


def _charge_and_resume(driver: Driver, resumed_leaf: str) -> tuple[list[Step], list[Step]]:
    """After a switch: the trip to C and the docking, then the first steps after it.

    Asserts what SPEC 3.4's commitment promises: Power Monitor holds the motor
    (Collision-Avoidance aside), Transport stays suspended, the robot docks until
    full, then Transport resumes at ``resumed_leaf``.
    """
    layout = driver.agent.layout
    switch = driver.steps[-1]
    assert switch.motor_goal == "power_monitor"
    assert switch.decision.switched
    assert switch.decision.suspended == {"transport"}
    trip = driver.run_until(lambda d: d.world.energy >= 1000, limit=60)
    for step in trip:
        assert step.motor_goal in ("power_monitor", "collision_avoidance")
        assert step.decision.suspended == {"transport"}
        assert not step.decision.switched
        assert step.states["transport"] == GoalState.SUSPENDED
        assert step.states["power_monitor"] == GoalState.ACTIVE
    docked = [step for step in trip if step.position == layout.terminal_c]
    assert docked, "the robot never reached C"
    first_dock = trip.index(docked[0])
    assert trip[first_dock:] == docked  # once on C it stays until full
    assert all(step.motor_leaf == "dock" and step.decision.motor_action == STAY for step in docked)
    assert [step.info["charged"] for step in docked[:-1]] == [100] * (len(docked) - 1)
    assert docked[0].info["recharge"]
    after = driver.run(3)
    assert after[0].position == layout.terminal_c
    assert after[0].energy == 1000
    assert after[0].motor_goal == "transport"
    assert after[0].motor_leaf == resumed_leaf
    assert after[0].decision.suspended == frozenset()
    assert after[0].states["transport"] == GoalState.ACTIVE
    assert after[1].position != layout.terminal_c
    return trip, after


def test_energy_below_580_switches_to_power_monitor_which_docks_then_transport_resumes() -> None:
    layout = layout_of(LANE, "lane")
    driver = Driver(layout, seed=1)
    driver.set_energy(585)
    before = driver.run_until(lambda d: bool(d.steps) and d.steps[-1].energy == 580, limit=20)
    # Get Item at A (STAY costs nothing), then Goto B from 585 down to 581.
    assert [step.energy for step in before] == [585, 585, 584, 583, 582, 581, 580]
    assert all(step.motor_goal == "transport" for step in before[:-1])
    assert before[-2].motor_leaf == "goto_B"
    assert before[-1].motor_leaf == "goto_C"
    assert before[-1].carrying
    _charge_and_resume(driver, resumed_leaf="goto_B")
    driver.run_until(lambda d: d.world.deliveries == 1, limit=30)
    assert driver.steps[-1].info["delivered"]
    assert driver.steps[-1].gripper_leaf == "leave_item"


def test_a_switch_at_a_picks_in_parallel_and_transport_resumes_with_goto_b() -> None:
    layout = layout_of(LANE, "lane")
    driver = Driver(layout, seed=1)
    driver.set_energy(580)
    step = driver.step()
    assert step.position == layout.terminal_a
    assert step.motor_goal == "power_monitor"
    assert step.motor_leaf == "goto_C"
    assert step.gripper_leaf == "get_item"
    assert step.decision.gripper_action == PICK
    assert step.info["picked"]
    assert step.info["moved"]  # the PICK and the move toward C in one step
    assert step.decision.suspended == {"transport"}
    _charge_and_resume(driver, resumed_leaf="goto_B")


def test_a_switch_at_b_drops_in_parallel_and_transport_resumes_with_goto_a() -> None:
    layout = layout_of(LANE, "lane")
    driver = Driver(layout, seed=2)
    driver.run_until(lambda d: d.position == layout.terminal_b, limit=30)
    driver.set_energy(575)
    step = driver.step()
    assert step.carrying
    assert step.motor_goal == "power_monitor"
    assert step.gripper_leaf == "leave_item"
    assert step.decision.gripper_action == DROP
    assert step.info["delivered"]
    assert step.info["moved"]
    _charge_and_resume(driver, resumed_leaf="goto_A")


def test_on_the_way_to_c_an_obj_plus_within_two_cells_is_collected() -> None:
    layout = layout_of(ALCOVE, "alcove")
    plus = (0, 6)
    driver = Driver(layout, seed=1)
    driver.set_energy(580)
    driver.step()
    trip, _ = _charge_and_resume(driver, resumed_leaf="goto_B")
    collecting = [step for step in [driver.steps[0], *trip] if step.motor_leaf == "collect_plus"]
    assert collecting
    # It locks on at distance 2 (M-AI 1/3) and goes straight up the alcove.
    first = collecting[0]
    assert max(abs(first.position[0] - plus[0]), abs(first.position[1] - plus[1])) == 2
    assert first.indices["collect_plus"][2] == pytest.approx(1 / 3)
    touched = [step for step in trip if step.info["touched_plus"]]
    assert len(touched) == 1
    assert touched[0].motor_leaf == "collect_plus"
    energies = [step.energy for step in trip]
    index = trip.index(touched[0])
    assert energies[index + 1] == energies[index] + 10 - 1
    # Then Recharge again, to C.
    assert trip[index + 1].motor_leaf == "goto_C"


def test_at_full_energy_the_same_obj_plus_is_ignored() -> None:
    layout = layout_of(ALCOVE, "alcove")
    for seed in range(3):
        driver = Driver(layout, seed=seed)
        driver.run_until(lambda d: d.world.deliveries == 2, limit=80)
        steps = driver.steps
        noticed = [step for step in steps if step.indices["collect_plus"][2] > 0]
        assert noticed, "the lane passes the Obj+ at distance 2"
        assert max(step.indices["collect_plus"][2] for step in noticed) >= 1 / 3
        for step in noticed:
            assert step.priority("power_monitor") < step.priority("transport")
        assert all(step.motor_goal == "transport" for step in steps)
        assert not any(step.info["touched_plus"] for step in steps)


# --- moving objects -----------------------------------------------------------------------------


def _session(
    layout_text: str, mobj: MovingObject, seed: int, pretrain: int
) -> dict[str, np.ndarray]:
    layout = layout_of(layout_text, "crossing")
    world = WorldConfig(transport_commands=2)
    env = gym.make(ENV_ID, layout=layout, moving=[mobj], config=world)
    agent = AttentionalAgent(layout, value_maps_of(layout), world=world, seed=seed)
    result = run_session(env, agent, seed=seed, pretrain_steps=pretrain)
    assert result.summary["deliveries"] == 2
    assert result.trace is not None
    trace = result.trace.arrays()
    assert result.summary["collisions_mobj"] == int(trace["collisions_mobj"].sum())
    return trace


@pytest.mark.parametrize(
    ("ends", "seed"),
    [(((3, 7), (6, 7)), 0), (((1, 7), (4, 7)), 1), (((0, 7), (3, 7)), 17)],
)
def test_a_forward_model_trained_on_a_reversing_patrol_removes_the_collision(
    ends: tuple[Cell, Cell], seed: int
) -> None:
    # A vertical patrol that turns back on the lane A (3, 0) -> B (3, 14) or one row
    # off it. Untrained, the model expects constant velocity at the turn.
    mobj = MovingObject(1, patrol_path(*ends), start=5)
    untrained = _session(CROSSING, mobj, seed, pretrain=0)
    trained = _session(CROSSING, mobj, seed, pretrain=200)
    ids = list(trained["goal_ids"])
    avoidance = ids.index("collision_avoidance")
    assert untrained["collisions_mobj"].sum() >= 1
    assert trained["collisions_mobj"].sum() == 0
    # Collision-Avoidance wins the motor on the collision course, in both runs.
    assert (untrained["motor_goal"] == avoidance).any()
    assert (trained["motor_goal"] == avoidance).any()
    # The collision came when the robot acted on a wrong prediction: a surprise follows it.
    hit = int(np.nonzero(untrained["collisions_mobj"])[0][0])
    assert untrained["sensory_attention"][hit + 1, ids.index("avoid_mobj")] > 0


def test_pretraining_teaches_the_turn_of_a_patrol() -> None:
    layout = layout_of(CROSSING, "crossing")
    mobj = MovingObject(1, patrol_path((3, 7), (6, 7)), start=0)
    env = gym.make(ENV_ID, layout=layout, moving=[mobj])
    env.reset(seed=0)
    agent = AttentionalAgent(layout, value_maps_of(layout), seed=0)
    model = agent.forward_models.model(1)
    assert model.predict((3, 7), (-1, 0)) == (2, 7)  # constant velocity, off the path
    agent.pretrain(watch_moving_objects(env.unwrapped, 30, seed=0))  # type: ignore[arg-type]
    assert model.predict((3, 7), (-1, 0)) == (4, 7)  # it turns back
    assert model.predict((6, 7), (1, 0)) == (5, 7)
    assert model.predict((4, 7), (1, 0)) == (5, 7)
    assert model.predict((5, 7), (-1, 0)) == (4, 7)


def _danger(step: Step) -> float:
    return max(
        (danger_of_moving(step.decision.intended, cell) for cell in step.predicted()), default=0.0
    )


def _recharge_trip(energy: int) -> list[Step]:
    layout = layout_of(RECHARGE_TRIP, "trip")
    mobj = MovingObject(1, patrol_path((0, 4), (6, 4)), start=0)
    driver = Driver(layout, moving=[mobj], seed=1)
    driver.set_energy(energy)
    return driver.run_until(lambda d: d.position == layout.terminal_c, limit=40)


def test_on_a_recharge_trip_collision_avoidance_wins_unless_energy_is_near_depletion() -> None:
    # The robot leaves A for C (6, 12) at once; a vertical patrol crosses its way.
    # At 575 Power Monitor has (10/52 + 0.21) / 4 = 0.10: both warnings beat it.
    # At 250 it has (10/52 + 0.994) / 4 = 0.297: neither does (0.196, 0.112).
    for energy, winner in ((575, "collision_avoidance"), (250, "power_monitor")):
        trip = _recharge_trip(energy)
        assert trip[0].decision.switched
        clean = [
            step
            for step in trip
            if _danger(step) > 0
            and step.indices["avoid_mobj"][1] == 0
            and step.indices["avoid_mobj"][2] == pytest.approx(_danger(step))
        ]
        assert {round(_danger(step), 3) for step in clean} == {0.333, 0.667}
        for step in clean:
            assert step.motor_goal == winner, (energy, step)
        near = [step for step in clean if _danger(step) == pytest.approx(2 / 3)]
        assert near[0].priority("collision_avoidance") == pytest.approx(0.196, abs=5e-4)
        if winner == "power_monitor":
            assert near[0].priority("power_monitor") == pytest.approx(0.297, abs=1e-3)
            assert near[0].indices["power_monitor"][3] > 0.99
        else:
            assert near[0].priority("power_monitor") < 0.11
            assert near[0].indices["power_monitor"][3] == pytest.approx(
                4 * near[0].priority("power_monitor") - W_POWER
            )


# --- commitment --------------------------------------------------------------------------------


def _motor_goals(steps: list[Step]) -> str:
    letters = {"transport": "T", "power_monitor": "P", "collision_avoidance": "C"}
    return "".join(letters[step.motor_goal or ""] for step in steps)


def _alcove_session(commitment: bool) -> tuple[Driver, list[Step]]:
    layout = layout_of(ALCOVE, "alcove")
    driver = Driver(
        layout,
        seed=3,
        config=AgentConfig(commitment=commitment),
        world=WorldConfig(transport_commands=2),
    )
    driver.set_energy(582)
    while not driver.done:
        driver.step()
    return driver, driver.steps


def _energy_leaving_c(driver: Driver, steps: list[Step]) -> list[int]:
    """The energy with which the robot stood on the first cell after C, each time it left C."""
    c = driver.agent.layout.terminal_c
    return [
        after.energy
        for before, after in itertools.pairwise(steps)
        if before.position == c and after.position != c
    ]


def test_with_commitment_one_switch_and_a_full_battery() -> None:
    driver, steps = _alcove_session(commitment=True)
    goals = _motor_goals(steps)
    assert goals.count("TP") == 1 and goals.count("PT") == 1
    assert sum(step.decision.switched for step in steps) == 1
    assert any(step.info["touched_plus"] for step in steps)
    assert _energy_leaving_c(driver, steps) == [999]  # full, then one move


def test_without_commitment_transport_and_power_monitor_trade_the_motor() -> None:
    driver, steps = _alcove_session(commitment=False)
    goals = _motor_goals(steps)
    # The Obj+ lifts the energy by 10: Transport takes the motor back; three moves
    # later (580 again) Power Monitor takes it again; on C it lets go after one
    # charge (680 puts B-AI near 0.03), long before the battery is full.
    assert goals.count("TP") >= 2
    assert goals.count("PT") >= 2
    plus = next(i for i, step in enumerate(steps) if step.info["touched_plus"])
    assert steps[plus].motor_goal == "power_monitor"
    assert steps[plus + 1].motor_goal == "transport"
    assert steps[plus + 1].motor_leaf == "goto_B"
    back = next(i for i in range(plus + 1, len(steps)) if steps[i].motor_goal == "power_monitor")
    assert steps[back].energy == 580
    assert all(step.decision.suspended == frozenset() for step in steps)
    # A switch opens a Power Monitor episode, which Transport's next win closes: one
    # switch per run of Power Monitor steps, not one per step it holds the motor.
    switches = [i for i, step in enumerate(steps) if step.decision.switched]
    assert len(switches) == goals.count("TP") >= 2
    assert all(steps[i - 1].motor_goal == "transport" for i in switches)
    leaving = _energy_leaving_c(driver, steps)
    assert leaving and max(leaving) < 700


def test_a_surprise_while_docked_does_not_move_the_robot_off_c() -> None:
    # A 3x3 loop east of C (4, 7) turns every other step: its turns surprise the
    # forward model (S-AI 0.5), which lifts Collision-Avoidance above a nearly full
    # Power Monitor. Nothing is predicted to hit C, so the dodge has nothing to dodge:
    # the robot stays docked until full.
    layout = layout_of(LANE, "lane")
    mobj = MovingObject(1, loop_path((2, 8), (4, 10)), start=0)
    driver = Driver(layout, moving=[mobj], seed=1)
    driver.set_energy(580)
    driver.run_until(lambda d: d.position == layout.terminal_c, limit=40)
    docked = driver.run_until(lambda d: d.world.energy >= 1000, limit=10)
    assert any(step.motor_goal == "collision_avoidance" for step in docked)
    assert all(step.position == layout.terminal_c for step in docked)
    assert all(step.decision.motor_action == STAY for step in docked)
    assert driver.position == layout.terminal_c


def test_with_an_idle_cost_docking_still_ends_and_transport_resumes() -> None:
    # A docked STAY charges, then costs idle_cost: "full" allows for it (else the robot
    # would wait on C for ever with Transport suspended).
    layout = load_layout("fig2")
    world = WorldConfig(idle_cost=1)
    maps = value_maps_of(layout, world)
    env = gym.make(ENV_ID, layout=layout, config=world)
    result = run_session(env, AttentionalAgent(layout, maps, world=world, seed=0), seed=0)
    assert result.summary["outcome"] == "success"
    assert result.summary["recharges"] >= 1
