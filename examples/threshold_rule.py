"""A new arbitration rule: Power Monitor takes the motor while its B-AI is above one half.

A homeostatic threshold instead of the paper's competition: Power Monitor holds the
motor whenever the energy map says the battery is in danger (B-AI of eq. 2 above
THRESHOLD), otherwise the next goal in the tree's tie order does. The avoid goals
never take the motor (the Move primitive still refuses moves into predicted
collisions). One class and its registration; an agent is then built with
``rule="threshold"``.

    python examples/threshold_rule.py
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym

from attentional import ENV_ID
from attentional.agent.context import StepContext
from attentional.agent.goals import GoalsTree
from attentional.arbitration import ArbitrationRule, Decision, register_rule
from attentional.arbitration.base import (
    PowerEpisodes,
    gripper_action_of,
    gripper_winner,
    motor_action_of,
)
from attentional.attentional_agent import AttentionalAgent
from attentional.learning.config import TrainingConfig
from attentional.learning.training import exact_value_maps
from attentional.sessions.session import SessionResult, run_session
from attentional.world import WorldConfig, load_layout

YARD = Path(__file__).resolve().parent / "yard.txt"


@register_rule
class ThresholdRule(ArbitrationRule):
    """Power Monitor while its B-AI is above THRESHOLD, else the first goal in tie order."""

    name = "threshold"
    THRESHOLD = 0.5

    def __init__(self) -> None:
        self.episodes = PowerEpisodes()  # switches counted as for every rule (SPEC 3.4)

    def reset(self) -> None:
        """A new session: no episode open."""
        self.episodes.reset()

    def decide(self, tree: GoalsTree, ctx: StepContext) -> Decision:
        """Evaluate the goals, then give the motor by the threshold."""
        for goal in tree.plain:  # every top-level goal but the avoid goals
            goal.evaluate(ctx)
        power = next(goal for goal in tree.plain if goal.is_homeostatic)  # Power Monitor
        others = sorted(
            (goal for goal in tree.plain if goal is not power and not goal.is_finished),
            key=lambda goal: tree.tie_rank[goal.id],
        )
        in_danger = power.boundary_attention > self.THRESHOLD
        winner = power if in_danger or not others else others[0]
        leaf = winner.descend()
        motor = motor_action_of(leaf, ctx)
        intended = leaf.behaviour.intended_cell(ctx, motor) if leaf else ctx.percept.cell
        avoid_ctx = ctx.with_intention(intended, None)  # c' for the avoid goals, no guide
        for goal in tree.avoiding:  # evaluated against c' so that the trace shows them
            goal.evaluate(avoid_ctx)
        gripper_goal, gripper_leaf = gripper_winner(tree)
        return Decision(
            motor_action=motor,
            gripper_action=gripper_action_of(gripper_leaf, ctx),
            motor_goal=winner.id,
            motor_leaf=leaf.id if leaf is not None else None,
            gripper_goal=gripper_goal.id if gripper_goal is not None else None,
            gripper_leaf=gripper_leaf.id if gripper_leaf is not None else None,
            intended=intended,
            switched=self.episodes.update(tree, winner.id, ctx),
            reason="B-AI above the threshold" if winner is power else "next in tie order",
            percept=ctx.percept,
        )


def run(seed: int = 0, moving: int = 3, max_energy: int = 200) -> SessionResult:
    """One session on the yard with a small battery, so that Power Monitor is needed."""
    layout = load_layout(YARD)
    world = WorldConfig(max_energy=max_energy)
    value_maps = exact_value_maps(layout, TrainingConfig(), world)  # the energy map: this battery
    agent = AttentionalAgent(layout, value_maps, world=world, seed=seed, rule="threshold")
    env = gym.make(ENV_ID, layout=layout, moving=moving, config=world)
    return run_session(env, agent, seed=seed)


if __name__ == "__main__":
    result = run()
    assert result.trace is not None
    trace = result.trace.arrays()
    power = list(trace["goal_ids"]).index("power_monitor")
    held = trace["motor_goal"] == power
    print(f"Power Monitor held the motor in {held.sum()} of {len(held)} steps,")
    print(f"with B-AI from {trace['boundary_attention'][held, power].min():.3f};")
    print(f"deliveries {result.summary['deliveries']}, recharges {result.summary['recharges']},")
    print(f"lowest energy {result.summary['min_energy']} of 200")
