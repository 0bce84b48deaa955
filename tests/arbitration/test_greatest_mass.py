"""``greatest_mass``: the move of largest weighted sum, a compromise no goal picks alone."""

from __future__ import annotations

import numpy as np
import pytest

from attentional.agent.attention import boundary_attention
from attentional.agent.config import AgentConfig
from attentional.attentional_agent import AttentionalAgent
from tests.agent.conftest import LANE, SE, W_POWER, W_TRANSPORT, E, S, layout_of, value_maps_of
from tests.arbitration.conftest import constant_map, decide, percept, zero_avoid_maps

GOTO_B = {E: 1.0, SE: 0.7}
"""Transport's map: east, or else south-east."""
GOTO_C = {S: 1.9, SE: 0.7}
"""Power Monitor's map: south, or else south-east."""


def _agent(rule: str, scale_b: float = 1.0) -> AttentionalAgent:
    layout = layout_of(LANE, "lane")
    value_maps = {
        **zero_avoid_maps(value_maps_of(layout)),
        "goto_B": scale_b * constant_map(layout, GOTO_B),
        "goto_C": constant_map(layout, GOTO_C),
    }
    return AttentionalAgent(layout, value_maps, config=AgentConfig(rule=rule), seed=0)


def _drive(agent: AttentionalAgent, energy: int) -> float:
    return boundary_attention(float(agent.value_maps["energy"][energy, 0]))


def test_the_weighted_sum_picks_a_compromise_that_no_single_goal_would() -> None:
    agent = _agent("greatest_mass")
    drive = _drive(agent, 100)  # 0.99972
    decision, _, _ = decide(agent, percept((2, 7), energy=100, carrying=True))
    # Worked by hand: E 20/52 = 0.385; S 10/52 * 0.9997 * 1.9 = 0.365;
    # SE 0.7 * (20/52 + 10/52 * 0.9997) = 0.404. Alone, goto_B picks E and goto_C picks S;
    # an unweighted sum (E 1, S 1.9, SE 1.4) would pick S.
    sums = {
        E: W_TRANSPORT * GOTO_B[E],
        S: W_POWER * drive * GOTO_C[S],
        SE: W_TRANSPORT * GOTO_B[SE] + W_POWER * drive * GOTO_C[SE],
    }
    assert sums[E] == pytest.approx(0.3846, abs=1e-4)
    assert sums[S] == pytest.approx(0.3653, abs=1e-4)
    assert sums[SE] == pytest.approx(0.4038, abs=1e-4)
    assert decision.motor_action == SE
    assert max(GOTO_B, key=GOTO_B.__getitem__) == E and max(GOTO_C, key=GOTO_C.__getitem__) == S
    # The acting leaf recorded is the one whose term pulls hardest toward SE: goto_B's 0.269.
    assert decision.motor_goal == "transport" and decision.motor_leaf == "goto_B"
    assert decision.intended == (3, 8)


def test_without_a_drive_power_monitor_weighs_nothing() -> None:
    decision, _, _ = decide(_agent("greatest_mass"), percept((2, 7), energy=1000, carrying=True))
    assert decision.motor_action == E  # 0.385 against SE's 0.269 + 0.00001


@pytest.mark.parametrize(("rule", "unscaled", "scaled"), [
    # Raw: with goto_B x 10, E = 3.85 beats SE = 2.69 + 0.13: the compromise is lost.
    ("greatest_mass", SE, E),
    # Normalised: goto_B / 1, goto_C / 1.9 before weighing: E 0.385, SE 0.269 + 0.071 = 0.340,
    # S 0.192; and goto_B x 10 is divided by 10 again, so the choice does not move.
    ("greatest_mass_norm", E, E),
])
def test_a_reward_scale_mismatch_moves_the_raw_sum_not_the_normalised_one(
    rule: str, unscaled: int, scaled: int
) -> None:
    at = percept((2, 7), energy=100, carrying=True)
    assert decide(_agent(rule), at)[0].motor_action == unscaled
    assert decide(_agent(rule, scale_b=10.0), at)[0].motor_action == scaled


def test_the_normalised_sum_divides_each_map_by_its_largest_absolute_value() -> None:
    agent = _agent("greatest_mass_norm", scale_b=10.0)
    _, tree, ctx = decide(agent, percept((2, 7), energy=100, carrying=True))
    from attentional.arbitration.candidates import candidates_of

    found = {c.leaf.id: c for c in candidates_of(tree, ctx, tree.plain)}
    scale = agent.rule.scale  # type: ignore[attr-defined]
    assert scale(found["goto_B"], ctx) == pytest.approx(1 / 10.0)
    assert scale(found["goto_C"], ctx) == pytest.approx(1 / 1.9)
    assert np.abs(agent.value_maps["goto_B"]).max() == 10.0


def test_the_largest_values_are_taken_once_when_the_agent_is_built() -> None:
    agent = _agent("greatest_mass_norm", scale_b=10.0)
    largest = agent.rule._largest  # type: ignore[attr-defined]
    assert largest["goto_B"] == 10.0 and largest["goto_C"] == pytest.approx(1.9)
    assert set(largest) == set(agent.value_maps)
    with pytest.raises(AttributeError):
        agent.value_maps = {}  # type: ignore[misc]
