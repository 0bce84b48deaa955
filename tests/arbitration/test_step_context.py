"""No rule writes into the step's context: every rule decides the same on a context that
refuses every write, so no part of a step reads a field another part set in that step."""

from __future__ import annotations

import sys
from dataclasses import fields
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.agent.config import AgentConfig
from attentional.agent.context import StepContext
from attentional.arbitration import RULES
from attentional.attentional_agent import AttentionalAgent
from attentional.learning.joint import JOINT, JointConfig
from attentional.learning.joint_space import num_joint_states
from attentional.world.config import WorldConfig
from tests.agent.conftest import CROSSING, layout_of, value_maps_of

WORLD = WorldConfig(max_steps=150)


class SealedStepContext(StepContext):
    """A step context that raises on any write once it is made."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        object.__setattr__(self, "_sealed", True)

    def __setattr__(self, name: str, value: Any) -> None:
        if getattr(self, "_sealed", False):
            raise AttributeError(f"a rule wrote StepContext.{name} during a step")
        super().__setattr__(name, value)


def decisions(rule: str, sealed: bool, monkeypatch: pytest.MonkeyPatch) -> list[tuple[Any, ...]]:
    """Every decision of one session of ``rule`` on the crossing with 4 moving objects."""
    layout = layout_of(CROSSING, "crossing")
    value_maps = dict(value_maps_of(layout, WORLD))
    num_states = num_joint_states(layout, JointConfig())
    value_maps[JOINT] = np.random.default_rng(0).random((num_states, 27))
    if sealed:
        agent_module = sys.modules[AttentionalAgent.__module__]
        monkeypatch.setattr(agent_module, "StepContext", SealedStepContext)
    agent = AttentionalAgent(layout, value_maps, config=AgentConfig(rule=rule), world=WORLD, seed=3)
    env = gym.make(ENV_ID, layout=layout, moving=4, config=WORLD)
    observation, _ = env.reset(seed=3)
    found = []
    done = False
    while not done:
        action, decision = agent.act(observation)
        found.append(
            (*action.tolist(), decision.motor_leaf, decision.gripper_leaf, decision.intended)
        )
        observation, _, terminated, truncated, _ = env.step(action)
        done = terminated or truncated
    monkeypatch.undo()
    return found


def test_the_sealed_context_refuses_a_write_and_so_does_its_intention() -> None:
    ctx = SealedStepContext(*(None for _ in fields(StepContext)[:7]))
    with pytest.raises(AttributeError, match=r"wrote StepContext\.intended"):
        ctx.intended = (0, 0)
    avoid_ctx = ctx.with_intention((1, 2), None)
    assert isinstance(avoid_ctx, SealedStepContext)
    assert (avoid_ctx.intended, ctx.intended) == ((1, 2), None)
    with pytest.raises(AttributeError, match=r"wrote StepContext\.guide"):
        avoid_ctx.guide = np.zeros(9)


@pytest.mark.parametrize("rule", sorted(RULES))
def test_every_rule_decides_the_same_on_a_sealed_context(
    rule: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    plain = decisions(rule, sealed=False, monkeypatch=monkeypatch)
    sealed = decisions(rule, sealed=True, monkeypatch=monkeypatch)
    assert sealed == plain
    assert len(plain) == WORLD.max_steps
    # The avoid goals saw a c' other than the robot's cell: the context they got carried it.
    assert any(intended != plain[0][-1] for *_, intended in plain)
