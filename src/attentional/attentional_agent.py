"""The Attentional Agent: observe, then let an arbitration rule decide (SPEC 3).

It is a client of the Gymnasium environment: :meth:`AttentionalAgent.act`
takes the env's observation and returns the env's action with the whole
decision; it also knows the static layout its value maps were trained on.
Which goal acts is the business of its arbitration rule
(:mod:`attentional.arbitration`; the paper's competition by default).

It sits above both of its halves: the goals and the parts they read
(:mod:`attentional.agent`) and the rules that make them compete
(:mod:`attentional.arbitration`, which imports the goals); the agent's parts
never import a rule (``tests/test_imports.py``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from attentional.agent.conditions import Situation, need_full_levels
from attentional.agent.config import AgentConfig
from attentional.agent.context import StepContext
from attentional.agent.forward_models import ForwardModelBank, LearningRule
from attentional.agent.goals import Goal, GoalsTree
from attentional.agent.needs import with_needs
from attentional.agent.observer import Observer
from attentional.agent.required_maps import check_value_maps
from attentional.agent.route_planning import HazardCache
from attentional.agent.tree import TreeSpec, load_tree
from attentional.arbitration import Decision, make_rule
from attentional.errors import InputError
from attentional.world.config import WorldConfig
from attentional.world.grid import Cell, moves
from attentional.world.layout import Layout, check_stations

AGENT_STREAM = 1
"""Spawn key of the agent's stream of a seed (the world's is the seed itself)."""
WATCH_STREAM = 2
"""Spawn key of the forward-model pre-training watch's stream of a seed."""


def agent_stream(seed: int) -> np.random.SeedSequence:
    """The agent's own seed sequence for a session seed (STYLE 2: a stream per part)."""
    return np.random.SeedSequence(seed, spawn_key=(AGENT_STREAM,))


class AttentionalAgent:
    """The agent of the paper's section 3 over a goals tree with value maps.

    Args:
        layout: The static layout its value maps were trained on.
        value_maps: Q tables by value-map name (``goto_A``, ..., ``energy``, and the maps of
            ``world.needs``: each need's boundary map and the goto map to its station).
        tree: The goals tree description (the shipped one by default); a monitor is added
            to it for each need of ``world.needs`` that none of its goals watches
            (:func:`~attentional.agent.needs.with_needs`).
        config: The agent's settings.
        world: The world's settings it knows (connectivity, battery, commands, needs).
        seed: Seed of its generator (tie-breaking). An int gives the agent's own
            stream of that seed (:func:`agent_stream`), independent of the world's,
            which ``env.reset(seed=...)`` draws from the same number.
        rule: The arbitration rule's name (:data:`attentional.arbitration.RULES`); None:
            the config's ``rule`` (``"attention"`` by default).

    Raises:
        InputError: If the rule is unknown, a value map that the rule or one of its goals
            reads is missing or has the wrong shape, the layout lacks a need's station,
            the tree cannot take the needs' monitors, or the priority rule's need settings
            do not fit the world (:meth:`AgentConfig.priority_fault`).
    """

    def __init__(
        self,
        layout: Layout,
        value_maps: Mapping[str, np.ndarray],
        tree: TreeSpec | None = None,
        config: AgentConfig | None = None,
        world: WorldConfig | None = None,
        seed: int | np.random.SeedSequence = 0,
        rule: str | None = None,
    ) -> None:
        self.layout = layout
        self._value_maps: Mapping[str, np.ndarray] = dict(value_maps)  # its own, not replaced
        self.config = config if config is not None else AgentConfig()
        self.world = world if world is not None else WorldConfig()
        check_stations(layout, tuple(need.station for need in self.world.needs))
        fault = self.config.priority_fault(self.world)
        if fault is not None:
            raise InputError(f"agent.{fault[0]}", fault[1])
        self.tree_spec = with_needs(tree if tree is not None else load_tree(), self.world)
        self.moves = moves(self.world.connectivity)
        self.rng = np.random.default_rng(agent_stream(seed) if isinstance(seed, int) else seed)
        self.rule = make_rule(rule if rule is not None else self.config.rule)
        self.tree = GoalsTree.build(self.tree_spec, self.world)
        self._need_full = need_full_levels(self.world)
        required = self.rule.required_value_maps(self.tree, layout, self.config, self.world)
        check_value_maps(required, value_maps)
        self.rule.bind(self.tree, value_maps, self.world)
        self._hazards: HazardCache = {}
        self.forward_models = ForwardModelBank(rule=LearningRule.of(self.config))
        # The learning modes that draw (random, uniform, far) draw from a stream of their own,
        # so that their draws do not shift the tie-breaking of the agent's stream: the modes'
        # routes stay paired.
        self._learning_rng = self.rng.spawn(1)[0]
        self.observer = self._new_observer()

    @property
    def value_maps(self) -> Mapping[str, np.ndarray]:
        """The value maps it acts with, by name (checked when it was built; not replaced)."""
        return self._value_maps

    @property
    def goals(self) -> list[Goal]:
        """Every goal, parents first, in description order."""
        return self.tree.goals

    def goal(self, goal_id: str) -> Goal:
        """The goal with this id."""
        return self.tree[goal_id]

    def reset(self) -> None:
        """Start a new session: fresh goals, observer and rule memory; forward models are kept."""
        self.tree = GoalsTree.build(self.tree_spec, self.world)
        self.observer = self._new_observer()
        self.rule.reset()

    def pretrain(self, watched: dict[int, list[Cell]]) -> None:
        """Forward-model learning from trajectories watched from outside (SPEC 3.5's option)."""
        self.forward_models.pretrain(watched)

    def act(self, observation: dict[str, Any]) -> tuple[np.ndarray, Decision]:
        """Choose ``(motor, gripper)`` for an observation of the environment.

        Observe (the Observer updates its estimate and the forward models), then
        the arbitration rule evaluates the goals and decides; then the goals tree
        remembers the selectors' choices and sets the goals' states.

        Returns:
            The action for ``env.step`` and the whole :class:`Decision` (who won each
            sub-space and why, and the percept it was made from), the way
            Stable-Baselines3's ``predict`` returns ``(action, state)``.
        """
        percept = self.observer.observe(observation)
        situation = Situation(
            percept,
            self.layout,
            self.world.max_energy,
            self.world.transport_commands,
            self.world.idle_cost,
            self._need_full,
        )
        ctx = StepContext(
            percept,
            situation,
            self.layout,
            self.moves,
            self.value_maps,
            self.config,
            self.rng,
            hazards=self._hazards,
            sensor_range=self.world.sensor_range,
        )
        decision = self.rule.decide(self.tree, ctx)
        self.tree.end_step((decision.motor_leaf, decision.gripper_leaf), decision.suspended)
        return decision.action, decision

    def _new_observer(self) -> Observer:
        return Observer(
            self.layout,
            self.forward_models,
            self._learning_rng,
            attention_range=self.config.attention_range,
            learning=self.config.fm_learning,
            novelty_threshold=self.config.fm_novelty_threshold,
        )
