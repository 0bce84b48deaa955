"""Goals at run time: states, the Monitor, attention with decay, and eq. (1) bottom-up.

A :class:`Goal` is built from a :class:`~attentional.agent.tree.GoalSpec`.
Composites (sequence, selector) have children; leaves carry a
:class:`~attentional.agent.behaviours.Behaviour` with their modules.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from enum import Enum

from attentional.agent.attention import action_index, boundary_attention, decayed
from attentional.agent.behaviours import BEHAVIOURS, Behaviour
from attentional.agent.conditions import Compiled, compile_conditions, holds
from attentional.agent.context import StepContext
from attentional.agent.tree import GoalSpec, TreeSpec


class GoalState(Enum):
    """Where a goal stands (SPEC 3.2)."""

    INACTIVE = "inactive"
    """Not on the path that acts this step."""
    ACTIVE = "active"
    """On the path of the winner of a sub-space this step."""
    SUSPENDED = "suspended"
    """Lost the competition (or is held by commitment) but keeps its place."""
    COMPLETED = "completed"
    """Done."""
    FAILED = "failed"
    """Cannot go on (a collect goal whose Obj+ went out of range)."""


@dataclass(eq=False)
class Goal:
    """One goal of the tree and its per-step attention state.

    Attributes:
        spec: Its description.
        weight: Intrinsic weight W.
        children: Sub-goals, in description order.
        behaviour: A leaf's modules (None for composites).
        parent: The parent goal (None at the top level).
        state: Its :class:`GoalState`.
        sensory: S-AI after decay.
        motor: M-AI after decay.
        boundary: B-AI.
        action_index: ActInd of eq. (1).
        contributing: Whether it feeds its parent's eq. (1) this step.
        current_step: For a sequence, the child that is its current step.
        chosen: For a selector, the child it chose last.
        raw_motor: This step's M-AI before decay.
    """

    spec: GoalSpec
    weight: float
    children: list[Goal] = field(default_factory=list)
    behaviour: Behaviour | None = None
    parent: Goal | None = None
    state: GoalState = GoalState.INACTIVE
    sensory: float = 0.0
    motor: float = 0.0
    boundary: float = 0.0
    action_index: float = 0.0
    contributing: bool = False
    current_step: Goal | None = None
    chosen: Goal | None = None
    raw_motor: float = 0.0
    _subtree: list[Goal] | None = field(default=None, repr=False)
    _when: Compiled = field(default=(), repr=False)
    _complete_when: Compiled = field(default=(), repr=False)

    def __post_init__(self) -> None:
        self._when = compile_conditions(self.spec.when)
        self._complete_when = compile_conditions(self.spec.complete_when)
        self._is_sequence = self.spec.kind == "sequence"
        self._aggregates_motor = self.spec.motor_attention == "children"
        self._boundary_map = self.spec.boundary_map

    @property
    def id(self) -> str:
        """The goal's id."""
        return self.spec.id

    @property
    def name(self) -> str:
        """The goal's display name."""
        return self.spec.name

    @property
    def is_leaf(self) -> bool:
        """Whether it acts itself."""
        return self.behaviour is not None

    def walk(self) -> list[Goal]:
        """This goal and all below it, parents first (the tree is fixed once built)."""
        if self._subtree is None:
            found = [self]
            for child in self.children:
                found.extend(child.walk())
            self._subtree = found
        return self._subtree

    def leaves(self) -> list[Goal]:
        """Its leaves (itself for a leaf)."""
        return [goal for goal in self.walk() if goal.is_leaf]

    @functools.cached_property
    def is_avoidance(self) -> bool:
        """All its leaves are avoid behaviours (left out when finding ``c'``)."""
        return all(
            leaf.behaviour is not None and leaf.behaviour.is_avoidance for leaf in self.leaves()
        )

    def rest(self) -> None:
        """Zero its indices and decay memory and those of everything below (off the active path)."""
        for goal in self.walk():
            goal.sensory = goal.motor = goal.boundary = goal.action_index = goal.raw_motor = 0.0
            goal.contributing = False

    def evaluate(self, ctx: StepContext) -> None:
        """Monitor, Attention Controller and eq. (1) for this goal and its active path.

        Children are evaluated first (bottom-up). A sequence evaluates only its
        current step (its other steps rest); a selector evaluates every child.
        """
        config = ctx.config
        situation = ctx.situation
        if self._is_sequence:
            current = None
            for child in self.children:
                if current is None and holds(child._when, situation):
                    current = child
                    child.evaluate(ctx)
                else:
                    child.rest()
                    child.state = GoalState.INACTIVE
            self.current_step = current
        else:
            for child in self.children:
                child.evaluate(ctx)

        raw_sensory = raw_motor = 0.0
        done = bool(self._complete_when) and holds(self._complete_when, situation)
        behaviour = self.behaviour
        if behaviour is not None:
            if behaviour.is_complete(ctx):
                done = True
                self.sensory = self.motor = 0.0
                behaviour.on_complete()
            raw_sensory, raw_motor = behaviour.raw_attention(ctx)
        if self._aggregates_motor:
            raw_motor = max((child.raw_motor for child in self.children), default=0.0)
        self.raw_motor = raw_motor
        self.sensory = decayed(raw_sensory, self.sensory, config.decay, config.decay_floor)
        self.motor = decayed(raw_motor, self.motor, config.decay, config.decay_floor)
        boundary = 0.0
        if self._boundary_map is not None:
            value = float(ctx.maps[self._boundary_map][ctx.percept.energy, 0])
            boundary = boundary_attention(value)
        self.boundary = boundary
        contributing_children = [
            child.action_index for child in self.children if child.contributing
        ]
        self.action_index = action_index(
            self.weight, self.sensory, self.motor, boundary, contributing_children
        )
        self.contributing = bool(self.sensory or self.motor or boundary or contributing_children)
        failed = behaviour is not None and not self.contributing and behaviour.on_idle(ctx)
        if done:
            self.state = GoalState.COMPLETED
        elif failed:
            self.state = GoalState.FAILED
        elif self.state in (GoalState.COMPLETED, GoalState.FAILED):
            self.state = GoalState.INACTIVE

    @property
    def is_finished(self) -> bool:
        """Completed this step."""
        return self.state == GoalState.COMPLETED

    def descend(self) -> Goal | None:
        """The leaf that acts for this goal (SPEC 3.4).

        A sequence goes to its current step; a selector to its child of highest
        action index (kept while unfinished and still contributing; its first
        child when none contributes).
        """
        if self.is_leaf:
            return self
        if self.spec.kind == "sequence":
            return self.current_step.descend() if self.current_step is not None else None
        kept = self.chosen
        if kept is None or kept.is_finished or not kept.contributing:
            if not any(child.contributing for child in self.children):
                # A default, not a choice: it is not kept once its siblings contribute.
                self.chosen = None
                return self.children[0].descend()
            kept = max(self.children, key=lambda child: child.action_index)
        self.chosen = kept
        return kept.descend()


def build_goals(tree: TreeSpec) -> list[Goal]:
    """The top-level goals of a tree description, in description order, with fresh state."""
    weights = tree.intrinsic_weights()
    goals: dict[str, Goal] = {}
    top: list[Goal] = []
    for spec in tree.goal:
        behaviour = None
        if spec.kind == "leaf" and spec.behaviour is not None:
            behaviour = BEHAVIOURS[spec.behaviour](spec.map, spec.target)
        goal = Goal(spec, weights[spec.id], behaviour=behaviour)
        goals[spec.id] = goal
        if spec.parent is None:
            top.append(goal)
        else:
            parent = goals[spec.parent]
            goal.parent = parent
            parent.children.append(goal)
    return top
