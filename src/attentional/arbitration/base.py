"""What every arbitration rule shares: the decision it returns and the interface it implements.

A rule decides, from the goals tree and the step's context, which goal acts
in each action sub-space (motor, gripper) and with which action. It may keep
memory across steps (commitment, an open Power Monitor episode), cleared by
:meth:`ArbitrationRule.reset` at the start of a session. Goals' attention and
priorities (eq. 1) are computed by the goals themselves
(:meth:`attentional.agent.goals.Goal.evaluate`); a rule says when.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from attentional.agent.config import AgentConfig
from attentional.agent.context import StepContext
from attentional.agent.goals import Goal, GoalsTree, LeafGoal
from attentional.agent.observer import Percept
from attentional.agent.required_maps import RequiredMap
from attentional.agent.route_planning import STAY
from attentional.world.config import WorldConfig
from attentional.world.grid import Cell, Gripper
from attentional.world.layout import Layout


@dataclass
class Decision:
    """What the agent chose in one step, and why.

    One is made every step, so it is a plain dataclass (a frozen one pays for each
    field it sets); nothing in the agent reads it back.

    Attributes:
        motor_action: The motor action (an index into the world's moves).
        gripper_action: The gripper action (:class:`~attentional.world.grid.Gripper`).
        motor_goal: Id of the top-level goal that won the motor (None: nobody asked).
        motor_leaf: Id of the leaf that produced the motor action.
        gripper_goal: Id of the top-level goal that won the gripper (None: nobody asked).
        gripper_leaf: Id of the leaf that produced the gripper action.
        intended: ``c'`` of SPEC 3.3: the cell the motor goal that would win without
            the avoid goals intends to enter (the agent's own cell when none).
        switched: A switch to Power Monitor happened (SPEC 3.4: it opens an episode).
        suspended: Ids of the top-level goals held by commitment after this step.
        reason: Why the motor winner won, in a few words.
        percept: The Observer's estimate the decision was made from.
    """

    motor_action: int
    gripper_action: int
    motor_goal: str | None
    motor_leaf: str | None
    gripper_goal: str | None
    gripper_leaf: str | None
    intended: Cell
    switched: bool = False
    suspended: frozenset[str] = frozenset()
    reason: str = ""
    percept: Percept | None = field(default=None, compare=False, repr=False)

    @property
    def action(self) -> np.ndarray:
        """``(motor, gripper)`` as the environment takes it."""
        return np.array([self.motor_action, self.gripper_action], dtype=np.int64)


def decision_of(
    ctx: StepContext,
    intended: Cell,
    motor_action: int,
    winner: Goal | None,
    leaf: LeafGoal | None,
    gripper: tuple[Goal | None, LeafGoal | None],
    switched: bool,
    suspended: frozenset[str],
    reason: str,
) -> Decision:
    """The decision of a step whose motor went to ``winner`` through ``leaf``.

    Args:
        ctx: The step (its percept is recorded).
        intended: ``c'``, the cell the winner without the avoid goals intends to enter.
        motor_action: The motor action.
        winner: The top-level goal that won the motor (None: nobody asked).
        leaf: Its leaf that acted.
        gripper: The gripper's winner and its leaf (:func:`gripper_winner`).
        switched: Whether a switch to Power Monitor happened.
        suspended: The goals held after this step.
        reason: Why the winner won.
    """
    gripper_goal, gripper_leaf = gripper
    return Decision(
        motor_action=motor_action,
        gripper_action=gripper_action_of(gripper_leaf, ctx),
        motor_goal=winner.id if winner is not None else None,
        motor_leaf=leaf.id if leaf is not None else None,
        gripper_goal=gripper_goal.id if gripper_goal is not None else None,
        gripper_leaf=gripper_leaf.id if gripper_leaf is not None else None,
        intended=intended,
        switched=switched,
        suspended=suspended,
        reason=reason,
        percept=ctx.percept,
    )


def whole_task_decision(
    tree: GoalsTree, ctx: StepContext, motor_action: int, gripper_action: int, reason: str
) -> Decision:
    """The decision of a policy over the whole task (no goal wins; SPEC 5.1's baselines).

    Its ``c'`` is the cell its motor action leads to; the avoid goals are evaluated
    against it, so that the trace shows what they would have asked for.
    """
    here = ctx.percept.cell
    d_row, d_col = ctx.moves[motor_action]
    intended = (here[0] + d_row, here[1] + d_col)
    avoid_ctx = ctx.with_intention(intended, None)
    for goal in tree.avoiding:
        goal.evaluate(avoid_ctx)
    return Decision(
        motor_action=motor_action,
        gripper_action=gripper_action,
        motor_goal=None,
        motor_leaf=None,
        gripper_goal=None,
        gripper_leaf=None,
        intended=intended,
        reason=reason,
        percept=ctx.percept,
    )


class ArbitrationRule(ABC):
    """How goals compete for the action sub-spaces. One instance per agent.

    Subclasses set :attr:`name` and implement :meth:`decide`; register them in
    :data:`attentional.arbitration.RULES`.
    """

    name: ClassVar[str]
    """The rule's name on the command line and in configs."""

    def reset(self) -> None:  # noqa: B027  (a hook: most rules remember nothing)
        """Forget what the rule remembered (a new session starts). Nothing by default."""

    def required_value_maps(
        self, tree: GoalsTree, layout: Layout, config: AgentConfig, world: WorldConfig
    ) -> dict[str, RequiredMap]:
        """Every value map the rule reads, by name: its goals' and any of its own.

        The goals' by default (every rule evaluates them); a rule that reads a map
        itself adds it. The agent checks them once, when it is built
        (:func:`~attentional.agent.required_maps.check_value_maps`).
        """
        return tree.required_value_maps(layout, config, world)

    def bind(  # noqa: B027  (a hook: most rules need nothing of these)
        self, tree: GoalsTree, value_maps: Mapping[str, np.ndarray], world: WorldConfig
    ) -> None:
        """Take what the rule needs of the agent's goals, value maps and world, once.

        The agent calls it when it is built, after the value maps are checked; none
        of these changes after that (a new session builds the same goals again).
        Nothing by default.
        """

    @abstractmethod
    def decide(self, tree: GoalsTree, ctx: StepContext) -> Decision:
        """Evaluate the goals as the rule needs and choose this step's actions."""


_NO_GRIPPER_ACTION = int(Gripper.NONE)


def motor_action_of(leaf: LeafGoal | None, ctx: StepContext) -> int:
    """The motor action of a leaf: its Action Generation, or STAY for a gripper leaf or none."""
    if leaf is None or leaf.behaviour.subspace != "motor":
        return STAY
    return leaf.behaviour.act(ctx)


def gripper_action_of(leaf: LeafGoal | None, ctx: StepContext) -> int:
    """The gripper action of a gripper leaf (NONE when there is none)."""
    if leaf is None:
        return _NO_GRIPPER_ACTION
    return leaf.behaviour.act(ctx)


def motor_values_of(leaf: LeafGoal, ctx: StepContext) -> np.ndarray | None:
    """A motor leaf's action values at its state now (None: a gripper leaf or no map)."""
    behaviour = leaf.behaviour
    return behaviour.values(ctx) if behaviour.subspace == "motor" else None


def guide_of(values: np.ndarray | None, motor_action: int, num_actions: int) -> np.ndarray:
    """The guide a choice gives the avoid leaves for their ties (SPEC 3.4).

    Its action values when it has them; a choice without a map (Dock, or a gripper
    step offering STAY) prefers its own motor action instead, so that a dodge with
    nothing to dodge does not leave C or A.

    Args:
        values: The chosen leaf's action values at its state (None: it has no map).
        motor_action: The motor action it chose.
        num_actions: The number of motor actions.
    """
    if values is not None:
        return values
    guide = np.zeros(num_actions)
    guide[motor_action] = 1.0
    return guide


def gripper_leaf_of(goal: Goal) -> LeafGoal | None:
    """The leaf through which an unfinished goal asks for the gripper, if it does now."""
    if goal.is_finished:
        return None
    leaf = goal.descend()
    if leaf is None or leaf.behaviour.subspace != "gripper":
        return None
    return leaf


def gripper_winner(tree: GoalsTree) -> tuple[Goal | None, LeafGoal | None]:
    """The gripper sub-space's competition (SPEC 3.4), the same for every rule.

    Among the top-level goals whose current leaf acts on the gripper, the highest
    priority wins (ties in the tree's tie order). Returns the goal and its leaf.
    """
    asking: list[Goal] = []
    leaves: list[LeafGoal] = []
    for goal in tree.with_gripper:
        leaf = gripper_leaf_of(goal)
        if leaf is not None:
            asking.append(goal)
            leaves.append(leaf)
    winner = highest_priority(asking, tree.tie_rank)
    return winner, leaves[asking.index(winner)] if winner is not None else None


def highest_priority(candidates: list[Goal], tie_rank: dict[str, int]) -> Goal | None:
    """The candidate of highest priority; ties go to the lowest tie rank (SPEC 3.4)."""
    best: Goal | None = None
    for goal in candidates:
        if (
            best is None
            or goal.priority > best.priority
            or (goal.priority == best.priority and tie_rank[goal.id] < tie_rank[best.id])
        ):
            best = goal
    return best


class PowerEpisodes:
    """Switches to a goal with a commitment and the episodes they open (SPEC 3.4), for any rule.

    A *switch* is a step at which a goal with a commitment (Power Monitor) wins
    the motor while the goal it would suspend (Transport) is unfinished, its
    B-AI is above ``switch_min_boundary`` and no episode of it is open; the
    episode closes at the first later step at which the suspended goal wins the
    motor again. Every rule counts switches this way, so that the switching
    measures of SPEC 4.2 mean the same thing for all of them. A tree without a
    commitment has no switches.
    """

    def __init__(self) -> None:
        self.open: set[str] = set()
        """Ids of the goals whose episode is open."""

    @property
    def is_open(self) -> bool:
        """An episode is open."""
        return bool(self.open)

    def reset(self) -> None:
        """No episode open (a new session)."""
        self.open.clear()

    def update(self, tree: GoalsTree, motor_goal: str | None, ctx: StepContext) -> bool:
        """Record who won the motor this step; True when it is a switch (an episode opens)."""
        if motor_goal is None:
            return False
        switched = False
        for goal in tree.committing:
            commitment = goal.commitment
            if commitment is None:
                continue
            if motor_goal == commitment.suspends:
                self.open.discard(goal.id)
            elif (
                motor_goal == goal.id
                and goal.id not in self.open
                and not tree[commitment.suspends].is_finished
                and goal.boundary_attention > ctx.config.switch_min_boundary
            ):
                self.open.add(goal.id)
                switched = True
        return switched
