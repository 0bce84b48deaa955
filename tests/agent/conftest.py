"""Tiny hand-made layouts, their exact value maps, and a step-by-step driver of the agent.

Every map is drawn with row 0 on top; cells are ``(row, col)``. The driver acts
through the Gymnasium environment exactly as :func:`run_session` does, and keeps,
for every step, the agent's :class:`Decision`, every goal's indices after the
decision, the env's ``info`` and the state before the action.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from attentional import ENV_ID
from attentional.agent.config import AgentConfig
from attentional.agent.goals import GoalState
from attentional.agent.observer import Percept
from attentional.agent.tree import TreeSpec
from attentional.arbitration import Decision
from attentional.attentional_agent import AttentionalAgent
from attentional.learning.config import TrainingConfig
from attentional.learning.training import ExactValueMapCache, exact_value_maps
from attentional.world.config import WorldConfig
from attentional.world.grid import Cell, moves
from attentional.world.layout import Layout, parse_layout
from attentional.world.moving import MovingObject

# Motor indices (8-connected) and gripper actions.
STAY, N, NE, E, SE, S, SW, W, NW = range(9)
NONE, PICK, DROP = range(3)

# The seven weights of SPEC 3.1, over the sum 52.
W_TRANSPORT, W_POWER, W_PLUS = 20 / 52, 10 / 52, 1 / 52
W_AVOID, W_MOBJ, W_SOBJ, W_MINUS = 5 / 52, 10 / 52, 5 / 52, 1 / 52

LANE = """\
...............
...............
A.............B
...............
.......C.......
"""
"""Open 5x15: A (2, 0), B (2, 14), C (4, 7). A->B is 14 moves; C is 2 rows below the lane."""

ALCOVE = """\
######+########
######.########
A.............B
#############..
#############.C
"""
"""A one-row lane A (2, 0) -> B (2, 14); an Obj+ at (0, 6) up a dead-end alcove (1, 6);
C (4, 14) below B, reached through (3, 13), (3, 14) or (4, 13).

Every shortest path A->B or A->C runs along row 2, so it passes the Obj+ at
distance 2 (columns 4..8) and never enters it.
"""

SOBJ_LANE = """\
.........
.........
A...#...B
.........
......C..
"""
"""Open 5x9 with an SObj at (2, 4) on the straight line A (2, 0) -> B (2, 8)."""

MINUS_LANE = """\
.........
.........
A...-...B
.........
......C..
"""
"""Open 5x9 with an Obj- at (2, 4) on the straight line A (2, 0) -> B (2, 8)."""

RECHARGE_TRIP = """\
...............
...............
...............
A.............B
...............
...............
............C..
"""
"""Open 7x15: A (3, 0), B (3, 14), C (6, 12): a 12-move trip from A to C."""

CROSSING = """\
...............
...............
...............
A.............B
...............
...............
...C...........
"""
"""Open 7x15: A (3, 0), B (3, 14), C (6, 3); room above and below the lane for MObj paths."""


def layout_of(text: str, name: str = "tiny") -> Layout:
    """Parse a layout given as text (checked like any layout file)."""
    return parse_layout(text, f"<{name}>", name=name)


EXACT = ExactValueMapCache()
"""The exact value maps the agent tests have made (each set once per test process)."""


def value_maps_of(layout: Layout, world: WorldConfig | None = None) -> dict[str, np.ndarray]:
    """The exact value maps of a layout."""
    return exact_value_maps(layout, TrainingConfig(), world or WorldConfig(), EXACT)


def beeline_map(layout: Layout, target: Cell) -> np.ndarray:
    """A goto map that knows nothing of hazards (like a poorly trained one).

    The value of a move is minus the Chebyshev distance from the cell it leads to
    to ``target``, minus 0.1 per row off the target's row: it heads straight for
    the target along its row, through SObj and Obj- alike.
    """
    q = np.zeros((layout.num_rows * layout.num_cols, len(moves(8))))
    for row in range(layout.num_rows):
        for col in range(layout.num_cols):
            for action, (d_row, d_col) in enumerate(moves(8)):
                r, c = row + d_row, col + d_col
                off = abs(r - target[0])
                q[row * layout.num_cols + col, action] = -(max(off, abs(c - target[1])) + 0.1 * off)
    return q


@dataclass(frozen=True)
class Step:
    """One step as the driver saw it.

    Attributes:
        position: The agent's cell before the action.
        energy: Its energy before the action.
        carrying: Whether it carried the item before the action.
        decision: The agent's :class:`Decision`.
        indices: ``{goal id: (priority, S-AI, M-AI, B-AI)}`` after the decision.
        info: The env's ``info`` of the step.
        mobj_cells: Where the moving objects were before the step.
        percept: The Observer's estimate the decision was made from.
        states: Every goal's :class:`GoalState` after the decision.
    """

    position: Cell
    energy: int
    carrying: bool
    decision: Decision
    indices: dict[str, tuple[float, float, float, float]]
    info: dict[str, Any]
    mobj_cells: tuple[Cell, ...]
    percept: Percept
    states: dict[str, GoalState]

    def predicted(self) -> list[Cell]:
        """The predicted next cells of the moving objects in sensor range."""
        return [obj.predicted_next for obj in self.percept.moving]

    @property
    def motor_goal(self) -> str | None:
        """The id of the top-level goal that won the motor."""
        return self.decision.motor_goal

    @property
    def motor_leaf(self) -> str | None:
        """The id of the leaf that produced the motor action."""
        return self.decision.motor_leaf

    @property
    def gripper_leaf(self) -> str | None:
        """The id of the leaf that produced the gripper action."""
        return self.decision.gripper_leaf

    def priority(self, goal_id: str) -> float:
        """Priority (eq. 1's ActInd) of a goal at this step."""
        return self.indices[goal_id][0]


class Driver:
    """The agent in the env, one step at a time, with room to change the world in between.

    Args:
        layout: The map.
        moving: The moving objects, or how many to generate at reset.
        value_maps: Value maps (the layout's exact ones by default).
        world: World settings, shared by the env and the agent.
        config: Agent settings.
        tree: A goals tree (the shipped one by default).
        seed: Seed of the env's reset and of the agent.
    """

    def __init__(
        self,
        layout: Layout,
        moving: Sequence[MovingObject] | int = (),
        value_maps: dict[str, np.ndarray] | None = None,
        world: WorldConfig | None = None,
        config: AgentConfig | None = None,
        tree: TreeSpec | None = None,
        seed: int = 0,
    ) -> None:
        self.world_config = world or WorldConfig()
        objects = moving if isinstance(moving, int) else list(moving)
        self.env = gym.make(ENV_ID, layout=layout, moving=objects, config=self.world_config)
        self.agent = AttentionalAgent(
            layout,
            value_maps if value_maps is not None else value_maps_of(layout, self.world_config),
            tree=tree,
            config=config,
            world=self.world_config,
            seed=seed,
        )
        self.observation, _ = self.env.reset(seed=seed)
        self.steps: list[Step] = []
        self.done = False

    @property
    def world(self) -> Any:
        """The env's :class:`World` (its state may be changed between steps)."""
        return self.env.unwrapped.world  # type: ignore[attr-defined]

    @property
    def position(self) -> Cell:
        """The agent's cell now."""
        return (int(self.observation["position"][0]), int(self.observation["position"][1]))

    def set_energy(self, energy: int) -> None:
        """Set the battery, in the world and in the observation the agent will see next."""
        self.world.energy = energy
        self.observation["energy"] = np.array([energy], dtype=np.int64)

    def step(self) -> Step:
        """One decision of the agent and one env step."""
        assert not self.done, "the session has ended"
        observation = self.observation
        mobj_cells = tuple(self.world.mobj_cells)
        action, decision = self.agent.act(observation)
        percept = decision.percept
        assert percept is not None
        indices = {
            goal.id: (
                goal.priority,
                goal.sensory_attention,
                goal.motor_attention,
                goal.boundary_attention,
            )
            for goal in self.agent.goals
        }
        self.observation, _, terminated, truncated, info = self.env.step(action)
        self.done = bool(terminated or truncated)
        step = Step(
            position=(int(observation["position"][0]), int(observation["position"][1])),
            energy=int(observation["energy"][0]),
            carrying=bool(observation["carrying"]),
            decision=decision,
            indices=indices,
            info=info,
            mobj_cells=mobj_cells,
            percept=percept,
            states={goal.id: goal.state for goal in self.agent.goals},
        )
        self.steps.append(step)
        return step

    def run(self, count: int) -> list[Step]:
        """Up to ``count`` steps (fewer if the session ends)."""
        return [self.step() for _ in range(count) if not self.done]

    def run_until(self, predicate: Callable[[Driver], bool], limit: int = 500) -> list[Step]:
        """Steps until ``predicate(self)`` holds before a step; fails after ``limit`` steps."""
        taken: list[Step] = []
        for _ in range(limit):
            if predicate(self):
                return taken
            taken.append(self.step())
        raise AssertionError(f"not reached in {limit} steps")
