"""A trained PPO policy in the place of the arbitration rule (SPEC 5, the optional ``ppo`` row).

Schulman et al., "Proximal Policy Optimization Algorithms" (2017), as
Stable-Baselines3 implements it (Raffin et al., JMLR 22, 2021): one network
trained on the Gymnasium env's observation and reward, the deep-RL point of
reference. Here it acts through the agent, so that a session runs, is counted
and traced like every rule's: the Observer observes and the goals are
evaluated every step (their priorities go into the trace), but the policy
alone picks both actions, from the env's observation, greedily. The Move
primitive does not filter them: the policy was trained without it, and what
it learned to avoid is part of what is measured.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from attentional.agent.context import StepContext
from attentional.agent.goals import GoalsTree
from attentional.arbitration.base import ArbitrationRule, Decision, whole_task_decision
from attentional.attentional_agent import AttentionalAgent
from attentional.baselines.policy import PpoPolicy, policy_input

PPO = "ppo"
"""The name of the PPO policy's row in the comparison and in traces."""


class PpoRule(ArbitrationRule):
    """The policy's greedy action for the step's observation (set by :class:`PpoAgent`).

    Args:
        policy: The trained policy.
        features: The network's input of the current step.
    """

    name = PPO

    def __init__(self, policy: PpoPolicy) -> None:
        self.policy = policy
        self.features: dict[str, np.ndarray] | None = None
        """The network's input of this step (:func:`policy_input` of the observation)."""

    def decide(self, tree: GoalsTree, ctx: StepContext) -> Decision:
        """Evaluate the goals (for the trace), then act from the policy."""
        if self.features is None:
            raise RuntimeError("PpoRule needs the step's observation (act through PpoAgent)")
        for goal in tree.plain:
            goal.evaluate(ctx)
        motor, gripper = self.policy.act(self.features)
        return whole_task_decision(tree, ctx, motor, gripper, "the PPO policy's greedy action")


class PpoAgent(AttentionalAgent):
    """The agent with a PPO policy for its rule; everything else as :class:`AttentionalAgent`.

    Args:
        layout: The static layout (the policy's).
        value_maps: The goals' value maps (they feed the goals' indices in the trace).
        policy: The trained policy.
        **kwargs: As for :class:`AttentionalAgent` (tree, config, world, seed); not ``rule``.
    """

    def __init__(
        self,
        layout: Any,
        value_maps: Mapping[str, np.ndarray],
        policy: PpoPolicy,
        **kwargs: Any,
    ) -> None:
        super().__init__(layout, value_maps, rule="attention", **kwargs)
        self.rule: PpoRule = PpoRule(policy)

    def act(self, observation: dict[str, Any]) -> tuple[np.ndarray, Decision]:
        """The policy's action for the observation (and the goals evaluated beside it)."""
        self.rule.features = policy_input(observation, self.layout, self.world)
        return super().act(observation)
