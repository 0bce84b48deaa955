"""Leaf behaviours: the modules of a leaf goal (SPEC 3.2), one small class each.

A leaf is built from named, replaceable parts:

- **State Evaluation** (:meth:`Behaviour.map_state`, :meth:`Behaviour.is_complete`):
  projects the percept onto the goal's value-map state and tests completion;
- **Rules** (:meth:`Behaviour.values`): its value map, read at that state;
- **Action Generation** (:meth:`Behaviour.act`): the action in its own
  sub-space, through route planning and the Move primitive;
- **Attention Controller** (:meth:`Behaviour.raw_attention`): the raw S-AI and M-AI
  of SPEC 3.3 (the goal applies the decay).

The Observer and the Forward Models are the agent's, shared by all goals
(:mod:`attentional.agent.observer`); the Monitor is the goal's state update
(:mod:`attentional.agent.goals`). To change one leaf, subclass its behaviour
and register it in :data:`BEHAVIOURS` under a new name.
"""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np

from attentional.agent.attention import danger_of_moving, novelty_of_static, opportunity_of_plus
from attentional.agent.conditions import satisfied_condition
from attentional.agent.context import StepContext
from attentional.agent.route_planning import STAY, allowed_moves, best_action, is_terminal_cell
from attentional.learning.config import ONE_STEP_HORIZON
from attentional.learning.states import (
    NUM_SOBJ_STATES,
    cell_state,
    minus_state,
    mobj_state,
    num_minus_states,
    num_mobj_states,
    sobj_mask_state,
    window,
)
from attentional.learning.subproblems import collect_goal_name
from attentional.world.grid import Cell, Gripper, distance
from attentional.world.layout import Layout
from attentional.world.objects import CellKind

Subspace = Literal["motor", "gripper"]

_TERMINAL_INDEX = {"A": 0, "B": 1, "C": 2}
"""Place of each terminal letter in :attr:`Layout.terminals` (the stations W, F, H are found
with :meth:`Layout.station`)."""


class Behaviour:
    """A leaf's modules. Subclasses override what differs.

    Args:
        value_map: The value map it acts with (None for leaves without one).
        target: A terminal letter (A, B, C) or a need's station (W, F, H) for goto and
            dock leaves.
    """

    subspace: ClassVar[Subspace] = "motor"
    """The action sub-space it acts on."""
    needs_value_map: ClassVar[bool] = True
    """Its goals-tree entry must name a ``value_map``."""
    needs_target: ClassVar[bool] = False
    """Its goals-tree entry must name a ``target`` terminal."""
    is_avoidance: ClassVar[bool] = False
    """Avoid leaves are left out of the competition that finds ``c'`` (SPEC 3.3)."""
    plans_route: ClassVar[bool] = False
    """It is a Route-Planning leaf of the paper's Fig. 1 (``move_filter = "goto"``)."""

    def __init__(self, value_map: str | None = None, target: str | None = None) -> None:
        self.value_map = value_map
        self.target = target

    def required_maps(self, plus_cells: tuple[Cell, ...]) -> list[str]:
        """The value maps this leaf needs (checked when the agent is built)."""
        return [self.value_map] if self.value_map else []

    def num_states(self, layout: Layout, attention_range: int) -> int:
        """Rows its maps must have: one per grid cell by default (goto and collect maps)."""
        return layout.num_rows * layout.num_cols

    # State Evaluation
    def map_state(self, ctx: StepContext) -> int:
        """The state of its value map now: the agent's cell by default."""
        return cell_state(ctx.percept.cell, ctx.layout.num_cols)

    def is_complete(self, ctx: StepContext) -> bool:
        """Whether the goal is done (never, by default)."""
        return False

    def on_complete(self) -> None:
        """Forget what the finished goal was after (Monitor hook)."""

    def on_idle(self, ctx: StepContext) -> bool:
        """The goal has stopped contributing (Monitor hook); True if it gave up (failed)."""
        return False

    # Rules
    def values(self, ctx: StepContext) -> np.ndarray | None:
        """Its map's action values at the current state (None without a map)."""
        if self.value_map is None:
            return None
        return ctx.value_maps[self.value_map][self.map_state(ctx)]

    # Attention Controller
    def raw_attention(self, ctx: StepContext) -> tuple[float, float]:
        """Raw ``(S-AI, M-AI)`` before decay."""
        return 0.0, 0.0

    # Action Generation
    def act(self, ctx: StepContext) -> int:
        """The action in its sub-space (a motor index or a gripper action)."""
        values = self.values(ctx)
        if values is None:
            return STAY
        config = ctx.config
        guide = ctx.guide if self.is_avoidance and config.avoid_ties == "guided" else None
        return best_action(values, self.allowed_moves(ctx), ctx.rng, config.tie_tolerance, guide)

    def allowed_moves(self, ctx: StepContext) -> list[int]:
        """The motor actions the Move primitive allows this leaf now (SPEC 3.4).

        The prediction filter applies to the leaves ``agent.move_filter`` names;
        avoid leaves refuse SObj, border and Obj- cells in every case.
        """
        move_filter = ctx.config.move_filter
        return allowed_moves(
            ctx.percept,
            ctx.moves,
            ctx.layout,
            refuse_hazards=self.is_avoidance,
            cache=ctx.hazards,
            refuse_predicted=move_filter == "all" or (move_filter == "goto" and self.plans_route),
        )

    def intended_cell(self, ctx: StepContext, action: int) -> Cell:
        """The cell a motor action leads to (the agent's own for gripper leaves)."""
        if self.subspace != "motor":
            return ctx.percept.cell
        d_row, d_col = ctx.moves[action]
        return ctx.percept.cell[0] + d_row, ctx.percept.cell[1] + d_col


# Read as module names every step (an enum member read from its class costs several times as much).
_PLUS, _SOBJ, _MINUS = CellKind.PLUS, CellKind.SOBJ, CellKind.MINUS


class Goto(Behaviour):
    """Route-Planning + Move to a terminal or station with its goto map; watches MObjs (S-AI)."""

    needs_target = True
    plans_route = True

    def __init__(self, value_map: str | None = None, target: str | None = None) -> None:
        super().__init__(value_map, target)
        self._terminal_index = _TERMINAL_INDEX.get(target or "A")
        self._station = target if self._terminal_index is None else None

    def is_complete(self, ctx: StepContext) -> bool:
        """At the target terminal or station."""
        if self._station is not None:
            return ctx.percept.cell == ctx.layout.station(self._station)
        assert self._terminal_index is not None
        return ctx.percept.cell == ctx.layout.terminals[self._terminal_index]

    def raw_attention(self, ctx: StepContext) -> tuple[float, float]:
        """S-AI: the route planner's surprise at the moving objects in range."""
        return ctx.percept.moving_novelty, 0.0


class Dock(Behaviour):
    """Stay on a station until its need is full: on C (the default) until the battery is."""

    needs_value_map = False

    def __init__(self, value_map: str | None = None, target: str | None = None) -> None:
        super().__init__(value_map, target)
        self._satisfied = satisfied_condition(target or "C")

    def is_complete(self, ctx: StepContext) -> bool:
        """Full: ``full`` on C (max energy, less a docked step's cost), ``full_W`` on W, ..."""
        return ctx.situation.facts[self._satisfied]

    def act(self, ctx: StepContext) -> int:
        """STAY."""
        return STAY


class Pick(Behaviour):
    """Get Item: PICK at A (gripper sub-space; offers STAY for the motor)."""

    subspace = "gripper"
    needs_value_map = False

    def act(self, ctx: StepContext) -> int:
        """PICK."""
        return int(Gripper.PICK)


class Drop(Pick):
    """Leave Item: DROP at B."""

    def act(self, ctx: StepContext) -> int:
        """DROP."""
        return int(Gripper.DROP)


class CollectPlus(Behaviour):
    """Collect the nearest charged Obj+ in range, with that Obj+'s own collect map.

    The target is fixed when the Obj+ raises the goal's M-AI and kept until it
    is collected (completion) or the goal stops contributing (its M-AI has
    decayed to 0 away from the target: the goal failed). Keeping it while the
    agent steps out of range for a moment lets a learned map's roundabout
    greedy path reach it; after a failure that Obj+ is left alone for
    ``AgentConfig.collect_retry_steps`` steps, so that a map whose greedy path
    circles near the Obj+ cannot hold the robot there (it would otherwise trade
    the motor with Goto C until the battery is empty).
    """

    # Its value maps are not named in the tree: one per Obj+ of the layout, collect_plus_ROW_COL.
    needs_value_map = False

    def __init__(self, value_map: str | None = None, target: str | None = None) -> None:
        super().__init__(value_map, target)
        self.plus: Cell | None = None
        self.ignored_until: dict[Cell, int] = {}

    def required_maps(self, plus_cells: tuple[Cell, ...]) -> list[str]:
        """One collect map per Obj+ of the layout."""
        return [collect_goal_name(cell) for cell in plus_cells]

    def is_complete(self, ctx: StepContext) -> bool:
        """The agent stands on the Obj+ it was after (it has just collected it)."""
        return self.plus is not None and ctx.percept.cell == self.plus

    def on_complete(self) -> None:
        """Let go of the collected Obj+."""
        self.plus = None

    def on_idle(self, ctx: StepContext) -> bool:
        """The goal stopped contributing: if it had a target it failed; let go of it a while."""
        if self.plus is None:
            return False
        self.ignored_until[self.plus] = ctx.percept.step + ctx.config.collect_retry_steps
        self.plus = None
        return True

    def raw_attention(self, ctx: StepContext) -> tuple[float, float]:
        """S-AI: a never-seen Obj+ in range; M-AI: closeness of its (nearest charged) Obj+."""
        percept, reach = ctx.percept, ctx.config.attention_range
        if self.plus is not None and self.plus not in percept.charged_plus:
            self.plus = None
        if self.plus is None:
            # The nearest in range that is not left alone; ties in (row, col) order.
            nearest: tuple[int, Cell] | None = None
            for c in percept.charged_plus:
                d = distance(percept.cell, c)
                if (
                    d < reach
                    and (nearest is None or (d, c) < nearest)
                    and self.ignored_until.get(c, -1) <= percept.step
                ):
                    nearest = (d, c)
            if nearest is not None:
                self.plus = nearest[1]
        sensory = novelty_of_static(seen_before=not ctx.percept.new_static[_PLUS])
        if self.plus is None:
            return sensory, 0.0
        return sensory, opportunity_of_plus(distance(percept.cell, self.plus), reach)

    def values(self, ctx: StepContext) -> np.ndarray | None:
        """The collect map of the current target."""
        if self.plus is None:
            return None
        return ctx.value_maps[collect_goal_name(self.plus)][self.map_state(ctx)]


class AvoidMobj(Behaviour):
    """Avoid moving objects: state = nearest MObj in range and its predicted displacement.

    With a k-step map (``agent.avoid_mobj_horizon`` >= 2) its values are the map's
    values at each MObj in range, added up (SPEC 3.4): the map is one object's, and
    every object in range costs what it costs alone.
    """

    is_avoidance = True

    def num_states(self, layout: Layout, attention_range: int) -> int:
        """``num_mobj_states(R)`` (the encoding of :mod:`attentional.learning.states`)."""
        return num_mobj_states(attention_range)

    def map_state(self, ctx: StepContext) -> int:
        """``avoid_mobj`` state from the forward models' predictions."""
        return mobj_state(ctx.percept.cell, _predicted_moves(ctx), ctx.config.attention_range)

    def values(self, ctx: StepContext) -> np.ndarray | None:
        """The one-step map at the nearest MObj; a k-step map summed over the MObjs in range."""
        if self.value_map is None or ctx.config.avoid_mobj_horizon == ONE_STEP_HORIZON:
            return super().values(ctx)
        table = ctx.value_maps[self.value_map]
        seen = window(ctx.config.attention_range)
        states = seen.mobj_states(ctx.percept.cell, _predicted_moves(ctx))
        if len(states) <= 1:
            return table[states[0] if states else seen.no_mobj]
        return table[states].sum(axis=0)

    def raw_attention(self, ctx: StepContext) -> tuple[float, float]:
        """S-AI: surprise at MObjs in range; M-AI: predicted closeness to ``c'``."""
        motor = 0.0
        intended = ctx.intended
        # Off the grid too: a bump leaves the robot where an MObj may still run into it.
        if intended is not None and not is_terminal_cell(ctx.layout, intended):
            reach = ctx.config.attention_range
            for obj in ctx.percept.moving:
                danger = danger_of_moving(intended, obj.predicted_next, reach)
                if danger > motor:
                    motor = danger
        return ctx.percept.moving_novelty, motor


class AvoidSobj(Behaviour):
    """Avoid static objects and the border: state = the 8-neighbour mask."""

    is_avoidance = True

    def num_states(self, layout: Layout, attention_range: int) -> int:
        """``NUM_SOBJ_STATES`` (the encoding of :mod:`attentional.learning.states`)."""
        return NUM_SOBJ_STATES

    def map_state(self, ctx: StepContext) -> int:
        """``avoid_sobj`` state."""
        return sobj_mask_state(ctx.layout, ctx.percept.cell)

    def raw_attention(self, ctx: StepContext) -> tuple[float, float]:
        """S-AI: a never-seen SObj in range; M-AI: 1 if ``c'`` is an SObj or off the grid."""
        sensory = novelty_of_static(seen_before=not ctx.percept.new_static[_SOBJ])
        intended = ctx.intended
        motor = 1.0 if intended is not None and ctx.layout.is_blocked(intended) else 0.0
        return sensory, motor


class AvoidMinus(Behaviour):
    """Avoid Obj-: state = the nearest Obj- in range."""

    is_avoidance = True

    def num_states(self, layout: Layout, attention_range: int) -> int:
        """``num_minus_states(R)`` (the encoding of :mod:`attentional.learning.states`)."""
        return num_minus_states(attention_range)

    def map_state(self, ctx: StepContext) -> int:
        """``avoid_minus`` state."""
        return minus_state(ctx.percept.cell, ctx.layout.minus_cells, ctx.config.attention_range)

    def raw_attention(self, ctx: StepContext) -> tuple[float, float]:
        """S-AI: a never-seen Obj- in range; M-AI: 1 if ``c'`` is an Obj-."""
        sensory = novelty_of_static(seen_before=not ctx.percept.new_static[_MINUS])
        intended = ctx.intended
        motor = (
            1.0
            if intended is not None
            and ctx.layout.in_bounds(intended)
            and ctx.layout.kind_at(intended) is _MINUS
            else 0.0
        )
        return sensory, motor


BEHAVIOURS: dict[str, type[Behaviour]] = {
    "goto": Goto,
    "dock": Dock,
    "pick": Pick,
    "drop": Drop,
    "collect_plus": CollectPlus,
    "avoid_mobj": AvoidMobj,
    "avoid_sobj": AvoidSobj,
    "avoid_minus": AvoidMinus,
}
"""Behaviour names usable in a goals tree description."""


def _predicted_moves(ctx: StepContext) -> list[tuple[Cell, Cell]]:
    """``(cell, predicted displacement)`` of each MObj in sensor range (the forward models')."""
    return [
        (obj.cell, (obj.predicted_next[0] - obj.cell[0], obj.predicted_next[1] - obj.cell[1]))
        for obj in ctx.percept.moving
    ]
