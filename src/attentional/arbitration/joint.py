"""One overall policy instead of goals: a single Q table over the whole task (SPEC 5, ``joint``).

Kasderidis & Taylor, "Combining Attention and Value Maps", section 3.2 (ii):
"Instead of learning an overall (joint) policy for the current set of goals
directly it is simpler to combine individual goal policies to an overall
strategy", since an overall policy needs "a value map (of the policy) for
each combination of goals ever encountered". This rule is that overall policy,
to compare against.

It reads both the motor and the gripper action from the ``joint`` table
(:mod:`attentional.learning.joint`) at (cell, carrying, the bin of every need's
level, docked), greedy among the moves the Move primitive allows, ties at
random. The goals are still evaluated every step (the trace keeps their
priorities), but none of them acts: the decision names no goal or leaf.
"""

from __future__ import annotations

import numpy as np

from attentional.agent.config import AgentConfig
from attentional.agent.context import StepContext
from attentional.agent.goals import GoalsTree
from attentional.agent.required_maps import RequiredMap
from attentional.agent.route_planning import STAY, allowed_moves, best_action
from attentional.arbitration.base import ArbitrationRule, Decision, whole_task_decision
from attentional.learning.joint import JOINT, JointConfig, joint_action, split_action
from attentional.learning.joint_space import JointSpace, joint_space
from attentional.world.config import WorldConfig
from attentional.world.grid import NUM_GRIPPER_ACTIONS, Cell, moves
from attentional.world.layout import Layout


class JointRule(ArbitrationRule):
    """The joint policy: greedy in its own table over (cell, carrying, bins, docked) (SPEC 5).

    Args:
        config: The bins of its states (those it was trained with).
    """

    name = "joint"

    def __init__(self, config: JointConfig | None = None) -> None:
        self.config = config if config is not None else JointConfig()
        self.previous_cell: Cell | None = None
        """The agent's cell at the step before (None at a session's start)."""
        self.space: JointSpace | None = None
        """Its table's states on the agent's layout and world (:meth:`required_value_maps`)."""

    def reset(self) -> None:
        """A new session: no step before."""
        self.previous_cell = None

    def required_value_maps(
        self, tree: GoalsTree, layout: Layout, config: AgentConfig, world: WorldConfig
    ) -> dict[str, RequiredMap]:
        """The goals' maps (they are evaluated for the trace) and the ``joint`` table.

        Raises:
            InputError: If the layout lacks a need's station.
        """
        num_actions = len(moves(world.connectivity)) * NUM_GRIPPER_ACTIONS
        self.space = joint_space(layout, world, self.config)
        shape = (self.space.num_states, num_actions)
        required = super().required_value_maps(tree, layout, config, world)
        required[JOINT] = RequiredMap(shape, f"rule {self.name!r}")
        return required

    def decide(self, tree: GoalsTree, ctx: StepContext) -> Decision:
        """Evaluate the goals (for the trace), then act from the joint table."""
        percept, layout = ctx.percept, ctx.layout
        table = ctx.value_maps[JOINT]
        for goal in tree.plain:
            goal.evaluate(ctx)
        space = self.space
        assert space is not None, "the agent asks for the rule's value maps when it is built"
        here = percept.cell
        docked = here in space.stations and self.previous_cell == here
        levels = (percept.energy, *percept.needs)
        state = space.state(here, percept.carrying, levels, docked)
        # Every move_filter but "none" filters: the joint's moves are its routes to A, B
        # and C, the part of the Goto leaves' Route-Planning under "goto" (SPEC 3.4).
        refuse = ctx.config.move_filter != "none"
        motors = allowed_moves(
            percept, ctx.moves, layout, cache=ctx.hazards, refuse_predicted=refuse
        ) or [STAY]
        allowed = [joint_action(m, g) for m in motors for g in range(NUM_GRIPPER_ACTIONS)]
        values: np.ndarray = table[state]
        motor, gripper = split_action(
            best_action(values, allowed, ctx.rng, ctx.config.tie_tolerance)
        )
        self.previous_cell = here
        return whole_task_decision(tree, ctx, motor, gripper, "the joint table's greedy action")
