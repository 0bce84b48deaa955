"""Named conditions on the percept, used by the goals tree description.

A sequence's current step is its first child whose ``when`` conditions all
hold; ``complete_when`` says when a goal is done. Each condition may be
negated with a leading ``not ``. Names are compiled once, when the goals are
built (:func:`compile_conditions`), and evaluated every step (:func:`holds`).

The energy's station is C (``at_C``, ``full``); a need beside energy
(``world.needs``) is named after its station S, one of W, F, H: ``at_S`` (the
robot is on S) and ``full_S`` (the need whose station is S is full). Named by
station, they are known before the world is (a goals tree is checked on its
own); in a world without a need at S, both are false.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from attentional.agent.observer import Percept
from attentional.errors import known_names
from attentional.world.config import STATION_SYMBOLS, WorldConfig
from attentional.world.layout import Layout

NeedFull = Mapping[str, tuple[int, int]]
"""By station symbol: the place of its need's level in ``Percept.needs``, and the level from
which it counts as full."""
_NO_NEEDS: NeedFull = {}


def station_condition(station: str) -> str:
    """The condition that holds on a station: ``at_C``, ``at_W``, ..."""
    return f"at_{station}"


def satisfied_condition(station: str) -> str:
    """The condition that holds once a station's need is full: ``full`` (C), ``full_W``, ..."""
    return "full" if station == "C" else f"full_{station}"


@dataclass
class Situation:
    """What conditions are evaluated against: the percept plus fixed facts of the session.

    Every condition is worked out once per step, when the situation is made. One is
    made every step, so it is a plain dataclass (a frozen one pays for each field it sets).
    """

    percept: Percept
    layout: Layout
    max_energy: int
    transport_commands: int
    idle_cost: int = 0
    need_full: NeedFull = field(default_factory=lambda: _NO_NEEDS)
    """The needs beside energy, by station (:data:`NeedFull`; see :func:`need_full_levels`)."""
    facts: dict[str, bool] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.facts = {}
        for name, test in CONDITIONS.items():
            self.facts[name] = test(self)


def need_full_levels(world: WorldConfig) -> NeedFull:
    """:data:`NeedFull` of a world's needs beside energy (``world.needs``).

    A STAY on the station restores, then pays the step's cost: the level never shows
    the capacity at the end of a step, so "full" allows for it (as energy's does). A
    plain dict, read only: the agent that keeps it is copied with it.
    """
    return {
        need.station: (index, need.capacity - need.step_cost)
        for index, need in enumerate(world.needs)
    }


def _at_station(station: str) -> Callable[[Situation], bool]:
    def test(s: Situation) -> bool:
        return station in s.need_full and s.percept.cell == s.layout.station(station)

    return test


def _full_at(station: str) -> Callable[[Situation], bool]:
    def test(s: Situation) -> bool:
        found = s.need_full.get(station)
        return found is not None and s.percept.needs[found[0]] >= found[1]

    return test


CONDITIONS: dict[str, Callable[[Situation], bool]] = {
    "at_A": lambda s: s.percept.cell == s.layout.terminal_a,
    "at_B": lambda s: s.percept.cell == s.layout.terminal_b,
    "at_C": lambda s: s.percept.cell == s.layout.terminal_c,
    "carrying": lambda s: s.percept.carrying,
    # A docked STAY charges, then pays idle_cost: with idle_cost > 0 the battery
    # never shows max_energy at the end of a step, so "full" allows for it.
    "full": lambda s: s.percept.energy >= s.max_energy - s.idle_cost,
    "all_delivered": lambda s: s.percept.deliveries >= s.transport_commands,
    **{station_condition(symbol): _at_station(symbol) for symbol in STATION_SYMBOLS},
    **{satisfied_condition(symbol): _full_at(symbol) for symbol in STATION_SYMBOLS},
}
"""Every condition a goals tree may name. To add one, add its test here."""


def check_condition(name: str) -> str | None:
    """What is wrong with a condition's name, or None if it is known."""
    base = name.removeprefix("not ").strip()
    if base not in CONDITIONS:
        return f"unknown condition {name!r}{known_names(base, sorted(CONDITIONS))}"
    return None


Compiled = tuple[tuple[str, bool], ...]
"""Conditions as ``(name, negated)`` pairs, ready to evaluate."""


def compile_conditions(conditions: Sequence[str]) -> Compiled:
    """Turn condition texts into ``(name, negated)`` pairs (names must be known)."""
    return tuple(
        (name.removeprefix("not ").strip(), name.startswith("not ")) for name in conditions
    )


def holds(conditions: Compiled, situation: Situation) -> bool:
    """Whether every compiled condition holds (an empty list always holds)."""
    facts = situation.facts
    for name, negated in conditions:  # noqa: SIM110  (a plain loop: this runs every step)
        if facts[name] == negated:
            return False
    return True
