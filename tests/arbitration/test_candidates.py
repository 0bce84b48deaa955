"""What the value-comparing rules share: candidates, drive, STAY offers, switches (SPEC 5)."""

from __future__ import annotations

import numpy as np
import pytest

from attentional.agent.attention import boundary_attention
from attentional.agent.config import AgentConfig
from attentional.agent.goals import GoalsTree
from attentional.agent.observer import Percept, TrackedObject
from attentional.agent.tree import load_tree
from attentional.arbitration.base import PowerEpisodes
from attentional.arbitration.candidates import Candidate, candidates_of, drive_of, goal_reward
from attentional.attentional_agent import AttentionalAgent
from tests.agent.conftest import LANE, STAY, layout_of, value_maps_of
from tests.arbitration.conftest import context, decide, percept

OPEN_9X13 = """\
.............
.............
.............
.............
A.....-.....B
.............
.............
.............
.#....C......
"""
"""A (4, 0), B (4, 12), C (8, 6); an Obj- at (4, 6), an SObj at (8, 1)."""

OPEN_13X13 = "\n".join(
    ["." * 13] * 6 + ["A" + "." * 11 + "B"] + ["." * 13] * 5 + ["......C.....#", ""]
)
"""A (6, 0), B (6, 12), C (12, 6) and an SObj at (12, 12); the centre is 7 from the border."""


def _candidates(text: str, seen: Percept) -> dict[str, Candidate]:
    layout = layout_of(text)
    agent = AttentionalAgent(layout, value_maps_of(layout), config=AgentConfig(rule="top_q"))
    _, tree, ctx = decide(agent, seen)
    found = candidates_of(tree, ctx, tree.top)
    return {c.leaf.id: c for c in found}


def test_at_a_transport_offers_stay_at_its_reward_and_power_monitor_its_map() -> None:
    found = _candidates(LANE, percept((2, 0), energy=1000))
    assert sorted(found) == ["avoid_sobj", "get_item", "goto_C"]  # the border is in sight
    get_item = found["get_item"]
    assert get_item.value_map is None
    assert get_item.values.tolist() == [20.0] + [0.0] * 8
    goto_c = found["goto_C"]
    assert goto_c.value_map == "goto_C"
    assert goto_c.drive == pytest.approx(boundary_attention(9.806993141830757), rel=1e-6)
    assert found["avoid_sobj"].drive == 1.0 and get_item.drive == 1.0


def test_dock_offers_ten_while_not_full_and_nothing_when_full() -> None:
    layout = layout_of(LANE)
    at_c = layout.terminal_c
    low = _candidates(LANE, percept(at_c, energy=400))
    assert low["dock"].values.tolist() == [10.0] + [0.0] * 8
    full = _candidates(LANE, percept(at_c, energy=1000))
    assert full["dock"].values.tolist() == [0.0] * 9


def test_an_avoid_leaf_is_a_candidate_when_its_hazard_is_in_sensor_range() -> None:
    # Sensor range 5: the Obj- at (4, 6) is seen from column 1 on, not from column 0.
    assert "avoid_minus" not in _candidates(OPEN_9X13, percept((4, 0)))
    assert "avoid_minus" in _candidates(OPEN_9X13, percept((4, 1)))
    # From (6, 6) the border is 7 away and the SObj 6; from (7, 7) the SObj is 5 away.
    assert "avoid_sobj" not in _candidates(OPEN_13X13, percept((6, 6)))
    assert "avoid_sobj" in _candidates(OPEN_13X13, percept((7, 7)))
    assert "avoid_sobj" in _candidates(OPEN_13X13, percept((6, 1)))  # the border
    mobj = TrackedObject(7, (0, 12), (0, -1), (0, 11), 0.0, False)
    assert "avoid_mobj" not in _candidates(OPEN_9X13, percept((2, 6)))
    assert "avoid_mobj" in _candidates(OPEN_9X13, percept((2, 6), moving=[mobj]))


def test_candidates_come_in_the_tie_order_with_the_moves_the_move_primitive_allows() -> None:
    mobj = TrackedObject(7, (1, 9), (1, 0), (2, 9), 0.0, True)
    found = _candidates(OPEN_9X13, percept((2, 8), carrying=True, moving=[mobj]))
    assert list(found) == ["avoid_mobj", "avoid_sobj", "avoid_minus", "goto_C", "goto_B"]
    east = 3
    assert east not in found["goto_B"].allowed  # (2, 9) is predicted occupied
    assert STAY in found["goto_B"].allowed


def test_the_reward_a_leaf_offers_is_its_nearest_valued_ancestor() -> None:
    tree = GoalsTree.build(load_tree())
    assert goal_reward(tree["get_item"]) == goal_reward(tree["leave_item"]) == 20.0
    assert goal_reward(tree["dock"]) == 10.0
    assert goal_reward(tree["avoid_minus"]) == 1.0
    assert drive_of(tree["transport"]) == 1.0


def test_a_switch_opens_one_episode_closed_when_transport_wins_again() -> None:
    layout = layout_of(LANE)
    agent = AttentionalAgent(layout, value_maps_of(layout))
    tree = GoalsTree.build(agent.tree_spec)
    ctx = context(agent, percept((2, 3)))
    power = tree["power_monitor"]
    episodes = PowerEpisodes()
    power.boundary_attention = 0.3
    winners = ["power_monitor", "power_monitor", "collision_avoidance", "transport"]
    winners += ["power_monitor", "transport"]
    assert [episodes.update(tree, w, ctx) for w in winners] == [
        True, False, False, False, True, False
    ]
    power.boundary_attention = 0.05  # not above switch_min_boundary: no switch
    assert not episodes.update(tree, "power_monitor", ctx)
    assert not episodes.update(tree, None, ctx)
    assert np.isclose(ctx.config.switch_min_boundary, 0.05)


@pytest.mark.parametrize(
    ("move_filter", "goto_refuses", "avoid_refuses"),
    [("all", True, True), ("goto", True, False), ("none", False, False)],
)
def test_the_move_primitive_of_a_candidate_follows_move_filter(
    move_filter: str, goto_refuses: bool, avoid_refuses: bool
) -> None:
    layout = layout_of(OPEN_9X13)
    config = AgentConfig(rule="top_q", move_filter=move_filter)  # type: ignore[arg-type]
    agent = AttentionalAgent(layout, value_maps_of(layout), config=config)
    mobj = TrackedObject(7, (1, 9), (1, 0), (2, 9), 0.0, True)
    _, tree, ctx = decide(agent, percept((2, 8), carrying=True, moving=[mobj]))
    found = {c.leaf.id: c for c in candidates_of(tree, ctx, tree.top)}
    east = 3
    assert (east not in found["goto_B"].allowed) == goto_refuses
    assert (east not in found["avoid_mobj"].allowed) == avoid_refuses
