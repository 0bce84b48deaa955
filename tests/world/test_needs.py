"""Needs beside energy (SPEC 1.8): levels, costs, stations, rewards and depletion, by hand."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from attentional.errors import InputError
from attentional.world.config import NeedConfig, WorldConfig
from attentional.world.dynamics import World
from attentional.world.env import GridWorldEnv
from attentional.world.grid import Gripper
from attentional.world.layout import parse_layout
from attentional.world.objects import OBSERVED_OF_KIND, ObservedClass

BAY = "#########\n#A.....B#\n#.......#\n#C.....W#\n#########\n"
WATER = NeedConfig(
    name="water", station="W", capacity=5, step_cost=1, move_cost=1, restore_rate=3, reward=7.0
)
STAY = 0


def _world(**settings: object) -> World:
    config = WorldConfig(needs=(WATER,), **settings)  # type: ignore[arg-type]
    return World(parse_layout(BAY), (), config, np.random.default_rng(0))


def _east() -> int:
    from attentional.world.grid import moves

    return moves(8).index((0, 1))


def test_a_need_costs_per_step_and_more_per_move_and_its_end_ends_the_session() -> None:
    world = _world()
    assert world.levels == [5] and not world.is_depleted
    events = world.step(_east(), Gripper.NONE)
    assert world.levels == [3] and events.restored == (0,)  # 1 per step, 1 more for the move
    world.step(STAY, Gripper.NONE)
    assert world.levels == [2] and world.energy == 999  # energy paid its move only
    world.step(STAY, Gripper.NONE)
    events = world.step(STAY, Gripper.NONE)
    assert world.levels == [0]
    assert events.depleted and events.depleted_need == "water" and world.is_depleted
    assert world.depleted_need == "water"


def test_its_station_restores_it_and_rewards_the_first_restoring_step_of_a_stay() -> None:
    world = _world()
    world.agent = parse_layout(BAY).station("W")  # type: ignore[assignment]
    events = world.step(STAY, Gripper.NONE)  # full: nothing to add, no reward
    assert (world.levels, events.restored, events.reward) == ([4], (0,), 0.0)
    events = world.step(STAY, Gripper.NONE)  # adds 1 (to 5), then the step's 1
    assert (world.levels, events.restored, events.reward) == ([4], (1,), 7.0)
    events = world.step(STAY, Gripper.NONE)  # the same stay: no second reward
    assert (world.levels, events.restored, events.reward) == ([4], (1,), 0.0)


def test_energy_ends_first_and_is_named_so() -> None:
    world = _world(max_energy=1)
    events = world.step(_east(), Gripper.NONE)
    assert events.depleted and events.depleted_need == "energy"


def test_one_need_world_has_no_levels_and_names_energy_when_empty() -> None:
    world = World(parse_layout(BAY), (), WorldConfig(max_energy=1), np.random.default_rng(0))
    assert world.levels == []
    events = world.step(_east(), Gripper.NONE)
    assert events.depleted_need == "energy" and events.restored == ()


def test_a_station_is_seen_with_a_class_of_its_own_and_a_c_keeps_its_code() -> None:
    layout = parse_layout(BAY)
    assert OBSERVED_OF_KIND[layout.cells[layout.station("W")]] == ObservedClass.STATION_W
    assert OBSERVED_OF_KIND[layout.cells[layout.terminal_c]] == ObservedClass.TERMINAL_C


def test_a_need_without_its_station_in_the_layout_is_refused_in_one_line() -> None:
    food = NeedConfig(name="food", station="F")
    with pytest.raises(InputError, match=r"world.needs\[0\] has its station at F"):
        GridWorldEnv(layout=parse_layout(BAY), config=WorldConfig(needs=(food,)))


def test_two_stations_of_one_symbol_are_refused_where_the_second_is() -> None:
    with pytest.raises(InputError, match=r"duplicate station W.*line 3"):
        parse_layout("#########\n#A.....B#\n#W......#\n#C.....W#\n#########\n")


@pytest.mark.parametrize(
    ("needs", "message"),
    [
        ([{"name": "energy", "station": "W"}], "energy is the first need"),
        ([{"name": "a", "station": "W"}, {"name": "a", "station": "F"}], "two needs have the name"),
        ([{"name": "a", "station": "W"}, {"name": "b", "station": "W"}], "two needs have the st"),
        ([{"name": "a", "station": "C"}], "W', 'F' or 'H'"),
        ([{"name": f"n{i}", "station": s} for i, s in enumerate("WFHW")], "at most 3"),
    ],
)
def test_bad_needs_are_refused(needs: list[dict[str, object]], message: str) -> None:
    with pytest.raises(ValidationError, match=message):
        WorldConfig.model_validate({"needs": tuple(needs)})


def test_the_env_observes_every_need_and_passes_the_checker() -> None:
    from gymnasium.utils.env_checker import check_env

    env = GridWorldEnv(layout=parse_layout(BAY), config=WorldConfig(needs=(WATER,)), moving=0)
    check_env(env, skip_render_check=True)
    observation, _ = env.reset(seed=0)
    assert observation["needs"].tolist() == [5]
    assert observation["needs"] in env.observation_space["needs"]
    _, _, terminated, _, info = env.step((_east(), Gripper.NONE))
    assert observation is not None and not terminated and info["restored"] == (0,)
    for _ in range(3):
        _, _, terminated, _, info = env.step((STAY, Gripper.NONE))
    assert terminated and info["depleted"] and info["depleted_need"] == "water"
