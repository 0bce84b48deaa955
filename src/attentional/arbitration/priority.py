"""Priority: a fixed order of goals, the first whose condition holds takes the motor.

Brooks, "A robust layered control system for a mobile robot" (IEEE Journal of
Robotics and Automation 2(1), 1986): a higher layer subsumes the ones below
when it has something to do; the same as a behaviour tree's fallback selector
(py_trees ``composites.Selector``); SPEC 5. In order: an avoid leaf when the
cell the next goal intends is predicted unsafe; else a homeostatic goal (Power
Monitor) when the level of the variable it watches (the energy) is below
``agent.priority_low_energy`` of its capacity (0.58 of ``world.max_energy``), and
then until that goal is satisfied at its station (docked full); else Transport.

In a world with needs beside energy (``world.needs``), each need's monitor is
such a goal too: its threshold is its share of ``agent.priority_low_needs``
(``priority_low_energy``'s when that is empty) of the need's capacity, and when
several are low at once the first in ``agent.priority_order`` (energy, then
``world.needs`` in order, by default) is served, until it is full at its station.

*Unsafe* (checked in this order, each handled by the first avoid leaf of its
kind in the tree): an MObj predicted within 1 cell of ``c'`` (never at a
terminal or a need's station, where MObjs do not go), an SObj or the border, an Obj-. The avoid
leaf acts with its own map, ties broken by the next goal's values (SPEC 3.4).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from attentional.agent.behaviours import AvoidMinus, AvoidMobj, AvoidSobj, Behaviour
from attentional.agent.config import AgentConfig
from attentional.agent.context import StepContext
from attentional.agent.goals import Goal, GoalsTree, LeafGoal
from attentional.agent.route_planning import is_terminal_cell
from attentional.arbitration.base import (
    ArbitrationRule,
    Decision,
    PowerEpisodes,
    decision_of,
    gripper_winner,
    guide_of,
    motor_action_of,
    motor_values_of,
)
from attentional.world.config import WorldConfig
from attentional.world.grid import Cell, distance
from attentional.world.objects import CellKind

UNSAFE_DISTANCE = 1
"""An MObj predicted this close (Chebyshev) to ``c'`` makes it unsafe [SPEC 5]."""


class PriorityRule(ArbitrationRule):
    """Subsumption over the goals: avoid, then a homeostatic goal when low, then Transport."""

    name = "priority"

    def __init__(self) -> None:
        self.restoring: str | None = None
        """The homeostatic goal that holds the motor until it is satisfied at its station."""
        self.episodes = PowerEpisodes()
        self.capacity: dict[str, int] = {}
        """Each homeostatic goal's capacity in a world (:meth:`bind`)."""
        self.world = WorldConfig()
        """The world the agent acts in (:meth:`bind`)."""
        self._order: tuple[AgentConfig, list[tuple[str, float]]] | None = None
        """For the agent's settings: the homeostatic goals' ids in serving order, with their
        thresholds (a new session builds the same goals again)."""

    def bind(
        self, tree: GoalsTree, value_maps: Mapping[str, np.ndarray], world: WorldConfig
    ) -> None:
        """Each homeostatic goal's capacity: its threshold is a share of it."""
        self.world = world
        self.capacity = {
            goal.id: goal.internal_variable.capacity(world)
            for goal in tree.homeostatic
            if goal.internal_variable is not None
        }

    def serving_order(self, tree: GoalsTree, config: AgentConfig) -> list[tuple[str, float]]:
        """The homeostatic goals' ids in the order they are served, each with its threshold.

        The threshold is the goal's share (``priority_low_energy`` for the energy, the
        need's of ``priority_low_needs``) of its capacity; the order is
        ``priority_order``'s (energy, then ``world.needs``, by default), goals watching
        the same need in description order.
        """
        if self._order is not None and self._order[0] is config:
            return self._order[1]
        shares = config.priority_shares(self.world)
        rank = config.priority_rank(self.world)
        order = []
        for goal in tree.homeostatic:
            variable = goal.internal_variable
            assert variable is not None, "a homeostatic goal watches a variable"
            threshold = round(shares[variable.name] * self.capacity[goal.id], 9)
            order.append((rank[variable.name], goal.id, threshold))
        order.sort(key=lambda item: item[0])
        served = [(goal_id, threshold) for _, goal_id, threshold in order]
        self._order = (config, served)
        return served

    def reset(self) -> None:
        """Nothing being restored, no episode open."""
        self.restoring = None
        self.episodes.reset()

    def decide(self, tree: GoalsTree, ctx: StepContext) -> Decision:
        """One step: the next goal, its ``c'``, then an avoid leaf if ``c'`` is unsafe."""
        for goal in tree.plain:
            goal.evaluate(ctx)
        situation = ctx.situation
        if self.restoring is not None:
            held_by = tree[self.restoring]
            if held_by.is_at_its_station(situation) and held_by.is_satisfied(situation):
                self.restoring = None
        if self.restoring is None:
            for goal_id, threshold in self.serving_order(tree, ctx.config):
                goal = tree[goal_id]
                if not goal.is_finished and goal.level(ctx.percept) < threshold:
                    self.restoring = goal.id
                    break
        restoring = tree[self.restoring] if self.restoring is not None else None
        others = sorted(
            (g for g in tree.plain if not g.is_homeostatic and not g.is_finished),
            key=lambda g: tree.tie_rank[g.id],
        )
        next_goal: Goal | None = restoring
        if next_goal is None:
            next_goal = others[0] if others else next(iter(tree.homeostatic), None)
        leaf = next_goal.descend() if next_goal is not None else None
        motor = motor_action_of(leaf, ctx)
        intended, guide = ctx.percept.cell, None
        if leaf is not None:
            intended = leaf.behaviour.intended_cell(ctx, motor)
            guide = guide_of(motor_values_of(leaf, ctx), motor, len(ctx.moves))
        avoid_ctx = ctx.with_intention(intended, guide)
        for goal in tree.avoiding:
            goal.evaluate(avoid_ctx)

        winner, reason = next_goal, "next in order"
        if restoring is not None and restoring.internal_variable is not None:
            variable = restoring.internal_variable
            reason = f"{variable.name} low: {variable.restoring}"
        avoider = self._avoid_leaf(tree, ctx, intended)
        if avoider is not None:
            leaf, reason = avoider
            motor = motor_action_of(leaf, avoid_ctx)
            winner = tree.top_of(leaf)

        gripper = gripper_winner(tree)
        held = frozenset(g.id for g in others) if restoring is not None else frozenset()
        switched = self.episodes.update(tree, winner.id if winner is not None else None, ctx)
        return decision_of(ctx, intended, motor, winner, leaf, gripper, switched, held, reason)

    def _avoid_leaf(
        self, tree: GoalsTree, ctx: StepContext, intended: Cell
    ) -> tuple[LeafGoal, str] | None:
        """The avoid leaf for the first hazard that makes ``intended`` unsafe, if any."""
        layout = ctx.layout
        checks: list[tuple[type[Behaviour], bool, str]] = [
            (
                AvoidMobj,
                not is_terminal_cell(layout, intended)
                and any(
                    distance(intended, obj.predicted_next) <= UNSAFE_DISTANCE
                    for obj in ctx.percept.moving
                ),
                "an MObj is predicted next to the intended cell",
            ),
            (AvoidSobj, layout.is_blocked(intended), "the intended cell is an SObj or the border"),
            (
                AvoidMinus,
                layout.in_bounds(intended) and layout.kind_at(intended) == CellKind.MINUS,
                "the intended cell is an Obj-",
            ),
        ]
        leaves = [leaf for goal in tree.avoiding for leaf in goal.leaves()]
        for kind, unsafe, why in checks:
            if not unsafe:
                continue
            for leaf in leaves:
                if isinstance(leaf.behaviour, kind) and not leaf.is_finished:
                    return leaf, why
        return None

