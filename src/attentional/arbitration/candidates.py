"""What the value-comparing rules of SPEC 5 share: the candidates, their drive and offers.

*Candidates* at a step (SPEC 5): the current leaf of Transport; Power
Monitor's Recharge leaf (Goto C or Dock), and Collect Obj+ while it has a
charged Obj+ in range as its target; each avoid leaf whose hazard is within
sensor range. In a tree of other shapes the same reading holds: for every
unfinished top-level goal, a sequence contributes its current step, a
selector every child, a leaf itself.

Each candidate carries its action values at the current state, the moves the
Move primitive allows it, and its *drive*: Power Monitor's B-AI (eq. 2) for
its leaves, 1 for the others, so that every rule that weighs goals against
each other knows the battery as well as the attention agent does. A leaf
without a value map offers STAY at its goal's reward and every move at 0
(Get Item and Leave Item 20, Dock 10 while not full) [ours].

:class:`CandidateRule` is the shape of ``top_q``, ``greatest_mass`` and
``negotiated_w``: the goals are evaluated as in the paper's rule (so the
trace holds every priority and Power Monitor has its B-AI); the rule's choice
among the candidates of the goals other than the avoid goals gives ``c'``
(SPEC 3.3) and the guide for ties in an avoid map; then the avoid goals are
evaluated and the rule chooses among all candidates. The gripper goes to the
same competition as in the paper's rule (SPEC 5: "the same gripper
sub-space").
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass

import numpy as np

from attentional.agent.behaviours import AvoidMinus, AvoidMobj, AvoidSobj, Behaviour, CollectPlus
from attentional.agent.context import StepContext
from attentional.agent.goals import Goal, GoalsTree, LeafGoal, SelectorGoal, SequenceGoal
from attentional.agent.route_planning import STAY, best_action
from attentional.arbitration.base import (
    ArbitrationRule,
    Decision,
    PowerEpisodes,
    decision_of,
    gripper_winner,
)
from attentional.learning.subproblems import collect_goal_name
from attentional.world.grid import Cell


@dataclass(frozen=True)
class Candidate:
    """A leaf that may take the motor this step, and what it offers.

    Attributes:
        goal: Its top-level goal.
        leaf: The leaf.
        values: Its action values at the current state, one per motor action (a
            map-less leaf's STAY offer), raw (the drive not applied).
        allowed: The motor actions the Move primitive allows it (STAY alone when
            it allows none: the Move primitive then stays).
        drive: The factor on its values: Power Monitor's B-AI for its leaves, else 1.
        value_map: The name of the value map its values come from (None: an offer).
    """

    goal: Goal
    leaf: LeafGoal
    values: np.ndarray
    allowed: tuple[int, ...]
    drive: float
    value_map: str | None

    @property
    def is_avoidance(self) -> bool:
        """An avoid leaf (its values can break ties only by a guide)."""
        return self.leaf.behaviour.is_avoidance

    @property
    def map_values(self) -> np.ndarray | None:
        """Its values when they come from a value map (None: a map-less leaf's offer)."""
        return self.values if self.value_map is not None else None

    def best_value(self) -> float:
        """``drive * max_a Q(s, a)`` over the allowed moves."""
        row = self.values.tolist()
        return self.drive * max(row[a] for a in self.allowed)

    def propose(self, ctx: StepContext, guide: np.ndarray | None = None) -> int:
        """The move its own Action Generation picks: the best allowed, ties as SPEC 3.4 says.

        A map-less leaf stays (Dock, and a gripper step offering STAY for the motor);
        an avoid leaf breaks ties in its map by ``guide`` (the values of the choice
        without the avoid goals) with ``agent.avoid_ties = "guided"``, then at random;
        every other leaf at random.
        """
        if self.value_map is None:
            return STAY
        guided = self.is_avoidance and ctx.config.avoid_ties == "guided"
        return best_action(
            self.values, self.allowed, ctx.rng, ctx.config.tie_tolerance, guide if guided else None
        )


@dataclass(frozen=True)
class Choice:
    """What a rule chose among candidates.

    Attributes:
        candidate: The candidate recorded as acting (its goal and leaf win the motor).
        action: The motor action.
        guide: Action values that stand for this choice when an avoid leaf breaks
            ties later in the step (SPEC 3.4).
        reason: Why, in a few words.
    """

    candidate: Candidate
    action: int
    guide: np.ndarray
    reason: str


def drive_of(goal: Goal) -> float:
    """A goal's drive: its B-AI (eq. 2) for a homeostatic goal (Power Monitor), else 1 (SPEC 5)."""
    return goal.boundary_attention if goal.is_homeostatic else 1.0


def goal_reward(leaf: Goal) -> float:
    """The reward of the goal a leaf serves: ``|value|`` of its nearest ancestor that has one."""
    goal: Goal | None = leaf
    while goal is not None:
        if goal.spec.value is not None:
            return abs(goal.spec.value)
        goal = goal.parent
    return 0.0


def stay_offer(leaf: LeafGoal, num_actions: int) -> np.ndarray:
    """A map-less leaf's offer (SPEC 5): STAY at its goal's reward, every move at 0.

    Get Item and Leave Item offer Transport's 20, Dock Power Monitor's 10 while
    the battery is not full (a finished leaf offers nothing).
    """
    offer = np.zeros(num_actions)
    if not leaf.is_finished:
        offer[STAY] = goal_reward(leaf)
    return offer


def allowed_for(leaf: LeafGoal, ctx: StepContext) -> tuple[int, ...]:
    """The motor actions the Move primitive allows a leaf (SPEC 3.4, per ``agent.move_filter``).

    STAY alone when it allows none (the Move primitive then stays).
    """
    allowed = leaf.behaviour.allowed_moves(ctx)
    return tuple(allowed) if allowed else (STAY,)


def hazard_in_sight(behaviour: Behaviour, ctx: StepContext) -> bool:
    """Whether an avoid leaf's hazard is within sensor range (SPEC 5's avoid candidates)."""
    if isinstance(behaviour, AvoidMobj):
        return bool(ctx.percept.moving)
    if isinstance(behaviour, AvoidSobj | AvoidMinus):
        sobj_seen, minus_seen = ctx.layout.sight_masks(ctx.sensor_range)
        seen = sobj_seen if isinstance(behaviour, AvoidSobj) else minus_seen
        return bool(seen[ctx.percept.cell])
    return True  # an avoid behaviour of another kind is always a candidate


def _current_leaves(goal: Goal) -> list[LeafGoal]:
    """The leaves on a goal's active path: a sequence's current step, every child of a selector."""
    if isinstance(goal, LeafGoal):
        return [goal]
    if isinstance(goal, SequenceGoal):
        return _current_leaves(goal.current_step) if goal.current_step is not None else []
    if isinstance(goal, SelectorGoal):
        return [leaf for child in goal.children for leaf in _current_leaves(child)]
    return []


def _offer(leaf: LeafGoal, ctx: StepContext) -> tuple[np.ndarray, str | None] | None:
    """A leaf's values and their map's name, its STAY offer, or None when it offers nothing."""
    behaviour = leaf.behaviour
    if isinstance(behaviour, CollectPlus):
        # A candidate while it has a charged Obj+ in range as its target (SPEC 3.3).
        if behaviour.plus is None:
            return None
        return behaviour.values(ctx), collect_goal_name(behaviour.plus)  # type: ignore[return-value]
    values = behaviour.values(ctx)
    if values is None:
        return stay_offer(leaf, len(ctx.moves)), None
    return values, behaviour.value_map


def candidates_of(
    tree: GoalsTree,
    ctx: StepContext,
    goals: list[Goal],
    moves_by_kind: dict[type[Behaviour], tuple[int, ...]] | None = None,
) -> list[Candidate]:
    """The candidates of these top-level goals now (evaluated this step), in tie order.

    Ties between candidates go to the top-level goal earlier in the tree's tie
    order (SPEC 3.4), then to the leaf listed first.

    Args:
        tree: The goals tree.
        ctx: The step's context.
        goals: The top-level goals whose leaves may be candidates.
        moves_by_kind: This step's allowed moves by behaviour class, filled as they are
            worked out (leaves of one class are allowed the same moves in one step).
    """
    if moves_by_kind is None:
        moves_by_kind = {}
    found: list[Candidate] = []
    for goal in goals:
        if goal.is_finished:
            continue
        drive = drive_of(goal)
        for leaf in _current_leaves(goal):
            if leaf.behaviour.is_avoidance and not hazard_in_sight(leaf.behaviour, ctx):
                continue
            offered = _offer(leaf, ctx)
            if offered is None:
                continue
            values, name = offered
            kind = type(leaf.behaviour)
            allowed = moves_by_kind.get(kind)
            if allowed is None:
                allowed = moves_by_kind[kind] = allowed_for(leaf, ctx)
            found.append(Candidate(goal, leaf, values, allowed, drive, name))
    found.sort(key=lambda c: (tree.tie_rank[c.goal.id], tree.index(c.leaf.id)))
    return found


def target_cell(ctx: StepContext, action: int) -> Cell:
    """The cell a motor action leads to from the agent's cell."""
    d_row, d_col = ctx.moves[action]
    return ctx.percept.cell[0] + d_row, ctx.percept.cell[1] + d_col


class CandidateRule(ArbitrationRule):
    """A rule that picks the motor among candidates (SPEC 5); subclasses write :meth:`choose`."""

    def __init__(self) -> None:
        self.episodes = PowerEpisodes()
        """Switches and Power Monitor episodes, counted as for the paper's rule."""

    def reset(self) -> None:
        """No episode open."""
        self.episodes.reset()

    @abstractmethod
    def choose(
        self, candidates: list[Candidate], ctx: StepContext, guide: np.ndarray | None
    ) -> Choice:
        """The rule itself: who acts among (non-empty) candidates, and with which move.

        Args:
            candidates: The candidates, in tie order.
            ctx: The step's context.
            guide: The values of this rule's choice without the avoid goals (None when
                choosing without them): they break ties in an avoid map.
        """

    def decide(self, tree: GoalsTree, ctx: StepContext) -> Decision:
        """Evaluate every goal, choose without then with the avoid goals, and the gripper."""
        for goal in tree.plain:
            goal.evaluate(ctx)
        moves_by_kind: dict[type[Behaviour], tuple[int, ...]] = {}
        plain = candidates_of(tree, ctx, tree.plain, moves_by_kind)
        first = self.choose(plain, ctx, None) if plain else None
        intended = target_cell(ctx, first.action) if first is not None else ctx.percept.cell
        guide = first.guide if first is not None else None
        avoid_ctx = ctx.with_intention(intended, guide)
        for goal in tree.avoiding:
            goal.evaluate(avoid_ctx)
        avoiding = candidates_of(tree, avoid_ctx, tree.avoiding, moves_by_kind)
        if avoiding:
            everyone = sorted(
                plain + avoiding, key=lambda c: (tree.tie_rank[c.goal.id], tree.index(c.leaf.id))
            )
            chosen: Choice | None = self.choose(everyone, avoid_ctx, guide)
        else:
            chosen = first

        winner = chosen.candidate.goal if chosen is not None else None
        leaf = chosen.candidate.leaf if chosen is not None else None
        motor = chosen.action if chosen is not None else STAY
        reason = chosen.reason if chosen is not None else "no goal asked for the motor"
        gripper = gripper_winner(tree)
        switched = self.episodes.update(tree, winner.id if winner is not None else None, ctx)
        return decision_of(
            ctx, intended, motor, winner, leaf, gripper, switched, frozenset(), reason
        )
