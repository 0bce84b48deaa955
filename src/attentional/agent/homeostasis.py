"""The internal variables that homeostatic goals watch (SPEC 3.3's B-AI, eq. 2).

A homeostatic goal (Power Monitor) has a boundary map: a value map read at the
level of one of the robot's internal variables, whose value gives the goal's
B-AI. The variable says how its level is read from the percept, how many levels
it has (the boundary map's rows), where it is restored and when it counts as
restored; a rule asks the goal (:meth:`attentional.agent.goals.Goal.is_satisfied`,
...) and never reads the variable by name. To add a need, add its variable here
and name it in the goals tree (``boundary_variable``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from operator import attrgetter

from attentional.agent.observer import Percept
from attentional.world.config import WorldConfig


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
    station="at_C",
    satisfied="full",
    restoring="recharging until docked full",
)
"""The battery: 0 to ``max_energy`` units, restored by docking at C (SPEC 1.4)."""

INTERNAL_VARIABLES: dict[str, InternalVariable] = {ENERGY.name: ENERGY}
"""The internal variables a goals tree may name, by name."""
