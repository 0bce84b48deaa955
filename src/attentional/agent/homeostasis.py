"""The internal variables that homeostatic goals watch (SPEC 3.3's B-AI, eq. 2).

A homeostatic goal (Power Monitor, and the monitor of each need beside energy)
has a boundary map: a value map read at the level of one of the robot's
internal variables, whose value gives the goal's B-AI. The variable says how its
level is read from the percept, how many levels it has (the boundary map's
rows), where it is restored and when it counts as restored; a rule asks the goal
(:meth:`attentional.agent.goals.Goal.is_satisfied`, ...) and never reads the
variable by name. The energy is always one; each need of ``world.needs`` is
another (:func:`internal_variables`), named by the need.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from operator import attrgetter

from attentional.agent.conditions import satisfied_condition, station_condition
from attentional.agent.observer import Percept
from attentional.world.config import NeedConfig, WorldConfig


@dataclass(frozen=True)
class InternalVariable:
    """One internal variable of the robot and what its homeostatic goal needs to know of it.

    Attributes:
        name: Its name in the goals tree (``boundary_variable``).
        level: Its level in a percept (a row of the boundary map).
        num_levels: Its number of levels in a world (the boundary map's rows).
        capacity: Its largest level in a world (a rule's thresholds are shares of it).
        station: The condition that holds where it is restored (``at_C``).
        satisfied: The condition that holds once it is restored (``full``).
        restoring: What restoring it is, in a few words (decision reasons).
    """

    name: str
    level: Callable[[Percept], int]
    num_levels: Callable[[WorldConfig], int]
    capacity: Callable[[WorldConfig], int]
    station: str
    satisfied: str
    restoring: str


ENERGY = InternalVariable(
    name="energy",
    level=attrgetter("energy"),
    num_levels=lambda world: world.max_energy + 1,
    capacity=lambda world: world.max_energy,
    station=station_condition("C"),
    satisfied=satisfied_condition("C"),
    restoring="recharging until docked full",
)
"""The battery: 0 to ``max_energy`` units, restored by docking at C (SPEC 1.4)."""

INTERNAL_VARIABLES: dict[str, InternalVariable] = {ENERGY.name: ENERGY}
"""The internal variables of every world, by name (the energy); a goals tree file may name these."""


def need_variable(index: int, need: NeedConfig) -> InternalVariable:
    """The internal variable of ``world.needs[index]``: its level, 0 to its capacity.

    It is restored at its station (``at_W``) and counts as restored once full
    (``full_W``: its capacity, less what a step on the station costs).
    """
    return InternalVariable(
        name=need.name,
        level=lambda percept: percept.needs[index],
        num_levels=lambda world: world.needs[index].capacity + 1,
        capacity=lambda world: world.needs[index].capacity,
        station=station_condition(need.station),
        satisfied=satisfied_condition(need.station),
        restoring=f"restoring {need.name} at {need.station} until full",
    )


def internal_variables(world: WorldConfig) -> dict[str, InternalVariable]:
    """Every internal variable of a world, by name: the energy, then each of ``world.needs``."""
    variables = dict(INTERNAL_VARIABLES)
    for index, need in enumerate(world.needs):
        variables[need.name] = need_variable(index, need)
    return variables
