"""A monitor goal for each need beside energy, added to a goals tree for a world [ours].

A world's needs beside energy (``world.needs``, SPEC 1.8) are watched as the
energy is, each by a top-level goal shaped like Power Monitor (SPEC 3.1): a
selector whose value is the need's station reward, whose B-AI (eq. 2) comes
from the need's own boundary map (the value map named by the need, read at its
level), and whose one child restores it: Goto its station (the ``goto_W`` map)
while off it, then Dock there until full. Users do not write them: for each need
that no goal of the tree watches already, :func:`with_needs` adds

```
monitor_water   selector  value = reward, boundary_map = boundary_variable = "water"
└── restore_water sequence  complete_when = [at_W, full_W]
    ├── goto_W    goto W, value map goto_W     when = [not at_W]
    └── dock_W    dock W                        when = [at_W]
```

after the tree's own goals, in ``world.needs`` order. Each is placed in the tie
order right after the tree's energy monitor (the goal watching the energy), and
takes a commitment like its: from a switch to it, the goal that the energy
monitor's commitment suspends (Transport) waits until the robot is on the need's
station and the need is full. A tree of a world with energy alone is returned as
it is. The intrinsic weights are those of the paper's rule over every goal,
monitors included (W = |value| / sum |value|); a tree whose ``value_total`` is
set has the monitors' values added to it.
"""

from __future__ import annotations

from attentional.agent.conditions import satisfied_condition, station_condition
from attentional.agent.homeostasis import ENERGY
from attentional.agent.tree import GoalCommitmentSpec, GoalSpec, TreeSpec
from attentional.errors import InputError
from attentional.learning.subproblems import station_goal_name
from attentional.world.config import STATION_SYMBOLS, NeedConfig, WorldConfig

MONITOR_PREFIX = "monitor_"
"""The id of a need's monitor: ``monitor_`` and the need's name (``monitor_water``)."""


def monitor_id(need: NeedConfig) -> str:
    """The id of a need's monitor goal, e.g. ``monitor_water``."""
    return f"{MONITOR_PREFIX}{need.name}"


def monitor_goals(need: NeedConfig, suspends: str | None) -> tuple[GoalSpec, ...]:
    """A need's monitor and its sub-tree (see the module docstring), parents first.

    Args:
        need: The need.
        suspends: The goal a switch to the monitor suspends (None: no commitment).
    """
    station = need.station
    at, full = station_condition(station), satisfied_condition(station)
    title = need.name.replace("_", " ")
    monitor = GoalSpec(
        id=monitor_id(need),
        label=f"{title.capitalize()} Monitor",
        kind="selector",
        value=need.reward,
        boundary_map=need.name,
        boundary_variable=need.name,
        commitment=(
            GoalCommitmentSpec(suspends=suspends, until=(at, full)) if suspends else None
        ),
    )
    restore = GoalSpec(
        id=f"restore_{need.name}",
        label=f"Restore {title}",
        parent=monitor.id,
        kind="sequence",
        complete_when=(at, full),
    )
    goto = GoalSpec(
        id=station_goal_name(station),
        label=f"Goto {station}",
        parent=restore.id,
        behaviour="goto",
        target=station,
        value_map=station_goal_name(station),
        when=(f"not {at}",),
    )
    dock = GoalSpec(
        id=f"dock_{station}",
        label=f"Dock {station}",
        parent=restore.id,
        behaviour="dock",
        target=station,
        when=(at,),
    )
    return monitor, restore, goto, dock


def with_needs(tree: TreeSpec, world: WorldConfig) -> TreeSpec:
    """The tree with a monitor for each of ``world.needs`` that none of its goals watches.

    Raises:
        InputError: If a monitor's goal id is taken by a goal of the tree, or the tree
            names a condition of a station (``at_W``, ``full_W``) whose need the world
            has not.
    """
    _check_station_conditions(tree, world)
    watched = set(tree.watched())
    needs = [need for need in world.needs if need.name not in watched]
    if not needs:
        return tree
    energy = _energy_monitor(tree)
    commitment = tree.commitments().get(energy.id) if energy is not None else None
    suspends = commitment.suspends if commitment is not None else None
    ids = {g.id for g in tree.goal}
    added: list[GoalSpec] = []
    for need in needs:
        for goal in monitor_goals(need, suspends):
            if goal.id in ids:
                index = world.needs.index(need)
                raise InputError(
                    "goals tree",
                    f"goal id {goal.id!r} is taken: the monitor of world.needs[{index}]"
                    f" ({need.name!r}) adds a goal of that id",
                )
            ids.add(goal.id)
            added.append(goal)
    tie_order = list(tree.tie_order)
    if energy is not None and energy.id in tie_order:
        at = tie_order.index(energy.id) + 1
        tie_order[at:at] = [monitor_id(need) for need in needs]
    value_total = tree.value_total
    if value_total is not None:
        value_total += sum(abs(need.reward) for need in needs)
    return TreeSpec.model_validate(
        {
            "tie_order": tuple(tie_order),
            "value_total": value_total,
            "commitment": tree.commitment,
            "goal": (*tree.goal, *added),
        },
        context={"variables": (*tree.watched(), *(need.name for need in needs))},
    )


def _energy_monitor(tree: TreeSpec) -> GoalSpec | None:
    """The tree's first top-level goal that watches the energy (Power Monitor), if any."""
    for goal in tree.goal:
        if goal.parent is None and goal.boundary_map and goal.boundary_variable == ENERGY.name:
            return goal
    return None


def _check_station_conditions(tree: TreeSpec, world: WorldConfig) -> None:
    """Refuse a condition of a station whose need the world has not (it would never hold)."""
    stations = {need.station for need in world.needs}
    missing = {
        name: symbol
        for symbol in STATION_SYMBOLS
        if symbol not in stations
        for name in (station_condition(symbol), satisfied_condition(symbol))
    }
    named = [
        (goal.id, condition)
        for goal in tree.goal
        for condition in (
            *goal.when,
            *goal.complete_when,
            *(goal.commitment.until if goal.commitment is not None else ()),
        )
    ]
    if tree.commitment is not None:
        named += [(tree.commitment.goal, condition) for condition in tree.commitment.until]
    for goal_id, condition in named:
        symbol = missing.get(condition.removeprefix("not ").strip())
        if symbol is not None:
            raise InputError(
                "goals tree",
                f"goal {goal_id!r} names {condition!r}, and world.needs has no need at"
                f" station {symbol}",
            )
