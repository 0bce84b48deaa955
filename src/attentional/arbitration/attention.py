"""The paper's competition: attention-driven priorities, one winner per action sub-space.

Kasderidis & Taylor, "Combining Attention and Value Maps", section 3.2 (iii-v)
and eq. (1); SPEC 3.4. Each top-level goal's priority is eq. (1) over its
attention indices and its contributing children; the highest wins the motor,
another competition the gripper, and the winner's leaf acts from its own value
map. One step, in order:

1. A commitment ends when its condition holds (docked and full); each goal with a
   commitment (Power Monitor, a need's monitor) holds its own, so that the goal
   they suspend waits until every one of them has ended. Meanwhile only the one
   that last held the motor competes freely (the latest to commit, until another
   holds the motor); every other homeostatic goal (one that committed earlier
   included) competes only when alarmed, its B-AI above ``switch_min_boundary``
   as a switch needs [ours]: a quiet one does not draw the robot off the station
   it is restoring at, and held commitments do not take the motor from each other
   step by step, each leaving its station before it is full (which kept every
   commitment open and Transport suspended). A goal that wins alarmed while
   another's commitment holds commits again, its episode still open.
2. The goals other than the avoid goals are evaluated and compete: the motor
   winner of that competition gives ``c'``, the cell it intends to enter, and
   its action values, which break ties in an avoid goal's map.
3. The avoid goals are evaluated (their M-AI reads ``c'``).
4. The motor: the unfinished, unsuspended top-level goal of highest priority,
   ties in the tree's tie order; it descends (sequence: its current step;
   selector: its kept or best child) to the leaf that acts, whose Action
   Generation applies the Move primitive's filter.
5. The gripper, in parallel: the same competition among the goals whose
   current leaf acts on the gripper.
6. A switch: a goal with a commitment (Power Monitor) wins the motor while the
   goal it suspends (Transport) is unfinished, its B-AI is above
   ``switch_min_boundary`` and no episode of it is open. It opens an episode
   (closed when Transport wins the motor again) and, with ``commitment`` on,
   suspends Transport in the motor sub-space until the goal's commitment ends.
"""

from __future__ import annotations

from attentional.agent.conditions import holds
from attentional.agent.context import StepContext
from attentional.agent.goals import Goal, GoalsTree
from attentional.arbitration.base import (
    ArbitrationRule,
    Decision,
    PowerEpisodes,
    decision_of,
    gripper_winner,
    guide_of,
    highest_priority,
    motor_action_of,
    motor_values_of,
)


class AttentionRule(ArbitrationRule):
    """The paper's rule: the highest priority of eq. (1) wins each sub-space (SPEC 3.4)."""

    name = "attention"

    def __init__(self) -> None:
        self.holding: dict[str, str] = {}
        """The goals whose commitment holds now, each with the goal it suspends, in the
        order they committed."""
        self.suspended: frozenset[str] = frozenset()
        """Top-level goals held by commitment (a new set when it changes: decisions keep theirs)."""
        self.active: str | None = None
        """The goal of ``holding`` that last held the motor: it keeps competing freely."""
        self.episodes = PowerEpisodes()
        """Switches and Power Monitor episodes (SPEC 3.4)."""

    def reset(self) -> None:
        """No goal suspended, no episode open."""
        self.holding = {}
        self.active = None
        self.suspended = frozenset()
        self.episodes.reset()

    def decide(self, tree: GoalsTree, ctx: StepContext) -> Decision:
        """One step of the competition (the module docstring lists its parts)."""
        if self.holding:
            for goal in tree.committing:
                commitment = goal.commitment
                if (
                    commitment is not None
                    and goal.id in self.holding
                    and holds(commitment.until, ctx.situation)
                ):
                    del self.holding[goal.id]
                    self.suspended = frozenset(self.holding.values())

        # Without the avoid goals: c' and the guide for ties in avoid maps (SPEC 3.3, 3.4).
        for goal in tree.plain:
            goal.evaluate(ctx)
        first_winner = highest_priority(self._candidates(tree.plain, ctx), tree.tie_rank)
        first_leaf = first_winner.descend() if first_winner is not None else None
        first_motor = motor_action_of(first_leaf, ctx)
        intended, guide = ctx.percept.cell, None
        if first_leaf is not None:
            intended = first_leaf.behaviour.intended_cell(ctx, first_motor)
            guide = guide_of(motor_values_of(first_leaf, ctx), first_motor, len(ctx.moves))
        avoid_ctx = ctx.with_intention(intended, guide)
        for goal in tree.avoiding:
            goal.evaluate(avoid_ctx)

        candidates = self._candidates(tree.top, ctx)
        winner = highest_priority(candidates, tree.tie_rank)
        if winner is first_winner:
            leaf, motor = first_leaf, first_motor
        else:
            leaf = winner.descend() if winner is not None else None
            motor = motor_action_of(leaf, avoid_ctx)

        gripper = gripper_winner(tree)
        switched = self.episodes.update(tree, winner.id if winner is not None else None, ctx)
        if (
            ctx.config.commitment
            and winner is not None
            and winner.commitment is not None
            and (switched or self._commits_again(tree, winner, ctx))
        ):
            self.holding.pop(winner.id, None)  # committed again: the latest now
            self.holding[winner.id] = winner.commitment.suspends
            self.suspended = frozenset(self.holding.values())
        if winner is not None and winner.id in self.holding:
            self.active = winner.id
        reason = _reason(winner, candidates)
        return decision_of(
            ctx, intended, motor, winner, leaf, gripper, switched, self.suspended, reason
        )

    def _commits_again(self, tree: GoalsTree, winner: Goal, ctx: StepContext) -> bool:
        """Whether a winner whose commitment has ended commits again while another's holds.

        Its episode is still open (the goal it suspends has not won since), so this is no
        switch; but alarmed again while another goal's commitment keeps that goal
        suspended, it needs its own until its station and full [ours]: else it leaves
        the station after a step, as soon as it is quiet again.
        """
        commitment = winner.commitment
        return (
            commitment is not None
            and bool(self.holding)
            and winner.id not in self.holding
            and winner.boundary_attention > ctx.config.switch_min_boundary
            and not tree[commitment.suspends].is_finished
        )

    def _candidates(self, goals: list[Goal], ctx: StepContext) -> list[Goal]:
        """The unfinished goals but those held by commitment or quiet beside the active one.

        A homeostatic goal other than the one that holds the motor by commitment competes
        only when alarmed (the module's 1.).
        """
        holding, floor = self.holding, ctx.config.switch_min_boundary
        active = self.active if self.active in holding else next(reversed(holding), None)
        candidates = []
        for goal in goals:
            if goal.is_finished or goal.id in self.suspended:
                continue
            if (
                holding
                and goal.is_homeostatic
                and goal.id != active
                and goal.boundary_attention <= floor
            ):
                continue
            candidates.append(goal)
        return candidates


def _reason(winner: Goal | None, candidates: list[Goal]) -> str:
    if winner is None:
        return "no goal asked for the motor"
    if len(candidates) == 1:
        return "the only goal asking"
    for goal in candidates:
        if goal is not winner and goal.priority == winner.priority:
            return "tie order"
    return "highest priority"
