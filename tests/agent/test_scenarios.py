"""Scenario tests on tiny hand-made maps (issue 4, "What it must show"), asserting each step.

Each scenario runs the agent through the Gymnasium env with the layout's exact
maps (:class:`tests.agent.conftest.Driver`); where a scenario needs a low battery,
the energy is set in the world and in the observation between two steps.
"""

from __future__ import annotations

from attentional.world.moving import MovingObject, loop_path
from tests.agent.conftest import LANE, STAY, Driver, layout_of


def test_a_surprise_while_docked_does_not_move_the_robot_off_c() -> None:
    # A 2x3 loop east of C (4, 7) turns every step or two: its turns surprise the forward
    # model (S-AI 0.5), which lifts Collision-Avoidance above a nearly full Power Monitor.
    # Nothing is predicted to hit C (terminals are never entered), so the dodge has
    # nothing to dodge: the robot stays docked until full.
    layout = layout_of(LANE, "lane")
    mobj = MovingObject(1, loop_path((2, 8), (4, 10)), start=0)
    driver = Driver(layout, moving=[mobj], seed=1)
    driver.set_energy(580)
    driver.run_until(lambda d: d.position == layout.terminal_c, limit=40)
    docked = driver.run_until(lambda d: d.world.energy >= 1000, limit=10)
    assert any(step.motor_goal == "collision_avoidance" for step in docked)
    assert all(step.position == layout.terminal_c for step in docked)
    assert all(step.decision.motor == STAY for step in docked)
    assert driver.position == layout.terminal_c
