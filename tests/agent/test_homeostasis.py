"""A homeostatic goal names the internal variable it watches, and rules ask the goal about it."""

from __future__ import annotations

from attentional.agent.conditions import Situation
from attentional.agent.config import AgentConfig
from attentional.agent.goals import Commitment, GoalsTree
from attentional.agent.homeostasis import ENERGY, INTERNAL_VARIABLES
from attentional.agent.observer import Percept
from attentional.agent.tree import load_tree
from attentional.world.config import WorldConfig
from attentional.world.objects import CellKind
from tests.agent.conftest import LANE, layout_of

LAYOUT = layout_of(LANE, "lane")  # C (4, 7)


def situation(cell: tuple[int, int], energy: int) -> Situation:
    percept = Percept(
        step=3,
        cell=cell,
        energy=energy,
        carrying=False,
        deliveries=0,
        moving=(),
        new_static={kind: () for kind in (CellKind.SOBJ, CellKind.PLUS, CellKind.MINUS)},
        charged_plus=frozenset(),
    )
    return Situation(percept, LAYOUT, max_energy=1000, transport_commands=10, idle_cost=1)


def test_power_monitor_watches_the_energy_and_answers_for_it() -> None:
    tree = GoalsTree.build(load_tree())
    power, transport = tree["power_monitor"], tree["transport"]
    assert INTERNAL_VARIABLES == {"energy": ENERGY}
    assert (power.internal_variable, transport.internal_variable) == (ENERGY, None)
    assert tree.homeostatic == [power]
    docked_full, docked_low, away_full = (
        situation((4, 7), 999),  # full: max_energy less a docked step's idle cost
        situation((4, 7), 998),
        situation((2, 0), 1000),
    )
    assert power.level(docked_low.percept) == 998
    assert [power.is_at_its_station(s) for s in (docked_full, docked_low, away_full)] == [
        True,
        True,
        False,
    ]
    assert [power.is_satisfied(s) for s in (docked_full, docked_low, away_full)] == [
        True,
        False,
        True,
    ]
    assert not transport.is_at_its_station(docked_full)
    assert not transport.is_satisfied(docked_full)


def test_the_commitment_is_power_monitors_own() -> None:
    tree = GoalsTree.build(load_tree())
    assert tree.committing == [tree["power_monitor"]]
    assert tree["power_monitor"].commitment == Commitment(
        "transport", (("at_C", False), ("full", False))
    )
    assert all(goal.commitment is None for goal in tree.goals if goal.id != "power_monitor")


def test_a_boundary_map_has_one_row_per_level_of_its_variable() -> None:
    tree = GoalsTree.build(load_tree())
    required = tree.required_value_maps(LAYOUT, AgentConfig(), WorldConfig(max_energy=300))
    assert required["energy"].shape == (301, 1)
    assert required["energy"].needed_by == "goal 'Power Monitor'"
