"""Goals at run time: composites as classes, each with its own evaluation of eq. (1).

A goal is built from a :class:`~attentional.agent.tree.GoalSpec`:

- :class:`LeafGoal` carries a :class:`~attentional.agent.behaviours.Behaviour`
  (its State Evaluation, Rules, Action Generation and Attention Controller);
- :class:`SequenceGoal` evaluates only its current step, read from the state
  every step (SPEC 3.4);
- :class:`SelectorGoal` evaluates every child and acts through the one of
  highest priority, which it keeps while that child is unfinished and still
  contributing.

Every step, :meth:`Goal.evaluate` runs bottom-up (the Monitor, the Attention
Controller, eq. 1); :meth:`Goal.descend` is a pure query of the leaf that would
act; :meth:`GoalsTree.end_step` is the one place where a selector's remembered
choice and the goals' states change after a decision. The model is py_trees'
``composites.py``: small classes, one fixed evaluation with hooks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from operator import attrgetter

from attentional.agent.attention import boundary_attention, decayed, priority
from attentional.agent.behaviours import BEHAVIOURS, Behaviour
from attentional.agent.conditions import Compiled, Situation, compile_conditions, holds
from attentional.agent.config import AgentConfig
from attentional.agent.context import StepContext
from attentional.agent.homeostasis import INTERNAL_VARIABLES, InternalVariable, internal_variables
from attentional.agent.observer import Percept
from attentional.agent.required_maps import RequiredMap
from attentional.agent.tree import GoalSpec, TreeSpec
from attentional.errors import InputError, known_names
from attentional.world.config import WorldConfig
from attentional.world.grid import moves
from attentional.world.layout import Layout


class GoalState(Enum):
    """Where a goal stands (SPEC 3.2)."""

    INACTIVE = "inactive"
    """Not on the path that acts this step."""
    ACTIVE = "active"
    """On the path of the winner of a sub-space this step."""
    SUSPENDED = "suspended"
    """A top-level goal that lost the competition (or is held by commitment) but keeps its place."""
    COMPLETED = "completed"
    """Its completion test holds this step."""
    FAILED = "failed"
    """It gave up this step: a Collect Obj+ whose M-AI decayed to 0 before it reached its Obj+."""


# The per-step code reads the states as module names: an enum member read from its
# class costs several times as much, and the goals are evaluated every step.
_INACTIVE = GoalState.INACTIVE
_ACTIVE = GoalState.ACTIVE
_SUSPENDED = GoalState.SUSPENDED
_COMPLETED = GoalState.COMPLETED
_OVER = (GoalState.COMPLETED, GoalState.FAILED)
"""The states of a goal that completed or failed this step."""


@dataclass(frozen=True)
class Commitment:
    """A goal's commitment (SPEC 3.4): from a switch to it, another goal waits.

    Attributes:
        suspends: Id of the top-level goal that does not compete for the motor meanwhile.
        until: When it ends (compiled conditions).
    """

    suspends: str
    until: Compiled


@dataclass(eq=False)
class Goal:
    """One goal of the tree and its per-step attention state (base of the three kinds).

    Attributes:
        spec: Its description.
        weight: Intrinsic weight W.
        id: Its id (the description's).
        children: Sub-goals, in description order.
        parent: The parent goal (None at the top level).
        state: Its :class:`GoalState`.
        sensory_attention: S-AI after decay.
        motor_attention: M-AI after decay.
        boundary_attention: B-AI.
        priority: ActInd of eq. (1).
        contributing: Whether it feeds its parent's eq. (1) this step.
        raw_motor_attention: This step's M-AI before decay.
        commitment: What a switch to it suspends, and until when (None: nothing).
        internal_variable: The internal variable its boundary map is read at (None: no
            boundary map).
    """

    spec: GoalSpec
    weight: float
    children: list[Goal] = field(default_factory=list)
    parent: Goal | None = None
    state: GoalState = GoalState.INACTIVE
    sensory_attention: float = 0.0
    motor_attention: float = 0.0
    boundary_attention: float = 0.0
    priority: float = 0.0
    contributing: bool = False
    raw_motor_attention: float = 0.0
    commitment: Commitment | None = None
    internal_variable: InternalVariable | None = None
    _subtree: list[Goal] | None = field(default=None, repr=False)
    _at_rest: bool = field(default=True, repr=False)
    id: str = field(init=False)

    def __post_init__(self) -> None:
        self.id = self.spec.id
        self._when: Compiled = compile_conditions(self.spec.when)
        self._complete_when: Compiled = compile_conditions(self.spec.complete_when)
        self._aggregates_motor = self.spec.motor_attention == "children"
        self._boundary_map = self.spec.boundary_map
        self._level_of = self.internal_variable.level if self.internal_variable else None
        self._quiet_priority = priority(self.weight, 0.0, 0.0, 0.0)
        """Eq. (1) with every index 0 and no contributing child (most goals, most steps)."""

    @property
    def name(self) -> str:
        """The goal's display name."""
        return self.spec.name

    @property
    def behaviour(self) -> Behaviour | None:
        """A leaf's modules (None for a composite)."""
        return None

    @property
    def is_finished(self) -> bool:
        """Completed this step."""
        return self.state is _COMPLETED

    @property
    def is_homeostatic(self) -> bool:
        """It watches an internal variable through a boundary map (Power Monitor)."""
        return self.internal_variable is not None

    def level(self, percept: Percept) -> int:
        """The level of the internal variable it watches (0 for a goal that watches none)."""
        return self._level_of(percept) if self._level_of is not None else 0

    def is_at_its_station(self, situation: Situation) -> bool:
        """The robot is where its internal variable is restored (at C for the energy)."""
        variable = self.internal_variable
        return variable is not None and situation.facts[variable.station]

    def is_satisfied(self, situation: Situation) -> bool:
        """Its internal variable is restored (the battery full)."""
        variable = self.internal_variable
        return variable is not None and situation.facts[variable.satisfied]

    @property
    def is_avoidance(self) -> bool:
        """All its leaves are avoid behaviours (left out when finding ``c'``)."""
        return all(leaf.behaviour.is_avoidance for leaf in self.leaves())

    def walk(self) -> list[Goal]:
        """This goal and all below it, parents first (the tree is fixed once built)."""
        if self._subtree is None:
            found = [self]
            for child in self.children:
                found.extend(child.walk())
            self._subtree = found
        return self._subtree

    def leaves(self) -> list[LeafGoal]:
        """Its leaves (itself for a leaf)."""
        return [goal for goal in self.walk() if isinstance(goal, LeafGoal)]

    def rest(self) -> None:
        """Zero its indices and decay memory and those of everything below (off the active path)."""
        for goal in self.walk():
            if goal._at_rest:  # nothing to zero: it has not been evaluated since it was
                continue
            goal.sensory_attention = goal.motor_attention = goal.boundary_attention = 0.0
            goal.priority = goal.raw_motor_attention = 0.0
            goal.contributing = False
            goal._at_rest = True

    def descend(self) -> LeafGoal | None:
        """The leaf that acts for this goal now (SPEC 3.4); changes nothing."""
        raise NotImplementedError

    # The evaluation of one step: children first, then the goal's own attention and eq. (1).
    def evaluate(self, ctx: StepContext) -> None:
        """Monitor, Attention Controller and eq. (1) for this goal and its active path."""
        children = self.children
        if children:
            self._evaluate_children(ctx)
        self._at_rest = False
        raw_sensory, raw_motor, done = self._own_attention(ctx)
        if self._complete_when and not done:
            done = holds(self._complete_when, ctx.situation)
        if self._aggregates_motor:
            raw_motor = 0.0
            for child in children:
                if child.raw_motor_attention > raw_motor:
                    raw_motor = child.raw_motor_attention
        self.raw_motor_attention = raw_motor
        # An index that is 0 and gets no new input stays 0: decay is worked out only otherwise.
        if raw_sensory or self.sensory_attention:
            config = ctx.config
            self.sensory_attention = decayed(
                raw_sensory, self.sensory_attention, config.decay, config.decay_floor
            )
        if raw_motor or self.motor_attention:
            config = ctx.config
            self.motor_attention = decayed(
                raw_motor, self.motor_attention, config.decay, config.decay_floor
            )
        boundary = 0.0
        if self._boundary_map is not None:
            boundary = boundary_attention(
                float(ctx.value_maps[self._boundary_map][self.level(ctx.percept), 0])
            )
        self.boundary_attention = boundary
        contributing: list[float] = []
        if children:
            for child in children:
                if child.contributing:
                    contributing.append(child.priority)
        self.contributing = bool(
            self.sensory_attention or self.motor_attention or boundary or contributing
        )
        if self.contributing:
            self.priority = priority(
                self.weight, self.sensory_attention, self.motor_attention, boundary, contributing
            )
        else:
            self.priority = self._quiet_priority
        if done:
            self.state = _COMPLETED
        elif not self.contributing and self._gave_up(ctx):
            self.state = GoalState.FAILED
        elif self.state in _OVER:
            self.state = _INACTIVE

    def _evaluate_children(self, ctx: StepContext) -> None:
        for child in self.children:
            child.evaluate(ctx)

    def _own_attention(self, ctx: StepContext) -> tuple[float, float, bool]:
        """Raw S-AI and M-AI of its own, and whether it completed (composites: none)."""
        return 0.0, 0.0, False

    def _gave_up(self, ctx: StepContext) -> bool:
        """Whether a goal that stopped contributing (and did not complete) failed."""
        return False


@dataclass(eq=False)
class LeafGoal(Goal):
    """A goal that acts itself, through its behaviour's modules."""

    leaf_behaviour: Behaviour | None = None

    @property
    def behaviour(self) -> Behaviour:
        """Its modules."""
        assert self.leaf_behaviour is not None, "a leaf is built with its behaviour"
        return self.leaf_behaviour

    def descend(self) -> LeafGoal:
        """Itself."""
        return self

    def _own_attention(self, ctx: StepContext) -> tuple[float, float, bool]:
        behaviour = self.leaf_behaviour
        assert behaviour is not None
        completed = behaviour.is_complete(ctx)
        if completed:
            self.sensory_attention = self.motor_attention = 0.0
            behaviour.on_complete()
        raw_sensory, raw_motor = behaviour.raw_attention(ctx)
        return raw_sensory, raw_motor, completed

    def _gave_up(self, ctx: StepContext) -> bool:
        behaviour = self.leaf_behaviour
        assert behaviour is not None
        return behaviour.on_idle(ctx)


@dataclass(eq=False)
class SequenceGoal(Goal):
    """Its current step acts: the first child whose ``when`` holds, read from the state.

    Attributes:
        current_step: The child that is its current step this step (None: none holds).
    """

    current_step: Goal | None = None

    def descend(self) -> LeafGoal | None:
        """Its current step's leaf."""
        return self.current_step.descend() if self.current_step is not None else None

    def _evaluate_children(self, ctx: StepContext) -> None:
        """Only the current step computes indices; the other steps rest (SPEC 3.3)."""
        current = None
        for child in self.children:
            if current is None and holds(child._when, ctx.situation):
                current = child
                child.evaluate(ctx)
            else:
                child.rest()
                child.state = _INACTIVE
        self.current_step = current


@dataclass(eq=False)
class SelectorGoal(Goal):
    """It acts through its child of highest priority, kept while unfinished and contributing.

    Attributes:
        chosen: The child it chose at the end of the last step (None: none yet, or the
            default first child, which is not kept once its siblings contribute).
    """

    chosen: Goal | None = None

    def choice(self) -> tuple[Goal, Goal | None]:
        """The child that acts now, and the one to remember (SPEC 3.4).

        The remembered child is kept while it is unfinished and contributing;
        otherwise the child of highest priority is chosen; when no child
        contributes the first child acts by default and nothing is remembered.
        """
        kept = self.chosen
        if kept is None or kept.is_finished or not kept.contributing:
            for child in self.children:
                if child.contributing:
                    break
            else:  # none contributes
                return self.children[0], None
            kept = max(self.children, key=_priority_of)
        return kept, kept

    def descend(self) -> LeafGoal | None:
        """The leaf of the child that acts now."""
        return self.choice()[0].descend()


_priority_of = attrgetter("priority")


_KINDS: dict[str, type[Goal]] = {
    "leaf": LeafGoal,
    "sequence": SequenceGoal,
    "selector": SelectorGoal,
}


@dataclass(eq=False)
class GoalsTree:
    """The goals of one agent, built from a description, with their per-step bookkeeping.

    Attributes:
        spec: The description.
        top: The top-level goals, in description order.
        goals: Every goal, parents first, in description order.
    """

    spec: TreeSpec
    top: list[Goal]
    goals: list[Goal]

    @classmethod
    def build(cls, spec: TreeSpec, world: WorldConfig | None = None) -> GoalsTree:
        """Fresh goals (indices 0, nothing remembered) for a description.

        Args:
            spec: The description.
            world: The world whose internal variables its homeostatic goals watch (the
                energy and each of ``world.needs``); None: the energy alone.

        Raises:
            InputError: If a goal watches an internal variable the world has not.
        """
        variables = internal_variables(world) if world is not None else INTERNAL_VARIABLES
        weights = spec.intrinsic_weights()
        by_id: dict[str, Goal] = {}
        top: list[Goal] = []
        for goal_spec in spec.goal:
            goal_class = _KINDS[goal_spec.kind]
            variable = None
            if goal_spec.boundary_map is not None:
                variable = variables.get(goal_spec.boundary_variable)
                if variable is None:
                    known = known_names(goal_spec.boundary_variable, sorted(variables))
                    raise InputError(
                        "goals tree",
                        f"goal {goal_spec.id!r} watches {goal_spec.boundary_variable!r}, which"
                        f" is no need of this world{known}",
                    )
            goal = goal_class(goal_spec, weights[goal_spec.id], internal_variable=variable)
            if isinstance(goal, LeafGoal) and goal_spec.behaviour is not None:
                behaviour_class = BEHAVIOURS[goal_spec.behaviour]
                goal.leaf_behaviour = behaviour_class(goal_spec.value_map, goal_spec.target)
            by_id[goal_spec.id] = goal
            if goal_spec.parent is None:
                top.append(goal)
            else:
                parent = by_id[goal_spec.parent]
                goal.parent = parent
                parent.children.append(goal)
        for goal_id, commitment in spec.commitments().items():
            until = compile_conditions(commitment.until)
            by_id[goal_id].commitment = Commitment(commitment.suspends, until)
        goals = [goal for root in top for goal in root.walk()]
        return cls(spec, top, goals)

    def __post_init__(self) -> None:
        self._by_id = {goal.id: goal for goal in self.goals}
        self._index = {goal.id: i for i, goal in enumerate(self.goals)}
        order = [*self.spec.tie_order, *(goal.id for goal in self.top)]
        self.tie_rank = {goal.id: order.index(goal.id) for goal in self.top}
        """Place of each top-level goal in the tie order (lower wins a tie)."""
        self.plain = [goal for goal in self.top if not goal.is_avoidance]
        """The top-level goals that are not avoid goals (they decide ``c'``)."""
        self.avoiding = [goal for goal in self.top if goal.is_avoidance]
        """The top-level avoid goals."""
        self.with_gripper = [
            goal
            for goal in self.top
            if any(leaf.behaviour.subspace == "gripper" for leaf in goal.leaves())
        ]
        """The top-level goals with a gripper leaf (the only ones that can ask for the gripper)."""
        self.homeostatic = [goal for goal in self.plain if goal.is_homeostatic]
        """The top-level goals that watch an internal variable, in description order."""
        self.committing = [goal for goal in self.top if goal.commitment is not None]
        """The top-level goals with a commitment, in description order."""
        self._path: dict[str, tuple[Goal, ...]] = {}
        for goal in self.goals:
            path: list[Goal] = []
            node: Goal | None = goal
            while node is not None:
                path.append(node)
                node = node.parent
            self._path[goal.id] = tuple(path)
        self._active: set[Goal] = set()

    def __getitem__(self, goal_id: str) -> Goal:
        return self._by_id[goal_id]

    def required_value_maps(
        self, layout: Layout, config: AgentConfig, world: WorldConfig
    ) -> dict[str, RequiredMap]:
        """Every value map a goal reads, in goal order, states x actions as its encoding says.

        A leaf's maps have one row per state of its behaviour's encoding and one column
        per motor action; a boundary map one row per level of its internal variable
        and one column.
        """
        num_actions = len(moves(world.connectivity))
        required: dict[str, RequiredMap] = {}
        for goal in self.goals:
            needed_by = f"goal {goal.name!r}"
            behaviour = goal.behaviour
            if behaviour is not None:
                rows = behaviour.num_states(layout, config.attention_range)
                for name in behaviour.required_maps(layout.plus_cells):
                    required.setdefault(name, RequiredMap((rows, num_actions), needed_by))
            variable = goal.internal_variable
            if goal.spec.boundary_map is not None and variable is not None:
                shape = (variable.num_levels(world), 1)
                required.setdefault(goal.spec.boundary_map, RequiredMap(shape, needed_by))
        return required

    def top_of(self, goal: Goal) -> Goal:
        """The top-level goal a goal belongs to (itself at the top level)."""
        return self._path[goal.id][-1]

    def index(self, goal_id: str | None) -> int:
        """Place of a goal in :attr:`goals` (-1 for None)."""
        return -1 if goal_id is None else self._index[goal_id]

    def end_step(self, acting: tuple[str | None, ...], suspended: frozenset[str]) -> None:
        """After a decision: remember each selector's choice and set every goal's state.

        This is the one place where a selector's remembered child changes: along
        the path of every unfinished top-level goal, each selector keeps the
        child it acted through (SPEC 3.4). Goals on the acting paths are ACTIVE;
        a top-level goal that lost, or is held by commitment, is SUSPENDED.

        Args:
            acting: Ids of the leaves that act this step (one per sub-space; None where none).
            suspended: The top-level goals held by commitment.
        """
        for root in self.top:
            if root.is_finished:
                continue
            goal: Goal | None = root
            while goal is not None:
                if isinstance(goal, SelectorGoal):
                    child, goal.chosen = goal.choice()
                    goal = child
                elif isinstance(goal, SequenceGoal):
                    goal = goal.current_step
                else:
                    goal = None
        on_path: set[Goal] = set()
        for leaf_id in acting:
            if leaf_id is not None:
                on_path.update(self._path[leaf_id])
        # Only this method makes a goal ACTIVE, so the goals whose state can change here
        # are those of the last step's acting paths, of this step's, and the top-level ones.
        for goal in self._active - on_path:
            if goal.state is _ACTIVE:
                goal.state = _SUSPENDED if goal.parent is None else _INACTIVE
        for goal in on_path:
            if goal.state not in _OVER:
                goal.state = _ACTIVE
        for goal in self.top:
            if goal.id in suspended and goal not in on_path and goal.state not in _OVER:
                goal.state = _SUSPENDED
        self._active = on_path
