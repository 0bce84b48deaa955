"""A new leaf behaviour: wait for a moving object to pass instead of stepping aside.

Wait For Gap pays attention as Avoid MObj does (S-AI: surprise at the moving
objects in range; M-AI: how close one is predicted to the cell the robot means to
enter), so it wins the motor in the same steps. Its Action Generation differs: it
stays where it is, and dodges with the avoid_mobj value map only when an object is
predicted next to the robot itself. It is registered under a name, which a goals
tree gives as a leaf's `behaviour`.

    python examples/wait_for_gap.py
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym

from attentional import ENV_ID
from attentional.agent.behaviours import BEHAVIOURS, AvoidMobj
from attentional.agent.context import StepContext
from attentional.agent.route_planning import STAY
from attentional.agent.tree import TreeSpec, load_tree
from attentional.attentional_agent import AttentionalAgent
from attentional.learning.config import TrainingConfig
from attentional.learning.training import exact_value_maps
from attentional.sessions.session import SessionResult, run_session
from attentional.world import WorldConfig, load_layout
from attentional.world.grid import distance

YARD = Path(__file__).resolve().parent / "yard.txt"


class WaitForGap(AvoidMobj):
    """Avoid MObj's attention, state and map; it acts by staying unless it is in the way."""

    def act(self, ctx: StepContext) -> int:
        """STAY, or the avoid_mobj map's move when an object is predicted within a cell."""
        cell = ctx.percept.cell
        if any(distance(cell, obj.predicted_next) <= 1 for obj in ctx.percept.moving):
            return super().act(ctx)
        return STAY


BEHAVIOURS["wait_for_gap"] = WaitForGap


def with_behaviour(tree: TreeSpec, goal_id: str, behaviour: str) -> TreeSpec:
    """The tree with one leaf's behaviour replaced, checked again as a file would be."""
    goals = [goal.model_dump() for goal in tree.goal]
    for goal in goals:
        if goal["id"] == goal_id:
            goal["behaviour"] = behaviour
    return TreeSpec.model_validate({**tree.model_dump(), "goal": goals})


def run(seed: int = 0, moving: int = 3) -> SessionResult:
    """One session on the yard with Avoid MObj waiting for the gap."""
    layout = load_layout(YARD)
    value_maps = exact_value_maps(layout, TrainingConfig(), WorldConfig())
    tree = with_behaviour(load_tree(), "avoid_mobj", "wait_for_gap")
    agent = AttentionalAgent(layout, value_maps, tree=tree, seed=seed)
    return run_session(gym.make(ENV_ID, layout=layout, moving=moving), agent, seed=seed)


if __name__ == "__main__":
    result = run()
    assert result.trace is not None
    trace = result.trace.arrays()
    held = trace["motor_leaf"] == list(trace["goal_ids"]).index("avoid_mobj")
    stays = int((trace["action"][held, 0] == STAY).sum())
    print(f"Wait For Gap held the motor in {held.sum()} of {len(held)} steps, {stays} of them")
    print(f"standing still; deliveries {result.summary['deliveries']},")
    print(f"collisions with moving objects {result.summary['collisions_mobj']}")
