"""A homeostatic goal names the internal variable it watches, and rules ask the goal about it."""

from __future__ import annotations

from importlib import resources

import pytest

from attentional.agent.conditions import Situation
from attentional.agent.config import AgentConfig
from attentional.agent.goals import Commitment, GoalsTree
from attentional.agent.homeostasis import ENERGY, INTERNAL_VARIABLES
from attentional.agent.observer import Percept
from attentional.agent.tree import load_tree, parse_tree
from attentional.errors import InputError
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


def _shipped_text() -> str:
    return resources.files("attentional.data").joinpath("goals.toml").read_text("utf-8")


def _with_own_commitment() -> str:
    """The shipped tree with Power Monitor's commitment written on the goal itself."""
    text = _shipped_text()
    table = "[commitment]\n"
    start = text.index(table)
    end = text.index("[[goal]]", start)
    own = '\n[goal.commitment]\nsuspends = "transport"\nuntil = ["at_C", "full"]\n'
    text = text[:start] + text[end:]
    anchor = 'id = "power_monitor"'
    at = text.index("\n\n", text.index(anchor))
    return text[:at] + own + text[at:]


def test_a_goal_may_hold_its_commitment_itself_with_the_same_meaning() -> None:
    own = parse_tree(_with_own_commitment())
    assert own.commitment is None
    assert own.commitments() == load_tree().commitments()
    tree = GoalsTree.build(own)
    assert tree.committing == [tree["power_monitor"]]
    assert tree["power_monitor"].commitment == Commitment(
        "transport", (("at_C", False), ("full", False))
    )


def test_a_shipped_tree_dumps_as_before_goals_held_commitments() -> None:
    dumped = load_tree().model_dump(mode="json")
    assert all("commitment" not in goal for goal in dumped["goal"])
    assert dumped["commitment"] == {
        "goal": "power_monitor",
        "suspends": "transport",
        "until": ["at_C", "full"],
    }


def test_a_commitment_written_twice_or_on_itself_is_refused() -> None:
    twice = _with_own_commitment() + (
        '\n[commitment]\ngoal = "power_monitor"\nsuspends = "transport"\n'
    )
    with pytest.raises(InputError, match="has a commitment of its own"):
        parse_tree(twice)
    itself = _with_own_commitment().replace('suspends = "transport"', 'suspends = "power_monitor"')
    with pytest.raises(InputError, match="cannot suspend itself"):
        parse_tree(itself)
    inner = _with_own_commitment().replace('suspends = "transport"', 'suspends = "goto_A"')
    with pytest.raises(InputError, match="'goto_A' is not a top-level goal"):
        parse_tree(inner)
