"""The agent's own action indices in situations that produce SPEC 3.4's figures.

Where a run produces the situation, the numbers come from the agent's goals
after ``act``; the one situation a run cannot reach (an MObj predicted *into*
the intended cell, which the Move primitive never intends) is built as a
percept and evaluated through the goals tree.
"""

from __future__ import annotations

from collections.abc import Mapping
from importlib import resources

import numpy as np
import pytest

from attentional.agent.attention import boundary_attention, danger_of_moving
from attentional.agent.conditions import Situation
from attentional.agent.context import StepContext
from attentional.agent.goals import GoalState
from attentional.agent.observer import Percept, TrackedObject
from attentional.agent.tree import parse_tree
from attentional.attentional_agent import AttentionalAgent
from attentional.world.moving import MovingObject, patrol_path
from attentional.world.objects import CellKind
from tests.agent.conftest import (
    CROSSING,
    LANE,
    MINUS_LANE,
    SOBJ_LANE,
    W_AVOID,
    W_MINUS,
    W_MOBJ,
    W_POWER,
    W_SOBJ,
    W_TRANSPORT,
    Driver,
    Step,
    beeline_map,
    layout_of,
    value_maps_of,
)

IDLE_TRANSPORT = W_TRANSPORT / 4


def _boundary(maps: Mapping[str, np.ndarray], energy: int) -> float:
    return boundary_attention(float(maps["energy"][energy, 0]))


def test_idle_indices_at_the_start() -> None:
    layout = layout_of(LANE, "lane")
    driver = Driver(layout)
    step = driver.step()  # at A, full battery, nothing in range
    assert step.priority("transport") == pytest.approx(IDLE_TRANSPORT)
    assert step.priority("transport") == pytest.approx(0.0962, abs=1e-4)
    assert step.priority("collision_avoidance") == pytest.approx(W_AVOID / 4)
    boundary = _boundary(driver.agent.value_maps, 1000)
    assert boundary < 1e-4
    assert step.indices["power_monitor"] == pytest.approx(
        ((W_POWER + boundary) / 4, 0.0, 0.0, boundary)
    )
    # Only the current step of a sequence computes indices (SPEC 3.3).
    assert step.priority("get_item") == pytest.approx(IDLE_TRANSPORT)
    for resting in ("goto_A", "goto_B", "leave_item", "dock"):
        assert step.indices[resting] == (0.0, 0.0, 0.0, 0.0)
    assert step.priority("goto_C") == pytest.approx(W_POWER / 4)
    assert step.motor_goal == "transport"
    assert step.gripper_leaf == "get_item"


def test_power_monitor_takes_the_motor_at_580_as_its_b_ai_passes_0_192() -> None:
    layout = layout_of(LANE, "lane")
    driver = Driver(layout, seed=1)
    driver.set_energy(585)
    driver.run_until(lambda d: bool(d.steps) and d.steps[-1].energy == 580)
    before, at = driver.steps[-2], driver.steps[-1]
    maps = driver.agent.value_maps
    b_581, b_580 = _boundary(maps, 581), _boundary(maps, 580)
    assert b_581 < W_TRANSPORT - W_POWER < b_580  # 0.1915 < 0.1923 < 0.1947
    assert b_581 == pytest.approx(0.1915, abs=1e-3)
    assert b_580 == pytest.approx(0.1947, abs=1e-3)
    assert before.energy == 581
    assert before.motor_goal == "transport"
    assert before.priority("power_monitor") == pytest.approx((W_POWER + b_581) / 4)
    assert at.motor_goal == "power_monitor"
    assert at.motor_leaf == "goto_C"
    assert at.decision.switched
    assert at.priority("power_monitor") == pytest.approx((W_POWER + b_580) / 4)
    assert at.priority("power_monitor") > at.priority("transport") == pytest.approx(
        IDLE_TRANSPORT
    )
    assert all(step.motor_goal == "transport" for step in driver.steps[:-1])


def test_near_depletion_power_monitor_reaches_0_298() -> None:
    layout = layout_of(LANE, "lane")
    driver = Driver(layout)
    driver.set_energy(5)
    step = driver.step()
    boundary = _boundary(driver.agent.value_maps, 5)
    assert boundary == pytest.approx(1.0, abs=1e-4)
    assert step.indices["power_monitor"][3] == boundary
    assert step.priority("power_monitor") == pytest.approx(0.298, abs=5e-4)
    assert step.motor_goal == "power_monitor"
    assert step.decision.switched


def _danger(step: Step) -> float:
    return max(
        (danger_of_moving(step.decision.intended, cell) for cell in step.predicted()), default=0.0
    )


def _collision_avoidance(k: float) -> float:
    """CA with its Avoid MObj child alarmed at ``k`` and nothing else (SPEC 3.4)."""
    return (W_AVOID + k + (W_MOBJ + k) / 4) / 5


def test_collision_avoidance_rises_with_the_predicted_distance_to_the_intended_cell() -> None:
    # A vertical patrol across the lane A (3, 0) -> B (3, 14); it turns far from the lane.
    layout = layout_of(CROSSING, "crossing")
    mobj = MovingObject(1, patrol_path((0, 7), (6, 7)), start=0)
    seen = []
    for seed in (1, 2, 3):
        driver = Driver(layout, moving=[mobj], seed=seed)
        driver.run(60)
        for step in driver.steps:
            k = _danger(step)
            _, sensory, motor, _ = step.indices["avoid_mobj"]
            if k == 0.0 or sensory or motor != pytest.approx(k):
                continue  # a surprise or a decaying memory: not the clean figure
            seen.append(round(k, 3))
            assert step.priority("collision_avoidance") == pytest.approx(
                _collision_avoidance(k)
            )
            # 0.112 at distance 2, 0.196 at 1: either overtakes idle Transport.
            assert step.priority("transport") == pytest.approx(IDLE_TRANSPORT)
            assert step.motor_goal == "collision_avoidance"
            assert step.motor_leaf == "avoid_mobj"
    assert set(seen) == {0.333, 0.667}
    assert _collision_avoidance(1 / 3) == pytest.approx(0.112, abs=5e-4)
    assert _collision_avoidance(2 / 3) == pytest.approx(0.196, abs=5e-4)


def _context(agent: AttentionalAgent, percept: Percept, intended: tuple[int, int]) -> StepContext:
    situation = Situation(
        percept, agent.layout, agent.world.max_energy, agent.world.transport_commands
    )
    return StepContext(
        percept,
        situation,
        agent.layout,
        agent.moves,
        agent.value_maps,
        agent.config,
        agent.rng,
        intended=intended,
    )


@pytest.mark.parametrize(("distance", "expected"), [(0, 0.279), (1, 0.196), (2, 0.112)])
def test_collision_avoidance_of_a_built_percept(distance: int, expected: float) -> None:
    layout = layout_of(CROSSING, "crossing")
    agent = AttentionalAgent(layout, value_maps_of(layout), seed=0)
    # The agent at (3, 5) intends (3, 6); an MObj, well predicted, is to enter (3 - d, 6).
    mobj = TrackedObject(1, (1 - distance, 6), (1, 0), (3 - distance, 6), 0.0, True)
    percept = Percept(
        step=10,
        cell=(3, 5),
        energy=1000,
        carrying=True,
        deliveries=0,
        moving=(mobj,),
        new_static={kind: () for kind in (CellKind.SOBJ, CellKind.PLUS, CellKind.MINUS)},
        charged_plus=frozenset(),
    )
    goal = agent.goal("collision_avoidance")
    goal.evaluate(_context(agent, percept, intended=(3, 6)))
    assert goal.motor_attention == pytest.approx(1 - distance / 3)
    assert goal.priority == pytest.approx(expected, abs=5e-4)
    assert agent.goal("avoid_mobj").priority == pytest.approx(
        (W_MOBJ + 1 - distance / 3) / 4
    )
    assert goal.descend() is agent.goal("avoid_mobj")


@pytest.mark.parametrize(
    ("text", "leaf", "weight", "expected", "event"),
    [
        (SOBJ_LANE, "avoid_sobj", W_SOBJ, 0.274, "collisions_sobj"),
        (MINUS_LANE, "avoid_minus", W_MINUS, 0.270, "touched_minus"),
    ],
    ids=["sobj", "minus"],
)
def test_an_intended_move_into_a_hazard_is_taken_over_by_its_avoid_goal(
    text: str, leaf: str, weight: float, expected: float, event: str
) -> None:
    # Goto B acts with a map that heads straight along row 2, through (2, 4).
    layout = layout_of(text, leaf)
    hazard = (2, 4)
    maps = dict(value_maps_of(layout))
    maps["goto_B"] = beeline_map(layout, layout.terminal_b)
    for seed in range(3):
        driver = Driver(layout, value_maps=maps, seed=seed)
        driver.run_until(lambda d: d.world.deliveries == 1, limit=30)
        alarmed = [step for step in driver.steps if step.decision.intended == hazard]
        assert len(alarmed) == 1
        step = alarmed[0]
        assert step.position == (2, 3)
        assert step.motor_goal == "collision_avoidance"
        assert step.motor_leaf == leaf
        # Transport lost the motor but keeps its place (SPEC 3.2).
        assert step.states["transport"] == GoalState.SUSPENDED
        assert step.states["goto_B"] == GoalState.INACTIVE
        assert step.states["collision_avoidance"] == step.states[leaf] == GoalState.ACTIVE
        assert step.indices[leaf] == pytest.approx(((weight + 1) / 4, 0.0, 1.0, 0.0))
        assert step.priority("collision_avoidance") == pytest.approx(expected, abs=5e-4)
        assert step.priority("collision_avoidance") == pytest.approx(
            (W_AVOID + 1 + (weight + 1) / 4) / 5
        )
        assert all(not s.info[event] for s in driver.steps)
        assert hazard not in [s.position for s in driver.steps]
        # The avoid goal's M-AI decays by half a step: it holds the motor while it is
        # above idle Transport, then lets Goto B go on.
        after = driver.steps[driver.steps.index(step) + 1]
        assert after.indices[leaf][2] == pytest.approx(0.5)


def test_a_static_object_in_range_at_the_start_is_novel_once_then_decays() -> None:
    # An SObj two cells east of A (2, 0): in range (distance 2) when first seen.
    text = "....#\n.....\nA.#..\n.....\n...BC\n"
    layout = layout_of(text, "novel")
    driver = Driver(layout)
    steps = driver.run(6)
    sensory = [step.indices["avoid_sobj"][1] for step in steps]
    assert sensory == pytest.approx([1.0, 0.5, 0.25, 0.125, 0.0625, 0.0])
    first = steps[0]
    leaf = (W_SOBJ + 1.0) / 4
    assert first.priority("avoid_sobj") == pytest.approx(leaf)
    assert first.priority("collision_avoidance") == pytest.approx((W_AVOID + leaf) / 5)
    # (0, 4) was first seen at distance 4: never novel.
    assert all(step.motor_goal == "transport" for step in steps)


def test_an_mobj_in_range_at_the_start_is_novel_for_avoid_mobj_and_goto_c() -> None:
    layout = layout_of(LANE, "lane")
    mobj = MovingObject(1, ((1, 2), (1, 2)), start=0)  # it stays put two cells from A
    driver = Driver(layout, moving=[mobj])
    first = driver.step()
    boundary = _boundary(driver.agent.value_maps, 1000)
    leaf = (W_POWER + 1.0) / 4  # Goto C: the route planner's surprise
    recharge = (W_POWER + leaf) / 5
    assert first.indices["goto_C"] == pytest.approx((leaf, 1.0, 0.0, 0.0))
    assert first.priority("recharge") == pytest.approx(recharge)
    assert first.priority("power_monitor") == pytest.approx(
        (W_POWER + boundary + recharge) / 5
    )
    assert first.indices["avoid_mobj"] == pytest.approx(((W_MOBJ + 1.0) / 4, 1.0, 0.0, 0.0))
    # Get Item watches nothing: Transport stays idle and wins.
    assert first.priority("transport") == pytest.approx(IDLE_TRANSPORT)
    assert first.motor_goal == "transport"
    # It was seen, did not move as "stays put" predicts: no more surprise.
    assert driver.step().indices["avoid_mobj"][1] == pytest.approx(0.5)


def _tied_tree(tie_order: str) -> str:
    """The shipped tree with Power Monitor worth 20 and the given tie order."""
    source = resources.files("attentional.data").joinpath("goals.toml").read_text("utf-8")
    line = "value = 10                          # point C: +10"
    assert line in source
    source = source.replace(line, "value = 20")
    return source.replace(
        'tie_order = ["collision_avoidance", "power_monitor", "transport"]', tie_order
    )


@pytest.mark.parametrize(
    ("tie_order", "winner"),
    [
        ('tie_order = ["collision_avoidance", "power_monitor", "transport"]', "power_monitor"),
        ('tie_order = ["collision_avoidance", "transport", "power_monitor"]', "transport"),
    ],
)
def test_ties_between_top_level_goals_follow_the_tie_order(tie_order: str, winner: str) -> None:
    # Power Monitor worth 20 like Transport, and an energy map with B-AI exactly 0:
    # both have ActInd (20/62) / 4.
    layout = layout_of(LANE, "lane")
    maps = dict(value_maps_of(layout))
    maps["energy"] = np.full_like(maps["energy"], 1000.0)
    tree = parse_tree(_tied_tree(tie_order))
    driver = Driver(layout, value_maps=maps, tree=tree)
    driver.step()  # Get Item at A: Transport offers STAY
    step = driver.step()
    assert step.priority("power_monitor") == step.priority("transport")
    assert step.priority("transport") == pytest.approx(20 / 62 / 4)
    assert step.motor_goal == winner
