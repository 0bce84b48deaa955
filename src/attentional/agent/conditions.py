"""Named conditions on the percept, used by the goals tree description.

A sequence's current step is its first child whose ``when`` conditions all
hold; ``complete_when`` says when a goal is done. Each condition may be
negated with a leading ``not ``. Names are compiled once, when the goals are
built (:func:`compile_conditions`), and evaluated every step (:func:`holds`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from attentional.agent.observer import Percept
from attentional.errors import known_names
from attentional.world.layout import Layout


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
    facts: dict[str, bool] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.facts = {}
        for name, test in CONDITIONS.items():
            self.facts[name] = test(self)


CONDITIONS: dict[str, Callable[[Situation], bool]] = {
    "at_A": lambda s: s.percept.cell == s.layout.terminal_a,
    "at_B": lambda s: s.percept.cell == s.layout.terminal_b,
    "at_C": lambda s: s.percept.cell == s.layout.terminal_c,
    "carrying": lambda s: s.percept.carrying,
    # A docked STAY charges, then pays idle_cost: with idle_cost > 0 the battery
    # never shows max_energy at the end of a step, so "full" allows for it.
    "full": lambda s: s.percept.energy >= s.max_energy - s.idle_cost,
    "all_delivered": lambda s: s.percept.deliveries >= s.transport_commands,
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
